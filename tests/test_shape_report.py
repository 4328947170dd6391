"""The shape study's report (analysis/studies/shape_report.py, shape_study.py): its judgements on known inputs;
the study's configuration gives each model a valid configuration with its own output root; the study's DAG
(a dry run: every model's campaign and drag tests, the report)."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.studies import shape_report as SR
from analysis.setup.checks import check_config
from analysis.setup.config import merge_configs
from analysis.studies.variants import shape_variants

ROOT = Path(__file__).resolve().parent.parent
STUDY = "config/studies/shape.yaml"
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def models() -> dict[str, dict]:
    """Each block model's configuration as the workflow makes it (workflow/rules/shape.smk)."""
    load = lambda p: yaml.safe_load((ROOT / p).read_text()) or {}  # noqa: E731
    return shape_variants(merge_configs(load("config.yaml"), load(STUDY)))


def iv(point, lo, hi, n=3):
    return {"point": point, "lo": lo, "hi": hi, "n_seeds": n, "level": 0.95}


def test_pooled_alignment_is_fishers_method():
    # one run: Fisher's p is the run's p; two runs of p = 0.05 each: chi2 = -2 ln(0.0025) with 4 dof,
    # P = 0.0025 (1 - ln 0.0025) = 0.01748
    assert SR.pooled_alignment([{"p": 0.2, "rank_fraction": 0.5}])["p_fisher"] == pytest.approx(0.2)
    two = SR.pooled_alignment([{"p": 0.05, "rank_fraction": 0.1}, {"p": 0.05, "rank_fraction": 0.3}])
    assert two["p_fisher"] == pytest.approx(0.0025 * (1 - math.log(0.0025)), rel=1e-12)
    assert two["median_rank_fraction"] == pytest.approx(0.2) and two["n_below_005"] == 0
    # mean rank 0.2 of 2 runs: z = (0.2 - 0.5) sqrt(24)
    assert two["rank_z"] == pytest.approx(-0.3 * math.sqrt(24))


def test_closest_to_rectangles_prefers_the_flattest():
    rough = {"a": [{"bed": "fixed", "mean_excess": 0.01, "amplitude": 0.1, "dissipation_excess": 0.005}],
             "b": [{"bed": "fixed", "mean_excess": -0.002, "amplitude": 0.03, "dissipation_excess": 0.001},
                   {"bed": "free", "mean_excess": 0.5, "amplitude": 0.5, "dissipation_excess": 0.5}],
             "flat": [{"bed": "fixed", "mean_excess": 0.0, "amplitude": float("nan"), "dissipation_excess": 0.0}]}
    best, scores = SR.closest_to_rectangles(rough)
    assert best == "flat" and scores["b"] == pytest.approx(0.033) and scores["a"] == pytest.approx(0.115)


def test_intervals_overlap():
    assert SR.intervals_overlap(iv(1, 0.8, 1.2), iv(1.1, 1.15, 1.3)) is True
    assert SR.intervals_overlap(iv(1, 0.8, 1.2), iv(1.5, 1.3, 1.7)) is False
    assert SR.intervals_overlap(iv(1, float("nan"), float("nan")), iv(1, 0, 2)) is None


def test_dependence_on_the_model():
    def findings(v1, lo, hi):
        return {"intervals": [{"size": "large", "verdicts": {"finding1": v1, "finding2": "holds at 95 %"},
                               "metrics": {"force_ratio ratedep/mu0.1": iv(1, lo, hi),
                                           "sawtooth_ratio ratedep/mu0.1": iv(2, 1.5, 2.5)}}]}
    same = SR.dependence({"a": findings("holds at 95 %", 0.9, 1.1), "b": findings("holds at 95 %", 1.0, 1.2)}, "large")
    assert not same["finding1"]["depends"] and not same["finding2"]["depends"]
    apart = SR.dependence({"a": findings("holds at 95 %", 0.9, 1.1), "b": findings("holds at 95 %", 1.3, 1.5)}, "large")
    assert apart["finding1"]["depends"] and apart["finding1"]["disjoint_intervals"] and not apart["finding2"]["depends"]
    verdict = SR.dependence({"a": findings("holds at 95 %", 0.9, 1.1), "b": findings("not shown at 95 %", 0.9, 1.1)},
                            "large")
    assert verdict["finding1"]["verdicts_differ"] and verdict["finding1"]["depends"]
    few = SR.dependence({"a": findings("too few seeds (2 < 3) for a verdict at 95 %", 0.9, 1.1),
                         "b": findings("too few seeds (1 < 3) for a verdict at 95 %", 0.9, 1.1)}, "large")
    assert few["finding1"]["depends"] is None and not few["finding1"]["verdicts_differ"]


