"""Pipeline tests.

* fast (seconds): dry runs of the campaign and of the SLURM profile; the analysis chain
  (run tables -> aggregate -> figures -> metrics -> report) on synthetic run folders;
* ``@pytest.mark.campaign``: the whole DAG end to end with config/ci.yaml on the real engine and
  decks, in a copy of the work tree, checking the real outputs; and a workflow killed in the middle
  of a shear that resumes from its checkpoint. Skipped if bin/liggghts is missing.
"""
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent

from analysis import cli
from analysis.setup.config import merge_configs
from analysis.tables.jams import jam_summary
from analysis.measures.metrics import mean_shear_force, median_shear_force
from liggghts_run import check_resumed_shear, kill_between_checkpoints, read_resume_state

SNAKEMAKE = Path(sys.executable).with_name("snakemake")
needs_snakemake = pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
CASES = ["mu0.1", "mu0.4", "mu0.7", "ratedep"]
JAM_PROXY_TOL = 0.1   # [-] |contacts' spring energy / the books' stored energy - 1| at the end of a CI shear: the dumped
#   forces include the dashpots; measured 0.977-1.036 over the five CI cases (seed 1, 2026-12-18), a 3x margin
FINDINGS = ["Finding 1", "Finding 2", "Finding 3"]


def load_config(ci: bool) -> dict:
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    if ci:
        cfg = merge_configs(cfg, yaml.safe_load((ROOT / "config" / "ci.yaml").read_text()))
    return cfg


RESUME_OVERRIDE = {"loading": {"displacement": 0.02}, "numerics": {"checkpoint_interval": 0.1}}


def resume_setup(work: Path) -> dict:
    """The run the kill/scancel resume tests interrupt: the CI config's mu0.4 shear of its first size
    and seed, 0.02 m long with a checkpoint every 0.1 s (an override file written into work/config).
    Returns its dt, time-series interval in steps, step count, run folder, target and override file."""
    cfg = merge_configs(load_config(ci=True), RESUME_OVERRIDE)
    size, seed = cfg["sizes"][0], cfg["seeds"][0]
    dt = float(cfg["block_sizes"][size]["dt"])
    over = work / "config" / "resume.yaml"
    over.write_text(yaml.safe_dump(RESUME_OVERRIDE))
    return {
        "dt": dt,
        "every": int(round(cfg["numerics"]["timeseries_interval"] / dt)),
        "nsteps": int(round((cfg["loading"]["displacement"] / cfg["loading"]["shear_velocity"]
                             + cfg["loading"]["ramp_time"] / 2) / dt)),
        "displacement": cfg["loading"]["displacement"],
        "rundir": work / "results" / "shear" / size / f"seed{seed}" / "mu0.4",
        "target": f"results/shear/{size}/seed{seed}/mu0.4/complete.json",
        "override": over,
    }


# ----------------------------------------------------------------------------- dry runs
def dry_run(*args, cwd=ROOT):
    return subprocess.run([str(SNAKEMAKE), "-n", *args], cwd=cwd, capture_output=True, text=True, timeout=180)


def _decks_present():
    return (ROOT / "inputs" / "pack.in").exists() and (ROOT / "inputs" / "shear.in").exists()


@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_dry_run_full_campaign_has_20_shear_runs():
    # 5 friction cases (the paper's four + ratestate) x 2 sizes x 2 seeds; the packings are shared
    p = dry_run("--cores", "2", "--forceall")
    assert p.returncode == 0, p.stdout + p.stderr
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    assert counts["shear"] == 20 and counts["pack"] == 4 and counts["templates"] == 2
    assert counts["run_tables"] == 20 and counts["report"] == 1


