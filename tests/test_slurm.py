"""SLURM tier (``-m slurm``): the CI campaign through a real single-node SLURM cluster.

The module starts the cluster of tools/slurm-local.sh (munged, slurmctld, slurmd from Debian's
packages) and stops it afterwards, pass or fail; a cluster that was already running is used and left
running. Then, each in a copy of the work tree:

* the CI campaign through ``sbatch``: ``snakemake --profile profiles/slurm --profile
  profiles/slurm-local --configfile config/ci.yaml``; every rule (engine included) is a SLURM job,
  seen by a ``squeue`` poller (log: .pytest_cache/d/slurm/squeue.log) and asking SLURM for the
  CPUs, memory and time limit config.yaml's ``resources:`` sets;
* the same config run locally (``--cores 2``): the same files under results/, bitwise equal but for
  the files that carry wall-clock times; runs.csv and findings.json numbers compared;
* a shear job cancelled with ``scancel`` between two checkpoints, the workflow seen to fail, and its
  rerun resuming from the checkpoint (the same checks as the local kill test in test_pipeline.py).

Times and the comparison are printed in the run's "measured" section (tests/conftest.py).
Not root: skipped (it starts daemons). Root without the packages: fails, saying what to install.
"""
import json
import os
import re
import shutil
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import MEASURED
from liggghts_run import check_resumed_shear, checkpoint_step, read_resume_state
from test_pipeline import ROOT, SNAKEMAKE, check_figures, check_report, copy_tree, load_config, resume_setup

pytestmark = pytest.mark.slurm

SLURM_LOCAL = ROOT / "tools" / "slurm-local.sh"
PROFILES = ["--profile", "profiles/slurm", "--profile", "profiles/slurm-local"]
CI = ["--configfile", "config/ci.yaml"]
RULES = {"engine", "templates", "pack", "shear", "run_tables", "aggregate", "figures", "metrics", "report"}
# Files whose content carries wall-clock time: compared without their time fields, or not at all.
TIMED_JSON = {"complete.json": ("finished",), "run_state.json": ("started",)}
TIMED_TEXT = {"log.liggghts", "screen.txt"}      # engine log and console: CPU/wall times, dates
TIMED_REPORT = {"report.md", "report.html"}     # the campaign report: its stamp (the command) and cost (times)


def without_stamp_and_cost(text: str) -> str:
    """A report without its stamp lines and its cost section (the last section)."""
    out = []
    for line in text.splitlines():
        if line.startswith(("## Cost", "<h2>Cost")):
            break
        if re.match(r"(- |<li>)(commit|config hash|command): ", line):
            continue
        out.append(line)
    return "\n".join(out)
# matplotlib stamps PDFs with the time unless SOURCE_DATE_EPOCH is set; both runs set it (and the
# SLURM jobs only see it if sbatch passes the environment on)
ENV = {**os.environ, "SOURCE_DATE_EPOCH": "0"}


def measured(request, line: str) -> None:
    request.config.stash[MEASURED].append(f"slurm: {line}")


def slurm_local(cmd: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SLURM_LOCAL), cmd], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def slurm_cluster(request):
    """The local cluster for this module: started (and timed) here, stopped after the last test."""
    if os.geteuid() != 0:
        pytest.skip("the slurm tier starts munged, slurmctld and slurmd: run it as root (CI does)")
    t_tier = time.monotonic()
    was_up = slurm_local("status").returncode == 0
    t0 = time.monotonic()
    p = slurm_local("start")
    started = time.monotonic() - t0
    if p.returncode != 0:
        pytest.fail(f"tools/slurm-local.sh start failed:\n{p.stdout}{p.stderr}", pytrace=False)
    if was_up:
        measured(request, "cluster was already running: used, not stopped")
    else:
        measured(request, f"cluster start {started:.1f} s ({p.stdout.strip().splitlines()[-1]})")
    logdir = Path(request.config.cache.mkdir("slurm"))
    yield logdir
    if not was_up:
        p = slurm_local("stop")
        st = slurm_local("status")
        assert p.returncode == 0 and st.returncode == 3, f"stop left the cluster running:\n{p.stdout}{p.stderr}{st.stdout}"
        left = [c for c in Path("/proc").glob("[0-9]*/comm") if _comm(c) in ("slurmctld", "slurmd", "slurmstepd")]
        assert not left, f"slurm processes still running after stop: {left}"
    measured(request, f"tier wall time {time.monotonic() - t_tier:.0f} s (cluster start to stop)")


def _comm(p: Path) -> str:
    try:
        return p.read_text().strip()
    except OSError:
        return ""


