#!/usr/bin/env python3
"""Benchmark our contact sub-models and rigid-body integrator against stock LIGGGHTS on one packed shear deck.

Default models (interleaved in every repeat): stock (hooke/stiffness + history, stock fix multisphere),
ours (evp + rate_dependent + fix contact/energy, stock fix multisphere), planar (ours with
fix multisphere/planar, on ours' packing), ratedep (planar with mu(v)), rsplanar (planar with rate_state).
Every ratio is of the loop time per step (the ratedep deck runs more steps than the others); targets
(issue 28, same run): ours/stock <= 1.10, planar/stock <= 0.60, ratedep/stock <= 0.65,
rsplanar/stock <= 0.80; peak RSS within 5 % of stock.
--callgrind N1 N2: instructions per step instead. --profile: per-function shares of a planar shear
step (perf where it counts instructions, callgrind otherwise; `make profile`).
--out FILE: everything printed, headed by a stamp the tool writes itself (commit and dirty flag, engine
key of the binary and of this tree's sources, machine, /proc/loadavg at start and end).

Runs inputs/shear.in twice per repeat in the same invocation, interleaved A B A B ...:
  A  stock : -var normal_model hooke/stiffness -var tangential_model history        -var energy 0
  B  ours  : -var normal_model evp             -var tangential_model rate_dependent -var energy 1
             (energy 1 = `fix contact/energy`, histogram accumulated every step)
Both with constant friction (-var mu 0.4 unless --mu), same geometry, seed and shear displacement.
With --pairs a third run joins each repeat (A B C A B C ...):
  C  pairs : as B, with `pairs yes` on fix contact/energy (block-pair interaction histogram too),
             on B's packing; the deck is inputs/shear.in with that keyword added to its
             contact/energy line (written to <workdir>/shear_pairs.in). Prints C/B per repeat.
A packing restart carries the contact history of its model, so each model gets its own packing
(inputs/pack.in, same seed and geometry); packings are cached in <workdir>/pack/ and reused.

Timed: only the shear runs. The benchmark figure is the sum of LIGGGHTS' own
"Loop time of X on N procs for S steps" lines of each shear log (the deck runs in checkpoint
segments); the process wall time (start-up, restart read/write included) and the peak RSS of the
child (os.wait4 rusage) are recorded too, and the "Pair/Neigh/Comm/Outpt/Modify/Other time (%)"
breakdown where the log has it. Prints the ratios per step of the loop time, the process wall time and
the process CPU time (the last two include start-up and I/O).

Usage (from anywhere; docs/benchmark.md):
  .venv/bin/python tools/bench_contact.py                                    # full box 0.6 x 0.4, small, d_shear 0.01 m
  .venv/bin/python tools/bench_contact.py --L 0.2 --H 0.13 --d-shear 0.002 --repeats 1   # smoke test (~1 min)
Exit status: 0 when all runs succeeded (whatever the ratio; --strict: 3 if the target is missed),
1 on a failed deck, 2 on bad arguments / missing engine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

REPO = Path(__file__).resolve().parents[1]
PACK_DECK = REPO / "inputs" / "pack.in"
SHEAR_DECK = REPO / "inputs" / "shear.in"
V_SHEAR = 0.02  # m/s, shear.in default (not overridden here)
DT = 5e-6  # s, vars.in default (not overridden here)

LOOP_RE = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs? for (\d+) steps")
BREAKDOWN_RE = re.compile(r"^(\w+)\s+time \(%\) = ([0-9.eE+-]+) \(([0-9.eE+-]+)\)")


class BenchError(RuntimeError):
    """A deck failed or produced no usable timing."""


@dataclass(frozen=True)
class Model:
    key: str
    label: str
    normal: str
    tangential: str
    energy: int
    pairs: bool = False          # fix contact/energy ... pairs yes (block-pair histogram): -var hist_pairs yes
    shear_tangential: str = ""   # shear with this tangential model on the packing of `tangential`
    integrator: str = "multisphere"   # -var integrator of the shear: multisphere (stock fix) | planar
    mu: str = ""                 # the shear's friction case (inputs/lib/friction_<mu>.in); "" = --mu

    @property
    def pack_as(self) -> str:
        """Name of the packing this model shears (the packing belongs to its contact-model pair)."""
        return f"{self.normal}_{self.tangential}".replace("/", "-")

    def contact_vars(self) -> list[tuple[str, str]]:
        return [("normal_model", self.normal), ("tangential_model", self.tangential)]

    def shear_vars(self) -> list[tuple[str, str]]:
        return (self.contact_vars() + ([("tangential_shear", self.shear_tangential)] if self.shear_tangential else [])
                + ([("hist_pairs", "yes" if self.pairs else "no")] if self.energy else [])
                + [("integrator", self.integrator)])


STOCK = Model("stock", "hooke/stiffness + history", "hooke/stiffness", "history", 0)
OURS = Model("ours", "evp + rate_dependent + contact/energy", "evp", "rate_dependent", 1)
PAIRS = Model("pairs", "ours + contact/energy pairs yes", "evp", "rate_dependent", 1, pairs=True)
# rate-and-state with memory, on the same packing as OURS (shear.in converts it to rate_state:
# inputs/lib/convert_pack.in, a run 0 outside the timed loop); Lishman's law (inputs/lib/vars.in rs_*)
RS = Model("rs", "evp + rate_state + contact/energy", "evp", "rate_dependent", 1, shear_tangential="rate_state")
# ours with the planar rigid-body integrator (fix multisphere/planar) on ours' packing
PLANAR = Model("planar", "ours + fix multisphere/planar", "evp", "rate_dependent", 1, integrator="planar")
# the laws the campaign runs beyond constant mu, each against stock constant mu (issue 23): the paper's
# rate-dependent eq. 1 (mu(v), a log10 per contact above mu_min Fn) and rate-and-state (the implicit
# slip solve per contact), both with the planar integrator, on ours' packing
RATEDEP = Model("ratedep", "planar + rate-dependent mu(v)", "evp", "rate_dependent", 1, integrator="planar",
                mu="ratedep")
RSPLANAR = Model("rsplanar", "planar + rate_state", "evp", "rate_dependent", 1, shear_tangential="rate_state",
                 integrator="planar")
MODELS = {m.key: m for m in (STOCK, OURS, PAIRS, RS, PLANAR, RATEDEP, RSPLANAR)}
# ratios of the loop time per step, issue 28 (same run): ours (our contact physics and books on the stock
# integrator), planar, ratedep (planar + mu(v)) and rsplanar (planar + rate_state) against stock
TARGETS = {"ours/stock": 1.10, "planar/stock": 0.60, "ratedep/stock": 0.65, "rsplanar/stock": 0.80}
RSS_TARGET = 1.05                                      # peak RSS within 5 % of stock
DEFAULT_MODELS = "stock,ours,planar,ratedep,rsplanar"


@dataclass
class ProcResult:
    returncode: int
    wall_s: float
    maxrss_kb: int
    cpu_s: float = 0.0   # user + system CPU time of the child (less sensitive to machine load than wall)


@dataclass
class LogTiming:
    loop_s: float
    steps: int
    n_loops: int
    procs: int
    breakdown_s: dict[str, float] = field(default_factory=dict)


@dataclass
class ShearRun:
    model: str
    rep: int
    timing: LogTiming
    wall_s: float
    maxrss_kb: int
    log: Path
    cpu_s: float = 0.0


# ----------------------------------------------------------------------------------------------
# stamp: what ran where (written by the tool into its output, never typed)
# ----------------------------------------------------------------------------------------------
def _run_text(cmd: list[str], cwd: Path | None = None, env: dict[str, str] | None = None) -> str | None:
    """stdout of a command, stripped; None when it cannot run or fails."""
    try:
        p = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                           stdin=subprocess.DEVNULL, timeout=120)
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout.decode(errors="replace").strip() if p.returncode == 0 else None


def git_state(repo: Path = REPO) -> dict[str, object]:
    """Commit of the work tree and whether tracked files differ from it (untracked files do not count)."""
    commit = _run_text(["git", "rev-parse", "HEAD"], cwd=repo)
    status = _run_text(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo)
    branch = _run_text(["git", "rev-parse", "--abbrev-ref", "HEAD"], cwd=repo)
    return {"commit": commit, "dirty": None if status is None else bool(status), "branch": branch}


def engine_key_of(engine: Path) -> str | None:
    """Build key of an engine binary: the ENGINE_KEY file engine/build.sh writes next to it, else the
    <key> of the cache path it links to (~/.cache/iceshear/engine/<key>/bin/liggghts)."""
    exe = Path(os.path.realpath(engine))
    keyfile = exe.parent / "ENGINE_KEY"
    if keyfile.is_file():
        key = keyfile.read_text().strip()
        if key:
            return key
    parts = exe.parts
    if len(parts) >= 4 and parts[-2] == "bin" and parts[-4] == "engine":
        return parts[-3]
    return None


def tree_engine_key(repo: Path = REPO) -> str | None:
    """The key engine/build.sh computes for this work tree's sources (ENGINE_KEY_ONLY=1: no build)."""
    env = dict(os.environ, ENGINE_KEY_ONLY="1")
    out = _run_text(["bash", str(repo / "engine" / "build.sh")], cwd=repo, env=env)
    return out.splitlines()[-1].strip() if out else None


