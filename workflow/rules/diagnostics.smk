# The diagnostics study (docs/pipeline.md, Diagnostics): each variant of diagnostics.variants is the campaign
# with the variant's keys (a Snakemake module of this workflow, variant_module in common.smk) in
# {RES}/<variant>/; the summary puts the variants' per-run diagnostics side by side -> {RES}/report.md.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/diagnostics.yaml
#
# Defined for the study's configuration only (`study: diagnostics`).
if config.get("study") == "diagnostics":
    from analysis.studies.variants import diagnostics_variants

    DIAG = config["diagnostics"]
    DIAG_VARIANTS = DIAG["variants"]

    DIAG_CFGS = diagnostics_variants(RAW_CONFIG)     # each variant's configuration
    # the benchmark files of each variant's packings and shears (its own sizes, seeds and cases)
    DIAG_BENCH = [f"{RES}/{v}/benchmarks/{kind}" for v, c in DIAG_CFGS.items()
                  for kind in [f"pack/{s}/seed{k}.tsv" for s in c["sizes"] for k in c["seeds"]]
                  + [f"shear/{s}/seed{k}/{case}.tsv" for s in c["sizes"] for k in c["seeds"] for case in c["cases"]]]
    # one module per variant: its rules are diag_<variant>_<rule>, its outputs under {RES}/<variant>/
    for _v, _c in DIAG_CFGS.items():
        variant_module(f"diag_{rule_name(_v)}", _c)

    rule diagnostics_report:
        input:
            runs=[f"{RES}/{v}/tables/runs.csv" for v in DIAG_VARIANTS],
            bench=DIAG_BENCH,
        output:
            md=f"{RES}/report.md",
            html=report(f"{RES}/report.html", caption="../report/diagnostics.rst", category="diagnostics"),
            json=f"{RES}/diagnostics.json",
        params:
            py=PY,
            variants=list(DIAG_VARIANTS),
            cfg=json.dumps({k: DIAG[k] for k in ("baseline", "drive", "damping") if k in DIAG}
                           | {"fast_speed": config["analysis"]["diagnostics"]["fast_speed"],
                              "bootstrap": config["analysis"]["bootstrap"]}),
            stamp=stamp_json,
        log:
            f"{RES}/logs/diagnostics_report.log",
        resources:
            runtime=res("report", "runtime"),
            mem_mb=res("report", "mem_mb"),
        shell:
            "{params.py} -m analysis.cli diagnostics-summary --variants {params.variants} --runs {input.runs} "
            "--bench {input.bench} --config {params.cfg:q} --stamp {params.stamp:q} "
            "--md {output.md} --html {output.html} --json {output.json} > {log} 2>&1"

    rule diagnostics:
        input:
            rules.diagnostics_report.output,

    STUDY_TARGETS["diagnostics"] = lambda wc: rules.diagnostics.input
