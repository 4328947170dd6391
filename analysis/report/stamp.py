"""The stamp and cost section of every study's report: commit, config hash and command (the workflow's
``stamp_json``, workflow/rules/common.smk) and the CPU time of the study's jobs from Snakemake's benchmark files."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .markdown import markdown_table, number


def stamp_lines(stamp: dict) -> list[str]:
    """The stamp as Markdown list items (commit, config hash, command), then a blank line."""
    return [f"- commit: `{stamp.get('commit', 'unknown')}`", f"- config hash: `{stamp.get('config_hash', 'unknown')}`",
            f"- command: `{stamp.get('command', 'unknown')}`", ""]


def benchmark_cost(paths: list[str | Path]) -> pd.DataFrame:
    """Snakemake benchmark files -> one row each: path, wall s, CPU s (``cpu_time``), max RSS [MB]."""
    rows = []
    for p in map(Path, paths):
        t = pd.read_csv(p, sep="\t")
        rows.append({"path": str(p), "wall_s": float(t["s"].iloc[0]), "cpu_s": float(t["cpu_time"].iloc[0]),
                     "max_rss_mb": float(t["max_rss"].iloc[0])})
    return pd.DataFrame(rows, columns=["path", "wall_s", "cpu_s", "max_rss_mb"])


def cost_lines(cost: pd.DataFrame | None, kinds: list[tuple[str, str]]) -> list[str]:
    """CPU seconds per job from the benchmark files, one row per kind (label, a substring of the path) and
    the total of all files."""
    if cost is None or not len(cost):
        return []
    groups = [(k, cost[cost["path"].str.contains(sub, regex=False)]) for k, sub in kinds]
    rows = [[k, len(c), number(c["cpu_s"].mean()), f"{number(c['cpu_s'].min())}–{number(c['cpu_s'].max())}",
             number(c["wall_s"].mean()), number(c["cpu_s"].sum()), number(c["wall_s"].sum())] for k, c in groups if len(c)]
    rows.append(["all", len(cost), "", "", "", number(cost["cpu_s"].sum()), number(cost["wall_s"].sum())])
    return (["## Cost (Snakemake benchmark files of this run)", "",
             "CPU s = the benchmark's `cpu_time`: Snakemake samples the job's processes every 0.5 s for its "
             "first 15 s, then every 30 s, so the CPU after the last sample is missing — exact for short jobs, a "
             "lower bound for long ones. Wall s = the job's wall time (exact; includes waiting for a core on a "
             "shared machine).", ""]
            + markdown_table(["job", "n", "CPU s, mean", "CPU s, range", "wall s, mean", "CPU s, total", "wall s, total"], rows))
