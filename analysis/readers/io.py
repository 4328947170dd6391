"""Readers for the run outputs of the decks (docs/interfaces.md) and atomic writers.

Column names are mapped to the contract's names through ALIASES, so a deck that prints, say,
``fx_upper`` instead of ``shear_force`` needs one line here, not a change in the analysis.
"""
from __future__ import annotations

import json
import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd

# contract name -> other names a deck may use
ALIASES: dict[str, tuple[str, ...]] = {
    "time": ("t", "simtime", "sim_time"),
    "displacement": ("disp", "shear_displacement", "dx"),
    "shear_force": ("fshear", "force_x", "fx"),
    "normal_force": ("fnormal", "lid_force", "fy"),
    "paper": ("e_paper", "paper_total"),
    "friction": ("e_friction", "friction_total"),
}


# ----------------------------------------------------------------------------- writing
@contextmanager
def atomic_path(path: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename onto ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_table(df: pd.DataFrame, path: str | Path) -> None:
    """CSV or Parquet by suffix, atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        if path.suffix == ".parquet":
            df.to_parquet(tmp, index=False)
        else:
            df.to_csv(tmp, index=False)


def read_table(path: str | Path) -> pd.DataFrame:
    path = Path(path)
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def write_json(obj, path: str | Path) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True, default=_json_default, allow_nan=True) + "\n")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(type(o))


def write_text(text: str, path: str | Path) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


# ----------------------------------------------------------------------------- timeseries
def _split(line: str) -> list[str]:
    line = line.strip().lstrip("#").strip()
    return [c for c in re.split(r"[,\s]+", line) if c]


def normalise_columns(df: pd.DataFrame) -> pd.DataFrame:
    rename = {}
    cols = set(df.columns)
    for name, alts in ALIASES.items():
        if name in cols:
            continue
        for a in alts:
            if a in cols:
                rename[a] = name
                break
    return df.rename(columns=rename)


def drop_rewound(df: pd.DataFrame, col: str = "time") -> pd.DataFrame:
    """After a resume from a checkpoint the deck may re-write rows already written: where time
    goes back, the later rows win (a row is kept only if it is earlier than every row after it)."""
    t = df[col].to_numpy()
    keep = np.zeros(t.size, dtype=bool)
    later_min = np.inf
    for i in range(t.size - 1, -1, -1):
        if t[i] < later_min:
            keep[i] = True
            later_min = t[i]
    return df[keep].reset_index(drop=True)


def read_timeseries(path: str | Path) -> pd.DataFrame:
    """timeseries.csv -> DataFrame with the contract's column names, sorted in time."""
    path = Path(path)
    with open(path) as fh:
        header = None
        for line in fh:
            if line.strip():
                header = _split(line)
                break
    if header is None:
        raise ValueError(f"{path}: empty timeseries")
    df = pd.read_csv(path, comment=None, skiprows=1, names=header, sep=r"[,\s]+", engine="python",
                     skip_blank_lines=True)
    df = df.apply(pd.to_numeric, errors="coerce").dropna(how="all")
    df = normalise_columns(df)
    if "time" not in df.columns:
        raise ValueError(f"{path}: no time column (have {list(df.columns)})")
    df = df.dropna(subset=["time"])
    if (np.diff(df["time"].to_numpy()) <= 0).any():
        df = drop_rewound(df)
    return df.reset_index(drop=True)


# ----------------------------------------------------------------------------- histogram
HIST_COLUMNS = ["contact", "iv", "if", "logv_lo", "logv_hi", "logf_lo", "logf_hi", "e_paper", "e_friction"]
# appended by fix contact/energy (stick/slip split; interaction file: counts), read when present
HIST_OPTIONAL_NUMERIC = ("e_paper", "e_friction", "e_paper_slip", "e_paper_stick", "n_interactions", "n_contacts")


def read_histogram(path: str | Path) -> pd.DataFrame:
    """histogram.csv -> tidy bins with centres (NaN centres for under/overflow bins)."""
    df = pd.read_csv(path, comment="#")
    df.columns = [c.strip() for c in df.columns]
    missing = [c for c in HIST_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: histogram lacks columns {missing} (have {list(df.columns)})")
    for c in ("logv_lo", "logv_hi", "logf_lo", "logf_hi", *HIST_OPTIONAL_NUMERIC):
        if c in df.columns:
            df[c] = pd.to_numeric(df[c], errors="coerce")
    df["contact"] = df["contact"].astype(str).str.strip()
    df["logv"] = 0.5 * (df["logv_lo"] + df["logv_hi"])
    df["logf"] = 0.5 * (df["logf_lo"] + df["logf_hi"])
    inner = np.isfinite(df["logv"]) & np.isfinite(df["logf"])
    df.loc[~inner, ["logv", "logf"]] = np.nan
    df["overflow"] = ~inner
    return df


# ----------------------------------------------------------------------------- dumps
def read_dump_snapshots(path: str | Path) -> list[tuple[int, pd.DataFrame, np.ndarray]]:
    """All snapshots of a LAMMPS text dump file: [(timestep, atoms, box_bounds 3x2), ...]."""
    snaps = []
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1].split()[0])
        n = int(lines[i + 3].split()[0])
        bounds = np.array([[float(v) for v in lines[i + 5 + k].split()[:2]] for k in range(3)])
        cols = lines[i + 8].split()[2:]
        rows = [ln.split() for ln in lines[i + 9:i + 9 + n]]
        atoms = pd.DataFrame(rows, columns=cols).apply(pd.to_numeric, errors="coerce")
        snaps.append((step, atoms, bounds))
        i += 9 + n
    return snaps


def dump_files(dump_dir: str | Path) -> list[Path]:
    d = Path(dump_dir)
    if not d.is_dir():
        return []
    files = [p for p in d.iterdir() if p.is_file() and not p.name.startswith(".")]

    def key(p: Path):
        if "final" in p.name:
            return (float("inf"), p.name)
        nums = re.findall(r"\d+", p.name)
        return (int(nums[-1]) if nums else -1, p.name)

    return sorted(files, key=key)


def first_last_snapshots(dump_dir: str | Path):
    """(first, last) snapshot of a run's dump folder, each (timestep, atoms, bounds); None if no dump."""
    files = dump_files(dump_dir)
    if not files:
        return None
    first = read_dump_snapshots(files[0])
    last = read_dump_snapshots(files[-1]) if files[-1] != files[0] else first
    if not first or not last:
        return None
    return first[0], last[-1]
