"""The config key engine.integrator (issue 13): schema, cross-check with mpi_ranks, deck variable."""
import copy
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from analysis.setup.config import ConfigError  # noqa: E402
from analysis.setup.checks import check_config  # noqa: E402
from analysis.setup.schema import schema_default  # noqa: E402
from analysis.setup.jobs import pack_vars  # noqa: E402


def base() -> dict:
    return yaml.safe_load((ROOT / "config.yaml").read_text())


def test_default_is_planar_and_reaches_the_decks():
    assert schema_default("engine", "integrator") == "planar"
    cfg = base()
    del cfg["engine"]["integrator"]                      # optional: the schema's default applies
    check_config(cfg)
    assert pack_vars(cfg, "small", 1, "inputs/templates/small_n2_r2")["integrator"] == "planar"
    cfg["engine"]["integrator"] = "multisphere"
    assert pack_vars(cfg, "small", 1, "inputs/templates/small_n2_r2")["integrator"] == "multisphere"


def test_unknown_integrator_is_named():
    cfg = base()
    cfg["engine"]["integrator"] = "rigid"
    with pytest.raises(ConfigError, match="integrator"):
        check_config(cfg)


@pytest.mark.parametrize("integrator, ok", [("planar", False), ("multisphere", True)])
def test_planar_is_serial(integrator, ok):
    cfg = copy.deepcopy(base())
    cfg["engine"]["integrator"] = integrator
    cfg["engine"]["mpi_ranks"] = 2
    if ok:
        check_config(cfg)
    else:
        with pytest.raises(ConfigError, match=r"engine.mpi_ranks = 2 is not allowed with engine.integrator = 'planar'"):
            check_config(cfg)
