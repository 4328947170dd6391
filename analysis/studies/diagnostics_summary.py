"""Across the diagnostics variants: where the fast energy comes from (docs/pipeline.md, Diagnostics).

Each variant of ``config/diagnostics/`` is a campaign of its own (its own output root, its own
``tables/runs.csv``); this module puts their per-run diagnostics side by side and answers the issue's
question with the numbers: start-up collapse, drive-speed sliding, contact ringing (dashpots) or
bump-driven slip events. Pure functions on DataFrames; the command is ``iceshear diagnostics-summary``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd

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


def read_variants(root: Path) -> dict[str, pd.DataFrame]:
    """``{variant: runs}`` for every ``<root>/<variant>/tables/runs.csv`` (variants sorted by name)."""
    out = {}
    for p in sorted(Path(root).glob("*/tables/runs.csv")):
        out[p.parent.parent.name] = pd.read_csv(p)
    return out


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


def rows_of(table: pd.DataFrame, case: str, variants: Sequence[str]) -> pd.DataFrame:
    """The rows of one case and the given variants."""
    return table[(table["case"] == case) & table["variant"].isin(list(variants))]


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


def summary_markdown(table: pd.DataFrame, cases: Sequence[str] | None = None,
                     scatter: pd.DataFrame | None = None, **kw) -> str:
    """The summary page: the side-by-side table, the answer lines per case and, if given, the seed
    scatter of the fast share (``seed_scatter`` of a many-seed campaign)."""
    cases = list(cases) if cases else sorted(table["case"].unique())
    L = ["# Diagnostics across variants: why the fast energy is where it is", "",
         "Each variant is one file of `config/diagnostics/` over `config/diagnostics.yaml` (large blocks, seed 1); "
         "numbers from each variant's `tables/runs.csv` (definitions in docs/pipeline.md, Diagnostics). "
         "Fast = the paper measure's share at slip rates ≥ 0.1 m/s.", ""]
    head = ["variant", "case", *COLUMNS.values()]
    L += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        vals = [f"{r[c]:.3g}" if r[c] == r[c] else "n/a" for c in COLUMNS]
        L.append("| " + " | ".join([r["variant"], r["case"], *vals]) + " |")
    L += ["", "## The four explanations, with their numbers", ""]
    for c in cases:
        L += answer_lines(table, c, **kw)
        if scatter is not None and c in scatter.index and scatter.loc[c, "n"] >= 2:
            s = scatter.loc[c]
            L.append(f"- **seed scatter** ({c}): over {int(s['n'])} seeds of the same configuration the window fast "
                     f"share is {_pct(s['mean'])} ± {_pct(s['sd'])} (sd): a single-seed variant's change smaller "
                     "than about 2 sd is within specimen scatter.")
        L.append("")
    return "\n".join(L) + "\n"