def cpu_model(cpuinfo: str) -> str:
    """'model name' of /proc/cpuinfo text (first CPU); '?' when absent."""
    for line in cpuinfo.splitlines():
        if line.lower().startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "?"


def machine_info() -> dict[str, object]:
    u = os.uname()
    try:
        model = cpu_model(Path("/proc/cpuinfo").read_text())
    except OSError:
        model = "?"
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {"uname": f"{u.sysname} {u.release} {u.machine}", "host": u.nodename, "cpu": model,
            "nproc": usable, "cpu_count": os.cpu_count()}


def read_loadavg() -> str:
    """/proc/loadavg as it is ('1min 5min 15min running/total lastpid'), or os.getloadavg()."""
    try:
        return Path("/proc/loadavg").read_text().strip()
    except OSError:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())


def make_stamp(engine: Path, argv: list[str]) -> dict[str, object]:
    """Everything the output file's header states: commit, engine keys, machine, load, command, time."""
    key = engine_key_of(engine)
    tree = tree_engine_key()
    return {"date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "command": " ".join([".venv/bin/python", "tools/bench_contact.py"] + argv),
            **git_state(), "engine": str(engine), "engine_resolved": os.path.realpath(engine),
            "engine_key": key, "tree_engine_key": tree, **machine_info(), "load_start": read_loadavg()}


def stamp_lines(st: dict[str, object]) -> list[str]:
    """The header of an output file, from make_stamp()'s dict (and load_end when set). Pure."""
    dirty = st.get("dirty")
    commit = f"{st.get('commit') or '?'}" + (" (dirty: tracked files differ from the commit)" if dirty
                                            else "" if dirty is False else " (dirty state unknown)")
    key, tree = st.get("engine_key"), st.get("tree_engine_key")
    if key and tree:
        match = "= this tree's sources" if key == tree else f"!= this tree's sources ({tree}): a stale engine"
    else:
        match = "(this tree's key unknown)" if key else "(key unknown)"
    lines = [f"# command: {st.get('command', '?')}",
             f"# date (UTC): {st.get('date_utc', '?')}",
             f"# commit: {commit}" + (f" on {st['branch']}" if st.get("branch") else ""),
             f"# engine key: {key or '?'} {match}; binary {st.get('engine_resolved', '?')}",
             f"# machine: {st.get('uname', '?')}, {st.get('cpu', '?')}, nproc {st.get('nproc', '?')}"
             + (f" (of {st['cpu_count']})" if st.get("cpu_count") not in (None, st.get("nproc")) else ""),
             f"# load (/proc/loadavg) at start: {st.get('load_start', '?')}"]
    if st.get("load_end"):
        lines.append(f"# load (/proc/loadavg) at end:   {st['load_end']}")
    return lines


class Tee:
    """stdout that also keeps a copy, so the output file holds exactly what the tool printed."""

    def __init__(self, stream):
        self.stream, self.parts = stream, []

    def write(self, text: str) -> int:
        self.parts.append(text)
        return self.stream.write(text)

    def flush(self) -> None:
        self.stream.flush()

    def text(self) -> str:
        return "".join(self.parts)


def per_step_s(loop_s: float, steps: int) -> float:
    """Loop time per step [s]; nan without steps. Pure."""
    return loop_s / steps if steps > 0 else float("nan")


def mean_per_step(pairs: list[tuple[float, int]]) -> float:
    """Mean over runs of (loop time / steps) of (loop_s, steps) pairs. Pure."""
    vals = [per_step_s(t, n) for t, n in pairs]
    return statistics.fmean(vals) if vals else float("nan")


def per_step_ratio(a: list[tuple[float, int]], b: list[tuple[float, int]]) -> float:
    """Ratio of the mean time per step of a's runs to b's: runs of different lengths (the ratedep deck
    runs 135000 steps where the others run 125000) compare per step, not per run. Pure."""
    return mean_per_step(a) / mean_per_step(b)


def per_repeat_ratios(a: list[tuple[float, int]], b: list[tuple[float, int]]) -> list[float]:
    """Per interleaved repeat i: (a_i per step) / (b_i per step). Pure."""
    return [per_step_s(*x) / per_step_s(*y) for x, y in zip(a, b)]


# ----------------------------------------------------------------------------------------------
# engine calls
# ----------------------------------------------------------------------------------------------
def var_args(pairs: list[tuple[str, str]]) -> list[str]:
    out: list[str] = []
    for name, value in pairs:
        out += ["-var", name, value]
    return out