@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_longest_jobs_first():
    """Snakemake's priorities follow the jobs' cost (workflow/rules/common.smk, job_cost): every small-block
    shear (3.2x the sphere-steps of a large one) before every large one, rate_state before the other laws of
    its size, a size's packings before its shears."""
    p = dry_run("--cores", "2", "--forceall")
    assert p.returncode == 0, p.stdout + p.stderr
    prio: dict[tuple, int] = {}
    rule = wc = None
    for ln in p.stdout.splitlines():
        s = ln.strip()
        if s.startswith("rule ") and s.endswith(":"):
            rule, wc = s[5:-1], None
        elif s.startswith("wildcards:"):
            wc = dict(kv.split("=", 1) for kv in s[len("wildcards:"):].strip().split(", "))
        elif s.startswith("priority:") and rule in ("pack", "shear") and wc:
            prio[(rule, wc["size"], wc.get("case"))] = int(s.split(":")[1])
    shear = {k: v for k, v in prio.items() if k[0] == "shear"}
    assert min(v for k, v in shear.items() if k[1] == "small") > max(v for k, v in shear.items() if k[1] == "large")
    for size in ("small", "large"):
        assert shear[("shear", size, "ratestate")] >= shear[("shear", size, "mu0.4")]
        assert prio[("pack", size, None)] > max(v for k, v in shear.items() if k[1] == size)


def job_resources(dry_run_stdout: str) -> dict[str, list[dict[str, str]]]:
    """rule name -> the `resources:` of each of its jobs, as Snakemake's dry run prints them."""
    out: dict[str, list[dict[str, str]]] = {}
    rule = None
    for ln in dry_run_stdout.splitlines():
        s = ln.strip()
        if s.startswith("rule ") and s.endswith(":"):
            rule = s[5:-1]
        elif s.startswith("resources:") and rule:
            kv = dict(item.split("=", 1) for item in s[len("resources:"):].split(", ") if "=" in item)
            out.setdefault(rule, []).append({k.strip(): v.strip() for k, v in kv.items()})
    return out


@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_slurm_profile_jobs_get_resources_from_config(tmp_path):
    """Each job submitted through the SLURM profile asks for the runtime and memory config.yaml's
    `resources:` sets for its rule (the one place), and a --configfile override changes them."""
    pytest.importorskip("snakemake_executor_plugin_slurm")
    cfg = load_config(ci=False)
    p = dry_run("--profile", "profiles/slurm", "--forceall")
    assert p.returncode == 0, p.stdout + p.stderr
    got = job_resources(p.stdout)
    r = cfg["resources"]
    for rule in ("engine", "pack", "shear", "figures", "report"):
        want = {**r["default"], **r.get(rule, {})}
        assert got[rule], rule
        for job in got[rule]:
            assert int(job["runtime"]) == want["runtime"] and int(job["mem_mb"]) == want["mem_mb"], (rule, job)
    assert all(job["cpus_per_task"] == "4" for job in got["engine"])
    assert all(job["cpus_per_task"] == "1" for job in got["shear"])
    over = tmp_path / "res.yaml"
    over.write_text("resources:\n  shear: {runtime: 7, mem_mb: 1234}\n")
    p = dry_run("--profile", "profiles/slurm", "--forceall", "--configfile", str(over))
    assert p.returncode == 0, p.stdout + p.stderr
    assert {(j["runtime"], j["mem_mb"]) for j in job_resources(p.stdout)["shear"]} == {("7", "1234")}


