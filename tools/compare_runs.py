#!/usr/bin/env python3
"""Put the runs of two result trees side by side: each run's force metrics, stored energy and books,
per case the mean and seed scatter before and after, and which runs jam.

Made for a change to the engine that moves every trajectory (issue 27: the reset of a parted pair's
history): the same config run at the commit before and at the commit after, each in its own
checkout (config/studies/history_reset.yaml says how), then

    .venv/bin/python tools/compare_runs.py BEFORE_RESULTS AFTER_RESULTS --out docs/measured/history_reset

writes report.md (stamped with both commits: each tree's checkout, or --before-commit/--after-commit)
and runs.csv (one row per run and tree), and prints both trees' CPU time from Snakemake's benchmark
files (pack and shear jobs: the campaign's cost before and after a speed-up, the same command). Reads, per run, results/tables/runs/<size>/seed<k>/<case>/run_metrics.json and
results/shear/<size>/seed<k>/<case>/timeseries.csv.

A run is called **jammed** (analysis/tables/jams.py) when the elastic energy stored in its contacts at the end of the shear
exceeds JAM_SHARE (5 %) of the work put in: a rubble that shears stores little at the end, a locked
chain of blocks holds its springs (the jam of af7c740's large seed 2, mu = 0.7: 24 J of 42 J). The
report lists every run's share, so the threshold can be judged against the runs themselves.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from analysis.readers.io import read_timeseries  # noqa: E402
from analysis.tables.jams import JAM_SHARE, is_jammed, jam_summary, stored_share  # noqa: E402,F401


def run_dirs(results: Path) -> list[tuple[str, int, str, Path]]:
    """(size, seed, case, tables dir) of every run with metrics under results/tables/runs."""
    out = []
    for m in sorted((results / "tables" / "runs").glob("*/seed*/*/run_metrics.json")):
        case, seed, size = m.parent.name, int(m.parent.parent.name[4:]), m.parent.parent.parent.name
        out.append((size, seed, case, m.parent))
    return out



def run_row(results: Path, size: str, seed: int, case: str, tables: Path) -> dict:
    """The compared numbers of one run."""
    m = json.loads((tables / "run_metrics.json").read_text())
    saw = m.get("sawtooth") or {}
    budget = m.get("budget") or {}
    row = {"size": size, "seed": seed, "case": case,
           "mean_force_per_m": m.get("mean_shear_force_per_m", float("nan")),
           "sawtooth_index": saw.get("sawtooth_index", float("nan")),
           "drops_per_cm": saw.get("drops_per_cm", float("nan")),
           "closure_fraction": budget.get("closure_fraction", float("nan")),
           "work_in": budget.get("work_in", float("nan"))}
    ts = read_timeseries(results / "shear" / size / f"seed{seed}" / case / "timeseries.csv")
    thickness = float(m.get("thickness", float("nan")))
    row["peak_force_per_m"] = float(ts["shear_force"].abs().max()) / thickness
    if "elastic" in ts:
        el = ts["elastic"]
    else:
        el = ts.get("elastic_n", 0.0) + ts.get("elastic_t", 0.0)
    row["elastic_end"] = float(np.asarray(el, float)[-1])
    row["stored_share"] = stored_share(row["elastic_end"], row["work_in"])
    row["jammed"] = is_jammed(row["elastic_end"], row["work_in"])
    # where the stored energy sits (the contacts at the end; runs made before the deck wrote them have none)
    rundir = results / "shear" / size / f"seed{seed}" / case
    row["place"], row["place_share"] = None, float("nan")
    if (rundir / "contacts" / "pairs_final.dump").is_file():
        j, _ = jam_summary(rundir)
        row["place"], row["place_share"] = j["place"], j["place_share"]
    return row


def same_packing(before: Path, after: Path, size: str, seed: int) -> bool:
    """Whether the two trees sheared the same packing of (size, seed): its final dump and pack_info.csv
    byte for byte the same (then the runs are paired: only the shear differs)."""
    files = ("pack_info.csv", "dump/pack_final.dump")
    pb, pa = (t / "pack" / size / f"seed{seed}" for t in (before, after))
    return all((pb / f).is_file() and (pa / f).is_file() and (pb / f).read_bytes() == (pa / f).read_bytes()
               for f in files)


def collect(results: Path, label: str) -> pd.DataFrame:
    rows = [run_row(results, *r) for r in run_dirs(results)]
    if not rows:
        raise SystemExit(f"compare_runs: no runs under {results}/tables/runs (run the pipeline first)")
    df = pd.DataFrame(rows)
    df["tree"] = label
    return df


def paired_table(g: pd.DataFrame, metric: str) -> pd.DataFrame | None:
    """The metric per seed (rows) and tree (columns before, after) when every seed of the case was sheared
    from the same packing in both trees (the ``same_packing`` column) and has the metric in both; else None."""
    if "same_packing" not in g or not g["same_packing"].all():
        return None
    w = g.pivot_table(index="seed", columns="tree", values=metric, aggfunc="first")
    if not {"before", "after"} <= set(w.columns) or w.isna().any().any() or len(w) < 2:
        return None
    return w.astype(float)


def paired_differences(g: pd.DataFrame, metric: str) -> pd.Series | None:
    """after - before per seed of paired runs (paired_table); else None."""
    w = paired_table(g, metric)
    return None if w is None else w["after"] - w["before"]


def paired_log_ratios(g: pd.DataFrame, metric: str) -> pd.Series | None:
    """ln(after / before) per seed of paired runs whose metric is > 0 in both trees; else None."""
    w = paired_table(g, metric)
    return None if w is None or (w <= 0).any().any() else np.log(w["after"] / w["before"])


def case_table(df: pd.DataFrame, metric: str) -> pd.DataFrame:
    """Per size and case: mean and sample sd over seeds before and after, the change of the mean and
    whether it lies beyond twice its standard error: of the per-seed differences where both trees
    sheared the same packings (paired), else of the two trees' seeds as independent samples."""
    out = []
    for (size, case), g in df.groupby(["size", "case"], sort=True):
        b = g[g.tree == "before"][metric].astype(float).dropna()
        a = g[g.tree == "after"][metric].astype(float).dropna()
        se = math.sqrt((b.var(ddof=1) / len(b) if len(b) > 1 else float("nan")) +
                       (a.var(ddof=1) / len(a) if len(a) > 1 else float("nan")))
        d = a.mean() - b.mean()
        pairs = paired_differences(g, metric)
        ratio, ratio_se = float("nan"), float("nan")
        if pairs is not None:       # the same packings: the seeds' own differences carry the scatter
            se = pairs.std(ddof=1) / math.sqrt(len(pairs))
            lr = paired_log_ratios(g, metric)
            if lr is not None:      # the typical factor a seed moves by (geometric mean) and its s.e. in log
                ratio, ratio_se = math.exp(lr.mean()), lr.std(ddof=1) / math.sqrt(len(lr))
        out.append({"size": size, "case": case, "n_before": len(b), "n_after": len(a),
                    "paired": pairs is not None, "ratio_gmean": ratio, "ratio_log_se": ratio_se,
                    "before_mean": b.mean(), "before_sd": b.std(ddof=1), "after_mean": a.mean(),
                    "after_sd": a.std(ddof=1), "before_median": b.median(), "after_median": a.median(), "change": d, "change_rel": d / b.mean() if b.mean() else float("nan"),
                    "beyond_2se": bool(abs(d) > 2 * se) if se == se else None})
    return pd.DataFrame(out)