def run_engine(cmd: list[str], screen: Path, cwd: Path) -> ProcResult:
    """Run cmd with stdout/stderr to `screen`; wall time and peak RSS of this child (os.wait4).

    stdout is line-buffered through stdbuf (same for both models): when LIGGGHTS aborts, the
    ERROR line reaches the screen file, while the tail of its own -log file is lost in the buffer."""
    stdbuf = shutil.which("stdbuf")
    full = ([stdbuf, "-oL", "-eL"] if stdbuf else []) + cmd
    with screen.open("w") as out:
        t0 = time.perf_counter()
        proc = subprocess.Popen(full, cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL)
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:  # Ctrl-C: do not leave the engine running
            proc.kill()
            proc.wait()
            raise
        wall = time.perf_counter() - t0
    rc = os.waitstatus_to_exitcode(status)
    proc.returncode = rc  # reaped by wait4; tell Popen
    return ProcResult(rc, wall, int(usage.ru_maxrss),  # ru_maxrss: kB on Linux
                      usage.ru_utime + usage.ru_stime)


def tail(path: Path, n: int = 30) -> str:
    if not path.exists():
        return f"    ({path} does not exist)"
    lines = path.read_text(errors="replace").splitlines()[-n:]
    return "\n".join("    " + line for line in lines)


def fail(what: str, cmd: list[str], res: ProcResult | None, log: Path, screen: Path,
         reason: str) -> BenchError:
    """Error with the last 30 lines of the deck's log (or of its screen output, when only that one
    holds the ERROR line: LIGGGHTS loses the buffered end of the -log file when it aborts)."""
    rc = "" if res is None else f" (exit status {res.returncode})"
    has_err = {p: p.exists() and "ERROR" in p.read_text(errors="replace") for p in (log, screen)}
    src = screen if (has_err[screen] and not has_err[log]) else log
    label = "screen output (line-buffered copy of the log)" if src == screen else "log"
    msg = [f"{what} failed{rc}: {reason}", "command: " + " ".join(cmd),
           f"last 30 lines of its {label} {src}:", tail(src)]
    return BenchError("\n".join(msg))


def parse_log(log: Path) -> LogTiming:
    """Sum every 'Loop time' line and the time breakdown that follows it."""
    loop, steps, n, procs = 0.0, 0, 0, 0
    brk: dict[str, float] = {}
    for line in log.read_text(errors="replace").splitlines():
        m = LOOP_RE.match(line)
        if m:
            loop += float(m.group(1))
            procs = max(procs, int(m.group(2)))
            steps += int(m.group(3))
            n += 1
            continue
        m = BREAKDOWN_RE.match(line)
        if m:
            brk[m.group(1)] = brk.get(m.group(1), 0.0) + float(m.group(2))
    return LogTiming(loop, steps, n, procs, brk)


# ----------------------------------------------------------------------------------------------
# packing (cached) and shear
# ----------------------------------------------------------------------------------------------
def geometry_vars(args: argparse.Namespace) -> list[tuple[str, str]]:
    return [("size", args.size), ("seed", str(args.seed)), ("L", repr(args.L)), ("H", repr(args.H))]


def pack_dir_for(args: argparse.Namespace, model: Model, extra: list[tuple[str, str]]) -> Path:
    tag = f"{model.pack_as}_{args.size}_L{args.L:g}_H{args.H:g}_seed{args.seed}"
    if extra:
        tag += "_" + hashlib.sha1(repr(extra).encode()).hexdigest()[:8]
    return args.workdir / "pack" / tag


def read_pack_info(pack_dir: Path) -> dict[str, str]:
    path = pack_dir / "pack_info.csv"
    lines = path.read_text().splitlines()
    if len(lines) < 2:
        raise BenchError(f"{path}: expected a header and one row")
    return dict(zip(lines[0].split(","), lines[1].split(",")))


def ensure_pack(args: argparse.Namespace, model: Model, extra: list[tuple[str, str]]) -> Path:
    pdir = pack_dir_for(args, model, extra)
    pvars = ([("root", str(REPO))] + geometry_vars(args) + model.contact_vars() + [("integrator", "multisphere")]
             + extra)
    meta = {"engine": str(args.engine.resolve()), "vars": [list(v) for v in pvars]}
    meta_file = pdir / "bench_pack.json"
    if (not args.repack and (pdir / "pack.restart").exists() and (pdir / "pack_info.csv").exists()
            and meta_file.exists() and json.loads(meta_file.read_text()) == meta):
        print(f"[pack]  {model.key:5s} cached   {pdir}", flush=True)
        return pdir
    if pdir.exists():
        shutil.rmtree(pdir)
    pdir.mkdir(parents=True)
    log, screen = pdir / "log.pack", pdir / "screen.pack"
    cmd = [str(args.engine), "-in", str(PACK_DECK), "-log", str(log)]
    cmd += var_args(pvars + [("pack_dir", str(pdir))])
    print(f"[pack]  {model.key:5s} packing  {pdir} ...", flush=True)
    res = run_engine(cmd, screen, REPO)
    if res.returncode != 0 or not (pdir / "pack.restart").exists():
        raise fail(f"packing ({model.key})", cmd, res, log, screen,
                   "no pack.restart written" if res.returncode == 0 else "engine error")
    meta_file.write_text(json.dumps(meta, indent=1))
    print(f"[pack]  {model.key:5s} done in {res.wall_s:.1f} s", flush=True)
    return pdir


def shear_once(args: argparse.Namespace, model: Model, pack_dir: Path, rep: int,
               extra: list[tuple[str, str]]) -> ShearRun:
    rdir = args.workdir / "shear" / f"{pack_dir.name}_{model.key}_rep{rep}"
    if rdir.exists():  # shear.in resumes from <run_dir>/restart: always start over
        shutil.rmtree(rdir)
    rdir.mkdir(parents=True)
    log, screen = rdir / "log.shear", rdir / "screen.shear"
    svars = ([("root", str(REPO))] + geometry_vars(args) + model.shear_vars()
             + [("energy", str(model.energy)), ("mu", model.mu or args.mu), ("d_shear", repr(args.d_shear)),
                ("pack_dir", str(pack_dir)), ("run_dir", str(rdir))] + extra)
    cmd = [str(args.engine), "-in", str(SHEAR_DECK), "-log", str(log)] + var_args(svars)
    res = run_engine(cmd, screen, REPO)
    if res.returncode != 0 or not (rdir / "DONE").exists():
        raise fail(f"shear ({model.key}, repeat {rep})", cmd, res, log, screen,
                   "no DONE file written" if res.returncode == 0 else "engine error")
    timing = parse_log(log)
    if timing.n_loops == 0 or timing.steps == 0:
        raise fail(f"shear ({model.key}, repeat {rep})", cmd, res, log, screen,
                   "no 'Loop time of ... for N steps' line in the log")
    return ShearRun(model.key, rep, timing, res.wall_s, res.maxrss_kb, log, res.cpu_s)


# ----------------------------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------------------------
def fmt_row(name: str, *cols: str, w0: int = 26, w: int = 40) -> str:
    return f"{name:<{w0}s} " + " ".join(f"{c:<{w}s}" for c in cols)