@pytest.mark.parametrize("model", ["clump", "smooth", "superquadric"])
def test_shape_configs_validate_with_their_own_root(model):
    cfg = models()[model]
    check_config(cfg)
    assert cfg["results"] == f"results/shape/{model}" and cfg["sizes"] == ["large"] and len(cfg["seeds"]) >= 3
    assert SR.block_model_of(cfg, "large") in ("clump", "superquadric") and "shape" not in cfg


def test_the_smooth_model_is_smoother_than_today_s():
    shapes = {m: SR.template_shape(models()[m], "large") for m in ("clump", "smooth")}
    c, s = shapes["clump"], shapes["smooth"]
    assert c["nsph"] == 8 and s["nsph"] == 24
    assert s["bump_long"] < c["bump_long"] / 3 and s["nesting_deg_long"] < c["nesting_deg_long"]
    assert abs(s["area_error"]) < abs(c["area_error"])
    # the bump period of today's clump: the sphere spacing along the long side, (b - d) / (m - 1)
    assert SR.bump_period(models()["clump"], "large") == pytest.approx((0.06 - 0.08 / 3) / 3, rel=1e-12)


def test_the_report_command_writes_a_stamped_report_from_what_has_run(tmp_path):
    """`iceshear shape-report` (the rule shape_report; no engine): the report and its JSON summary are written,
    stamped, with every section, whatever has run so far (here: nothing, an empty roughness root)."""
    from analysis.cli import main

    cfgs = {m: {**c, "results": str(tmp_path / m)} for m, c in models().items() if m in ("clump", "smooth")}
    stamp = {"commit": "abc123", "config_hash": "feedbeef", "command": "snakemake --cores 2"}
    out = {k: tmp_path / f"report.{k}" for k in ("md", "html", "json")}
    assert main(["shape-report", "--configs", json.dumps(cfgs), "--roughness-root", str(tmp_path / "rough"),
                 "--stamp", json.dumps(stamp), *[a for k, p in out.items() for a in (f"--{k}", str(p))]]) == 0
    md = out["md"].read_text()
    for section in ("## The block models", "## Roughness", "## Cost per run", "## Energy books", "## Findings per block model",
                    "## Do the sawtooth's force drops come at the bump period?", "abc123", "feedbeef"):
        assert section in md
    assert "| smooth | clump | perimeter | 24 |" in md
    assert json.loads(out["json"].read_text())["stamp"] == stamp


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_dry_run_of_the_study_is_every_model_its_drag_tests_and_the_report():
    """One command, no tool starting Snakemake: each model's campaign to its findings, its drag tests (the
    superquadric model's by the superquadric build), then the report."""
    p = subprocess.run([str(SNAKEMAKE), "-n", "-p", "--cores", "2", "--forceall", "--configfile", STUDY],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    study = yaml.safe_load((ROOT / STUDY).read_text())
    for m, cfg in models().items():
        assert counts[f"shape_{m}_shear"] == len(cfg["seeds"]) * len(cfg["cases"]) and counts[f"shape_{m}_metrics"] == 1
        assert f"shape_{m}_report" not in counts
    assert counts["shape_drag"] == len(models()) * len(study["shape"]["drags"])
    assert "bin/liggghts-superquadric -in inputs/roughness/drag.in -var block_model superquadric" in p.stdout
    assert counts["shape_report"] == 1 and "results/shape/report.md" in p.stdout


def test_energy_closure_reads_the_runs_table(tmp_path):
    """Each run's closure of its energy books, for one size and the study's cases only."""
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "runs.csv").write_text(
        "size,seed,case,budget_closure_fraction\nlarge,1,ratedep,-0.14\nlarge,2,mu0.4,0.0003\n"
        "small,1,ratedep,0.5\nlarge,1,ratestate,0.2\n")
    e = SR.energy_closure(tmp_path, "large", ["ratedep", "mu0.4"])
    assert sorted(zip(e["seed"], e["case"], e["closure"])) == [(1, "ratedep", -0.14), (2, "mu0.4", 0.0003)]
    assert len(SR.energy_closure(tmp_path / "none", "large")) == 0


def test_superquadric_outline_is_the_superellipse():
    """Fig. 2's outline of a superquadric block: every vertex on |u/hx|^n + |v/hy|^n = 1 in the body
    frame, the extreme points at the half-axes, turned by theta."""
    from analysis.report.figures import superquadric_outline
    p = superquadric_outline(0.1, 0.2, 0.03, 0.02, 8.0, 0.0)
    u, v = p[:, 0] - 0.1, p[:, 1] - 0.2
    np.testing.assert_allclose(np.abs(u / 0.03) ** 8 + np.abs(v / 0.02) ** 8, 1.0, rtol=1e-12)
    assert u.max() == pytest.approx(0.03, rel=1e-12) and v.max() == pytest.approx(0.02, rel=1e-12)
    q = superquadric_outline(0.0, 0.0, 0.03, 0.02, 8.0, math.pi / 2)
    assert q[:, 1].max() == pytest.approx(0.03, rel=1e-12) and q[:, 0].max() == pytest.approx(0.02, rel=1e-12)