def cpu_seconds(results: Path) -> dict[str, float]:
    """CPU time [s] of a tree's engine jobs from Snakemake's benchmark files (cpu_time column):
    'pack', 'shear', and 'shear <size>' per block size."""
    out: dict[str, float] = {}
    for kind in ("pack", "shear"):
        for f in sorted((results / "benchmarks" / kind).glob("**/*.tsv")):
            t = pd.read_csv(f, sep="\t")
            if "cpu_time" not in t or not len(t):
                continue
            cpu = float(t["cpu_time"].iloc[-1])
            out[kind] = out.get(kind, 0.0) + cpu
            if kind == "shear":
                size = f.relative_to(results / "benchmarks" / kind).parts[0]
                out[f"shear {size}"] = out.get(f"shear {size}", 0.0) + cpu
    return out


def git_commit(tree: Path) -> str:
    try:
        return subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (subprocess.CalledProcessError, FileNotFoundError):
        return "unknown"


def fmt(x, spec=".3g") -> str:
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if x is None or (isinstance(x, float) and x != x):
        return "–"
    return format(x, spec)


def factor(gmean: float, log_se: float) -> str:
    """'1.02 ×/÷ 1.25': the geometric mean of the paired ratios and exp of its standard error in log."""
    return "–" if gmean != gmean else f"{gmean:.3g} ×/÷ {math.exp(log_se):.3g}"


def place(r) -> str:
    """Where most of a run's stored energy sits and its share ('–' without the contacts at the end)."""
    return "–" if not isinstance(r.place, str) else f"{r.place} ({r.place_share:.0%})"