def report(args: argparse.Namespace, runs: dict[str, list[ShearRun]],
           packs: dict[str, dict[str, str]], load: tuple[float, float]) -> float:
    keys = list(runs)
    def col(key: str, fn: Callable[[list[ShearRun]], str]) -> str:
        return fn(runs[key])

    def mean(xs: list[float]) -> float:
        return statistics.fmean(xs)

    def loops(rs: list[ShearRun]) -> list[float]:
        return [r.timing.loop_s for r in rs]

    def walls(rs: list[ShearRun]) -> list[float]:
        return [r.wall_s for r in rs]

    def loopsteps(rs: list[ShearRun]) -> list[tuple[float, int]]:
        return [(r.timing.loop_s, r.timing.steps) for r in rs]

    def share(rs: list[ShearRun], name: str) -> str:
        tot = sum(r.timing.loop_s for r in rs)
        part = sum(r.timing.breakdown_s.get(name, 0.0) for r in rs)
        return f"{100 * part / tot:.1f} %" if tot > 0 else "-"

    names: list[str] = []
    for key in keys:
        for r in runs[key]:
            for n in r.timing.breakdown_s:
                if n not in names:
                    names.append(n)

    print()
    print(f"Shear benchmark: size {args.size}, L {args.L:g} m, H {args.H:g} m, seed {args.seed}, "
          f"mu {args.mu}, d_shear {args.d_shear:g} m ({args.d_shear / V_SHEAR:g} s), "
          f"repeats {args.repeats}, engine {args.engine}")
    print(f"load average (1 min) before / after: {load[0]:.2f} / {load[1]:.2f}  "
          f"({os.cpu_count()} CPUs)")
    print()
    print(fmt_row("", *keys))
    print(fmt_row("model", *(MODELS[k].label for k in keys)))
    print(fmt_row("packing blocks / spheres",
                  *(f"{packs[k].get('nblocks', '?')} / {packs[k].get('nspheres', '?')}"
                    for k in keys)))
    print(fmt_row("steps per run", *(col(k, lambda rs: ", ".join(str(r.timing.steps) for r in rs))
                                     for k in keys)))
    print(fmt_row("loop time per run [s]",
                  *(col(k, lambda rs: ", ".join(f"{x:.3f}" for x in loops(rs)))
                    for k in keys)))
    print(fmt_row("loop time mean [s]", *(f"{mean(loops(runs[k])):.3f}" for k in keys)))
    if args.repeats > 1:
        print(fmt_row("loop time min..max [s]",
                      *(f"{min(loops(runs[k])):.3f} .. {max(loops(runs[k])):.3f}"
                        for k in keys)))
    print(fmt_row("ms per 1000 steps",
                  *(f"{1e6 * mean_per_step(loopsteps(runs[k])):.2f}" for k in keys)))
    for n in names:
        print(fmt_row(f"{n} share of loop time", *(share(runs[k], n) for k in keys)))
    print(fmt_row("process wall per run [s]",
                  *(col(k, lambda rs: ", ".join(f"{x:.3f}" for x in walls(rs)))
                    for k in keys)))
    print(fmt_row("process wall mean [s]", *(f"{mean(walls(runs[k])):.3f}" for k in keys)))
    print(fmt_row("process CPU time per run [s]",
                  *(col(k, lambda rs: ", ".join(f"{r.cpu_s:.3f}" for r in rs)) for k in keys)))
    print(fmt_row("peak RSS (max over runs)",
                  *(f"{max(r.maxrss_kb for r in runs[k]) / 1024:.1f} MiB" for k in keys)))
    tput = {k: throughput(runs[k], packs[k]) for k in keys}
    print(fmt_row("sphere-steps/s per core", *(f"{tput[k][0]:.3g}" for k in keys)))
    print(fmt_row("block-steps/s per core", *(f"{tput[k][1]:.3g}" for k in keys)))
    cpu_tput = {k: cpu_throughput(runs[k], packs[k]) for k in keys}
    print(fmt_row("sphere-steps per CPU second", *(f"{cpu_tput[k][0]:.3g}" for k in keys)))
    print(fmt_row("block-steps per CPU second", *(f"{cpu_tput[k][1]:.3g}" for k in keys)))
    if "stock" in runs:
        rss0 = max(r.maxrss_kb for r in runs["stock"])
        print(fmt_row("peak RSS / stock", *(f"{max(r.maxrss_kb for r in runs[k]) / rss0:.3f}"
                                            + ("" if k == "stock" else
                                               f" (<= {RSS_TARGET:g}: "
                                               f"{'MET' if max(r.maxrss_kb for r in runs[k]) <= RSS_TARGET * rss0 else 'NOT MET'})")
                                            for k in keys)))
    print()
    if len({runs[k][0].timing.steps for k in keys}) > 1:
        print("note: the models ran different numbers of steps; every ratio below is per step")
    if len({packs[k].get("nblocks") for k in keys}) > 1:
        print("WARNING: the packings hold a different number of blocks")
    ratios: dict[str, dict[str, float]] = {}
    pairs = [(a, b) for a, b in (("ours", "stock"), ("planar", "stock"), ("planar", "ours"), ("rs", "stock"),
                                 ("rs", "ours"), ("ratedep", "stock"), ("rsplanar", "stock"),
                                 ("ratedep", "planar"), ("rsplanar", "planar")) if a in runs and b in runs]
    for a, b in pairs:
        ra, rb = runs[a], runs[b]
        rl = per_step_ratio(loopsteps(ra), loopsteps(rb))
        rw = per_step_ratio([(r.wall_s, r.timing.steps) for r in ra], [(r.wall_s, r.timing.steps) for r in rb])
        rc = per_step_ratio([(r.cpu_s, r.timing.steps) for r in ra], [(r.cpu_s, r.timing.steps) for r in rb])
        # repeat-to-repeat scatter of the ratio (interleaved pairs a_i / b_i)
        per = per_repeat_ratios(loopsteps(ra), loopsteps(rb))
        ratios[f"{a}/{b}"] = {"loop": rl, "wall": rw, "cpu": rc, "per_repeat_loop": per}
        tgt = args.target if (a, b) == ("ours", "stock") else TARGETS.get(f"{a}/{b}")
        print(f"ratio {a}/{b} per step, loop time    : {rl:.3f}  (per repeat {', '.join(f'{x:.3f}' for x in per)})"
              + (f"  (target <= {tgt:g}: {'MET' if rl <= tgt else 'NOT MET'})" if tgt is not None else ""))
        print(f"ratio {a}/{b} per step, process wall : {rw:.3f}")
        print(f"ratio {a}/{b} per step, process CPU  : {rc:.3f}")
    ratio_loop = ratios.get("ours/stock", {}).get("loop", float("nan"))
    ratio_wall = ratios.get("ours/stock", {}).get("wall", float("nan"))
    ok = ratio_loop <= args.target
    out = args.workdir / "bench_results.json"
    out.write_text(json.dumps({
        "settings": {"size": args.size, "L": args.L, "H": args.H, "seed": args.seed, "mu": args.mu,
                     "d_shear": args.d_shear, "repeats": args.repeats, "engine": str(args.engine)},
        "load_avg_before_after": load,
        "runs": [{"model": r.model, "rep": r.rep, "steps": r.timing.steps, "loop_s": r.timing.loop_s,
                  "breakdown_s": r.timing.breakdown_s, "wall_s": r.wall_s, "cpu_s": r.cpu_s,
                  "maxrss_kb": r.maxrss_kb,
                  "log": str(r.log)} for k in keys for r in runs[k]],
        "ratio_loop": ratio_loop, "ratio_wall": ratio_wall, "target": args.target, "met": ok,
        "ratios": ratios,
    }, indent=1))
    print(f"(results: {out})")
    if PAIRS.key in runs:
        report_pairs(runs)
    return ratio_loop


