"""The statistics and diagnostics configurations: valid over config.yaml, and what they ask for."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from analysis.setup.checks import check_config
from analysis.setup.specs import fig5_window
from analysis.setup.config import merge_configs

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def merged(*files) -> dict:
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    for f in files:
        cfg = merge_configs(cfg, yaml.safe_load((ROOT / f).read_text()))
    return cfg


def test_stats_config_is_large_blocks_eight_seeds_all_cases():
    cfg = merged("config/stats.yaml")
    check_config(cfg)
    assert cfg["sizes"] == ["large"] and len(cfg["seeds"]) >= 8 and cfg["cases"] == ["mu0.1", "mu0.4", "mu0.7", "ratedep"]
    assert cfg["results"] != "results"


def test_diagnostics_variants_are_valid_and_apart():
    variants = sorted((ROOT / "config" / "diagnostics").glob("*.yaml"))
    assert {p.stem for p in variants} == {"v0.01", "v0.02", "v0.04", "zeta0.05", "zeta0.7", "tdamp_off"}
    roots = set()
    for p in variants:
        cfg = merged("config/diagnostics.yaml", p.relative_to(ROOT))
        check_config(cfg)
        roots.add(cfg["results"])
        # the window leaves out the first 0.2 s of the run whatever the drive speed
        assert fig5_window(cfg)[0] >= 0.2 * cfg["loading"]["shear_velocity"] - 1e-12
    assert len(roots) == len(variants) and "results" not in roots


def test_tangential_damping_variant_switches_the_shear_only():
    """tdamp_off turns the shear deck's tangential dashpot off and keeps the baseline's packing."""
    from analysis.setup.jobs import pack_vars, shear_vars

    base = merged("config/diagnostics.yaml", "config/diagnostics/v0.02.yaml")
    off = merged("config/diagnostics.yaml", "config/diagnostics/tdamp_off.yaml")
    assert shear_vars(base, "ratedep", "large", 1, "t", "p")["tdamp"] == "on"
    assert shear_vars(off, "ratedep", "large", 1, "t", "p")["tdamp"] == "off"
    assert pack_vars(off, "large", 1, "t") == pack_vars(base, "large", 1, "t")


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_stats_dry_run_writes_under_its_own_root():
    p = subprocess.run([str(SNAKEMAKE), "-n", "--cores", "2", "--forceall", "--configfile", "config/stats.yaml"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    assert counts["shear"] == 32 and counts["pack"] == 8
    assert "results/stats/report/report.md" in p.stdout and "results/shear/" not in p.stdout
