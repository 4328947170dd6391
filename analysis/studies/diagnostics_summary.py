"""Across the diagnostics variants: where the fast energy comes from (docs/pipeline.md, Diagnostics).

Each variant of ``diagnostics.variants`` (config/studies/diagnostics.yaml) is a campaign of its own (its own
output root, its own ``tables/runs.csv``, the study's seeds); this module puts their per-run diagnostics side
by side — per variant and case the mean over seeds, the seed scatter and the bootstrap interval of the mean
(analysis/measures/stats.py) — and answers the issue's question with the numbers: start-up collapse,
drive-speed sliding, contact ringing (dashpots) or bump-driven slip events. Pure functions on DataFrames;
the command is ``iceshear diagnostics-summary``, the study's report rule (workflow/rules/diagnostics.smk).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from ..measures import stats as S
from ..report.markdown import markdown_table
from ..report.stamp import cost_lines, stamp_lines

# the columns of tables/runs.csv compared across variants (analysis/tables/aggregate.py writes them)
COLUMNS = {
    "f3_share_fast": "fast share (window)",
    "f3_whole_share_fast": "fast share (whole run)",
    "f3_share_below_low_speed": "share < low speed (window)",
    "diag_viscous_share_window": "viscous share (window)",
    "diag_startup_share": "start-up share",
    "diag_bump_band_share": "force variance in bump band",
    "diag_spectrum_peak": "force spectrum peak [1/m]",
    "diag_bump_spacing": "bump spacing [m]",
    "startup_lid_drop": "lid drop [m]",
}


def read_variants(names: Sequence[str], paths: Sequence[str | Path]) -> dict[str, pd.DataFrame]:
    """``{variant: runs}`` from each variant's ``tables/runs.csv`` (same order as ``names``)."""
    if len(names) != len(paths):
        raise ValueError(f"{len(names)} variants for {len(paths)} runs tables")
    return {n: pd.read_csv(p) for n, p in zip(names, paths)}