class SqueuePoller(threading.Thread):
    """`squeue` every half second while a campaign runs, into a log file (and kept as rows)."""

    FMT = "%i|%T|%k|%C|%m|%l|%M|%R"      # job id, state, comment (rule + wildcards), CPUs, memory, limit, used, node/reason

    def __init__(self, log: Path, every: float = 0.5):
        super().__init__(daemon=True)
        self.log, self.every, self.rows = log, every, []
        self._halt = threading.Event()

    def run(self):
        with open(self.log, "w") as f:
            f.write("# time|" + self.FMT.replace("%", "") + "   (squeue -o, every %.1f s)\n" % self.every)
            while not self._halt.is_set():
                p = subprocess.run(["squeue", "-h", "-o", self.FMT], capture_output=True, text=True)
                stamp = time.strftime("%H:%M:%S")
                for ln in p.stdout.splitlines():
                    f.write(f"{stamp}|{ln}\n")
                    self.rows.append(ln.split("|"))
                f.flush()
                self._halt.wait(self.every)

    def stop(self):
        self._halt.set()
        self.join()


SUBMITTED = re.compile(r"Job \d+ has been submitted with SLURM jobid (\d+) \(log: (\S+)\)")


def submitted_jobs(snakemake_output: str) -> dict[str, str]:
    """SLURM job id -> rule, from the executor's "submitted with SLURM jobid" lines."""
    return {jid: re.search(r"/rule_([^/]+)/", log).group(1) for jid, log in SUBMITTED.findall(snakemake_output)}


@dataclass
class Run:
    work: Path
    wall: float
    out: str = ""
    jobs: dict = field(default_factory=dict)       # SLURM job id -> rule
    seen: list = field(default_factory=list)       # squeue rows


@pytest.fixture(scope="module")
def local_run(request, tmp_path_factory):
    work = copy_tree(tmp_path_factory.mktemp("local") / "repo")
    t0 = time.monotonic()
    p = subprocess.run([str(SNAKEMAKE), "--cores", "2", *CI], cwd=work, env=ENV, capture_output=True, text=True,
                       timeout=1800)
    wall = time.monotonic() - t0
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    measured(request, f"CI campaign, local --cores 2: {wall:.0f} s (engine rule not run: the link is up to date)")
    return Run(work, wall)


@pytest.fixture(scope="module")
def slurm_run(request, slurm_cluster, tmp_path_factory):
    work = copy_tree(tmp_path_factory.mktemp("slurm") / "repo")
    # without the link the engine rule runs too, as a SLURM job: engine/build.sh finds the cached
    # build (made by the test command before the tests) and re-links bin/liggghts and lib/
    (work / "bin" / "liggghts").unlink()
    poller = SqueuePoller(slurm_cluster / "squeue.log")
    poller.start()
    t0 = time.monotonic()
    try:
        p = subprocess.run([str(SNAKEMAKE), *PROFILES, *CI], cwd=work, env=ENV, capture_output=True, text=True,
                           timeout=1800)
    finally:
        poller.stop()
    wall = time.monotonic() - t0
    out = p.stdout + p.stderr
    (slurm_cluster / "snakemake.log").write_text(out)
    assert p.returncode == 0, out[-5000:]
    jobs = submitted_jobs(out)
    measured(request, f"CI campaign through SLURM: {wall:.0f} s, {len(jobs)} SLURM jobs "
                      f"(squeue log: {slurm_cluster / 'squeue.log'})")
    return Run(work, wall, out, jobs, poller.rows)


