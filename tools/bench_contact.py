#!/usr/bin/env python3
"""Benchmark our contact sub-models and rigid-body integrator against stock LIGGGHTS on one packed shear deck.

Default models (interleaved in every repeat): stock (hooke/stiffness + history, stock fix multisphere),
ours (evp + rate_dependent + fix contact/energy, stock fix multisphere), planar (ours with
fix multisphere/planar, on ours' packing). Targets (issue 13): ours/stock <= 1.00, planar/stock <= 0.6
of the mean loop time, peak RSS within 5 % of stock. --callgrind N1 N2: instructions per step instead.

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
breakdown where the log has it. Prints ours/stock of the mean loop time (target <= 1.05) and of the
mean process wall time.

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
# loop-time ratios: issue 13 (ours, planar), issue 23 (ratedep, rsplanar against stock constant mu)
TARGETS = {"ours/stock": 1.00, "planar/stock": 0.75, "ratedep/stock": 0.80, "rsplanar/stock": 0.90}
RSS_TARGET = 1.05                                      # peak RSS within 5 % of stock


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
                  *(f"{1e6 * mean(loops(runs[k])) / runs[k][0].timing.steps:.2f}"
                    for k in keys)))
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
        print("WARNING: the models ran a different number of steps; compare ms per 1000 steps")
    if len({packs[k].get("nblocks") for k in keys}) > 1:
        print("WARNING: the packings hold a different number of blocks")
    ratios: dict[str, dict[str, float]] = {}
    pairs = [(a, b) for a, b in (("ours", "stock"), ("planar", "stock"), ("planar", "ours"), ("rs", "stock"),
                                 ("rs", "ours"), ("ratedep", "stock"), ("rsplanar", "stock"),
                                 ("ratedep", "planar"), ("rsplanar", "planar")) if a in runs and b in runs]
    for a, b in pairs:
        rl = mean(loops(runs[a])) / mean(loops(runs[b]))
        rw = mean(walls(runs[a])) / mean(walls(runs[b]))
        # repeat-to-repeat scatter of the ratio (interleaved pairs a_i / b_i)
        per = [x.timing.loop_s / y.timing.loop_s for x, y in zip(runs[a], runs[b])]
        ratios[f"{a}/{b}"] = {"loop": rl, "wall": rw, "per_repeat_loop": per}
        tgt = args.target if (a, b) == ("ours", "stock") else TARGETS.get(f"{a}/{b}")
        print(f"ratio {a}/{b}, mean loop time    : {rl:.3f}  (per repeat {', '.join(f'{x:.3f}' for x in per)})"
              + (f"  (target <= {tgt:g}: {'MET' if rl <= tgt else 'NOT MET'})" if tgt is not None else ""))
        print(f"ratio {a}/{b}, mean process wall : {rw:.3f}")
        rc = mean([r.cpu_s for r in runs[a]]) / mean([r.cpu_s for r in runs[b]])
        ratios[f"{a}/{b}"]["cpu"] = rc
        print(f"ratio {a}/{b}, mean process CPU  : {rc:.3f}")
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
    cmd = ([valgrind, "--tool=callgrind", f"--callgrind-out-file={rdir / 'callgrind.out'}", str(args.engine),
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
    p.add_argument("--models", default="stock,ours,planar,ratedep,rsplanar",
                   help="comma-separated models, interleaved in this order: stock (hooke/stiffness + history), "
                        "ours (evp + rate_dependent, sphere-contact histogram only), pairs (ours + the block-pair histogram, "
                         "as the campaign runs), rs (evp + rate_state on ours' packing), planar (ours with fix "
                         "multisphere/planar on ours' packing), ratedep (planar with the paper's rate-dependent mu(v)), "
                         "rsplanar (planar with rate_state); stock, ours, pairs and rs use stock fix multisphere")
    p.add_argument("--strict", action="store_true", help="exit status 3 if the target is not met")
    p.add_argument("--callgrind", nargs=2, type=int, metavar=("N1", "N2"), default=None,
                   help="instead of timed runs: instructions per shear step of every model under valgrind "
                        "callgrind, (I(N2) - I(N1)) / (N2 - N1) from two runs of N1 and N2 steps (no "
                        "re-consolidation, no speed ramp), so set-up cancels; load-independent")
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
    args.models = [m.strip() for m in args.models.split(",") if m.strip()]
    if not args.models or any(m not in MODELS for m in args.models):
        p.error(f"--models {','.join(args.models)}: allowed {', '.join(MODELS)}")
    args.workdir = args.workdir.resolve()
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if not args.engine.exists():
        print(f"error: engine {args.engine} not found (build it: `make engine`, or pass --engine)",
              file=sys.stderr)
        return 2
    if not os.access(args.engine, os.X_OK):
        print(f"error: engine {args.engine} is not executable", file=sys.stderr)
        return 2
    args.engine = args.engine.absolute()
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
