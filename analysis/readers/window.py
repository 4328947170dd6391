"""Histograms restricted to a displacement window (the steady part of the shear, without start-up).

The engine's histogram files are cumulative since the fix was defined. A window [d0, d1] is the
difference of two cumulative files: H(d1) - H(d0), where H(d) is the file at that displacement: the
run's final ``histogram.csv`` at the end of the run, and a **snapshot** elsewhere. Snapshots are
copies of the histogram file the shear deck keeps (docs/interfaces.md):

    <run_dir>/hist/histogram.<step>.csv         sphere contacts, cumulative up to LIGGGHTS step <step>
    <run_dir>/hist/histogram_pairs.<step>.csv   block-pair interactions, same step

(<step> the absolute step, as the dumps ``dump/shear.<step>.dump``). A window edge is matched by the
snapshot nearest to it within ``tolerance`` [m]; with none, the window cannot be made and the caller
falls back to the whole run, labelled as such.
"""
from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .units import ENERGY_COLUMNS

SNAPSHOT_DIR = "hist"
KEY_COLUMNS = ["contact", "iv", "if"]
COUNT_COLUMNS = ("n_interactions", "n_contacts")


def snapshot_files(rundir: str | Path, stem: str = "histogram") -> dict[int, Path]:
    """{step: path} of the snapshots ``hist/<stem>.<step>.csv`` of a run folder."""
    d = Path(rundir) / SNAPSHOT_DIR
    if not d.is_dir():
        return {}
    pat = re.compile(rf"^{re.escape(stem)}\.(\d+)\.csv$")
    return {int(m.group(1)): p for p in d.iterdir() if (m := pat.match(p.name))}


def step_displacement(steps, ts_step, ts_displacement) -> np.ndarray:
    """Shear displacement [m] at LIGGGHTS steps, interpolated in the timeseries' (step, displacement)."""
    s = np.asarray(ts_step, dtype=float)
    d = np.asarray(ts_displacement, dtype=float)
    order = np.argsort(s)
    return np.interp(np.asarray(steps, dtype=float), s[order], d[order])


def histogram_difference(later: pd.DataFrame, earlier: pd.DataFrame) -> pd.DataFrame:
    """Bin by bin ``later - earlier`` of the energy (and count) columns of two cumulative histograms of
    the same bins; bins absent from ``earlier`` count as 0. Rounding noise below zero is clipped;
    a real decrease (> 1e-9 of the total) means the files are not of one cumulative account."""
    cols = [c for c in (*ENERGY_COLUMNS, *COUNT_COLUMNS) if c in later.columns]
    e = earlier.set_index(KEY_COLUMNS)[[c for c in cols if c in earlier.columns]]
    out = later.set_index(KEY_COLUMNS).copy()
    sub = e.reindex(out.index).fillna(0.0)
    for c in sub.columns:
        diff = out[c].to_numpy(float) - sub[c].to_numpy(float)
        scale = max(float(np.abs(out[c]).sum()), 1e-300)
        if diff.min(initial=0.0) < -1e-9 * scale:
            raise ValueError(f"histogram column {c} decreases between the snapshots (by {-diff.min():.3g}): "
                             "not one cumulative account")
        out[c] = np.clip(diff, 0.0, None)
    return out.reset_index()[list(later.columns)]


@dataclass
class Window:
    kind: str                 # 'steady' (the configured window) or 'whole' (the whole run: fallback)
    start: float              # [m] displacement of the start actually used
    end: float                # [m] of the end actually used
    requested: tuple          # (start, end) asked for [m]
    label: str                # for figures and tables
    note: str = ""            # why a fallback was taken

    def as_dict(self) -> dict:
        return asdict(self)


def nearest_snapshot(displacements: dict[int, float], target: float, tolerance: float) -> int | None:
    """Step of the snapshot whose displacement is nearest ``target``, if within ``tolerance`` [m]."""
    if not displacements:
        return None
    step = min(displacements, key=lambda s: (abs(displacements[s] - target), s))
    return step if abs(displacements[step] - target) <= tolerance else None


def window_histogram(final: pd.DataFrame, run_end: float, snapshots: dict[int, pd.DataFrame],
                     snapshot_disp: dict[int, float], start: float, end: float | None,
                     tolerance: float) -> tuple[pd.DataFrame, Window]:
    """The histogram of [start, end] m (end None = run_end) from the final file and snapshots; the
    whole run, with ``kind='whole'`` and a note, when a needed snapshot is missing."""
    end_req = run_end if end is None else end
    req = (float(start), None if end is None else float(end))

    def whole(note: str) -> tuple[pd.DataFrame, Window]:
        return final, Window("whole", 0.0, float(run_end), req, f"whole run (0–{run_end * 1e3:.3g} mm)", note)

    if start <= tolerance and end_req >= run_end - tolerance:
        return final, Window("steady", 0.0, float(run_end), req, f"{0:g}–{run_end * 1e3:.3g} mm")
    s0 = nearest_snapshot(snapshot_disp, start, tolerance)
    if s0 is None:
        return whole(f"no histogram snapshot within {tolerance * 1e3:.3g} mm of the window start "
                     f"{start * 1e3:.3g} mm (hist/histogram.<step>.csv)")
    if end_req >= run_end - tolerance:
        hi, d1 = final, float(run_end)
    else:
        s1 = nearest_snapshot(snapshot_disp, end_req, tolerance)
        if s1 is None:
            return whole(f"no histogram snapshot within {tolerance * 1e3:.3g} mm of the window end {end_req * 1e3:.3g} mm")
        hi, d1 = snapshots[s1], float(snapshot_disp[s1])
    d0 = float(snapshot_disp[s0])
    return histogram_difference(hi, snapshots[s0]), Window("steady", d0, d1, req, f"{d0 * 1e3:.3g}–{d1 * 1e3:.3g} mm")