COLLECTED_RE = re.compile(r"Collected : (\d+)")


def callgrind_instructions(args: argparse.Namespace, model: Model, pack_dir: Path, nsteps: int,
                           extra: list[tuple[str, str]]) -> int:
    """Instructions (callgrind `Collected`) of one shear run of `nsteps` steps (recon 0, t_vramp 0)."""
    valgrind = shutil.which("valgrind")
    if not valgrind:
        raise BenchError("--callgrind needs valgrind (apt-get install valgrind)")
    rdir = args.workdir / "callgrind" / "runs" / f"{model.key}_{nsteps}"
    if rdir.exists():
        shutil.rmtree(rdir)
    rdir.mkdir(parents=True)
    log, screen = rdir / "log.shear", rdir / "screen.shear"
    d_shear = nsteps * DT * V_SHEAR
    svars = ([("root", str(REPO))] + geometry_vars(args) + model.shear_vars()
             + [("energy", str(model.energy)), ("mu", model.mu or args.mu), ("d_shear", repr(d_shear)), ("recon", "0"),
                ("t_vramp", "0"), ("pack_dir", str(pack_dir)), ("run_dir", str(rdir))] + extra)
    cmd = (["env", f"GLIBC_TUNABLES={GLIBC_NO_REP_STRING}",   # rep stosb would count one instruction per byte
            valgrind, "--tool=callgrind", f"--callgrind-out-file={rdir / 'callgrind.out'}", str(args.engine),
            "-in", str(SHEAR_DECK), "-log", str(log)] + var_args(svars))
    res = run_engine(cmd, screen, REPO)
    m = COLLECTED_RE.findall(screen.read_text(errors="replace"))
    if res.returncode != 0 or not m:
        raise fail(f"callgrind shear ({model.key}, {nsteps} steps)", cmd, res, log, screen,
                   "engine error" if res.returncode else "no 'Collected :' line from callgrind")
    return int(m[-1])


def valgrind_pack_copy(args: argparse.Namespace, pack_dir: Path) -> Path:
    """A copy of a packing for runs under valgrind. shear.in checks that the packing was made by the
    running engine (inputs/lib/checks.sh reads the build key next to /proc/<pid>/exe); under valgrind
    that is valgrind's tool binary, which has no key ("none:<path>"), so the copy's record names it."""
    import glob

    tools = sorted(glob.glob("/usr/lib*/valgrind/callgrind-*-linux"))
    if not tools:
        raise BenchError("valgrind's callgrind tool binary not found under /usr/lib*/valgrind/")
    dst = args.workdir / "callgrind" / ("pack_" + pack_dir.name)
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(pack_dir, dst)
    rec = dst / "pack_vars.in"
    lines = [f"variable pack_engine_key string none:{tools[0]}" if ln.startswith("variable pack_engine_key ")
             else ln for ln in rec.read_text().splitlines()]
    rec.write_text("\n".join(lines) + "\n")
    return dst


def run_callgrind(args: argparse.Namespace, models: list[Model], pack_dirs: dict[str, Path],
                  extra: list[tuple[str, str]]) -> dict[str, float]:
    n1, n2 = args.callgrind
    per_step: dict[str, float] = {}
    copies = {d: valgrind_pack_copy(args, d) for d in set(pack_dirs.values())}
    pack_dirs = {k: copies[d] for k, d in pack_dirs.items()}
    for m in models:
        i1 = callgrind_instructions(args, m, pack_dirs[m.key], n1, extra)
        i2 = callgrind_instructions(args, m, pack_dirs[m.key], n2, extra)
        per_step[m.key] = (i2 - i1) / (n2 - n1)
        print(f"[callgrind] {m.key:6s} {n1} steps: {i1:.4e}, {n2} steps: {i2:.4e} instructions -> "
              f"{per_step[m.key]:.4e} per step", flush=True)
    print()
    print(f"instructions per shear step (callgrind, difference of {n1}- and {n2}-step runs):")
    for k, v in per_step.items():
        print(f"  {k:8s} {v:.4e}" + (f"   {k}/stock {v / per_step['stock']:.3f}"
                                     if "stock" in per_step and k != "stock" else ""))
    for a, b in (("planar", "ours"),):
        if a in per_step and b in per_step:
            print(f"  {a}/{b} {per_step[a] / per_step[b]:.3f}")
    (args.workdir / "callgrind_results.json").write_text(json.dumps(
        {"n1": n1, "n2": n2, "per_step": per_step}, indent=1))
    return per_step


