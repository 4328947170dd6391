"""Config validation: a table of bad values, each rejected with a message naming key, value and
what is allowed; through Snakemake, a bad config stops the run before any job."""
import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.config import ConfigError, check_config, merge_configs, semantic_errors  # noqa: E402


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


DELETE = object()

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
    ("block_sizes/large/dt", 1e-3, ["block_sizes.large.dt", "0.001", "<= 0.0001"]),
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
]


@pytest.mark.parametrize("key,value,fragments", BAD, ids=[f"{k}={v!r}" for k, v, _ in BAD])
def test_bad_value_is_named(key, value, fragments):
    cfg = setk(base(), key, value if value is DELETE else copy.deepcopy(value))
    with pytest.raises(ConfigError) as ei:
        check_config(cfg)
    msg = str(ei.value)
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in message:\n{msg}"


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
