# The shape study (docs/shape.md): each block model of shape.models is the campaign with the model's keys (a
# Snakemake module of this workflow, variant_module in common.smk) in {RES}/<model>/; the roughness drag tests
# of each model's template (inputs/roughness/drag.in, shape.drags) in {RES}/roughness/<size>/<model>/; the
# report over the models -> {RES}/report.md.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/shape.yaml
#
# Defined for the study's configuration only (`study: shape`).
if config.get("study") == "shape":
    from analysis.studies.variants import shape_variants

    SHAPE = config["shape"]
    SHAPE_CFGS = shape_variants(RAW_CONFIG)
    SHAPE_REPORT_CFGS = json.dumps(SHAPE_CFGS)        # as given, before the modules fill their defaults in
    for _m, _c in SHAPE_CFGS.items():
        variant_module(f"shape_{rule_name(_m)}", _c)
    ROUGH = f"{RES}/roughness"
    DRAG = f"{ROUGH}/{{size}}/{{model}}/{{bed}}/mu{{mu}}"
    SHAPE_SIZE = SHAPE.get("size", "large")
    # every drag test: size/model/bed/mu<mu> (its folder under ROUGH, its benchmark under {RES}/benchmarks/drag/)
    SHAPE_DRAGS = [f"{SHAPE_SIZE}/{m}/{bed}/mu{mu:g}" for m in SHAPE_CFGS for bed, mu in SHAPE.get("drags", [])]

    wildcard_constraints:
        model=_alt(SHAPE_CFGS),
        bed="fixed|free|none",
        mu=r"[0-9.eE+-]+",

    # one drag test of a model's template: one block pressed on a bed and dragged (docs/shape.md)
    rule shape_drag:
        input:
            engine=lambda wc: engine_binary(SHAPE_CFGS[wc.model], wc.size),
            deck="inputs/roughness/drag.in",
            lib=sorted(str(p) for p in Path("inputs/roughness").iterdir() if p.is_file()),
            tin=f"{RES}/{{model}}/templates/{{size}}/templates.in",
        output:
            f"{DRAG}/DONE",
        params:
            block_model=lambda wc: block_model(SHAPE_CFGS[wc.model], wc.size),
            dt=lambda wc: f"{size_dt(SHAPE_CFGS[wc.model], wc.size):g}",
            tdir=lambda wc, input: str(Path(input.tin).parent),
            out=lambda wc, output: str(Path(output[0]).parent),
        log:
            f"{RES}/logs/drag/{{size}}/{{model}}/{{bed}}/mu{{mu}}.log",
        benchmark:
            f"{RES}/benchmarks/drag/{{size}}/{{model}}/{{bed}}/mu{{mu}}.tsv"
        resources:
            runtime=res("shear", "runtime"),
            mem_mb=res("shear", "mem_mb"),
        shell:
            "mkdir -p {params.out} && {input.engine} -in {input.deck} -var block_model {params.block_model} "
            "-var tdir {params.tdir} -var bed {wildcards.bed} -var mu {wildcards.mu} -var dt {params.dt} "
            "-var out_dir {params.out} -log none > {log} 2>&1"

    rule shape_report:
        input:
            findings=[f"{RES}/{m}/metrics/findings.json" for m in SHAPE_CFGS],
            runs=[f"{RES}/{m}/tables/runs.csv" for m in SHAPE_CFGS],
            drags=[f"{ROUGH}/{d}/DONE" for d in SHAPE_DRAGS],
            bench=[f"{RES}/{m}/benchmarks/{kind}" for m, c in SHAPE_CFGS.items()
                   for kind in [f"pack/{s}/seed{k}.tsv" for s in c["sizes"] for k in c["seeds"]]
                   + [f"shear/{s}/seed{k}/{case}.tsv" for s in c["sizes"] for k in c["seeds"] for case in c["cases"]]]
                  + [f"{RES}/benchmarks/drag/{d}.tsv" for d in SHAPE_DRAGS],
        output:
            md=f"{RES}/report.md",
            html=report(f"{RES}/report.html", caption="../report/shape.rst", category="shape"),
            json=f"{RES}/shape.json",
        params:
            py=PY,
            cfgs=SHAPE_REPORT_CFGS,
            size=SHAPE_SIZE,
            # the drag tests' root: <root>/<size>/<model>/<bed>/mu<mu>/DONE
            rough=lambda wc, input: str(Path(input.drags[0]).parents[4]) if input.drags else ROUGH,
            campaign=f"--campaign {SHAPE['campaign']}" if SHAPE.get("campaign") else "",
            stamp=stamp_json,
        log:
            f"{RES}/logs/shape_report.log",
        resources:
            runtime=res("report", "runtime"),
            mem_mb=res("report", "mem_mb"),
        shell:
            "{params.py} -m analysis.cli shape-report --configs {params.cfgs:q} --size {params.size} "
            "--roughness-root {params.rough} {params.campaign} --bench {input.bench} --stamp {params.stamp:q} "
            "--md {output.md} --html {output.html} --json {output.json} > {log} 2>&1"

    rule shape:
        input:
            rules.shape_report.output,

    STUDY_TARGETS["shape"] = lambda wc: rules.shape.input
