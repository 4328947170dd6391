"""Forces and energies per metre of out-of-plane thickness, the units the paper's 2D model uses.

The model is a slab of thickness t (the clump's sphere diameter unless ``box.thickness`` is set:
13.3 mm for small, 26.7 mm for large blocks), so the engine's forces are N per t and its energies J
per t. Everything a user compares with the paper is converted here, at the output: timeseries
forces F/t [N/m], histogram force axes log10(F/t) [log10 N/m] and energies E/t [J/m]. The raw
files the engine writes stay as they are.

The engine's ``fix contact/energy ... thickness T`` may already write the histograms per metre; the
run then says so (:func:`histogram_thickness`) and the histogram is not converted a second time.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

ENERGY_COLUMNS = ("e_paper", "e_friction", "e_paper_slip", "e_paper_stick")
FORCE_EDGE_COLUMNS = ("logf_lo", "logf_hi")
HIST_THICKNESS_VAR = "hist_thickness"       # deck variable: T of `fix contact/energy ... thickness T` (0/absent: none)
HEADER_THICKNESS = re.compile(r"^#\s*thickness\s*[=:]?\s*([0-9.eE+-]+)")


def thickness_from_info(info: dict[str, float]) -> float | None:
    """t [m] from a template's info.in variables (``blk_t``), None if absent or not positive."""
    t = info.get("blk_t")
    return float(t) if t is not None and t > 0 else None


def thickness_from_pack_info(path: str | Path) -> float | None:
    """t [m] from a packing's pack_info.csv (column ``blk_t``), None if absent."""
    p = Path(path)
    if not p.exists():
        return None
    df = pd.read_csv(p)
    if "blk_t" not in df.columns:
        return None
    t = float(df["blk_t"].iloc[0])
    return t if t > 0 else None


def histogram_thickness(rundir: str | Path, hist_path: str | Path | None = None) -> float | None:
    """T [m] the engine's histograms of a run are already written per (``fix contact/energy ...
    thickness T``), or None when they are per the model's thickness. Read from the run's deck
    variables (run_state.json: ``hist_thickness``) or from a first line ``# thickness T`` of the file."""
    rundir = Path(rundir)
    state = rundir / "run_state.json"
    if state.exists():
        try:
            v = json.loads(state.read_text()).get("variables", {}).get(HIST_THICKNESS_VAR)
        except json.JSONDecodeError:
            v = None
        if v not in (None, "", "0", 0):
            t = float(v)
            if t > 0:
                return t
    hist_path = Path(hist_path) if hist_path is not None else rundir / "histogram.csv"
    if hist_path.exists():
        with open(hist_path) as fh:
            m = HEADER_THICKNESS.match(fh.readline().strip())
        if m:
            return float(m.group(1))
    return None


def force_per_metre(force: np.ndarray | pd.Series, thickness: float) -> np.ndarray:
    """F [N per model thickness] -> F / t [N/m]."""
    if not thickness > 0:
        raise ValueError(f"thickness must be > 0 m, got {thickness!r}")
    return np.asarray(force, dtype=float) / thickness


def histogram_per_metre(hist: pd.DataFrame, thickness: float, file_thickness: float | None) -> pd.DataFrame:
    """A histogram table with its force edges in log10(N/m) and energies in J/m.

    ``file_thickness`` is the T the file is already per (then only checked against ``thickness``),
    None when the file is per the model: force edges shift by -log10(t), energies divide by t
    (centres ``logf`` follow the edges; under/overflow edges stay infinite)."""
    if file_thickness is not None:
        if not np.isclose(file_thickness, thickness, rtol=1e-3):
            raise ValueError(f"histogram is per thickness {file_thickness} m but the run's thickness is "
                             f"{thickness} m (fix contact/energy thickness must equal outOfPlaneThickness)")
        return hist.copy()
    if not thickness > 0:
        raise ValueError(f"thickness must be > 0 m, got {thickness!r}")
    out = hist.copy()
    shift = -np.log10(thickness)
    for c in FORCE_EDGE_COLUMNS + ("logf",):
        if c in out.columns:
            out[c] = out[c] + shift
    for c in ENERGY_COLUMNS:
        if c in out.columns:
            out[c] = out[c] / thickness
    return out