# ----------------------------------------------------------------------------- synthetic chain
def synthetic_run(rundir: Path, case: str, seed: int, rng) -> None:
    """A run folder in the decks' format (docs/interfaces.md) with known properties:
    forces scale with the case's friction, ratedep has a sawtooth, ratedep and mu0.7 have
    two clouds in the steady window; every case has a start-up blob at (log v, log F) = (-0.5, 2.5)
    that only the window snapshot hist/histogram.40000.csv (d = 4 mm) holds; block-pair file = the
    sphere-contact file; stick/slip columns split the paper measure at log v = -3. Its run_state.json
    names a template folder whose info.in holds only the thickness (0.0267 m) and a packing folder
    without pack_info.csv, so the budget has no lid-work and no gravity term."""
    rundir.mkdir(parents=True)
    tdir, pack = rundir.parent / "template", rundir.parent / "pack"
    tdir.mkdir(exist_ok=True)
    pack.mkdir(exist_ok=True)
    (tdir / "info.in").write_text("variable blk_t equal 0.0267     # out-of-plane thickness [m]\n")
    (rundir / "run_state.json").write_text(json.dumps({"deck": "inputs/shear.in", "variables": {
        "dt": "5e-06", "g": "9.81", "tdir": str(tdir), "pack_dir": str(pack)}}))
    n = 3001
    t = np.linspace(0, 3, n)
    d = 0.02 * t
    level = {"mu0.1": 20, "mu0.4": 60, "mu0.7": 90, "ratedep": 22}[case]
    f = level * (1 - np.exp(-d / 0.004)) + rng.normal(0, 0.2, n)
    if case == "ratedep":
        f += 6 * ((d / 0.004) % 1.0)
    wall = np.cumsum(f * 0.02 * (t[1] - t[0]))
    ke = 1e-4 * np.ones(n)
    el = 1e-3 * (1 - np.exp(-t))
    fric = 0.8 * (wall - el + el[0])
    visc = 0.2 * (wall - el + el[0])
    ts = pd.DataFrame({"time": t, "displacement": d, "shear_force": f, "normal_force": 1000.0, "lid_y": 0.42,
                       "lid_angle": 0.0, "ke": ke, "friction": fric, "paper": fric * 1.1, "viscous": visc,
                       "plastic": 0.0, "elastic": el, "wall_work": wall, "step": np.arange(n) * 200})
    ts.to_csv(rundir / "timeseries.csv", index=False)
    rows = []
    ve = np.linspace(-8, 0, 41)
    fe = np.linspace(-3, 3, 31)
    peaks = [(-4, 2)] if case in ("mu0.4",) else [(-1.5, 1)]
    if case in ("ratedep", "mu0.7"):
        peaks = [(-4, 2), (-1.5, 1)]
    for contact in ("pp", "pw"):
        for i in range(40):
            for j in range(30):
                lv, lf = (ve[i] + ve[i + 1]) / 2, (fe[j] + fe[j + 1]) / 2
                e = sum(np.exp(-((lv - pv) ** 2) / 0.3 - ((lf - pf) ** 2) / 0.3) for pv, pf in peaks)
                e = e if e > 1e-6 else 0.0
                rows.append((contact, i, j, ve[i], ve[i + 1], fe[j], fe[j + 1], e, e * 0.9))
    h = pd.DataFrame(rows, columns=["contact", "iv", "if", "logv_lo", "logv_hi", "logf_lo", "logf_hi",
                                    "e_paper", "e_friction"])
    h["e_paper_stick"] = np.where(h["logv_hi"] <= -3, 0.95, 0.05) * h["e_paper"]
    h["e_paper_slip"] = h["e_paper"] - h["e_paper_stick"]
    blob = np.isclose(h["logv_lo"], -0.6) & np.isclose(h["logf_lo"], 2.4) & (h["contact"] == "pp")
    snap = h.copy()
    snap[["e_paper", "e_friction", "e_paper_stick", "e_paper_slip"]] = 0.0
    snap.loc[blob, ["e_paper", "e_paper_slip", "e_friction"]] = 50.0     # start-up: fast, high force
    h.loc[blob, ["e_paper", "e_paper_slip", "e_friction"]] += 50.0
    scale = fric[-1] / h["e_friction"].sum()          # the engine's files are in J of the model (no thickness keyword)
    h["e_friction"] *= scale
    snap["e_friction"] *= scale
    h.to_csv(rundir / "histogram.csv", index=False)
    h.to_csv(rundir / "histogram_pairs.csv", index=False)
    (rundir / "hist").mkdir()
    for stem in ("histogram", "histogram_pairs"):
        snap.to_csv(rundir / "hist" / f"{stem}.40000.csv", index=False)
    (rundir / "dump").mkdir()
    for step in (0, 15000):
        xs = rng.uniform(0.01, 0.59, 20)
        ys = rng.uniform(0.01, 0.39, 20)
        lines = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", "20", "ITEM: BOX BOUNDS ff ff ff",
                 "-0.1 0.8", "-0.05 1.3", "-0.05 0.05", "ITEM: ATOMS id mol type x y z radius vx vy vz"]
        lines += [f"{k + 1} {k // 4 + 1} 1 {x} {y} 0 0.01 0 0 0" for k, (x, y) in enumerate(zip(xs, ys))]
        (rundir / "dump" / f"shear.{step}.dump").write_text("\n".join(lines) + "\n")


