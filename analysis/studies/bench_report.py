"""The benchmark's report (the rule bench_report, workflow/rules/bench.smk; ``iceshear bench-report``): the
workflow's stamp (commit, config hash, command), the CPU time of the benchmark job (its Snakemake benchmark
file), then tools/bench_contact.py's own output (its stamp: commit, engine key, machine, load; the ratios)."""
from __future__ import annotations

from pathlib import Path

from ..readers.io import write_text
from ..report.markdown import markdown_to_html
from ..report.stamp import benchmark_cost, cost_lines, stamp_lines


def bench_markdown(txt: str, stamp: dict, bench: list[str]) -> str:
    L = ["# Contact-model and integrator benchmark", ""] + stamp_lines(stamp)
    L += ["The benchmark's own output (tools/bench_contact.py; what it measures: docs/benchmark.md):", "", "```",
          txt.rstrip("\n"), "```", ""]
    L += cost_lines(benchmark_cost(bench) if bench else None, [("benchmark", "/benchmarks/bench_contact")])
    return "\n".join(L) + "\n"


def write_bench_report(txt_path: Path, stamp: dict, bench: list[str], md_path: Path, html_path: Path) -> None:
    md = bench_markdown(Path(txt_path).read_text(), stamp, bench)
    write_text(md, md_path)
    write_text(markdown_to_html(md, "iceshear: benchmark"), html_path)
