"""Helpers for engine tests: run a deck with our LIGGGHTS build and read its thermo output."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Dict, List, Mapping, Optional

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DECKS = REPO / "tests" / "decks"


def engine_binary() -> Path:
    return Path(os.environ.get("ICESHEAR_LIGGGHTS", REPO / "bin" / "liggghts"))


def run_deck(deck: Path, cwd: Path, variables: Optional[Mapping[str, object]] = None,
             binary: Optional[Path] = None, timeout: float = 600) -> str:
    """Run `liggghts -in deck -var k v ...` in cwd; return the log text. Raises on failure."""
    exe = Path(binary) if binary else engine_binary()
    if not exe.exists():
        raise FileNotFoundError(f"{exe} missing: run `make engine`")
    cmd = [str(exe), "-in", str(deck), "-log", "log.liggghts"]
    for k, v in (variables or {}).items():
        cmd += ["-var", str(k), str(v)]
    cwd.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace",
                          timeout=timeout)
    log = (cwd / "log.liggghts").read_text(errors="replace") if (cwd / "log.liggghts").exists() else ""
    if proc.returncode != 0 or "ERROR" in proc.stdout:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-25:])
        raise RuntimeError(f"{' '.join(cmd)} failed (rc {proc.returncode}):\n{tail}")
    return log


def thermo_blocks(log: str) -> List[Dict[str, np.ndarray]]:
    """Every thermo block of a LIGGGHTS log (one per `run`) as {column: values}."""
    blocks: List[Dict[str, np.ndarray]] = []
    lines = log.splitlines()
    i = 0
    while i < len(lines):
        words = lines[i].split()
        if words and words[0] == "Step":
            cols = words
            rows = []
            i += 1
            while i < len(lines) and not lines[i].startswith("Loop time"):
                parts = lines[i].split()
                if len(parts) == len(cols):
                    try:
                        rows.append([float(p) for p in parts])
                    except ValueError:
                        pass
                i += 1
            arr = np.array(rows, dtype=float).reshape(-1, len(cols))
            blocks.append({c: arr[:, k] for k, c in enumerate(cols)})
        i += 1
    return blocks
