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


def loop_steps(log: str) -> List[int]:
    """Steps of every `run` in a LIGGGHTS log ("Loop time of X on N procs for S steps ...")."""
    import re

    return [int(m) for m in re.findall(r"^Loop time of \S+ on \d+ procs for (\d+) steps", log, re.M)]


def read_resume_state(run_dir: Path) -> Dict[str, float]:
    """The variables shear.in writes to restart/resume.in with each checkpoint (resume_flag, resume_time, step0)."""
    out: Dict[str, float] = {}
    f = Path(run_dir) / "restart" / "resume.in"
    if f.exists():
        for line in f.read_text().splitlines():
            w = line.split()
            if len(w) == 4 and w[0] == "variable" and w[2] == "equal":
                out[w[1]] = float(w[3])
    return out


def check_resumed_log(log: str, run_dir: Path, ckpt_step: int, end_step: int) -> None:
    """The log of a resumed shear read the run's checkpoint and ran only the steps after it."""
    # the last echo of the read_restart line is the one with every variable substituted
    read = [l.split()[1] for l in log.splitlines() if l.startswith("read_restart ") and "$" not in l]
    want = "/".join(Path(run_dir).parts[-2:]) + "/restart/ckpt.restart"
    assert read and read[-1].endswith(want), f"the checkpoint was not read: {read}"
    first = thermo_blocks(log)[0]["Step"][0]
    assert int(first) == ckpt_step, (first, ckpt_step)
    assert sum(loop_steps(log)) == end_step - ckpt_step, (loop_steps(log), end_step, ckpt_step)


def check_timeseries_rows(ts, step0: int, every: int, end_step: int) -> None:
    """timeseries.csv rows: one per `every` steps from step0 + every to end_step, none twice, none missing."""
    steps = np.asarray(ts["step"], dtype=np.int64)
    want = np.arange(step0 + every, end_step + 1, every, dtype=np.int64)
    dup = len(steps) - len(np.unique(steps))
    assert dup == 0, f"{dup} duplicated rows"
    missing = np.setdiff1d(want, steps)
    extra = np.setdiff1d(steps, want)
    assert len(missing) == 0 and len(extra) == 0, (missing[:5], extra[:5])
    assert np.all(np.diff(steps) > 0)


def checkpoint_step(run_dir: Path, dt: float) -> int:
    """Step of the run's current checkpoint, from restart/resume.in (step0 + resume_time / dt)."""
    st = read_resume_state(run_dir)
    return int(round(st["step0"] + st["resume_time"] / dt))


def kill_between_checkpoints(cmd: List[str], run_dir: Path, dt: float, cwd: Path, env=None,
                             rows_past: int = 5, timeout: float = 900) -> int:
    """Start `cmd` in its own process group, wait for its first checkpoint, then SIGKILL the whole
    group once the time series holds `rows_past` rows written after that checkpoint and no later
    checkpoint has landed: a kill in the middle of a segment, not at a boundary. Returns the step of
    the checkpoint the kill left behind."""
    import signal
    import time

    run_dir = Path(run_dir)
    ts = run_dir / "timeseries.csv"
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
                            start_new_session=True)
    t0 = time.time()
    try:
        while time.time() - t0 < timeout and proc.poll() is None:
            st = read_resume_state(run_dir)
            if st.get("resume_flag") == 1 and ts.exists():
                rows = ts.read_text().splitlines()[1:-1]        # the last line may be half-written
                past = [r for r in rows if float(r.split(",", 1)[0]) > st["resume_time"] + 1e-12]
                if len(past) >= rows_past and read_resume_state(run_dir) == st:
                    os.killpg(proc.pid, signal.SIGKILL)
                    break
            time.sleep(0.02)
        else:
            raise AssertionError("the run ended (or timed out) before it could be killed between checkpoints")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return checkpoint_step(run_dir, dt)


