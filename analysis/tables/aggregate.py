"""The campaign's tables from the per-run ones: force.parquet, histogram.parquet, budget.csv and runs.csv
(one row per run, :func:`flatten_run_metrics`), and a metric's values per seed from runs.csv."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..readers.io import read_table, write_table
from .per_run import ID_COLUMNS


def aggregate(run_dirs: list[str | Path], outdir: str | Path) -> None:
    """Concatenate the per-run tables: force.parquet, histogram.parquet, budget.csv, runs.csv."""
    outdir = Path(outdir)
    forces, hists, budgets, rows = [], [], [], []
    for d in map(Path, run_dirs):
        forces.append(read_table(d / "force.csv"))
        if (d / "histogram.csv").exists():
            hists.append(read_table(d / "histogram.csv"))
        b = read_table(d / "budget.csv")
        if len(b):
            budgets.append(b)
        m = json.loads((d / "run_metrics.json").read_text())
        rows.append(flatten_run_metrics(m))
    write_table(pd.concat(forces, ignore_index=True), outdir / "force.parquet")
    write_table(pd.concat(hists, ignore_index=True) if hists else pd.DataFrame(columns=ID_COLUMNS),
                outdir / "histogram.parquet")
    write_table(pd.concat(budgets, ignore_index=True) if budgets else pd.DataFrame(columns=ID_COLUMNS),
                outdir / "budget.csv")
    write_table(pd.DataFrame(rows), outdir / "runs.csv")


F3_COLUMNS = ("verdict", "lobe_ratio", "saddle_ratio", "separation", "slow_high_load", "share_below_low_speed",
              "share_fast", "stick_share_below_low_speed")


def flatten_run_metrics(m: dict) -> dict:
    row = {k: m.get(k, float("nan")) for k in ("case", "size", "seed", "thickness", "mean_shear_force",
                                                "mean_shear_force_per_m", "median_shear_force",
                                                "median_shear_force_per_m", "max_displacement", "simulated_time")}
    row.update(jam_columns(m))
    saw = m.get("sawtooth") or {}
    for k in ("n_drops", "drops_per_cm", "mean_drop_rel", "max_drop_rel", "sawtooth_index", "hf_fluctuation"):
        row[k] = saw.get(k, float("nan"))
    bi = (m.get("bimodality") or {})
    for key in ("e_paper.pp", "e_friction.pp"):
        b = bi.get(key) or {}
        p = key.replace(".", "_")
        for k in ("bimodal", "dip_depth", "peak_logv", "second_peak_logv", "gap_logv",
                  "fraction_below_gap", "fraction_above_gap"):
            row[f"{p}_{k}"] = b.get(k, float("nan"))
    fig5 = m.get("fig5") or {}
    key = m.get("finding3_judged")
    j = fig5.get(key) or {}
    for k in F3_COLUMNS:
        row[f"f3_{k}"] = j.get(k, float("nan"))
    for part in ("lobe", "partner"):
        for ax in ("logv", "logf"):
            row[f"f3_{part}_{ax}"] = (j.get(part) or {}).get(ax, float("nan"))
    for ax in ("logv", "logf"):
        row[f"f3_saddle_{ax}"] = (j.get("lobe") or {}).get(f"saddle_{ax}", float("nan"))
    w = j.get("window") or {}
    row["f3_source"] = j.get("source", "")
    row["f3_window"] = w.get("kind", "")
    row["f3_window_start"] = w.get("start", float("nan"))
    row["f3_window_end"] = w.get("end", float("nan"))
    row["f3_window_label"] = w.get("label", "")
    whole = fig5.get(f"{j.get('source', '')}.whole") or {}
    for k in ("verdict", "share_below_low_speed", "share_fast"):
        row[f"f3_whole_{k}"] = whole.get(k, float("nan"))
    dg = m.get("diagnostics") or {}
    for k in ("bump_spacing", "spectrum_peak", "spectrum_resolution", "bump_band_share", "viscous_share_window",
              "viscous_share_run", "startup_share"):
        row[f"diag_{k}"] = dg.get(k, float("nan"))
    su = dg.get("start_up") or {}
    for k in ("lid_drop", "lid_drop_total", "ke_peak", "ke_peak_displacement", "ke_at_window"):
        row[f"startup_{k}"] = su.get(k, float("nan"))
    bud = m.get("budget") or {}
    for k in ("work_in", "delta_stored", "dissipated", "closure_error", "closure_fraction"):
        row[f"budget_{k}"] = bud.get(k, float("nan"))
    hv = m.get("hist_vs_totals") or {}
    row["hist_vs_totals_rel_diff"] = hv.get("rel_diff", float("nan"))
    return row


JAM_COLUMNS = ("jammed", "stored_share", "stored_end", "work", "place", "place_share", "proxy_over_books")


def jam_columns(m: dict) -> dict:
    """runs.csv's jam columns of a run's metrics (``jam_<key>``; ``jam_jammed`` empty and ``jam_reason`` said
    when the run has no jam verdict: no books, no contacts at the end, or metrics made before the block)."""
    j = m.get("jam")
    if not isinstance(j, dict):
        reason = m.get("jam_reason") or "no jam block in run_metrics.json (made before jams were measured)"
        return {**{f"jam_{k}": (None if k in ("jammed", "place") else float("nan")) for k in JAM_COLUMNS},
                "jam_reason": reason}
    return {**{f"jam_{k}": j.get(k, float("nan")) for k in JAM_COLUMNS}, "jam_reason": ""}


def per_seed_samples(runs: pd.DataFrame, metric: str, cases: list[str], fill: float | None = None) -> dict[str, np.ndarray]:
    """case -> metric per seed, seeds that ran every one of ``cases`` only (paired)."""
    if metric not in runs.columns:
        return {}
    t = runs.pivot(index="seed", columns="case", values=metric)
    if not set(cases) <= set(t.columns):
        return {}
    t = t[cases].astype(float)
    if fill is not None:
        t = t.fillna(fill)
    t = t.dropna()
    return {c: t[c].to_numpy() for c in cases}
