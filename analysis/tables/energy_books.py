"""A run's energy books from its timeseries: which columns are work in, stored and dissipated energy, the
terms the deck does not print (lid work, gravity's potential energy from the dumps), and the budget
(:func:`analysis.measures.metrics.energy_budget`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..measures import metrics as M
from ..readers.io import dump_files, read_dump_snapshots


def budget_terms(ts: pd.DataFrame) -> tuple[dict, dict, dict, list[str]]:
    """Pick the budget's terms from a run's timeseries (contract names, with fall-backs).

    Returns (work_in, stored, dissipated, notes). Work in: ``wall_work`` (the walls, including a
    mesh lid), ``lid_work`` (a body lid loaded by an external force) if the deck prints it,
    gravity as ``gravity_work`` or as -(pe - pe0) from ``pe``. Stored: ``ke`` (bodies), elastic
    spring energy (``elastic`` or ``elastic_n`` + ``elastic_t``). Dissipated: friction
    (``friction`` or ``friction_pp`` + ``friction_pw``), ``viscous``, ``plastic``.
    """
    c = set(ts.columns)
    notes: list[str] = []
    col = lambda name: ts[name].to_numpy(dtype=float)  # noqa: E731
    work: dict = {}
    for name in ("wall_work", "lid_work", "lid_moment_work", "gravity_work"):
        if name in c:
            work[name] = col(name)
    if "gravity_work" not in c:
        if "pe" in c:
            pe = col("pe")
            work["gravity"] = -(pe - pe[0])
        else:
            notes.append("no gravity term (neither gravity_work nor pe in timeseries)")
    if "lid_work" not in c and "wall_work" in c:
        notes.append("lid work assumed inside wall_work (no lid_work column)")
    stored: dict = {}
    if "ke" in c:
        stored["ke"] = col("ke")
    elif {"ke_trans", "ke_rot"} <= c:
        stored["ke"] = col("ke_trans") + col("ke_rot")
    else:
        notes.append("no kinetic energy column")
    if "elastic" in c:
        stored["elastic"] = col("elastic")
    elif {"elastic_n", "elastic_t"} <= c:
        stored["elastic"] = col("elastic_n") + col("elastic_t")
    else:
        notes.append("no elastic energy column")
    diss: dict = {}
    if "friction" in c:
        diss["friction"] = col("friction")
    elif {"friction_pp", "friction_pw"} <= c:
        diss["friction"] = col("friction_pp") + col("friction_pw")
    else:
        notes.append("no friction dissipation column")
    for name in ("viscous", "plastic"):
        if name in c:
            diss[name] = col(name)
        else:
            notes.append(f"no {name} column")
    if not work:
        notes.append("no work-in column at all")
    return work, stored, diss, notes


def run_budget(ts: pd.DataFrame, n_windows: int = 10) -> tuple[M.Budget | None, list[str]]:
    work, stored, diss, notes = budget_terms(ts)
    if not work:
        return None, notes
    return M.energy_budget(ts["time"].to_numpy(float), work, stored, diss, n_windows=n_windows), notes


def read_deck_info(path: str | Path) -> dict[str, float]:
    """``variable NAME equal VALUE`` lines of a template info.in -> {NAME: VALUE}."""
    out = {}
    for line in Path(path).read_text().splitlines():
        parts = line.split("#")[0].split()
        if len(parts) >= 4 and parts[0] == "variable" and parts[2] in ("equal", "index", "string"):
            try:
                out[parts[1]] = float(parts[3])
            except ValueError:
                pass
    return out


def add_external_work(ts: pd.DataFrame, rundir: Path, tdir: Path | None, pack_dir: Path | None,
                      gravity: float, dt: float) -> tuple[pd.DataFrame, list[str]]:
    """Add the work terms the deck does not print, from state functions (exact at sample times):

    * ``lid_work`` = -F_lid (lid_y - lid_y0): the lid is a free body loaded by a constant downward
      force F_lid = sigma_n L t (pack_info.csv); a uniform force per lid sphere has no moment;
    * ``pe`` = g sum m_i y_i over the block spheres (type 1) from the dumps, interpolated in time
      between dumps (so window closures are exact only at dump times; the whole-run value is exact
      when the first and last dumps are the run's ends).
    """
    notes: list[str] = []
    ts = ts.copy()
    if "lid_work" not in ts.columns and "lid_y" in ts.columns and pack_dir is not None:
        info = Path(pack_dir) / "pack_info.csv"
        if info.exists():
            F = float(pd.read_csv(info)["F_lid"].iloc[0])
            y = ts["lid_y"].to_numpy(float)
            ts["lid_work"] = -F * (y - y[0])
            notes.append(f"lid work from -F_lid*dy_lid with F_lid = {F:.6g} N (pack_info.csv)")
        else:
            notes.append("no pack_info.csv: lid work unknown")
    if "pe" not in ts.columns and "gravity_work" not in ts.columns and tdir is not None and gravity > 0:
        info = read_deck_info(Path(tdir) / "info.in") if (Path(tdir) / "info.in").exists() else {}
        files = dump_files(Path(rundir) / "dump")
        if "blk_mass" in info and "blk_nsph" in info and files:
            m = info["blk_mass"] / info["blk_nsph"]
            if "step" in ts.columns:   # dumps are named by absolute step; the deck's time may start at 0
                s0, t0 = float(ts["step"].iloc[0]), float(ts["time"].iloc[0])
                step_time = lambda st: t0 + (st - s0) * dt  # noqa: E731
            else:
                step_time = lambda st: st * dt  # noqa: E731
            times, pes = [], []
            for f in files:
                for step, atoms, _ in read_dump_snapshots(f):
                    blocks = atoms[atoms["type"] == 1] if "type" in atoms else atoms
                    times.append(step_time(step))
                    pes.append(gravity * m * float(blocks["y"].sum()))
            order = np.argsort(times)
            t_d, pe_d = np.asarray(times)[order], np.asarray(pes)[order]
            ts["pe"] = np.interp(ts["time"].to_numpy(float), t_d, pe_d)
            notes.append(f"gravity from the potential energy in {len(t_d)} dumps (interpolated between dumps)")
        else:
            notes.append("gravity potential energy unknown (no dumps or template info)")
    return ts, notes