def summary_table(variants: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per variant × case × size × seed with the compared columns (missing ones NaN)."""
    rows = []
    for name, runs in variants.items():
        for _, r in runs.iterrows():
            row = {"variant": name, "case": r["case"], "size": r["size"], "seed": int(r["seed"])}
            row |= {c: float(r[c]) if c in r and pd.notna(r[c]) else math.nan for c in COLUMNS}
            rows.append(row)
    cols = ["variant", "case", "size", "seed", *COLUMNS]
    return pd.DataFrame(rows, columns=cols).sort_values(["case", "variant"]).reset_index(drop=True)


def variant_means(table: pd.DataFrame) -> pd.DataFrame:
    """One row per variant x case: the mean over seeds of every compared column (NaN seeds left out), and
    ``n_seeds``."""
    g = table.groupby(["variant", "case"], sort=False)
    out = g[list(COLUMNS)].mean().reset_index()
    out["n_seeds"] = g.size().values
    return out


def rows_of(table: pd.DataFrame, case: str, variants: Sequence[str]) -> pd.DataFrame:
    """The seed means (:func:`variant_means`) of one case and the given variants, in the given order."""
    m = variant_means(table)
    m = m[(m["case"] == case) & m["variant"].isin(list(variants))]
    return m.set_index("variant").loc[[v for v in variants if v in set(m["variant"])]].reset_index()


def intervals(table: pd.DataFrame, column: str, bootstrap: Mapping) -> pd.DataFrame:
    """Per variant x case: n seeds, mean, seed scatter (sample sd) and the percentile bootstrap interval of the
    mean over seeds of ``column`` (config analysis.bootstrap: n_resamples, level, rng_seed)."""
    rows = []
    rng = np.random.default_rng(int(bootstrap.get("rng_seed", 2015)))
    for (v, c), g in table.groupby(["variant", "case"], sort=False):
        vals = g[column].to_numpy(dtype=float)
        vals = vals[np.isfinite(vals)]
        iv = S.bootstrap_interval({c: vals}, S.mean_of(c), int(bootstrap.get("n_resamples", 10000)),
                                  float(bootstrap.get("level", 0.95)), rng) if vals.size else None
        rows.append({"variant": v, "case": c, "n": int(vals.size), "mean": float(vals.mean()) if vals.size else math.nan,
                     "sd": float(vals.std(ddof=1)) if vals.size >= 2 else math.nan,
                     "lo": iv.lo if iv else math.nan, "hi": iv.hi if iv else math.nan})
    return pd.DataFrame(rows, columns=["variant", "case", "n", "mean", "sd", "lo", "hi"])


def spread(table: pd.DataFrame, case: str, variants: Sequence[str], column: str) -> tuple[float, float]:
    """(min, max) of a column over the given variants of one case (NaN, NaN if none ran)."""
    v = rows_of(table, case, variants)[column].dropna()
    return (float(v.min()), float(v.max())) if len(v) else (math.nan, math.nan)


def seed_scatter(runs: pd.DataFrame, column: str = "f3_share_fast") -> pd.DataFrame:
    """Per case: number of seeds, mean and sample standard deviation of a column over seeds (the
    specimen scatter a single-seed variant's change must be compared with)."""
    g = runs.groupby("case")[column]
    return pd.DataFrame({"n": g.count(), "mean": g.mean(), "sd": g.std(ddof=1)})


def _pct(x: float) -> str:
    return "n/a" if x != x else f"{100 * x:.1f} %"


def answer_lines(table: pd.DataFrame, case: str, baseline: str = "v0.02",
                 drive: Sequence[str] = ("v0.01", "v0.02", "v0.04"),
                 damping: Sequence[str] = ("zeta0.05", "v0.02", "zeta0.7", "tdamp_off"),
                 fast_speed: float = 0.1) -> list[str]:
    """The four candidate explanations of one case's fast energy, each with its numbers.

    Read: the start-up explains what the window removes (whole-run minus window fast share, and the
    share of the run's dissipation spent before the window); drive-speed sliding cannot put energy at
    v >= fast_speed when the drive is 5-50x slower, and would move with the drive; contact ringing
    moves with the dashpots; bump-driven events put force variance at the bump wavenumber.
    """
    b = rows_of(table, case, [baseline])
    if b.empty:
        return [f"- {case}: the baseline variant {baseline} did not run."]
    b = b.iloc[0]
    out = []
    whole, win = b["f3_whole_share_fast"], b["f3_share_fast"]
    out.append(f"- **start-up collapse** ({case}): fast share {_pct(whole)} over the whole run, {_pct(win)} in the "
               f"steady window; {_pct(b['diag_startup_share'])} of the run's contact dissipation is spent before "
               f"the window (lid drop {b['startup_lid_drop'] * 1e3:.2f} mm).")
    lo, hi = spread(table, case, drive, "f3_share_fast")
    d = {v: rows_of(table, case, [v])["f3_share_fast"] for v in drive}
    seq = ", ".join(f"{v}: {_pct(float(s.iloc[0]))}" for v, s in d.items() if len(s))
    out.append(f"- **drive-speed sliding** ({case}): the drive is {', '.join(v[1:] for v in drive)} m/s, all below "
               f"{fast_speed:g} m/s; window fast share by drive {seq} (range {_pct(lo)}–{_pct(hi)}).")
    d = {v: rows_of(table, case, [v]) for v in damping}
    seq = ", ".join(f"{v}: {_pct(float(s['f3_share_fast'].iloc[0]))} fast, viscous {_pct(float(s['diag_viscous_share_window'].iloc[0]))}"
                    for v, s in d.items() if len(s))
    out.append(f"- **contact ringing** ({case}): by damping variant {seq}.")
    bs, pk, band = b["diag_bump_spacing"], b["diag_spectrum_peak"], b["diag_bump_band_share"]
    kb = 1 / bs if bs == bs and bs else math.nan
    out.append(f"- **bump-driven slip events** ({case}): force-spectrum peak {pk:.3g} 1/m against the bump "
               f"wavenumber {kb:.3g} 1/m; {_pct(band)} of the force variance in the bump band.")
    return out


def interval_lines(table: pd.DataFrame, bootstrap: Mapping, columns: Sequence[str] = ("f3_share_fast",
                   "diag_viscous_share_window")) -> list[str]:
    """Per compared column: a table of variant x case, mean ± seed scatter [bootstrap interval of the mean]."""
    level = float(bootstrap.get("level", 0.95))
    L = []
    for col in columns:
        iv = intervals(table, col, bootstrap)
        rows = [[r["variant"], r["case"], r["n"],
                 f"{_pct(r['mean'])} ± {_pct(r['sd'])}" + (f" [{_pct(r['lo'])}, {_pct(r['hi'])}]" if r["lo"] == r["lo"] else "")]
                for _, r in iv.iterrows()]
        L += [f"### {COLUMNS[col]} over seeds", ""]
        L += markdown_table(["variant", "case", "seeds", f"mean ± sd [{level * 100:g} % interval of the mean]"], rows)
    return L


def summary_markdown(table: pd.DataFrame, cases: Sequence[str] | None = None,
                     scatter: pd.DataFrame | None = None, stamp: Mapping | None = None,
                     bootstrap: Mapping | None = None, cost: pd.DataFrame | None = None, **kw) -> str:
    """The summary page: the stamp (if given), the seed means and intervals (if ``bootstrap``), the per-run
    table, the answer lines per case and, if given, the seed scatter of the fast share (:func:`seed_scatter`),
    the cost of the study's jobs (:func:`analysis.report.stamp.benchmark_cost`)."""
    cases = list(cases) if cases else sorted(table["case"].unique())
    L = ["# Diagnostics across variants: why the fast energy is where it is", ""]
    if stamp is not None:
        L += stamp_lines(dict(stamp))
    L += ["Each variant is one entry of `diagnostics.variants` (config/studies/diagnostics.yaml) merged over the "
          "study's configuration; numbers from each variant's `tables/runs.csv` (definitions in docs/pipeline.md, "
          "Diagnostics). Fast = the paper measure's share at slip rates ≥ 0.1 m/s. The explanations below use each "
          "variant's mean over its seeds.", ""]
    if bootstrap is not None:
        L += ["## Over seeds", ""] + interval_lines(table, bootstrap)
        L += ["## Every run", ""]
    head = ["variant", "case", "seed", *COLUMNS.values()]
    L += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        vals = [f"{r[c]:.3g}" if r[c] == r[c] else "n/a" for c in COLUMNS]
        L.append("| " + " | ".join([r["variant"], r["case"], str(int(r["seed"])), *vals]) + " |")
    L += ["", "## The four explanations, with their numbers", ""]
    for c in cases:
        L += answer_lines(table, c, **kw)
        if scatter is not None and c in scatter.index and scatter.loc[c, "n"] >= 2:
            s = scatter.loc[c]
            L.append(f"- **seed scatter** ({c}): over {int(s['n'])} seeds of the same configuration the window fast "
                     f"share is {_pct(s['mean'])} ± {_pct(s['sd'])} (sd): a variant's change of the mean smaller "
                     "than about 2 sd / sqrt(seeds) is within specimen scatter.")
        L.append("")
    if cost is not None:
        L += cost_lines(cost, [("packing", "/benchmarks/pack/"), ("shear", "/benchmarks/shear/")])
        L.append("")
    return "\n".join(L) + "\n"