def check_resumed_shear(run_dir: Path, ckpt_step: int, step0: int, end_step: int, every: int,
                        displacement: float) -> None:
    """A shear run folder that was killed (or cancelled) between checkpoints and rerun holds a whole
    result: the kept first log, a second log that read the checkpoint and ran only the rest, every
    time-series row once, tallies that continue across the resume, the histogram summing to the
    friction total, and a marker that says it resumed. Shared by the local and the SLURM kill tests."""
    import json

    import pandas as pd

    run_dir = Path(run_dir)
    assert (run_dir / "complete.json").exists()
    assert (run_dir / "log.liggghts.1").exists(), "the first run's log is kept as log.liggghts.1"
    check_resumed_log((run_dir / "log.liggghts").read_text(), run_dir, ckpt_step, end_step)
    ts = pd.read_csv(run_dir / "timeseries.csv")             # the raw file, not a de-duplicating reader
    check_timeseries_rows(ts, step0, every, end_step)
    assert abs(ts["displacement"].iloc[-1] - displacement) <= 1e-6 * displacement
    k = int(np.argmax(ts["step"].to_numpy() > ckpt_step))    # first row after the resume
    for col in ("friction", "viscous", "paper", "wall_work"):
        d = np.diff(ts[col].to_numpy())
        if col != "wall_work":                                # dissipation never decreases
            assert np.all(d >= -1e-12 * abs(ts[col].iloc[-1])), f"{col} decreased"
        # the tally continues: no jump at the resume beyond 10x the typical increment (a reset to 0
        # would jump by the whole total accumulated before the checkpoint)
        assert abs(d[k - 1]) <= 10 * np.median(np.abs(d)) + 1e-15, (col, d[k - 1], np.median(np.abs(d)))
    hist = pd.read_csv(run_dir / "histogram.csv")
    total = float(ts["friction"].iloc[-1])
    assert abs(hist["e_friction"].sum() - total) <= 1e-3 * total, (hist["e_friction"].sum(), total)
    assert json.loads((run_dir / "complete.json").read_text())["resumed_from"]


def paper_eq1(v: float) -> float:
    """The paper's eq. 1, written as printed (independent of our implementations): the reference the
    engine tests compare mu(v) with."""
    import math

    if v <= 1e-6:
        return 0.7
    if v >= 1e-2:
        return 0.1
    return 0.1 - 0.15 * math.log10(100 * v)


def incline_slide_ode(theta_deg: float, t_end: float, h: float = 1e-5) -> tuple:
    """(x, v) at t_end of a block sliding from rest down an incline with the paper's mu(v):
    dv/dt = g (sin theta - mu(v) cos theta), by RK4 with a fine step h [s]. From v = 0, mu(0) = 0.7:
    above atan(0.7) the block starts at once."""
    import math

    s, c, g = math.sin(math.radians(theta_deg)), math.cos(math.radians(theta_deg)), 9.81
    v, x = 0.0, 0.0
    acc = lambda u: g * (s - paper_eq1(u) * c)  # noqa: E731
    for _ in range(int(round(t_end / h))):
        k1 = acc(v); k2 = acc(v + 0.5 * h * k1); k3 = acc(v + 0.5 * h * k2); k4 = acc(v + h * k3)
        x += h * v + h * h / 6 * (k1 + k2 + k3)
        v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x, v


def run_cpp_unit(source: str, workdir: Path) -> str:
    """Compile tests/cpp/<source> against src_contact_model/ (-Wall -Werror) and run it; its output
    must end its summary with ' 0 failed'. Returns the output."""
    import shutil

    cxx = shutil.which("g++") or shutil.which("c++")
    assert cxx, "a C++ compiler is needed (build-essential)"
    exe = Path(workdir) / Path(source).stem
    subprocess.run([cxx, "-std=c++11", "-O2", "-Wall", "-Werror", f"-I{REPO / 'src_contact_model'}",
                    str(REPO / "tests" / "cpp" / source), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout
    assert " 0 failed" in out.stdout
    return out.stdout


def shear_energy_books(ts, F_lid: float):
    """The energy books of a shear time series (inputs/shear.in's columns): work put in W (wall work +
    lid work -F_lid d lid_y, the lid loaded by a constant F_lid that includes its own weight, - d PE of
    the blocks) and the closure W - d(KE + springs) - d(friction + viscous + plastic), both from the
    first row on (arrays)."""
    w = ts["wall_work"] - F_lid * (ts["lid_y"] - ts["lid_y"][0]) - (ts["pe"] - ts["pe"][0])
    stored = ts["ke"] + ts["elastic"]
    diss = ts["friction"] + ts["viscous"] + ts["plastic"]
    return w, w - (stored - stored[0]) - (diss - diss[0])
