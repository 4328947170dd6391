# The scaling study (issue 16, docs/scaling.md): each scale of `scales` is the campaign with the keys the
# scale rules give it (analysis.studies.scaling.scale_overrides), a Snakemake module of this workflow
# (variant_module, common.smk) in {RES}/<scale>/; the report over every scale -> {RES}/report.md.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/scaling.yaml
#   (a planned scale, e.g. box4, through SLURM: --profile profiles/slurm ... results/scaling/box4/tables/runs.csv)
#
# Defined for the study's configuration only (`study: scaling`).
if config.get("study") == "scaling":
    from analysis.studies.variants import scaling_variants

    SCALES = config["scales"]
    # each scale's configuration: the rules applied to the study's configuration as given (RAW_CONFIG)
    SCALE_CFGS = scaling_variants(RAW_CONFIG)
    SCALE_REPORT_CFGS = json.dumps(SCALE_CFGS)        # as given, before the modules fill their defaults in
    for _n, _c in SCALE_CFGS.items():
        variant_module(f"scale_{rule_name(_n)}", _c)
    # the scales the report waits for: every one not planned, and a planned one once its runs table exists
    SCALES_IN = [n for n, s in SCALES.items()
                 if not s.get("planned") or Path(f"{RES}/{n}/tables/runs.csv").exists()]

    rule scaling_report:
        input:
            runs=[f"{RES}/{n}/tables/runs.csv" for n in SCALES_IN],
            bench=[f"{RES}/{n}/benchmarks/{kind}" for n in SCALES_IN
                   for kind in [f"pack/{s}/seed{k}.tsv" for s in SCALE_CFGS[n]["sizes"] for k in SCALE_CFGS[n]["seeds"]]
                   + [f"shear/{s}/seed{k}/{c}.tsv" for s in SCALE_CFGS[n]["sizes"] for k in SCALE_CFGS[n]["seeds"]
                      for c in SCALE_CFGS[n]["cases"]]],
        output:
            md=f"{RES}/report.md",
            html=report(f"{RES}/report.html", caption="../report/scaling.rst", category="scaling"),
            csv=f"{RES}/report/scaling.csv",
        params:
            py=PY,
            cfgs=SCALE_REPORT_CFGS,
            outdir=lambda wc, output: str(Path(output.csv).parent),
            stamp=stamp_json,
        log:
            f"{RES}/logs/scaling_report.log",
        resources:
            runtime=res("report", "runtime"),
            mem_mb=res("report", "mem_mb"),
        shell:
            "{params.py} -m analysis.cli scaling-report --configs {params.cfgs:q} --bench {input.bench} "
            "--stamp {params.stamp:q} --outdir {params.outdir} --md {output.md} --html {output.html} > {log} 2>&1"

    rule scaling:
        input:
            rules.scaling_report.output,

    STUDY_TARGETS["scaling"] = lambda wc: rules.scaling.input