def test_analysis_chain_on_synthetic_runs(tmp_path):
    cfg = load_config(ci=False)
    cfg["sizes"] = ["large"]
    cfg["seeds"] = [1]
    cfg["cases"] = CASES          # the synthetic runs are the paper's four cases
    rng = np.random.default_rng(1)
    cfgjson = json.dumps(cfg)
    dirs = []
    for case in CASES:
        rd = tmp_path / "shear" / "large" / "seed1" / case
        synthetic_run(rd, case, 1, rng)
        out = tmp_path / "tables" / "runs" / "large" / "seed1" / case
        assert cli.main(["run-tables", "--rundir", str(rd), "--case", case, "--size", "large", "--seed", "1",
                         "--config", json.dumps({"analysis": cfg["analysis"], "block": cfg["block_sizes"]["large"]}),
                         "--outdir", str(out)]) == 0
        dirs.append(str(out))
    assert cli.main(["aggregate", "--outdir", str(tmp_path / "tables"), *dirs]) == 0
    assert cli.main(["figures", "--config", cfgjson, "--tables", str(tmp_path / "tables"),
                     "--shear-root", str(tmp_path / "shear"), "--outdir", str(tmp_path / "figures")]) == 0
    assert cli.main(["metrics", "--config", cfgjson, "--runs", str(tmp_path / "tables" / "runs.csv"),
                     "--out", str(tmp_path / "metrics" / "findings.json")]) == 0
    assert cli.main(["report", "--config", cfgjson, "--metrics", str(tmp_path / "metrics" / "findings.json"),
                     "--runs", str(tmp_path / "tables" / "runs.csv"), "--figdir", str(tmp_path / "figures"),
                     "--md", str(tmp_path / "report" / "report.md"),
                     "--html", str(tmp_path / "report" / "report.html")]) == 0
    m = json.loads((tmp_path / "metrics" / "findings.json").read_text())
    g = m["groups"][0]
    assert g["finding1"] is True, g["ratios"]
    assert g["finding2"] is True and g["finding2_clearest"] is True
    assert g["finding3"] is True and g["two_clouds"]["mu0.7"] == "holds" and g["two_clouds"]["mu0.1"] == "absent"
    runs = pd.read_csv(tmp_path / "tables" / "runs.csv")
    assert np.allclose(runs["budget_closure_fraction"], 0.0, atol=1e-9)
    assert np.allclose(runs["hist_vs_totals_rel_diff"], 0.0, atol=1e-9)      # J/m back to J of the model
    assert set(runs["f3_source"]) == {"pairs"} and set(runs["f3_window"]) == {"steady"}
    assert np.allclose(runs["f3_window_start"], 0.004)
    assert (runs["f3_whole_share_fast"] > runs["f3_share_fast"] + 0.1).all()  # the start-up blob is left out
    assert np.allclose(runs["mean_shear_force_per_m"], runs["mean_shear_force"] / 0.0267)
    assert np.allclose(runs["diag_bump_spacing"], 0.0111111, rtol=1e-4)
    # no contacts at the end in these synthetic runs: no jam verdict, said why; the median force is there
    assert runs["jam_jammed"].isna().all() and runs["jam_reason"].str.contains("no contacts at the end").all()
    assert np.isfinite(runs["median_shear_force_per_m"]).all()
    fc = pd.read_csv(tmp_path / "metrics" / "findings.csv")       # the three ways side by side (issue 29, 4)
    assert {"finding1_without_jams", "finding1_median_force", "finding1_confidence_median_force",
            "rests_on_jams"} <= set(fc.columns)
    assert m["jams"]["unknown_runs"] and m["jams"]["variants"]["without_jams"] == m["jams"]["variants"]["all"]
    f3 = json.loads((tmp_path / "figures" / "fig5_energy_paper.json").read_text())
    judged = {p["case"]: p["judged"]["verdict"] for p in f3["panels"]}
    assert judged == {c: g["two_clouds"][c] for c in CASES}          # the figure shows what was judged
    check_figures(tmp_path / "figures", present=[("large", 1)], fig5=("large", 1), cases=CASES)
    check_report(tmp_path / "report", n_runs=4)


# ----------------------------------------------------------------------------- output checks
ENCODING = {"mu0.1": ("μ = 0.1", "#ff0000", "o"), "mu0.4": ("μ = 0.4", "#008000", "s"),
            "mu0.7": ("μ = 0.7", "#0000ff", "D"), "ratedep": ("rate-dependent", "#000000", "^"),
            "ratestate": ("rate-and-state", "#ff8c00", "v")}


