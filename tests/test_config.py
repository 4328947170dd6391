"""Config validation: a table of bad values, each rejected with a message naming key, value and
what is allowed; through Snakemake, a bad config stops the run before any job."""
import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent

from analysis.setup.config import ConfigError, merge_configs, stable_dt  # noqa: E402
from analysis.setup.checks import check_config, semantic_errors
from analysis.setup.specs import findings_spec


def base() -> dict:
    return yaml.safe_load((ROOT / "config.yaml").read_text())


def merged(path: Path) -> dict:
    return merge_configs(base(), yaml.safe_load(path.read_text()))


def test_shipped_configs_are_valid():
    check_config(base())
    check_config(merged(ROOT / "config" / "ci.yaml"))


def setk(cfg, dotted, value):
    keys = dotted.split("/")
    d = cfg
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    if value is DELETE:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value
    return cfg


class _Delete:
    """the key removed from the config (its repr is stable, so test ids are the same in every process)"""
    def __repr__(self):
        return "<deleted>"


DELETE = _Delete()

# (key path with '/' separators, bad value, fragments the message must contain)
BAD = [
    ("friction_cases/mu0.1/mu", -0.1, ["friction_cases.mu0.1.mu", "-0.1", ">= 0"]),
    ("friction_cases/ratedep/v_low", 0.1, ["friction_cases.ratedep.v_low", "0.1", "v_low < v_high"]),
    ("friction_cases/ratedep/mu_fast", 0.9, ["friction_cases.ratedep.mu_fast", "0.9", "mu_fast <= mu_slow",
                                             "allow_mu_fast_above_slow"]),
    ("friction_cases/ratedep/v_high", 0.0, ["friction_cases.ratedep.v_high", "0.0", "> 0"]),
    ("friction_cases/ratedep/mu_slow", -0.7, ["friction_cases.ratedep.mu_slow", "-0.7", ">= 0"]),
    ("friction_cases/mu0.4/law", "exotic", ["friction_cases.mu0.4.law", "exotic", "constant", "rate_dependent"]),
    ("friction_cases/mu0.4/mu", DELETE, ["friction_cases.mu0.4", "missing", "mu"]),
    ("block_sizes/small/resolution", 0, ["block_sizes.small.resolution", "0", ">= 1"]),
    ("block_sizes/large/dt", 1e-2, ["block_sizes.large.dt", "0.01", "<= 0.001"]),
    ("block_sizes/large/dt", "fast", ["block_sizes.large.dt", "'fast'", "allowed: 'auto'"]),
    ("seeds", [], ["seeds", "[]", "at least 1"]),
    ("seeds", [0, 1], ["seeds.0", "0", ">= 1"]),
    ("cases", ["mu0.1", "mu0.2"], ["cases", "mu0.2", "friction_cases"]),
    ("sizes", ["huge"], ["sizes", "huge", "block_sizes"]),
    ("box/length", "long", ["box.length", "long", "number"]),
    ("loading/shear_velocity", -0.02, ["loading.shear_velocity", "-0.02", "> 0"]),
    ("loading/sigma_n", -5760.0, ["loading.sigma_n", "-5760", ">= 0"]),
    ("numerics/timeseries_interval", 0.01, ["numerics.timeseries_interval", "0.01", "<= 0.001"]),
    ("analysis/force_window", [0.05, 0.01], ["analysis.force_window", "start < end"]),
    ("analysis/force_window", [0.01, 0.1], ["analysis.force_window", "loading.displacement"]),
    ("material/damping_ratio", 1.5, ["material.damping_ratio", "1.5", "<= 1"]),
    ("material/normal_stiffness", "4.0e8", ["material.normal_stiffness", "4.0e8", "number"]),  # YAML 1.1 trap
    ("loadng", {"sigma_n": 1.0}, ["unknown key", "loadng"]),
    # ---- cross-value checks (formulas: docs/pipeline.md, "Cross-value checks") ----
    ("block_sizes/small/dt", 1.4e-5, ["block_sizes.small.dt = 1.4e-05", "dt <= 6.9e-06 s", "dt_safety (0.5)",
                                      "dt_c", "= 1.38e-05 s", "sqrt(k/m*)", "5.333e+06 N/m", "0.0004585 kg",
                                      "zeta = 0.3"]),
    ("block_sizes/large/dt", 2.0e-5, ["block_sizes.large.dt = 2e-05", "dt <= 1.38e-05 s", "= 2.76e-05 s"]),
    ("numerics/dt_safety", 0.3, ["block_sizes.small.dt = 5e-06", "dt <= 4.14e-06 s", "dt_safety (0.3)"]),
    ("block_sizes/small/orientations", 13, ["block_sizes.small.orientations", "13", "<= 12"]),
    ("block_sizes/small/width", 0.04, ["block_sizes.small.width = 0.04", "width (short side) <= height"]),
    ("box/flange", 0.05, ["loading.displacement = 0.06", "displacement < box.flange (= 0.05 m)"]),
    ("loading/displacement", 0.09, ["loading.displacement = 0.09", "box.flange (= 0.08 m)"]),
    ("box/target_height", 0.2, ["box.target_height = 0.2", "block size 'large'",
                                ">= 4 x block_sizes.large.height (= 0.24 m)"]),
    ("box/length", 0.1, ["box.length = 0.1", "block size 'small'", ">= 4 x block_sizes.small.height (= 0.12 m)"]),
    ("numerics/timeseries_interval", 1e-6, ["numerics.timeseries_interval = 1e-06", ">= the time step",
                                            "block_sizes.small.dt (= 5e-06 s)"]),
    ("material/normal_stiffness", 1.0e+4, ["material.normal_stiffness = 10000.0", "overlap estimate",
                                            "<= 0.05 x sphere diameter"]),
    ("analysis/sawtooth/smooth_window", 0.05, ["analysis.sawtooth.smooth_window = 0.05",
                                              "< the force window's length", "0.05 m"]),
    ("analysis/force_window", [0.01, 0.0101], ["analysis.force_window", "at least 10 samples",
                                               "numerics.timeseries_interval (= 0.01 s)"]),
    ("analysis/reference_case", "mu0.3", ["analysis.reference_case = 'mu0.3'", "defined under friction_cases"]),
    ("analysis/finding1/well_below", ["mu0.4", "mu9"], ["analysis.finding1.well_below.1 = 'mu9'", "friction_cases"]),
    ("analysis/finding3/similar", "mu9", ["analysis.finding3.similar = 'mu9'", "friction_cases"]),
    ("analysis/specimen_case", "mu9", ["analysis.specimen_case = 'mu9'", "friction_cases"]),
    # ---- block models (docs/superquadric.md) ----
    ("block_sizes/large/block_model", "cube", ["block_sizes.large.block_model", "cube", "clump", "superquadric"]),
    ("block_sizes/large/blockiness", 8, ["block_sizes.large.blockiness = 8", "only with block_model superquadric"]),
    ("block_sizes/large", {"width": 0.04, "height": 0.06, "resolution": 2, "ratio": 2, "dt": 8e-6,
                           "block_model": "superquadric", "blockiness": 12},
     ["block_sizes.large.blockiness", "12", "<= 10"]),
    ("block_sizes/large", {"width": 0.04, "height": 0.06, "resolution": 2, "ratio": 2, "dt": 8e-6,
                           "block_model": "superquadric", "layout": "perimeter"},
     ["block_sizes.large.layout = 'perimeter' is not allowed with block_model superquadric"]),
]


