# Per-run tables -> aggregate -> figures -> metrics -> report (scripts: analysis/cli.py sub-commands).


rule run_tables:
    input:
        shear=f"{RES}/shear/{RUN}/complete.json",
        tin=f"{RES}/templates/{{size}}/templates.in",
        pack=f"{RES}/pack/{{size}}/seed{{seed}}/complete.json",
    output:
        metrics=f"{RES}/tables/runs/{RUN}/run_metrics.json",
        force=f"{RES}/tables/runs/{RUN}/force.csv",
        budget=f"{RES}/tables/runs/{RUN}/budget.csv",
    params:
        py=PY,
        rundir=lambda wc, input: str(Path(input.shear).parent),
        outdir=lambda wc, output: str(Path(output.metrics).parent),
        cfg=lambda wc: json.dumps(run_tables_config(wc.size)),
    log:
        f"{RES}/logs/tables/{RUN}.log",
    resources:
        runtime=res("run_tables", "runtime"),
        mem_mb=res("run_tables", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli run-tables --rundir {params.rundir} --case {wildcards.case} --size {wildcards.size} "
        "--seed {wildcards.seed} --config {params.cfg:q} --outdir {params.outdir} > {log} 2>&1"


rule aggregate:
    input:
        [f"{RES}/tables/runs/{r['size']}/seed{r['seed']}/{r['case']}/run_metrics.json" for r in runs()],
    output:
        force=f"{RES}/tables/force.parquet",
        hist=f"{RES}/tables/histogram.parquet",
        budget=f"{RES}/tables/budget.csv",
        runs=f"{RES}/tables/runs.csv",
    params:
        py=PY,
        dirs=lambda wc, input: [str(Path(p).parent) for p in input],
        outdir=lambda wc, output: str(Path(output.runs).parent),
    log:
        f"{RES}/logs/aggregate.log",
    resources:
        runtime=res("aggregate", "runtime"),
        mem_mb=res("aggregate", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli aggregate --outdir {params.outdir} {params.dirs} > {log} 2>&1"


FIGS = {
    "fig1_friction_law": "fig1.rst",
    "fig2_specimens": "fig2.rst",
    "fig4_force_displacement": "fig4.rst",
    "fig5_energy_paper": "fig5_paper.rst",
    "fig5_energy_paper_whole": "fig5_paper_whole.rst",
    "fig5_energy_friction": "fig5_friction.rst",
    "fig5_stick_slip": "fig5_stick_slip.rst",
}


rule figures:
    input:
        tables=rules.aggregate.output,
        specimens=specimen_runs,
    output:
        png=[report(f"{RES}/figures/{f}.png", caption=f"../report/{cap}", category="Figures")
             for f, cap in FIGS.items()],
        other=[f"{RES}/figures/{f}.{ext}" for f in FIGS for ext in ("pdf", "json")],
    params:
        py=PY,
        cfg=json.dumps(config),
        tables=lambda wc, input: str(Path(input.tables[0]).parent),
        shear_root=f"{RES}/shear",   # where the specimen runs' dumps are (their markers are inputs)
        outdir=lambda wc, output: str(Path(output.png[0]).parent),
    log:
        f"{RES}/logs/figures.log",
    resources:
        runtime=res("figures", "runtime"),
        mem_mb=res("figures", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli figures --config {params.cfg:q} --tables {params.tables} "
        "--shear-root {params.shear_root} --outdir {params.outdir} > {log} 2>&1"


rule metrics:
    input:
        runs=rules.aggregate.output.runs,
    output:
        json=f"{RES}/metrics/findings.json",
        csv=report(f"{RES}/metrics/findings.csv", caption="../report/findings.rst", category="Findings"),
    params:
        py=PY,
        cfg=json.dumps(config),
    log:
        f"{RES}/logs/metrics.log",
    resources:
        runtime=res("metrics", "runtime"),
        mem_mb=res("metrics", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli metrics --config {params.cfg:q} --runs {input.runs} --out {output.json} > {log} 2>&1"


rule report:
    input:
        metrics=rules.metrics.output.json,
        runs=rules.aggregate.output.runs,
        figs=rules.figures.output.png,
        # the engine jobs' benchmark files: the report's cost section
        bench=lambda wc: engine_benchmarks(),
    output:
        md=f"{RES}/report/report.md",
        html=report(f"{RES}/report/report.html", caption="../report/findings_report.rst", category="Findings"),
    params:
        py=PY,
        cfg=json.dumps(config),
        figdir=lambda wc, input: str(Path(input.figs[0]).parent),
        stamp=stamp_json,
    log:
        f"{RES}/logs/report.log",
    resources:
        runtime=res("report", "runtime"),
        mem_mb=res("report", "mem_mb"),
    shell:
        "{params.py} -m analysis.cli report --config {params.cfg:q} --metrics {input.metrics} --runs {input.runs} "
        "--figdir {params.figdir} --stamp {params.stamp:q} --bench {input.bench} --md {output.md} --html {output.html} "
        "> {log} 2>&1"


# the campaign: the default target of a configuration without `study` (rule all, Snakefile)
STUDY_TARGETS["campaign"] = lambda wc: [rules.report.output.md, rules.report.output.html, rules.metrics.output.json]
