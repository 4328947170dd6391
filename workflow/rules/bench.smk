# The contact-model and integrator benchmark (docs/benchmark.md): tools/bench_contact.py, the script of the rule
# bench_contact (it times the engine on its own packed shear deck, in {RES}/work/), then the stamped report
# -> {RES}/report.md.
#
#   .venv/bin/snakemake --cores 2 --configfile config/studies/bench.yaml
#
# Defined for the study's configuration only (`study: bench`).
if config.get("study") == "bench":

    rule bench_contact:
        input:
            engine=ENGINE,
            tool="tools/bench_contact.py",
            decks=["inputs/pack.in", "inputs/shear.in"],
            lib=sorted(str(p) for p in Path("inputs/lib").glob("*.in")),
        output:
            txt=f"{RES}/bench_contact.txt",
        params:
            py=PY,
            workdir=f"{RES}/work",
            args=" ".join(shlex.quote(a) for a in config["bench"].get("args", [])),
        log:
            f"{RES}/logs/bench_contact.log",
        benchmark:
            f"{RES}/benchmarks/bench_contact.tsv"
        threads: 2                 # a timing: nothing else beside it (Snakemake caps it at --cores)
        resources:
            runtime=res("shear", "runtime"),
            mem_mb=res("shear", "mem_mb"),
        shell:
            "{params.py} {input.tool} --engine {input.engine} --workdir {params.workdir} --out {output.txt} "
            "{params.args} > {log} 2>&1"

    rule bench_report:
        input:
            txt=rules.bench_contact.output.txt,
            bench=f"{RES}/benchmarks/bench_contact.tsv",
        output:
            md=f"{RES}/report.md",
            html=report(f"{RES}/report.html", caption="../report/bench.rst", category="benchmark"),
        params:
            py=PY,
            stamp=stamp_json,
        log:
            f"{RES}/logs/bench_report.log",
        resources:
            runtime=res("report", "runtime"),
            mem_mb=res("report", "mem_mb"),
        shell:
            "{params.py} -m analysis.cli bench-report --txt {input.txt} --bench {input.bench} --stamp {params.stamp:q} "
            "--md {output.md} --html {output.html} > {log} 2>&1"

    rule bench:
        input:
            rules.bench_report.output,

    STUDY_TARGETS["bench"] = lambda wc: rules.bench.input
