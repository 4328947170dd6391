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

from .io import write_json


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
def template_name(config: dict, size: str) -> str:
    b = config["block_sizes"][size]
    return f"{size}_n{b['resolution']}_r{b['ratio']:g}"


def _g(x) -> str:
    return f"{x:.10g}" if isinstance(x, float) else str(x)


def common_vars(config: dict, size: str, seed: int, tdir: str) -> dict:
    """Variables shared by pack.in and shear.in (names from inputs/lib/vars.in, docs/decks.md)."""
    from .config import block_model, box_flange, schema_default, size_dt

    b = config["block_sizes"][size]
    m = config["material"]
    e = config["engine"]
    return {
        "root": ".",
        "size": size,
        "nres": b["resolution"],
        "ratio": _g(float(b["ratio"])),
        "tdir": tdir,
        "seed": seed,
        "L": _g(float(config["box"]["length"])),
        "H": _g(float(config["box"]["target_height"])),
        "flange": _g(box_flange(config)),
        "sigma_n": _g(float(config["loading"]["sigma_n"])),
        "rho": _g(float(m["density"])),
        "g": _g(float(m["gravity"])),
        "dt": _g(size_dt(config, size)),
        "zeta": _g(float(m["damping_ratio"])),
        "kn_pa": _g(float(m["normal_stiffness"])),
        "kt_pa": _g(float(m["tangential_stiffness"])),
        "plastic_pa": _g(float(m["plastic_limit"])),
        "normal_model": e["normal_model"],
        "tangential_model": e["tangential_model"],
        "energy": int(bool(e["energy"])),
        "integrator": e.get("integrator", schema_default("engine", "integrator")),
    } | ({"zwall": _g(float(config["box"]["wall_half_depth"]))} if config["box"].get("wall_half_depth") else {}) \
      | ({"block_model": "superquadric"} if block_model(config, size) == "superquadric" else {})


def pack_vars(config: dict, size: str, seed: int, tdir: str) -> dict:
    v = common_vars(config, size, seed, tdir)
    v["mu_pack"] = _g(float(config["material"]["mu_pack"]))
    v["settle_max"] = _g(float(config["numerics"]["settle_time"]))
    if config["numerics"].get("ke_block") is not None:
        v["ke_block"] = _g(float(config["numerics"]["ke_block"]))
    return v


def shear_vars(config: dict, case: str, size: str, seed: int, tdir: str, pack_dir: str,
               dt: float | None = None) -> dict:
    """Variables of inputs/shear.in (its header lists them); run_dir is added by run_deck.

    ``dt`` [s]: a time step of the shear alone (re-consolidation and shear; the packing keeps the one it
    was made with, shear.in does not compare them), e.g. the dt-convergence study's factor x the size's
    step; None = the size's step (:func:`analysis.config.size_dt`), the campaign's."""
    from .config import case_params, fig5_window, schema_default, size_dt

    p = case_params(config, case)
    n = config["numerics"]
    ld = config["loading"]
    dt = size_dt(config, size) if dt is None else float(dt)
    v = common_vars(config, size, seed, tdir)
    v["dt"] = _g(dt)
    v |= {
        "pack_dir": pack_dir,
        "mu": "custom",          # generic: any case is given by its four numbers (inputs/lib/friction_custom.in)
        "mu_slow": _g(p["mu_slow"]),
        "mu_fast": _g(p["mu_fast"]),
        "v_low": _g(p["v_low"]),
        "v_high": _g(p["v_high"]),
        "v_shear": _g(float(ld["shear_velocity"])),
        "d_shear": _g(float(ld["displacement"])),
        "ts_dt": _g(float(n["timeseries_interval"])),
        "dump_dt": _g(float(n["dump_interval"])),
        "ckpt_dt": _g(float(n["checkpoint_interval"])),
        "thermo_dt": _g(float(n["progress_interval"])),
        "hist_every": max(1, int(round(float(n["histogram_interval"]) / dt))),
        "t_vramp": _g(float(ld.get("ramp_time", schema_default("loading", "ramp_time")))),
        # histogram snapshot at the start of Fig. 5's steady window (analysis/window.py subtracts it)
        "hist_win": _g(float(fig5_window(config)[0] or 0.0)),
        # shear deck only: the packing keeps its dashpot, so a variant shears the baseline's specimen
        "tdamp": "on" if config["material"].get("tangential_damping",
                                                 schema_default("material", "tangential_damping")) else "off",
    }
    # optional (the deck's defaults when absent; set by the scaling configurations, docs/scaling.md)
    if n.get("ke_block") is not None:
        v["ke_block"] = _g(float(n["ke_block"]))
    if n.get("histogram_force_range") is not None:
        v["hist_fmin"], v["hist_fmax"] = (_g(float(x)) for x in n["histogram_force_range"])
    rc = {**schema_default("numerics", "reconsolidation"), **n.get("reconsolidation", {})}
    v |= {"recon": int(bool(rc["enabled"])), "recon_min": _g(float(rc["min_time"])),
          "recon_max": _g(float(rc["max_time"]))}
    if p["law"] == "rate_state":
        # the shear runs tangential rate_state on the packing made with engine.tangential_model
        # (shear.in converts it: inputs/lib/convert_pack.in)
        rs = p["rs"]
        v |= {"tangential_shear": "rate_state", "rs_mu0": _g(rs["mu0"]), "rs_A": _g(rs["A"]),
              "rs_B": _g(rs["B"]), "rs_V0": _g(rs["V0"]), "rs_Dc": _g(rs["Dc"]), "rs_tc": _g(rs["t_c"]),
              "rs_law": rs["law"], "rs_mu_max": _g(rs["mu_max"]), "rs_v_init": _g(rs["v_init_min"])}
    return v
