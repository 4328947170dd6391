"""The statistics and diagnostics configurations (config/studies/): valid over config.yaml, and what they ask for;
the diagnostics study's DAG (a dry run: every variant, its seeds, the report)."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from analysis.setup.checks import check_config
from analysis.setup.specs import fig5_window
from analysis.setup.config import merge_configs
from analysis.studies.variants import diagnostics_variants

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def merged(*files) -> dict:
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    for f in files:
        cfg = merge_configs(cfg, yaml.safe_load((ROOT / f).read_text()))
    return cfg


def test_stats_config_is_large_blocks_eight_seeds_all_cases():
    cfg = merged("config/studies/stats.yaml")
    check_config(cfg)
    assert cfg["sizes"] == ["large"] and len(cfg["seeds"]) >= 8 and cfg["cases"] == ["mu0.1", "mu0.4", "mu0.7", "ratedep"]
    assert cfg["results"] != "results"


DIAG = "config/studies/diagnostics.yaml"


def diag_variant(name: str) -> dict:
    """A diagnostics variant's configuration as the workflow makes it (workflow/rules/diagnostics.smk)."""
    return diagnostics_variants(merged(DIAG))[name]


def test_diagnostics_variants_are_valid_and_apart():
    study = merged(DIAG)
    variants = study["diagnostics"]["variants"]
    assert set(variants) == {"v0.01", "v0.02", "v0.04", "zeta0.05", "zeta0.7", "tdamp_off"}
    assert len(study["seeds"]) >= study["analysis"].get("bootstrap", {}).get("min_seeds", 3) >= 3
    d = study["diagnostics"]
    assert d["baseline"] in variants and set(d["drive"]) <= set(variants) and set(d["damping"]) <= set(variants)
    roots = set()
    for name in variants:
        cfg = diag_variant(name)
        check_config(cfg)
        assert "study" not in cfg and "diagnostics" not in cfg      # a variant is a plain campaign
        roots.add(cfg["results"])
        # the window leaves out the first 0.2 s of the run whatever the drive speed
        assert fig5_window(cfg)[0] >= 0.2 * cfg["loading"]["shear_velocity"] - 1e-12
    assert len(roots) == len(variants) and "results" not in roots


def test_tangential_damping_variant_switches_the_shear_only():
    """tdamp_off turns the shear deck's tangential dashpot off and keeps the baseline's packing."""
    from analysis.setup.jobs import pack_vars, shear_vars

    base, off = diag_variant("v0.02"), diag_variant("tdamp_off")
    assert shear_vars(base, "ratedep", "large", 1, "t", "p")["tdamp"] == "on"
    assert shear_vars(off, "ratedep", "large", 1, "t", "p")["tdamp"] == "off"
    assert pack_vars(off, "large", 1, "t") == pack_vars(base, "large", 1, "t")


def dry_run(*configfiles: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SNAKEMAKE), "-n", "--cores", "2", "--forceall", "--configfile", *configfiles],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


def job_counts(stdout: str) -> dict[str, int]:
    return {ln.split()[0]: int(ln.split()[1]) for ln in stdout.splitlines()
            if len(ln.split()) == 2 and ln.split()[1].isdigit()}


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_diagnostics_dry_run_is_every_variant_at_every_seed_and_the_report():
    """One command, no shell loop: every variant's packings and shears under its own root, then the report."""
    study = merged(DIAG)
    p = dry_run(DIAG)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = job_counts(p.stdout)
    n_seeds, n_cases = len(study["seeds"]), len(study["cases"])
    for v in study["diagnostics"]["variants"]:
        r = f"diag_{v.replace('.', '_')}"
        assert counts[f"{r}_pack"] == n_seeds and counts[f"{r}_shear"] == n_seeds * n_cases, v
        assert counts[f"{r}_aggregate"] == 1 and f"results/diagnostics/{v}/tables/runs.csv" in p.stdout
        assert f"{r}_report" not in counts            # a variant's own campaign report is not needed
    assert counts["diagnostics_report"] == 1 and counts["engine"] == 1
    assert "results/diagnostics/report.md" in p.stdout and "results/shear/" not in p.stdout


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_stats_dry_run_writes_under_its_own_root():
    p = subprocess.run([str(SNAKEMAKE), "-n", "--cores", "2", "--forceall", "--configfile", "config/studies/stats.yaml"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    assert counts["shear"] == 32 and counts["pack"] == 8
    assert "results/stats/report/report.md" in p.stdout and "results/shear/" not in p.stdout


# ----------------------------------------------------------------------------- the CI box end to end
DIAG_CI = [DIAG, "config/studies/diagnostics_ci.yaml"]


@pytest.mark.campaign
@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
@pytest.mark.skipif(not (ROOT / "bin" / "liggghts").exists(), reason="bin/liggghts missing: bash engine/build.sh")
def test_diagnostics_ci_study_end_to_end(tmp_path):
    """The CI box of the diagnostics study on the real engine: one command runs every variant (a module of the
    workflow) and writes the stamped report; each variant's runs carry its own keys."""
    import json

    import pandas as pd
    from test_pipeline import committed_copy

    work = committed_copy(tmp_path / "repo")
    cmd = [str(SNAKEMAKE), "--cores", "2", "--configfile", *DIAG_CI]
    p = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    study = merged(*DIAG_CI)
    res = work / study["results"]
    out = json.loads((res / "diagnostics.json").read_text())
    md = (res / "report.md").read_text()
    assert out["stamp"]["command"] == " ".join(["snakemake", *cmd[1:]]) and out["stamp"]["config_hash"] in md
    assert out["variants"] == list(study["diagnostics"]["variants"]) and "## Cost" in md
    for v, cfg in diagnostics_variants(study).items():
        runs = pd.read_csv(res / v / "tables" / "runs.csv")
        assert len(runs) == len(study["cases"]) * len(study["seeds"]), v
        state = json.loads((res / v / "shear" / "large" / "seed1" / "ratedep" / "run_state.json").read_text())["variables"]
        assert float(state["v_shear"]) == pytest.approx(cfg["loading"]["shear_velocity"]), v
        assert state["tdamp"] == ("off" if v == "tdamp_off" else "on") and float(state["zeta"]) == pytest.approx(
            cfg["material"]["damping_ratio"]), v