@pytest.mark.parametrize("key,value,fragments", BAD, ids=[f"{k}={v!r}" for k, v, _ in BAD])
def test_bad_value_is_named(key, value, fragments):
    cfg = setk(base(), key, value if value is DELETE else copy.deepcopy(value))
    with pytest.raises(ConfigError) as ei:
        check_config(cfg)
    msg = str(ei.value)
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in message:\n{msg}"


def test_displacement_beyond_half_the_box():
    cfg = base()
    cfg["box"]["flange"] = 1.0
    cfg["loading"]["displacement"] = 0.35
    with pytest.raises(ConfigError) as ei:
        check_config(cfg)
    assert "loading.displacement = 0.35" in str(ei.value) and "box.length / 2 (= 0.3 m)" in str(ei.value)


def test_stability_estimate_brackets_the_measured_limits():
    """Today's steps pass, the measured stable limits (small 7e-6 s, large 1e-5 s) are at or near the
    accepted bound, twice those are rejected; and the numbers of docs/pipeline.md."""
    cfg = base()
    st = {s: stable_dt(cfg, s) for s in ("small", "large")}
    assert st["small"]["dt_c"] == pytest.approx(1.3797e-5, rel=1e-4)
    assert st["large"]["dt_c"] == pytest.approx(2.7594e-5, rel=1e-4)
    assert st["small"]["dt_max"] >= cfg["block_sizes"]["small"]["dt"] and st["small"]["dt_max"] >= 0.98 * 7e-6
    assert st["large"]["dt_max"] >= 1e-5 >= cfg["block_sizes"]["large"]["dt"]
    for size, measured in (("small", 7e-6), ("large", 1e-5)):
        c = base()
        c["block_sizes"][size]["dt"] = 2 * measured
        with pytest.raises(ConfigError, match=f"block_sizes.{size}.dt"):
            check_config(c)
    # a size defined but not run is not checked against the box (config/ci.yaml keeps large defined)
    ci = merged(ROOT / "config" / "ci.yaml")
    assert ci["box"]["target_height"] < 4 * ci["block_sizes"]["large"]["height"]
    check_config(ci)


