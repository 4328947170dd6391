# The time-step convergence study (issue 21, 1b): every packing of sizes x seeds sheared with every case at
# each factor of dt_convergence.factors x block_sizes.<size>.dt (the shear's own dt; the packing keeps its
# step), then the findings' metrics side by side with their seed scatter -> {RES}/report.md.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/dt_convergence.yaml
#   (its `study: dt_convergence` makes rule all this study's target, registered below; or name the target
#   rule dt_convergence before --configfile)
#
# The shear, run-tables and aggregate jobs are the campaign's rules (`use rule`) with the factor in their
# paths ({RES}/dtx<factor>/...) and the shear dt in their variables; the campaign's own jobs are untouched.
#
# Defined for the study's configuration only (`study: dt_convergence`): its report shares the path {RES}/report.md
# with the other studies'.
if config.get("study") == "dt_convergence":
    from analysis.studies.dt_convergence import factor_label

    DT_FACTORS = [float(f) for f in config.get("dt_convergence", {}).get("factors", [1.0, 0.5])]
    DTX = f"{RES}/dtx{{dtf}}"     # a study job's folder: the factor as factor_label spells it

    # the shear time step of a study job: its factor x the size's dt
    dt_shear = lambda wc: float(wc.dtf) * size_dt(config, wc.size)
    # the benchmark files of the study's packings and shears (the report's cost table)
    DT_BENCH = engine_benchmarks([f"{RES}/dtx{factor_label(f)}" for f in DT_FACTORS])
    # (no `def` here: snakemake --lint asks for functions in common.smk; the study's helpers are expressions)

    wildcard_constraints:
        dtf=_alt([factor_label(f) for f in DT_FACTORS]),

    use rule shear as shear_dt with:
        output:
            f"{DTX}/shear/{RUN}/complete.json",
        params:
            vars=lambda wc, input: json.dumps(shear_vars(config, wc.case, wc.size, int(wc.seed), str(Path(input.tin).parent),
                                                         str(Path(input.pack).parent), dt=dt_shear(wc))),
        log:
            f"{DTX}/logs/shear/{RUN}.log",
        benchmark:
            f"{DTX}/benchmarks/shear/{RUN}.tsv"

    use rule run_tables as run_tables_dt with:
        input:
            shear=f"{DTX}/shear/{RUN}/complete.json",
            tin=f"{RES}/templates/{{size}}/templates.in",
            pack=f"{RES}/pack/{{size}}/seed{{seed}}/complete.json",
        output:
            metrics=f"{DTX}/tables/runs/{RUN}/run_metrics.json",
            force=f"{DTX}/tables/runs/{RUN}/force.csv",
            budget=f"{DTX}/tables/runs/{RUN}/budget.csv",
        log:
            f"{DTX}/logs/tables/{RUN}.log",

    use rule aggregate as aggregate_dt with:
        input:
            lambda wc: [f"{RES}/dtx{wc.dtf}/tables/runs/{r['size']}/seed{r['seed']}/{r['case']}/run_metrics.json"
                        for r in runs()],
        output:
            force=f"{DTX}/tables/force.parquet",
            hist=f"{DTX}/tables/histogram.parquet",
            budget=f"{DTX}/tables/budget.csv",
            runs=f"{DTX}/tables/runs.csv",
        log:
            f"{DTX}/logs/aggregate.log",

    rule dt_convergence_report:
        input:
            runs=[f"{RES}/dtx{factor_label(f)}/tables/runs.csv" for f in DT_FACTORS],
            bench=DT_BENCH,
        output:
            md=f"{RES}/report.md",
            html=report(f"{RES}/report.html", caption="../report/dt_convergence.rst", category="dt convergence"),
            json=f"{RES}/dt_convergence.json",
        params:
            py=PY,
            cfg=json.dumps(config),
            factors=" ".join(factor_label(f) for f in DT_FACTORS),
            stamp=stamp_json,
        log:
            f"{RES}/logs/dt_convergence_report.log",
        resources:
            runtime=res("report", "runtime"),
            mem_mb=res("report", "mem_mb"),
        shell:
            "{params.py} -m analysis.cli dt-convergence --config {params.cfg:q} --factors {params.factors} "
            "--runs {input.runs} --bench {input.bench} --stamp {params.stamp:q} "
            "--md {output.md} --html {output.html} --json {output.json} > {log} 2>&1"

    rule dt_convergence:
        input:
            rules.dt_convergence_report.output,

    STUDY_TARGETS["dt_convergence"] = lambda wc: rules.dt_convergence.input