def markdown(df: pd.DataFrame, stamps: dict, cpu: dict | None = None) -> str:
    lines = ["# Before and after: " + stamps["what"], "",
             f"Made by `tools/compare_runs.py` on {stamps['date']}: before = `{stamps['before']}` "
             f"(commit {stamps['before_commit']}), after = `{stamps['after']}` (commit {stamps['after_commit']}); "
             f"this file written at commit {stamps['tool_commit']}.", "",
             f"A run is **jammed** when the elastic energy stored at the end exceeds {JAM_SHARE:.0%} of the work "
             "put in. Per case: mean ± sample sd over seeds; 'beyond' = the change of the mean exceeds twice "
             "its standard error: " + ("of the per-seed differences (**paired**: every run of both trees sheared the "
             "same packing, its final dump and pack_info.csv byte for byte the same)" if df["same_packing"].all()
             else "the two trees' seeds as independent samples (their packings differ)") + ". "
             "The median over seeds is given beside the mean: a single jammed run cannot move it far.", ""]
    for metric, unit in (("mean_force_per_m", "N/m"), ("sawtooth_index", "-"), ("peak_force_per_m", "N/m"),
                         ("elastic_end", "J"), ("closure_fraction", "-")):
        t = case_table(df, metric)
        lines += [f"## {metric} [{unit}]", "",
                  "| size | case | before (n) | after (n) | change | beyond 2 s.e. | median before | median after | "
                  "paired: a seed's factor (×/÷ s.e.) |", "|---|---|---|---|---|---|---|---|---|"]
        for r in t.itertuples():
            lines.append(f"| {r.size} | {r.case} | {fmt(r.before_mean)} ± {fmt(r.before_sd)} ({r.n_before}) | "
                         f"{fmt(r.after_mean)} ± {fmt(r.after_sd)} ({r.n_after}) | {fmt(r.change_rel, '+.0%')} | "
                         f"{fmt(r.beyond_2se)} | {fmt(r.before_median)} | {fmt(r.after_median)} | "
                         f"{factor(r.ratio_gmean, r.ratio_log_se)} |")
        lines.append("")
    lines += ["## Jams", "", "| size | case | jammed before | jammed after |", "|---|---|---|---|"]
    for (size, case), g in df.groupby(["size", "case"], sort=True):
        def seeds(tree):
            j = g[(g.tree == tree) & g.jammed]
            return f"{len(j)} of {int((g.tree == tree).sum())}" + (
                f" (seed {', '.join(str(s) for s in sorted(j.seed))})" if len(j) else "")
        lines.append(f"| {size} | {case} | {seeds('before')} | {seeds('after')} |")
    if cpu:
        keys = sorted(set(cpu["before"]) | set(cpu["after"]))
        lines += ["", "## CPU time of the engine jobs (Snakemake's benchmark files, cpu_time) [s]", "",
                  "| jobs | before | after | after / before |", "|---|---|---|---|"]
        for k in keys:
            b, a = cpu["before"].get(k, float("nan")), cpu["after"].get(k, float("nan"))
            lines.append(f"| {k} | {fmt(b, '.0f')} | {fmt(a, '.0f')} | {fmt(a / b if b else float('nan'), '.2f')} |")
    lines += ["", "## Every run", "",
              "| tree | size | seed | case | mean F [N/m] | peak F [N/m] | sawtooth | stored at end [J] | work [J] | "
              "stored share | most of it at | closure |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in df.sort_values(["size", "case", "seed", "tree"], ascending=[True, True, True, False]).itertuples():
        lines.append(f"| {r.tree} | {r.size} | {r.seed} | {r.case} | {fmt(r.mean_force_per_m)} | "
                     f"{fmt(r.peak_force_per_m)} | {fmt(r.sawtooth_index)} | {fmt(r.elastic_end)} | "
                     f"{fmt(r.work_in)} | {fmt(r.stored_share, '.2%')} | {place(r)} | {fmt(r.closure_fraction, '.1e')} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("before", type=Path, help="results tree of the commit before")
    ap.add_argument("after", type=Path, help="results tree of the commit after")
    ap.add_argument("--out", type=Path, required=True, help="folder for report.md and runs.csv")
    ap.add_argument("--what", default="the change", help="what changed (the report's title)")
    ap.add_argument("--before-commit", help="commit of the before tree (default: git of its checkout)")
    ap.add_argument("--after-commit", help="commit of the after tree (default: git of its checkout)")
    args = ap.parse_args(argv)
    for p in (args.before, args.after):
        if not (p / "tables" / "runs").is_dir():
            ap.error(f"{p}: no tables/runs folder (a pipeline results tree is expected)")
    df = pd.concat([collect(args.before, "before"), collect(args.after, "after")], ignore_index=True)
    df["same_packing"] = [same_packing(args.before, args.after, r.size, r.seed) for r in df.itertuples()]
    stamps = {"what": args.what, "before": str(args.before), "after": str(args.after),
              "before_commit": args.before_commit or git_commit(args.before),
              "after_commit": args.after_commit or git_commit(args.after),
              "tool_commit": git_commit(REPO),
              "date": pd.Timestamp.now(tz="UTC").strftime("%Y-%m-%d %H:%M UTC")}
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "runs.csv", index=False)
    cpu = {"before": cpu_seconds(args.before), "after": cpu_seconds(args.after)}
    (args.out / "report.md").write_text(markdown(df, stamps, cpu))
    for tree in ("before", "after"):
        print(f"compare_runs: {tree} CPU [s]: " + ", ".join(f"{k} {v:.0f}" for k, v in sorted(cpu[tree].items())))
    print(f"compare_runs: {len(df)} runs -> {args.out}/report.md, runs.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