def check_figures(figdir: Path, present: list[tuple[str, int]], fig5: tuple[str, int], cases: list[str]) -> None:
    for name in ("fig1_friction_law", "fig2_specimens", "fig4_force_displacement", "fig5_energy_paper",
                 "fig5_energy_paper_whole", "fig5_energy_friction", "fig5_stick_slip"):
        for ext in ("png", "pdf", "json"):
            p = figdir / f"{name}.{ext}"
            assert p.exists() and p.stat().st_size > 0, p
    f1 = json.loads((figdir / "fig1_friction_law.json").read_text())
    labels = [ln["label"] for ln in f1["panels"][0]["lines"]]
    assert len(labels) == len(cases) and "rate-dependent" in labels

    f4 = json.loads((figdir / "fig4_force_displacement.json").read_text())
    assert len(f4["panels"]) == 4
    assert [(p["size"], p["seed"]) for p in f4["panels"]] == [("large", 1), ("large", 2), ("small", 1), ("small", 2)]
    enc = {ENCODING[c][0]: ENCODING[c][1:] for c in cases}
    for p in f4["panels"]:
        if (p["size"], p["seed"]) in present:
            assert p["status"] == "ok"
            got = {ln["label"]: (ln["color"], ln["marker"]) for ln in p["lines"]}
            assert got == enc, got
            assert all(ln["n_points"] > 10 for ln in p["lines"])
        else:
            assert p["status"] == "not run"

    assert f4["force_unit"] == "N/m" and all(p["ylabel"] == "shear force [N/m]" for p in f4["panels"] if p["status"] == "ok")
    for measure in ("paper", "paper_whole", "friction"):
        f5 = json.loads((figdir / f"fig5_energy_{measure}.json").read_text())
        assert f5["force_unit"] == "N/m"
        assert (f5["size"], f5["seed"]) == fig5 and f5["contact"] == "pp"
        assert len(f5["panels"]) == len(cases)
        for p in f5["panels"]:
            assert p["status"] == "ok" and p["total_energy"] > 0 and p["nonempty_bins"] > 0, p

    f2 = json.loads((figdir / "fig2_specimens.json").read_text())
    assert {p["state"] for p in f2["panels"]} == {"initial", "final"}
    sizes_ok = {p["size"] for p in f2["panels"] if p["status"] == "ok"}
    assert sizes_ok, f2


def check_report(repdir: Path, n_runs: int) -> None:
    md = (repdir / "report.md").read_text()
    html = (repdir / "report.html").read_text()
    for f in FINDINGS:
        assert f in md and f in html
    assert md.count("holds**") + md.count("does not hold**") >= 3
    assert "Energy budget per run" in md
    assert len([ln for ln in md.splitlines() if ln.startswith("- ") and "closure" in ln]) == n_runs
    assert "differ from the paper" in md
    jams = md[md.index("## Jams: runs that end locked"):md.index("## Energy budget per run")]      # issue 29, 4
    assert "JAM_SHARE" in jams and "The findings three ways" in jams and "Jams" in html
    assert len([ln for ln in jams.splitlines() if ln.startswith("| ") and " seeds" in ln]) >= 1   # k of n seeds


# ----------------------------------------------------------------------------- real engine
ENGINE = ROOT / "bin" / "liggghts"
campaign = pytest.mark.campaign
needs_engine = pytest.mark.skipif(not (ENGINE.exists() and os.access(ENGINE, os.X_OK)),
                                  reason="bin/liggghts missing: build it with `bash engine/build.sh`")


def copy_tree(dst: Path) -> Path:
    """Copy the work tree (symlinks kept: bin/liggghts, lib point into the engine cache) and mark the
    engine link up to date, so the test uses the engine that is built and never starts a build (which
    would share the engine cache's work folder with any build running at the same time)."""
    ign = shutil.ignore_patterns(".git", "results", ".venv", ".snakemake", "__pycache__", ".pytest_cache")
    shutil.copytree(ROOT, dst, symlinks=True, ignore=ign)
    link = dst / "bin" / "liggghts"
    now = time.time()
    os.utime(link, (now, now), follow_symlinks=False)
    return dst


def committed_copy(dst: Path) -> Path:
    """copy_tree, made a git repository with one commit: a study report's stamp reads the tree's commit."""
    work = copy_tree(dst)
    subprocess.run(["git", "init", "-q"], cwd=work, check=True)
    subprocess.run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-q", "--allow-empty", "-m", "t"],
                   cwd=work, check=True)
    return work


