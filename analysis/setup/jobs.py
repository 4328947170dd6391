"""Run one LIGGGHTS deck (packing or shear) as a restartable, atomically-completed job.

The Snakefile's pack and shear rules declare only a small marker file ``complete.json`` as their
output; the run folder (timeseries, histogram, dumps, restart/ checkpoints, log.liggghts) is
managed here, so Snakemake never deletes the checkpoints of a killed run:

* a ``run_state.json`` in the run folder holds a hash of the deck variables; if it matches and a
  checkpoint exists in ``restart/``, the run folder is kept and the deck resumes by itself (it reads
  ``restart/resume.in``); otherwise the run folder is cleared and the run starts from scratch;
* the old log is kept as ``log.liggghts.<k>`` on resume; the new log is ``log.liggghts``;
* the marker is written (tmp + rename) only after the engine exits 0 and the expected outputs
  exist, so a killed job never leaves a run that looks complete.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from ..readers.io import write_json


def vars_hash(variables: dict) -> str:
    blob = json.dumps({k: str(v) for k, v in sorted(variables.items())}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def engine_key(engine: str | Path) -> str:
    """Build key of an engine binary: engine/build.sh installs it as ENGINE_KEY next to the binary
    (a symlink is followed into the engine cache); "unknown" for a binary without one."""
    f = Path(engine).resolve().parent / "ENGINE_KEY"
    return f.read_text().strip() if f.is_file() else "unknown"


def latest_checkpoint(rundir: Path) -> Path | None:
    rdir = rundir / "restart"
    if not rdir.is_dir():
        return None
    cands = [p for p in rdir.iterdir() if p.is_file() and not p.name.startswith(".") and p.stat().st_size > 0]
    restarts = [p for p in cands if p.suffix == ".restart"]
    cands = restarts or cands
    if not cands:
        return None
    # LIGGGHTS restart files named like shear.<step>.restart: the newest by step, else by mtime
    import re

    def key(p: Path):
        nums = re.findall(r"\d+", p.name)
        return (int(nums[-1]) if nums else -1, p.stat().st_mtime)

    return max(cands, key=key)


def run_deck(engine: str, deck: str, rundir: str | Path, variables: dict, marker: str | Path,
             expect: list[str] = (), resume: bool = True, extra_args: list[str] = (),
             dir_var: str = "outdir") -> int:
    rundir = Path(rundir)
    rundir.mkdir(parents=True, exist_ok=True)
    state_file = rundir / "run_state.json"
    # a checkpoint of another engine build is not continued (the deck would refuse it): start over
    h = vars_hash({**variables, "__deck__": deck, "__engine__": engine_key(engine)})
    ckpt = None
    if resume and state_file.exists():
        try:
            state = json.loads(state_file.read_text())
        except json.JSONDecodeError:
            state = {}
        if state.get("hash") == h:
            ckpt = latest_checkpoint(rundir)
    if ckpt is None:
        # fresh start: clear everything this run produced before
        for p in rundir.iterdir():
            if p.name == state_file.name:
                continue
            shutil.rmtree(p) if p.is_dir() else p.unlink()
    write_json({"hash": h, "deck": deck, "variables": variables, "started": time.time()}, state_file)
    log = rundir / "log.liggghts"
    if ckpt is not None and log.exists():
        k = 1
        while (rundir / f"log.liggghts.{k}").exists():
            k += 1
        log.rename(rundir / f"log.liggghts.{k}")
    args = [engine, "-in", deck, "-log", str(log)]
    allvars = dict(variables)
    allvars[dir_var] = str(rundir)
    for k, v in allvars.items():
        args += ["-var", k, str(v)]
    args += list(extra_args)
    msg = (f"[run] {'resuming from ' + str(ckpt) if ckpt else 'starting'}: {' '.join(args)}\n"
           f"[run] watch progress: tail -f {log}\n")
    sys.stderr.write(msg)
    with open(rundir / "screen.txt", "ab") as screen:
        screen.write(msg.encode())
        screen.flush()
        rc = subprocess.call(args, stdout=screen, stderr=subprocess.STDOUT)
    if rc != 0:
        sys.stderr.write(f"[run] engine exited with {rc}; see {log} and {rundir / 'screen.txt'}\n")
        return rc
    missing = [e for e in expect if not (rundir / e).exists()]
    if missing:
        sys.stderr.write(f"[run] engine exited 0 but {missing} missing in {rundir}\n")
        return 3
    write_json({"hash": h, "deck": deck, "variables": variables, "resumed_from": str(ckpt) if ckpt else None,
                "finished": time.time(), "outputs": sorted(os.listdir(rundir))}, marker)
    return 0


# ----------------------------------------------------------------------------- deck variables
def pack_vars(config: dict, size: str, seed: int, tdir: str) -> dict:
    """Variables of inputs/pack.in: the rows of analysis/setup/deck_registry.py the pipeline gives the packing."""
    from .deck_registry import Ctx, deck_vars

    return deck_vars("pack", Ctx(config, size, seed, tdir))


def shear_vars(config: dict, case: str, size: str, seed: int, tdir: str, pack_dir: str,
               dt: float | None = None) -> dict:
    """Variables of inputs/shear.in (analysis/setup/deck_registry.py); run_dir is added by run_deck.

    ``dt`` [s]: a time step of the shear alone (re-consolidation and shear; the packing keeps the one it
    was made with, shear.in does not compare them), e.g. the dt-convergence study's factor x the size's
    step; None = the size's step (:func:`analysis.setup.config.size_dt`), the campaign's."""
    from .deck_registry import Ctx, deck_vars

    return deck_vars("shear", Ctx(config, size, seed, tdir, case=case, pack_dir=pack_dir, dt_shear=dt))