# ----------------------------------------------------------------------------------------------
# --profile: per-function shares of a shear step (perf where the hardware counts instructions,
# callgrind otherwise)
# ----------------------------------------------------------------------------------------------
# glibc's memset/memcpy use `rep stosb`/`rep movsb` above a threshold; callgrind counts every byte of
# those as one instruction (~30x what they cost), so under callgrind they take the vector loops instead
GLIBC_NO_REP_STRING = "glibc.cpu.x86_rep_stosb_threshold=0x7fffffff:glibc.cpu.x86_rep_movsb_threshold=0x7fffffff"
# what the step is spent on: the first pattern a function name matches (self counts, so the groups
# partition the step)
PROFILE_GROUPS: list[tuple[str, str]] = [
    ("rigid bodies: fix multisphere(/planar)", r"FixMultisphere|Multisphere::|PlanarPair|MathExtra::(q_to_exyz|"
                                               r"richardson|angmom_to_omega|mq_to_omega|quat_to_mat)"),
    ("mesh walls: contact history", r"FixContactHistoryMesh"),
    ("mesh walls: contacts and stress", r"FixWallGran|Walls::Granular|FixMeshSurface|MeshModule|FixNeighlistMesh|"
                                        r"TriMesh|MultiNodeMesh|FixMoveMesh|FixMesh|MeshMover"),
    ("energy books: tally, flush, histograms", r"ContactTally|FixContactEnergy|tally_and_apply"),
    ("pair loop: contact models", r"PairStyles::Granular|PairGran|ContactModels::|Iceshear::"),
    ("neighbour lists", r"Neighbor::|NPair|NBin|NStencil|half_bin|granular_bin"),
    ("gravity, addforce, reduce, output", r"FixGravity|FixAddForce|ComputeReduce|FixAveTime|FixPrint|Variable::|"
                                          r"Thermo::|Output::|Dump|Compute"),
    ("memset/memcpy", r"mem(set|cpy|move)"),
]
CG_LINE_RE = re.compile(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(\S.*)$")


def callgrind_symbol(field: str) -> str:
    """'file:function [object]' of callgrind_annotate -> the function. Pure."""
    field = re.sub(r"\s+\[[^\]]*\]\s*$", "", field.strip())
    m = re.match(r"^(\?\?\?|[^\s:()]+\.[A-Za-z]+):(.*)$", field)
    return m.group(2) if m else field


def parse_callgrind_annotate(text: str) -> tuple[int, dict[str, int]]:
    """(program total, {function: count}) of `callgrind_annotate` output (self or --inclusive=yes). Pure."""
    total, counts = 0, {}
    for line in text.splitlines():
        m = CG_LINE_RE.match(line)
        if not m:
            continue
        n = int(m.group(1).replace(",", ""))
        if "PROGRAM TOTALS" in m.group(2):
            total = n
            continue
        name = callgrind_symbol(m.group(2))
        counts[name] = counts.get(name, 0) + n
    return total, counts


def short_name(name: str, width: int = 96) -> str:
    """A C++ signature without its argument list (templates kept), cut to width. Pure."""
    depth, out = 0, []
    for i, ch in enumerate(name):  # drop the outermost (...) argument list that follows the name
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
        elif ch == "(" and depth == 0 and i > 0 and not name.startswith("operator", max(0, i - 8)):
            out.append("()")
            break
        out.append(ch)
    s = "".join(out)
    return s if len(s) <= width else s[:width - 3] + "..."


def group_shares(self_counts: dict[str, int], total: int) -> list[tuple[str, float]]:
    """Share of the total per PROFILE_GROUPS group (first match) and 'other'. Pure."""
    acc = {g: 0 for g, _ in PROFILE_GROUPS}
    other = 0
    for name, n in self_counts.items():
        for g, pat in PROFILE_GROUPS:
            if re.search(pat, name):
                acc[g] += n
                break
        else:
            other += n
    out = [(g, acc[g] / total if total else float("nan")) for g, _ in PROFILE_GROUPS]
    out.append(("other", other / total if total else float("nan")))
    return out


def perf_counts_instructions() -> bool:
    """True when `perf stat -e instructions:u` counts (hardware counters reachable), else False."""
    perf = shutil.which("perf")
    if not perf:
        return False
    try:
        p = subprocess.run([perf, "stat", "-x,", "-e", "instructions:u", "true"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return False
    first = p.stderr.decode(errors="replace").strip().splitlines()[:1]
    return p.returncode == 0 and bool(first) and first[0].split(",")[0].strip().isdigit()


# "  31.02%  30.86%  [.] symbol   -  -": Children and Self (--children) or Self alone, optionally
# command and object columns before "[.]", optionally perf's trailing IPC columns
PERF_LINE_RE = re.compile(r"^\s*([\d.]+)%\s+(?:([\d.]+)%\s+)?(?:\S+\s+\S+\s+)?\[[.kHu]\]\s+(.*?)(?:\s+-\s+-)?\s*$")


def parse_perf_report(text: str) -> dict[str, tuple[float, float | None]]:
    """{symbol: (self share, children share or None)} of `perf report --stdio` (with or without
    --children). Pure."""
    out: dict[str, tuple[float, float | None]] = {}
    for line in text.splitlines():
        m = PERF_LINE_RE.match(line)
        if not m:
            continue
        a, b, sym = float(m.group(1)) / 100, m.group(2), m.group(3).strip()
        # with --children the columns are Children, Self
        out[sym] = (float(b) / 100, a) if b is not None else (a, None)
    return out


def run_profile(args: argparse.Namespace, models: list[Model], pack_dirs: dict[str, Path],
                extra: list[tuple[str, str]]) -> int:
    """Per-function shares of `args.profile_steps` shear steps of each model (recon 0, t_vramp 0: the
    benchmark's shear from its packing at constant speed), only the step loop counted."""
    n = args.profile_steps
    tool = args.profile_tool
    if tool == "auto":
        tool = "perf" if perf_counts_instructions() else "callgrind"
    need = {"callgrind": ("valgrind", "callgrind_annotate"), "perf": ("perf",)}[tool]
    for exe in need:
        if not shutil.which(exe):
            raise BenchError(f"--profile with {tool} needs {exe} (apt-get install "
                             f"{'valgrind' if tool == 'callgrind' else 'linux-perf'})")
    if tool == "callgrind":
        copies = {d: valgrind_pack_copy(args, d) for d in set(pack_dirs.values())}
        pack_dirs = {k: copies[d] for k, d in pack_dirs.items()}
    hw = tool == "perf" and perf_counts_instructions()
    print(f"profile: {n} shear steps per model from its packing (recon 0, t_vramp 0), by "
          + ("callgrind instruction counts inside Verlet::run (the step loop; set-up and output between "
             "runs not counted; glibc's rep-string memset/memcpy off, see GLIBC_NO_REP_STRING)"
             if tool == "callgrind" else
             ("perf instructions:u samples" if hw else "perf cpu-clock samples (time: depends on the load)")
             + " of the whole process"), flush=True)
    for m in models:
        rdir = args.workdir / "profile" / f"{m.key}_{n}"
        if rdir.exists():
            shutil.rmtree(rdir)
        rdir.mkdir(parents=True)
        log, screen = rdir / "log.shear", rdir / "screen.shear"
        svars = ([("root", str(REPO))] + geometry_vars(args) + m.shear_vars()
                 + [("energy", str(m.energy)), ("mu", m.mu or args.mu), ("d_shear", repr(n * DT * V_SHEAR)),
                    ("recon", "0"), ("t_vramp", "0"), ("pack_dir", str(pack_dirs[m.key])), ("run_dir", str(rdir))]
                 + extra)
        deck = [str(args.engine), "-in", str(SHEAR_DECK), "-log", str(log)] + var_args(svars)
        if tool == "callgrind":
            out = rdir / "callgrind.out"
            cmd = ["env", f"GLIBC_TUNABLES={GLIBC_NO_REP_STRING}", shutil.which("valgrind"), "--tool=callgrind",
                   "--toggle-collect=LAMMPS_NS::Verlet::run(int)", f"--callgrind-out-file={out}"] + deck
        else:
            out = rdir / "perf.data"
            cmd = ([shutil.which("perf"), "record", "-q", "-o", str(out), "-e",
                    "instructions:u" if hw else "cpu-clock", "-F", "999"] + deck)
        print(f"[profile] {m.key} ...", end=" ", flush=True)
        res = run_engine(cmd, screen, REPO)
        if res.returncode != 0 or not out.exists():
            raise fail(f"profile ({m.key})", cmd, res, log, screen, "engine or profiler error")
        steps = parse_log(log).steps
        print(f"{steps} steps, {res.wall_s:.0f} s", flush=True)
        rows: list[tuple[str, float, float | None]] = []
        if tool == "callgrind":
            ann = shutil.which("callgrind_annotate")
            self_txt = _run_text([ann, "--threshold=100", str(out)]) or ""
            incl_txt = _run_text([ann, "--inclusive=yes", "--threshold=100", str(out)]) or ""
            total, selfc = parse_callgrind_annotate(self_txt)
            _, inclc = parse_callgrind_annotate(incl_txt)
            if not total or not steps:
                raise BenchError(f"profile ({m.key}): no instructions counted ({out})")
            for name, c in selfc.items():
                rows.append((name, c / total, inclc.get(name, 0) / total))
            print(f"\n== {m.key} ({m.label}): {total / steps:.4e} instructions per step "
                  f"({total:,} in {steps} steps of the step loop)")
            groups = group_shares(selfc, total)
        else:
            # self shares only: the engine has no frame pointers, so perf's call chains (children) are not reliable
            rep = _run_text([shutil.which("perf"), "report", "-i", str(out), "--stdio", "--no-children",
                             "--sort", "symbol", "--percent-limit", "0.05"]) or ""
            parsed = parse_perf_report(rep)
            if not parsed:
                raise BenchError(f"profile ({m.key}): perf report gave no samples ({out})")
            rows = [(name, sf, ch) for name, (sf, ch) in parsed.items()]
            print(f"\n== {m.key} ({m.label}): perf {'instructions:u' if hw else 'cpu-clock'} samples of "
                  f"the whole process ({steps} steps of the step loop plus set-up)")
            scale = sum(r[1] for r in rows) or 1.0
            groups = group_shares({r[0]: round(1e6 * r[1] / scale) for r in rows}, 10 ** 6)
        rows.sort(key=lambda r: -r[1])
        print("share of the step by what it is spent on (self counts):")
        for g, sh in groups:
            print(f"  {100 * sh:5.1f} %  {g}")
        print(f"functions, self >= {args.profile_min:g} % (self / inclusive share of the step):")
        for name, sf, inc in rows:
            if 100 * sf < args.profile_min:
                continue
            print(f"  {100 * sf:5.1f} %  {'' if inc is None else f'{100 * inc:5.1f} %'}  {short_name(name)}")
        # the rigid-body fix, inclusive (its functions calling each other: the largest inclusive count)
        fx = [r for r in rows if re.search(r"FixMultisphere", r[0])]
        if fx and fx[0][2] is not None:
            top = [r for r in rows if re.search(r"FixMultisphere\w*::(initial_integrate|final_integrate|pre_force"
                                                r"|pre_final_integrate|pre_neighbor)\(", r[0])]
            tot = sum(r[2] for r in top)
            print(f"rigid bodies, inclusive (initial_integrate + final_integrate + pre_force + "
                  f"pre_final_integrate + pre_neighbor): {100 * tot:.1f} % of the step")
    print()
    return 0


def throughput(rs: list[ShearRun], pack: dict[str, str]) -> tuple[float, float]:
    """(sphere-steps, block-steps) per second of loop time and per core (MPI rank) of a model's runs.
    Spheres counted: all atoms of the packing (blocks' spheres; the lid is not in nspheres)."""
    steps = sum(r.timing.steps for r in rs)
    core_s = sum(r.timing.loop_s * max(1, r.timing.procs) for r in rs)
    ns, nb = float(pack.get("nspheres", "nan")), float(pack.get("nblocks", "nan"))
    return steps * ns / core_s, steps * nb / core_s


def cpu_throughput(rs: list[ShearRun], pack: dict[str, str]) -> tuple[float, float]:
    """As throughput(), per second of process CPU time (start-up and I/O included): on a loaded
    machine the loop's wall time counts the time the engine waited for a core."""
    steps = sum(r.timing.steps for r in rs)
    cpu = sum(r.cpu_s for r in rs)
    ns, nb = float(pack.get("nspheres", "nan")), float(pack.get("nblocks", "nan"))
    return steps * ns / cpu, steps * nb / cpu


def report_pairs(runs: dict[str, list[ShearRun]]) -> None:
    """The pair-histogram variant against `ours` (same packing, same deck otherwise)."""
    a, b = runs[OURS.key], runs[PAIRS.key]
    la, lb = [r.timing.loop_s for r in a], [r.timing.loop_s for r in b]
    per = [y / x for x, y in zip(la, lb)]
    print()
    print("pairs yes (block-pair histogram) against ours (pairs no), same packing:")
    print(fmt_row("loop time per run [s]", ", ".join(f"{x:.3f}" for x in la), ", ".join(f"{x:.3f}" for x in lb)))
    print(fmt_row("loop time mean [s]", f"{statistics.fmean(la):.3f}", f"{statistics.fmean(lb):.3f}"))
    print(fmt_row("Pair share of loop time",
                  *(f"{100 * sum(r.timing.breakdown_s.get('Pair', 0) for r in rs) / sum(r.timing.loop_s for r in rs):.1f} %"
                    for rs in (a, b))))
    print(f"ratio pairs/ours per repeat        : {', '.join(f'{x:.3f}' for x in per)}")
    print(f"ratio pairs/ours, mean loop time    : {statistics.fmean(lb) / statistics.fmean(la):.3f}  "
          f"(target <= 1.10)")
    print(f"ratio pairs/stock, mean loop time   : "
          f"{statistics.fmean(lb) / statistics.fmean(r.timing.loop_s for r in runs[STOCK.key]):.3f}")


# ----------------------------------------------------------------------------------------------
def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--engine", type=Path,
                   default=Path(os.environ.get("ICESHEAR_LIGGGHTS", REPO / "bin" / "liggghts")),
                   help="LIGGGHTS binary with our sub-models (env ICESHEAR_LIGGGHTS)")
    p.add_argument("--size", choices=("small", "large"), default="small", help="block size")
    p.add_argument("--L", type=float, default=0.6, help="box length [m]")
    p.add_argument("--H", type=float, default=0.4, help="nominal specimen height [m]")
    p.add_argument("--seed", type=int, default=1, help="run seed 1..500 (same for both packings)")
    p.add_argument("--d-shear", type=float, default=0.01,
                   help="shear displacement [m] (v_shear 0.02 m/s: 0.01 m = 0.5 s = 100000 steps)")
    p.add_argument("--mu", default="0.4", help="friction case of shear.in (constant: 0.1|0.4|0.7)")
    p.add_argument("--repeats", type=int, default=2, help="shear runs per model, interleaved A B A B")
    p.add_argument("--workdir", type=Path, default=Path("/tmp/iceshear-bench"),
                   help="packings (cached) and shear runs")
    p.add_argument("--repack", action="store_true", help="ignore cached packings")
    p.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                   help="extra -var for both decks and both models (part of the packing cache key)")
    p.add_argument("--target", type=float, default=TARGETS["ours/stock"], help="target ratio ours/stock")
    p.add_argument("--models", default=None,
                   help=f"comma-separated models (default {DEFAULT_MODELS}; planar with --profile), interleaved in this order: stock (hooke/stiffness + history), "
                        "ours (evp + rate_dependent, sphere-contact histogram only), pairs (ours + the block-pair histogram, "
                         "as the campaign runs), rs (evp + rate_state on ours' packing), planar (ours with fix "
                         "multisphere/planar on ours' packing), ratedep (planar with the paper's rate-dependent mu(v)), "
                         "rsplanar (planar with rate_state); stock, ours, pairs and rs use stock fix multisphere")
    p.add_argument("--strict", action="store_true", help="exit status 3 if the target is not met")
    p.add_argument("--callgrind", nargs=2, type=int, metavar=("N1", "N2"), default=None,
                   help="instead of timed runs: instructions per shear step of every model under valgrind "
                        "callgrind, (I(N2) - I(N1)) / (N2 - N1) from two runs of N1 and N2 steps (no "
                        "re-consolidation, no speed ramp), so set-up cancels; load-independent")
    p.add_argument("--profile", action="store_true",
                   help="instead of timed runs: per-function shares of --profile-steps shear steps of each of "
                        "--models (default planar), by perf where it counts instructions, else callgrind "
                        "(`make profile`)")
    p.add_argument("--profile-steps", type=int, default=400, help="shear steps of a --profile run")
    p.add_argument("--profile-tool", choices=("auto", "perf", "callgrind"), default="auto",
                   help="auto: perf if `perf stat -e instructions:u` counts, else callgrind (perf with "
                        "cpu-clock samples where forced without hardware counters)")
    p.add_argument("--profile-min", type=float, default=0.3, help="list functions of at least this self share [%%]")
    p.add_argument("--out", type=Path, default=None,
                   help="also write everything printed to this file, headed by the stamp (commit, engine "
                        "key, machine, load), e.g. docs/measured/bench_contact.txt")
    p.add_argument("--pairs", action="store_true",
                   help="also run ours with `pairs yes` (block-pair histogram) in every repeat")
    args = p.parse_args(argv)
    if args.repeats < 1:
        p.error("--repeats must be >= 1")
    if args.callgrind and not 0 < args.callgrind[0] < args.callgrind[1]:
        p.error(f"--callgrind {args.callgrind[0]} {args.callgrind[1]}: allowed 0 < N1 < N2 (steps)")
    if not 1 <= args.seed <= 500:
        p.error("--seed must be 1..500 (inputs/lib/seeds.in)")
    if args.L <= 0 or args.H <= 0 or args.d_shear <= 0:
        p.error("--L, --H and --d-shear must be > 0")
    if not (REPO / "inputs" / "lib" / f"friction_{args.mu}.in").exists():
        p.error(f"--mu {args.mu}: no inputs/lib/friction_{args.mu}.in")
    if args.mu in ("ratedep", "custom"):
        print("note: --mu ratedep/custom is not constant friction; stock 'history' uses mu_slow only, "
              "so the two runs are not the same physics", file=sys.stderr)
    reserved = {"root", "size", "seed", "L", "H", "normal_model", "tangential_model", "tangential_shear", "energy", "mu",
                "d_shear", "pack_dir", "run_dir", "integrator"}
    bad = [n for n, _ in args.var if n in reserved]
    if bad:
        p.error(f"--var {bad[0]}: set by the benchmark (use its own option)")
    if args.profile and args.callgrind:
        p.error("--profile and --callgrind: choose one")
    if args.profile_steps < 1:
        p.error("--profile-steps must be >= 1")
    if args.profile and args.models is None:
        args.models = "planar"
    if args.models is None:
        args.models = DEFAULT_MODELS
    args.models = [m.strip() for m in args.models.split(",") if m.strip()]
    if not args.models or any(m not in MODELS for m in args.models):
        p.error(f"--models {','.join(args.models)}: allowed {', '.join(MODELS)}")
    args.workdir = args.workdir.resolve()
    return args


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    if args.out is None:
        return bench(args, argv)
    tee = Tee(sys.stdout)
    old, sys.stdout = sys.stdout, tee
    try:
        rc = bench(args, argv)
    finally:
        sys.stdout = old
    stamp = getattr(args, "stamp", None)
    if stamp is not None:
        stamp["load_end"] = read_loadavg()
        head = "\n".join(stamp_lines(stamp)) + "\n"
        # the stamp as printed at the start is replaced by the full one (with the load at the end)
        body = tee.text().split("\n")[args.stamp_printed:]
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(head + f"# exit status: {rc}\n\n" + "\n".join(body))
        print(f"(output with its stamp: {args.out})")
    return rc


def bench(args: argparse.Namespace, argv: list[str]) -> int:
    if not args.engine.exists():
        print(f"error: engine {args.engine} not found (build it: `make engine`, or pass --engine)",
              file=sys.stderr)
        return 2
    if not os.access(args.engine, os.X_OK):
        print(f"error: engine {args.engine} is not executable", file=sys.stderr)
        return 2
    args.engine = args.engine.absolute()
    args.stamp = make_stamp(args.engine, argv)
    args.stamp_printed = len(stamp_lines(args.stamp))
    for line in stamp_lines(args.stamp):
        print(line)
    extra = [(n, v) for n, v in args.var]
    args.workdir.mkdir(parents=True, exist_ok=True)
    models = [MODELS[k] for k in args.models] + ([PAIRS] if args.pairs and "pairs" not in args.models else [])
    nsteps = round(args.d_shear / V_SHEAR / DT) if not any(n in ("v_shear", "dt") for n, _ in extra) else None
    print(f"engine {args.engine} -> {args.engine.resolve()}")
    print(f"workdir {args.workdir}; shear d_shear {args.d_shear:g} m"
          + (f" = {nsteps} steps" if nsteps else ""), flush=True)
    try:
        # a model with shear_tangential shears the packing of its tangential model (made once)
        pack_dirs: dict[str, Path] = {}
        made: dict[tuple, Path] = {}
        for m in models:
            k = tuple(m.contact_vars())
            if k not in made:
                made[k] = ensure_pack(args, m, extra)
            pack_dirs[m.key] = made[k]
        packs = {k: read_pack_info(d) for k, d in pack_dirs.items()}
        if args.callgrind:
            run_callgrind(args, models, pack_dirs, extra)
            return 0
        if args.profile:
            return run_profile(args, models, pack_dirs, extra)
        load0 = os.getloadavg()[0]
        runs: dict[str, list[ShearRun]] = {m.key: [] for m in models}
        total = args.repeats * len(models)
        i = 0
        for rep in range(1, args.repeats + 1):
            for m in models:
                i += 1
                print(f"[shear {i}/{total}] {m.key:5s} repeat {rep} ...", end=" ", flush=True)
                r = shear_once(args, m, pack_dirs[m.key], rep, extra)
                runs[m.key].append(r)
                print(f"loop {r.timing.loop_s:.3f} s ({r.timing.steps} steps), wall {r.wall_s:.3f} s, "
                      f"maxrss {r.maxrss_kb / 1024:.1f} MiB", flush=True)
        load1 = os.getloadavg()[0]
    except BenchError as e:
        print(f"\nerror: {e}", file=sys.stderr)
        return 1
    ratio = report(args, runs, packs, (load0, load1))
    return 3 if (args.strict and ratio > args.target) else 0


if __name__ == "__main__":
    sys.exit(main())