@campaign
@needs_engine
@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_ci_campaign_end_to_end(tmp_path, monkeypatch):
    work = copy_tree(tmp_path / "repo")
    p = subprocess.run([str(SNAKEMAKE), "--cores", "2", "--configfile", "config/ci.yaml"], cwd=work,
                       capture_output=True, text=True, timeout=3600)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    cfg = load_config(ci=True)
    res = work / "results"
    present = [(s, k) for s in cfg["sizes"] for k in cfg["seeds"]]
    check_figures(res / "figures", present=present, fig5=(cfg["analysis"]["fig5_size"], cfg["analysis"]["fig5_seed"]),
                  cases=cfg["cases"])
    check_report(res / "report", n_runs=len(present) * len(cfg["cases"]))
    # the workflow's report is stamped and ends with the CPU time of its engine jobs: one benchmark file per
    # packing and per shear, each kind's total the sum of its files
    md = (res / "report" / "report.md").read_text()
    assert "- commit: `" in md and "- config hash: `" in md and "- command: `" in md
    cost = md[md.index("## Cost"):]
    n_jobs = len(present) * (1 + len(cfg["cases"]))
    assert f"| all | {n_jobs} |" in cost, cost
    # metrics finite and computed from the runs themselves
    runs = pd.read_csv(res / "tables" / "runs.csv")
    assert len(runs) == len(present) * len(cfg["cases"])
    d0, d1 = cfg["analysis"]["force_window"]
    for _, r in runs.iterrows():
        ts = pd.read_csv(res / "shear" / r["size"] / f"seed{r['seed']}" / r["case"] / "timeseries.csv")
        assert mean_shear_force(ts["displacement"], ts["shear_force"], d0, d1) == pytest.approx(r["mean_shear_force"])
        assert np.isfinite(r["sawtooth_index"]) and np.isfinite(r["budget_closure_fraction"])
        assert abs(r["hist_vs_totals_rel_diff"]) < 1e-3       # histogram (b) sums to the engine's totals
        assert ts["displacement"].max() == pytest.approx(cfg["loading"]["displacement"], rel=0.01)
        # the contacts at the end account for the energy the books say is stored (analysis/tables/jams.py: the
        # dumped forces include the dashpots, a few per cent at the end of a shear; JAM_PROXY_TOL)
        monkeypatch.chdir(work)            # a run's run_state.json names its template relative to the workflow
        j, places = jam_summary(res / "shear" / r["size"] / f"seed{r['seed']}" / r["case"])
        assert abs(j["proxy_over_books"] - 1.0) < JAM_PROXY_TOL, (r["case"], j)
        assert places["share"].sum() == pytest.approx(1.0, rel=1e-12)
        # the pipeline's jam columns are that summary (runs.csv, from run_metrics.json's jam block)
        assert r["jam_jammed"] in (True, False) and r["jam_stored_share"] == pytest.approx(j["stored_share"], rel=1e-12)
        assert r["jam_place"] == j["place"]
        assert r["jam_work"] == pytest.approx(r["budget_work_in"], rel=1e-9)      # the work of the run's budget
        assert median_shear_force(ts["displacement"], ts["shear_force"], d0, d1) == pytest.approx(r["median_shear_force"])
    m = json.loads((res / "metrics" / "findings.json").read_text())
    assert set(m["jams"]["variants"]) == {"all", "without_jams", "median_force"} and not m["jams"]["unknown_runs"]
    for g in m["groups"]:
        assert all(np.isfinite(v) for v in g["ratios"].values())
        assert all(np.isfinite(v) for v in g["mean_shear_force"].values())
    # Snakemake's own report of the finished campaign holds the figures marked with report()
    rep = res / "report" / "snakemake.html"
    p = subprocess.run([str(SNAKEMAKE), "--configfile", "config/ci.yaml", "--report", str(rep)], cwd=work,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0 and rep.exists(), p.stdout[-2000:] + p.stderr[-2000:]
    text = rep.read_text(errors="replace")
    for name in ("fig1_friction_law", "fig4_force_displacement", "fig5_energy_paper", "findings.csv", "report.html"):
        assert name in text, name
    # complete markers only for finished runs
    for s, k in present:
        for c in cfg["cases"]:
            assert (res / "shear" / s / f"seed{k}" / c / "complete.json").exists()


@campaign
@needs_engine
@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_killed_workflow_resumes_shear_from_checkpoint(tmp_path):
    """SIGKILL of Snakemake and the engine together in the middle of a checkpoint segment; the rerun
    reads the checkpoint, runs only the remaining steps, and gives a whole result: every time-series
    row once, tallies and histogram continuing across the resume, the marker only at the end."""
    work = copy_tree(tmp_path / "repo")
    r = resume_setup(work)
    rundir, dt = r["rundir"], r["dt"]
    cmd = [str(SNAKEMAKE), r["target"], "--cores", "1", "--configfile", "config/ci.yaml", str(r["override"])]
    ckpt = kill_between_checkpoints(cmd, rundir, dt, cwd=work, timeout=1200)
    assert not (rundir / "complete.json").exists(), "a killed run must not look complete"
    step0 = int(read_resume_state(rundir)["step0"])
    # a hard kill leaves Snakemake's lock behind: unlock, then re-run the incomplete job
    subprocess.run(cmd + ["--unlock"], cwd=work, capture_output=True, text=True, timeout=120, check=True)
    p = subprocess.run(cmd + ["--rerun-incomplete"], cwd=work, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    check_resumed_shear(rundir, ckpt, step0, step0 + r["nsteps"], r["every"], r["displacement"])


@needs_snakemake
@pytest.mark.parametrize("study", [None, "dt_convergence", "diagnostics", "scaling", "shape", "bench"])
def test_snakemake_lint_has_only_the_answered_lint(study):
    """`snakemake --lint` reports nothing but the conda/container lint, which workflow/rules/common.smk
    answers (the software is the project's venv and engine build): the campaign's and every study's rules
    (each study's rule file defines its rules for its own configuration only)."""
    extra = ["--configfile", f"config/studies/{study}.yaml"] if study else []
    p = subprocess.run([str(SNAKEMAKE), "--lint", *extra], cwd=ROOT, capture_output=True, text=True, timeout=300)
    kinds = {ln.strip() for ln in (p.stdout + p.stderr).splitlines() if ln.startswith("    * ")}
    assert kinds <= {"* Specify a conda environment or container for each rule.:"}, kinds


def test_run_tables_take_dt_g_and_thickness_from_the_runs_run_state(tmp_path):
    """analysis.tables.per_run.run_state: dt and g are the variables the shear was given, the thickness the
    template's blk_t, else its packing's pack_info.csv; without run_state.json, or with one that lacks dt, g,
    tdir or pack_dir, the message names the file and what is missing (no fallback to the config or the deck
    defaults)."""
    from analysis.tables.per_run import run_state

    run, tdir, pack = tmp_path / "run", tmp_path / "tmpl", tmp_path / "pack"
    for d in (run, tdir, pack):
        d.mkdir()
    with pytest.raises(FileNotFoundError, match="run_state.json missing.*run the shear with the pipeline"):
        run_state(run)
    full = {"dt": "2.5e-06", "g": "9.7", "tdir": str(tdir), "pack_dir": str(pack)}
    for left_out in (["g"], ["dt", "g"], ["pack_dir"]):
        (run / "run_state.json").write_text(json.dumps({"variables": {k: x for k, x in full.items()
                                                                      if k not in left_out}}))
        with pytest.raises(ValueError) as e:
            run_state(run)
        msg = str(e.value)
        assert str(run / "run_state.json") in msg and "rerun the shear with the pipeline" in msg
        assert [k for k in full if f" {k} (" in msg] == left_out, msg
    (run / "run_state.json").write_text(json.dumps({"deck": "inputs/shear.in"}))
    with pytest.raises(ValueError, match="no 'variables' object"):
        run_state(run)
    (run / "run_state.json").write_text(json.dumps({"variables": {**full, "dt": "fast"}}))
    with pytest.raises(ValueError, match="dt = 'fast' is not a number"):
        run_state(run)
    (run / "run_state.json").write_text(json.dumps({"variables": full}))
    (pack / "pack_info.csv").write_text("blk_t,F_lid\n0.02,1.0\n")
    st = run_state(run)
    assert (st["dt"], st["g"], st["thickness"]) == (2.5e-6, 9.7, 0.02) and st["tdir"] == tdir
    (tdir / "info.in").write_text("variable blk_t equal 0.0133     # out-of-plane thickness [m]\n")
    assert run_state(run)["thickness"] == 0.0133