def test_every_rule_is_a_slurm_job_with_its_resources(slurm_run):
    """Every job of the CI DAG went through sbatch, was seen running in squeue on the node, ended
    COMPLETED, and asked SLURM for its rule's CPUs, memory and time limit (config.yaml `resources:`)."""
    cfg = load_config(ci=True)
    jobs = slurm_run.jobs
    rules = sorted(jobs.values())
    assert set(rules) == RULES, rules
    assert rules.count("shear") == len(cfg["cases"]) and rules.count("run_tables") == len(cfg["cases"])
    seen: dict[str, list] = {}
    for row in slurm_run.seen:
        seen.setdefault(row[0], []).append(row)
    states = {jid: {r[1] for r in seen.get(jid, [])} for jid in jobs}
    assert all("RUNNING" in s for s in states.values()), {j: s for j, s in states.items() if "RUNNING" not in s}
    assert any("PENDING" in s for s in states.values()), "no job was ever seen waiting (4 shear jobs on 2 CPUs)"
    node = subprocess.run(["hostname", "-s"], capture_output=True, text=True).stdout.strip()
    r = cfg["resources"]
    for jid, rule in jobs.items():
        row = seen[jid][-1]
        want = {**r["default"], **r.get(rule, {})}
        cpus = 2 if rule == "engine" else 1       # profiles/slurm-local: the engine job gets the node's 2 CPUs
        assert int(row[3]) == cpus, (rule, row)
        assert _mb(row[4]) == want["mem_mb"], (rule, row)
        assert _minutes(row[5]) == want["runtime"], (rule, row)
        assert any(x[1] == "RUNNING" and x[7] == node for x in seen[jid]), (rule, seen[jid])
        assert row[2].startswith(f"rule_{rule}"), row
    final = subprocess.run(["squeue", "-h", "-t", "all", "-j", ",".join(jobs), "-o", "%i|%T"],
                           capture_output=True, text=True).stdout.split()
    assert {ln.split("|")[1] for ln in final} == {"COMPLETED"}, final
    # each job's SLURM log (kept by profiles/slurm-local) and the workflow's outputs
    logs = list((slurm_run.work / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert {p.stem for p in logs} >= set(jobs), sorted(p.name for p in logs)
    res = slurm_run.work / "results"
    present = [(s, k) for s in cfg["sizes"] for k in cfg["seeds"]]
    check_figures(res / "figures", present=present, fig5=(cfg["analysis"]["fig5_size"], cfg["analysis"]["fig5_seed"]),
                  cases=cfg["cases"])
    check_report(res / "report", n_runs=len(present) * len(cfg["cases"]))
    assert (slurm_run.work / "bin" / "liggghts").resolve().is_file(), "the engine job did not link bin/liggghts"


def _mb(s: str) -> int:
    units = {"K": 1 / 1024, "M": 1, "G": 1024, "T": 1024 * 1024}
    return int(round(float(s[:-1]) * units[s[-1]])) if s[-1] in units else int(s)


def _minutes(s: str) -> int:
    days, _, hms = s.rpartition("-")
    parts = [int(x) for x in hms.split(":")]
    while len(parts) < 3:
        parts.insert(0, 0)
    h, m, sec = parts
    return int(days or 0) * 1440 + h * 60 + m + (sec > 0)


def result_files(res: Path) -> set[str]:
    """Files under results/ but the per-job logs and benchmarks (times of this machine's run)."""
    return {p.relative_to(res).as_posix() for p in res.rglob("*")
            if p.is_file() and p.relative_to(res).parts[0] not in ("logs", "benchmarks")}


def _numbers(x, path=""):
    """Every number in a JSON value, by its path."""
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, f"{path}/{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _numbers(v, f"{path}/{i}")
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield path, float(x)


def test_slurm_results_equal_the_local_run(request, slurm_run, local_run):
    """The same files; metrics and energy closures equal (rtol 1e-12: float noise only; they turn out
    bitwise equal); every other file bitwise equal (up to the absolute path of the work tree, which
    the two copies do not share), but the engine log and console (times) and the time stamps in
    complete.json / run_state.json."""
    a, b = local_run.work / "results", slurm_run.work / "results"
    fa, fb = result_files(a), result_files(b)
    assert fa == fb, {"only local": sorted(fa - fb)[:20], "only slurm": sorted(fb - fa)[:20]}
    # the numbers first: a mismatch here says which metric differs and by how much
    ra, rb = pd.read_csv(a / "tables" / "runs.csv"), pd.read_csv(b / "tables" / "runs.csv")
    assert list(ra.columns) == list(rb.columns) and len(ra) == len(rb)
    num = [c for c in ra.columns if pd.api.types.is_numeric_dtype(ra[c])]
    assert "budget_closure_fraction" in num and "mean_shear_force" in num
    worst = 0.0
    for c in num:
        x, y = ra[c].to_numpy(float), rb[c].to_numpy(float)
        np.testing.assert_allclose(y, x, rtol=1e-12, atol=0, equal_nan=True, err_msg=c)
        d = np.abs(y - x)[np.isfinite(x) & (x != 0)] / np.abs(x[np.isfinite(x) & (x != 0)])
        worst = max(worst, float(d.max()) if d.size else 0.0)
    for c in ra.columns.difference(num):
        assert ra[c].astype(str).tolist() == rb[c].astype(str).tolist(), c
    ja = dict(_numbers(json.loads((a / "metrics" / "findings.json").read_text())))
    jb = dict(_numbers(json.loads((b / "metrics" / "findings.json").read_text())))
    assert ja.keys() == jb.keys()
    for k in ja:
        assert jb[k] == pytest.approx(ja[k], rel=1e-12, abs=0, nan_ok=True), k
    # then every file
    same, located, timed, differ = 0, 0, 0, []
    for rel in sorted(fa):
        name = Path(rel).name
        if name in TIMED_TEXT or re.fullmatch(r"log\.liggghts\.\d+", name):
            timed += 1
            continue
        if name in TIMED_REPORT:
            timed += 1
            if without_stamp_and_cost((a / rel).read_text()) != without_stamp_and_cost((b / rel).read_text()):
                differ.append(rel)
            continue
        if name in TIMED_JSON:
            xa, xb = json.loads((a / rel).read_text()), json.loads((b / rel).read_text())
            for k in TIMED_JSON[name]:
                xa.pop(k, None), xb.pop(k, None)
            timed += 1
            if xa != xb:
                differ.append(rel)
            continue
        xa, xb = (a / rel).read_bytes(), (b / rel).read_bytes()
        if xa == xb:
            same += 1
        elif xa.replace(bytes(local_run.work), bytes(slurm_run.work)) == xb:
            located += 1                        # holds the work tree's absolute path (restart/run_vars.in)
        else:
            differ.append(rel)
    measured(request, f"results vs local: {len(fa)} files, {same} bitwise equal, {located} equal but for "
                      f"the work tree's path, {timed} carry times "
                      f"(json compared without them: {len(TIMED_JSON)} kinds, reports without stamp and cost; engine logs not compared); "
                      f"runs.csv {len(num)} numeric columns x {len(ra)} runs, max rel. diff {worst:.1e}; "
                      f"findings.json {len(ja)} numbers equal; differing: {differ or 'none'}")
    assert not differ, differ


def test_scancel_mid_shear_then_rerun_resumes_from_checkpoint(request, slurm_run, tmp_path):
    """`scancel` of a running shear job between two checkpoints: the workflow reports the job failed
    (CANCELLED) and leaves no marker; its rerun resumes the deck from the checkpoint, runs only the
    remaining steps and gives every time-series row once (as the local kill test)."""
    # a copy of the finished SLURM tree: templates and packing are done, only the shear runs
    work = tmp_path / "repo"
    shutil.copytree(slurm_run.work, work, symlinks=True)
    r = resume_setup(work)
    rundir, dt = r["rundir"], r["dt"]
    shutil.rmtree(rundir)                       # no checkpoint of the campaign's own (shorter) run
    cmd = [str(SNAKEMAKE), r["target"], *PROFILES, "--configfile", "config/ci.yaml", str(r["override"])]
    first_log = tmp_path / "first.log"
    t0 = time.monotonic()
    with open(first_log, "w") as out:
        proc = subprocess.Popen(cmd + ["--retries", "0"], cwd=work, env=ENV, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    jid = None
    try:
        deadline = time.monotonic() + 900
        while time.monotonic() < deadline and proc.poll() is None:
            jobs = submitted_jobs(first_log.read_text())
            jid = next((j for j, rule in jobs.items() if rule == "shear"), None)
            st = read_resume_state(rundir)
            ts = rundir / "timeseries.csv"
            if jid and st.get("resume_flag") == 1 and ts.exists():
                rows = ts.read_text().splitlines()[1:-1]            # the last line may be half-written
                past = [r for r in rows if float(r.split(",", 1)[0]) > st["resume_time"] + 1e-12]
                if len(past) >= 5 and read_resume_state(rundir) == st:
                    subprocess.run(["scancel", jid], check=True, timeout=60)
                    t_sim = (float(past[-1].split(",", 1)[0]), st["resume_time"])
                    break
            time.sleep(0.05)
        else:
            pytest.fail("the shear job ended (or timed out) before it could be cancelled between checkpoints:\n"
                        + first_log.read_text()[-3000:])
        t_cancel = time.monotonic()
        rc = proc.wait(timeout=600)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, 9)
            proc.wait()
    t_seen = time.monotonic()
    first = first_log.read_text()
    assert rc != 0, "the workflow must fail when its shear job is cancelled:\n" + first[-3000:]
    assert re.search(rf"SLURM-job '{jid}' failed, SLURM status is: 'CANCELLED'", first), first[-3000:]
    state = subprocess.run(["squeue", "-h", "-t", "all", "-j", jid, "-o", "%T"], capture_output=True, text=True)
    assert state.stdout.strip() == "CANCELLED", state.stdout + state.stderr
    assert not (rundir / "complete.json").exists(), "a cancelled run must not look complete"
    ckpt = checkpoint_step(rundir, dt)
    step0 = int(read_resume_state(rundir)["step0"])
    # the rerun: the profile's command as a user would type it again
    t1 = time.monotonic()
    p = subprocess.run(cmd, cwd=work, env=ENV, capture_output=True, text=True, timeout=1800)
    t_rerun = time.monotonic() - t1
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert set(submitted_jobs(p.stdout + p.stderr).values()) == {"shear"}, "only the cancelled job runs again"
    check_resumed_shear(rundir, ckpt, step0, step0 + r["nsteps"], r["every"], r["displacement"])
    measured(request, f"scancel of shear job {jid} at simulated t = {t_sim[0]:.3f} s (checkpoint at "
                      f"{t_sim[1]:.3f} s, step {ckpt} of {step0 + r['nsteps']}), {t_cancel - t0:.0f} s after the "
                      f"workflow started; it saw CANCELLED "
                      f"and failed {t_seen - t_cancel:.0f} s later; rerun resumed from the checkpoint, "
                      f"{t_rerun:.0f} s")