def test_findings_spec_reads_config():
    cfg = base()
    cfg["friction_cases"]["mu0.25"] = {"law": "constant", "mu": 0.25}
    cfg["analysis"]["finding1"] = {"comparable_to": "mu0.25", "comparable_tolerance": 0.1,
                                   "well_below": ["mu0.7"], "well_below_ratio": 0.5}
    spec = findings_spec(cfg)
    assert spec["comparable_to"] == "mu0.25" and spec["well_below"] == ["mu0.7"]
    assert spec["comparable_tolerance"] == 0.1 and spec["well_below_ratio"] == 0.5
    assert spec["reference"] == "ratedep" and spec["baseline2"] == "mu0.1"
    cfg["analysis"]["reference_case"] = "nope"
    with pytest.raises(ConfigError, match="analysis.reference_case = 'nope'"):
        findings_spec(cfg)


def test_velocity_strengthening_allowed_explicitly():
    cfg = base()
    cfg["friction_cases"]["ratedep"]["mu_fast"] = 0.9
    cfg["friction_cases"]["ratedep"]["allow_mu_fast_above_slow"] = True
    check_config(cfg)


def test_new_case_is_a_config_edit():
    cfg = base()
    cfg["friction_cases"]["mu0.25"] = {"law": "constant", "mu": 0.25}
    cfg["cases"].append("mu0.25")
    check_config(cfg)
    assert semantic_errors(cfg) == []


# ---- through Snakemake: the run stops at parse time, no job is started ----------------------------
SNAKEMAKE = Path(sys.executable).with_name("snakemake")

SNAKE_BAD = [
    ("friction_cases:\n  ratedep:\n    v_low: 0.1\n", "friction_cases.ratedep.v_low = 0.1"),
    ("friction_cases:\n  mu0.1:\n    mu: -0.1\n", "friction_cases.mu0.1.mu = -0.1"),
    ("seeds: [0]\n", "seeds.0 = 0"),
    ("block_sizes:\n  small:\n    dt: 2.0e-5\n", "block_sizes.small.dt = 2e-05 is not allowed; allowed: dt <= 6.9e-06 s"),
    ("loading:\n  displacement: 0.1\n", "displacement < box.flange (= 0.08 m)"),
]


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"snakemake not installed next to {sys.executable}")
@pytest.mark.parametrize("text,fragment", SNAKE_BAD, ids=[f for _, f in SNAKE_BAD])
def test_snakemake_refuses_bad_config(tmp_path, text, fragment):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    p = subprocess.run([str(SNAKEMAKE), "-n", "--cores", "1", "--configfile", str(bad)], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    out = p.stdout + p.stderr
    assert p.returncode != 0, out
    assert fragment in out, out
    assert "CONFIG ERROR" in out
    assert "Building DAG" not in out and "jobid" not in out, "a job was scheduled despite the bad config"
