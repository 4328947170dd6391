"""The time-step convergence study (issue 21, 1b; analysis/studies/dt_convergence.py, workflow/rules/dt_convergence.smk).

* fast: the paired statistics on synthetic seeds with known answers; the verdict; the study's DAG (dry run):
  the same packing per seed sheared at each factor x dt, the campaign's jobs unchanged;
* ``campaign``: the CI box of the study end to end on the real engine, its report's numbers recomputed
  from the runs.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.studies import dt_convergence as D
from analysis.measures import stats as S
from analysis.setup.specs import findings_spec
from analysis.setup.config import merge_configs
from analysis.setup.jobs import shear_vars

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
needs_snakemake = pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
STUDY = ["config/studies/dt_convergence.yaml"]
STUDY_CI = [*STUDY, "config/studies/dt_convergence_ci.yaml"]
CASES = ["mu0.1", "mu0.4", "mu0.7", "ratedep"]


def study_config(files=STUDY) -> dict:
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    for f in files:
        cfg = merge_configs(cfg, yaml.safe_load((ROOT / f).read_text()))
    return cfg


# ----------------------------------------------------------------------------- statistics
def test_per_seed_and_prefixed_difference_are_paired():
    a = np.array([1.0, 2.0, 4.0])
    s = {"x|c": a, "y|c": a + np.array([0.5, 0.5, 0.5])}
    stat_x, stat_y = S.on_prefix(S.mean_of("c"), "x|"), S.on_prefix(S.mean_of("c"), "y|")
    assert S.per_seed(s, stat_x).tolist() == [1.0, 2.0, 4.0]
    # a constant shift seed by seed: every paired resample gives exactly 0.5 (an unpaired one would not)
    iv = S.bootstrap_interval(s, S.difference(stat_x, stat_y), 2000, 0.95, np.random.default_rng(0))
    assert iv.point == pytest.approx(0.5) and iv.lo == pytest.approx(0.5) and iv.hi == pytest.approx(0.5)


def test_within_scatter_uses_the_pooled_seed_scatter():
    assert D.within_scatter(1.0, 1.0, 1.0) is True
    assert D.within_scatter(1.01, 1.0, 1.0) is False
    assert D.within_scatter(0.9, 0.0, np.sqrt(2 * 0.81)) is True     # pooled = 0.9
    assert D.within_scatter(0.5, float("nan"), 1.0) is None


def synthetic_runs(shift: dict[str, float], seeds=(1, 2, 3, 4)) -> dict[str, pd.DataFrame]:
    """runs.csv of two factors: per case a seed-to-seed spread; at dt x 0.5 the mean force of each case
    multiplied by 1 + shift[case] (every other metric unchanged)."""
    rng = np.random.default_rng(5)
    base = {"mu0.1": 500.0, "mu0.4": 2000.0, "mu0.7": 3000.0, "ratedep": 600.0}
    rows1, rows2 = [], []
    for k in seeds:
        spec = rng.lognormal(0.0, 0.1)                  # the specimen: all cases of a seed together
        for c in CASES:
            r = {"case": c, "size": "large", "seed": k, "mean_shear_force_per_m": base[c] * spec * rng.lognormal(0, 0.05),
                 "sawtooth_index": 10 + k, "f3_lobe_ratio": np.nan, "f3_saddle_ratio": np.nan, "f3_separation": np.nan,
                 "f3_share_below_low_speed": 0.01 * (1 + CASES.index(c)) * spec, "budget_closure_fraction": 1e-4 * k,
                 "f3_verdict": "absent", "hf_fluctuation": 0.1, "drops_per_cm": 1.0}
            rows1.append(r)
            rows2.append({**r, "mean_shear_force_per_m": r["mean_shear_force_per_m"] * (1 + shift.get(c, 0.0))})
    return {"1": pd.DataFrame(rows1), "0.5": pd.DataFrame(rows2)}


def _metric(res: dict, name: str) -> dict:
    return next(m for m in res["metrics"] if m["name"] == name)


def test_study_finds_a_shift_beyond_the_scatter_and_none_elsewhere():
    cfg = study_config()
    runs = synthetic_runs({"mu0.4": 0.5})                # +50 % force at dt/2 for mu0.4 only
    res = D.study(runs, [1.0, 0.5], cfg)["sizes"]["large"]
    dt = cfg["block_sizes"]["large"]["dt"]
    assert res["dt"] == {"1": pytest.approx(dt), "0.5": pytest.approx(dt / 2)}
    m = _metric(res, "mean shear force [N/m], mu0.4")
    f1, f2 = (runs[k].query("case == 'mu0.4'")["mean_shear_force_per_m"].to_numpy() for k in ("1", "0.5"))
    assert m["levels"]["1"]["point"] == pytest.approx(f1.mean())
    assert m["levels"]["1"]["scatter"] == pytest.approx(np.std(f1, ddof=1))
    assert m["levels"]["0.5"]["per_seed"] == pytest.approx(f2.tolist())
    c = m["comparisons"]["0.5"]
    assert c["difference"] == pytest.approx(f2.mean() - f1.mean())
    assert c["within_scatter"] is False and c["lo"] > 0
    # the ratio of finding 1 with mu0.4 moves too (by 1/1.5), the one with mu0.1 does not
    r4 = _metric(res, "force ratio ratedep/mu0.4")["comparisons"]["0.5"]
    assert r4["relative"] == pytest.approx(1 / 1.5 - 1)
    r1 = _metric(res, "force ratio ratedep/mu0.1")["comparisons"]["0.5"]
    assert r1["difference"] == pytest.approx(0.0, abs=1e-12) and r1["within_scatter"] is True
    beyond = res["tally"]["0.5"]["beyond"]
    assert "mean shear force [N/m], mu0.4" in beyond and "force ratio ratedep/mu0.4" in beyond
    assert not any("mu0.1" in b or "mu0.7" in b for b in beyond)
    # no second cloud anywhere: lobe 0, saddle 1 (the campaign's fill), equal at both steps
    lobe = _metric(res, "lobe ratio, ratedep")
    assert lobe["levels"]["1"]["point"] == 0.0 and lobe["comparisons"]["0.5"]["within_scatter"] is True


def test_unchanged_runs_are_within_the_scatter_everywhere():
    runs = synthetic_runs({})
    res = D.study(runs, [1.0, 0.5], study_config())["sizes"]["large"]
    assert res["tally"]["0.5"]["beyond"] == []
    n = len(D.study_metrics(findings_spec(study_config()), CASES))
    assert res["tally"]["0.5"]["within"] == n


def test_a_case_not_run_drops_its_ratios_only():
    sp = findings_spec(study_config())
    names = [m["name"] for m in D.study_metrics(sp, ["mu0.1", "ratedep"])]
    assert "force ratio ratedep/mu0.1" in names and "force ratio ratedep/mu0.4" not in names
    assert "mean shear force [N/m], mu0.1" in names and "mean shear force [N/m], mu0.4" not in names


def test_report_carries_the_stamp_and_the_numbers():
    cfg = study_config()
    runs = synthetic_runs({"mu0.4": 0.5})
    res = D.study(runs, [1.0, 0.5], cfg)
    stamp = {"commit": "abc123", "config_hash": "feedbeef", "command": "snakemake --cores 2"}
    md = D.build_markdown(res, cfg, stamp)
    for s in ("abc123", "feedbeef", "snakemake --cores 2", "**beyond**", "### finding 1", "### energy books"):
        assert s in md
    m = _metric(res["sizes"]["large"], "mean shear force [N/m], mu0.4")
    assert D.level_cell(m["levels"]["0.5"]) in md


def test_shear_dt_only_changes_dt_and_the_histogram_steps():
    cfg = study_config()
    a = shear_vars(cfg, "ratedep", "large", 1, "t", "p")
    assert a == shear_vars(cfg, "ratedep", "large", 1, "t", "p", dt=None)
    dt = cfg["block_sizes"]["large"]["dt"]
    b = shear_vars(cfg, "ratedep", "large", 1, "t", "p", dt=dt / 2)
    assert {k for k in a if a[k] != b[k]} == {"dt", "hist_every"}
    assert (float(a["dt"]), float(b["dt"])) == (dt, dt / 2) and b["hist_every"] == 2 * a["hist_every"]


# ----------------------------------------------------------------------------- the DAG
def dry_run(*args):
    return subprocess.run([str(SNAKEMAKE), "-n", "-p", "--forceall", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def shell_vars(out: str) -> list[dict]:
    """The deck variables of every `analysis.cli run` shell command of a dry run."""
    res = []
    for ln in out.splitlines():
        if "analysis.cli run " in ln and "--vars '" in ln:
            rundir = ln.split("--rundir ")[1].split()[0]
            res.append({"rundir": rundir, **json.loads(ln.split("--vars '")[1].split("'")[0])})
    return res


@needs_snakemake
def test_dry_run_of_the_study_shears_each_packing_at_each_dt():
    p = dry_run("--cores", "2", "--configfile", *STUDY)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    cfg = study_config()
    jobs = shell_vars(p.stdout)
    shears = [j for j in jobs if "/shear/" in j["rundir"]]
    packs = [j for j in jobs if "/pack/" in j["rundir"]]
    assert len(packs) == len(cfg["seeds"])
    assert len(shears) == len(cfg["dt_convergence"]["factors"]) * len(cfg["seeds"]) * len(cfg["cases"])
    for j in shears:
        f = float(j["rundir"].split("/dtx")[1].split("/")[0])
        assert float(j["dt"]) == pytest.approx(f * cfg["block_sizes"]["large"]["dt"])
        assert j["pack_dir"] == f"results/dt_convergence/pack/large/seed{j['seed']}"   # one packing per seed
    assert {float(j["dt"]) for j in packs} == {cfg["block_sizes"]["large"]["dt"]}
    assert "dt_convergence_report" in p.stdout and "results/dt_convergence/report.md" in p.stdout


@needs_snakemake
def test_adding_a_case_to_the_study_is_one_config_edit(tmp_path):
    over = tmp_path / "more.yaml"
    over.write_text(yaml.safe_dump({"cases": [*CASES, "ratestate"]}))
    p = dry_run("--cores", "2", "--configfile", *STUDY, str(over))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    shears = [j for j in shell_vars(p.stdout) if "/shear/" in j["rundir"]]
    assert sum(j["rundir"].endswith("/ratestate") for j in shears) == 2 * 3


@needs_snakemake
def test_the_campaign_dag_has_no_study_job():
    p = dry_run("--cores", "2")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "dtx" not in p.stdout and "dt_convergence" not in p.stdout


# ----------------------------------------------------------------------------- the CI box end to end
@pytest.mark.campaign
@needs_snakemake
@pytest.mark.skipif(not (ROOT / "bin" / "liggghts").exists(), reason="bin/liggghts missing: bash engine/build.sh")
def test_ci_study_end_to_end(tmp_path):
    from test_pipeline import committed_copy

    from analysis.measures.metrics import mean_shear_force

    work = committed_copy(tmp_path / "repo")
    cmd = [str(SNAKEMAKE), "--cores", "2", "--configfile", *STUDY_CI]
    p = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    cfg = study_config(STUDY_CI)
    res = work / cfg["results"]
    out = json.loads((res / "dt_convergence.json").read_text())
    md = (res / "report.md").read_text()
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=work, capture_output=True, text=True).stdout.strip()
    assert out["stamp"]["commit"].startswith(head) and out["stamp"]["commit"] in md
    assert out["stamp"]["config_hash"] in md and out["stamp"]["command"] == " ".join(["snakemake", *cmd[1:]])
    assert f"`{out['stamp']['command']}`" in md
    d0, d1 = cfg["analysis"]["force_window"]
    big = out["sizes"]["large"]
    for lab in ("1", "0.5"):
        runs = pd.read_csv(res / f"dtx{lab}" / "tables" / "runs.csv")
        assert len(runs) == len(cfg["cases"]) * len(cfg["seeds"])
        for c in cfg["cases"]:
            per_seed = []
            for k in sorted(cfg["seeds"]):
                rundir = res / f"dtx{lab}" / "shear" / "large" / f"seed{k}" / c
                state = json.loads((rundir / "run_state.json").read_text())["variables"]
                assert float(state["dt"]) == pytest.approx(float(lab) * cfg["block_sizes"]["large"]["dt"])
                assert state["pack_dir"].endswith(f"pack/large/seed{k}")
                ts = pd.read_csv(rundir / "timeseries.csv")
                t = runs.query("case == @c and seed == @k")["thickness"].iloc[0]
                per_seed.append(mean_shear_force(ts["displacement"], ts["shear_force"], d0, d1) / t)
            m = next(m for m in big["metrics"] if m["name"] == f"mean shear force [N/m], {c}")
            assert m["levels"][lab]["per_seed"] == pytest.approx(per_seed)
            assert m["levels"][lab]["scatter"] == pytest.approx(np.std(per_seed, ddof=1))
    # the two steps really differ (a run at the same dt twice would give a difference of exactly 0)
    diffs = [m["comparisons"]["0.5"]["difference"] for m in big["metrics"] if m["name"].startswith("mean shear force")]
    assert all(np.isfinite(diffs)) and any(d != 0 for d in diffs)
    assert "## Cost" in md and len(out["cost"]) == len(cfg["seeds"]) * (1 + 2 * len(cfg["cases"]))


def test_the_verdict_sentence_claims_nothing_that_no_metric_tested():
    """With one seed no metric has a seed scatter: the report must not read 'independent of the time step'
    (it did: 0 of 34 within, all untestable, and the sentence still claimed convergence)."""
    none = {"within": 0, "beyond": [], "untestable": ["mean shear force [N/m], mu0.1"]}
    assert "nothing is shown" in D.convergence_sentence("small", "5e-06", "0.5", none)
    assert "independent" not in D.convergence_sentence("small", "5e-06", "0.5", none)
    some = {"within": 3, "beyond": [], "untestable": []}
    assert "independent of the time step" in D.convergence_sentence("small", "5e-06", "0.5", some)
    moved = {"within": 3, "beyond": ["sawtooth index, mu0.1"], "untestable": []}
    assert "**beyond**" in D.convergence_sentence("small", "5e-06", "0.5", moved)
