"""Shared test set-up: the engine binary fixture and the tier markers' rule.

Tiers (pytest.ini declares them; the Makefile selects them):
  unmarked   unit tests, seconds, no engine            -> `make test-fast`
  engine     runs our LIGGGHTS build on tiny decks
  slow       longer engine checks
  campaign   runs the Snakemake DAG end to end
  slurm      runs the CI campaign through a single-node SLURM cluster it starts (tests/test_slurm.py)
`analysis` and `iceshear_engine` are imported from the installed package (pip install -e .); the helper
module tests/liggghts_run.py is found through pytest.ini's `pythonpath`.
"""
from pathlib import Path

import pytest

from liggghts_run import engine_binary

TIERS = ("engine", "slow", "campaign", "slurm")

# lines a test wants in the run's output whether it passes or fails (measured times, comparisons):
# `config.stash[MEASURED].append(line)`; printed in a "measured" section at the end of the run
MEASURED = pytest.StashKey[list]()


def pytest_configure(config):
    config.stash[MEASURED] = []


# under pytest-xdist (`make test` runs workers) each worker has its own stash: a worker hands its lines
# to the controller, which prints them all
def pytest_sessionfinish(session):
    out = getattr(session.config, "workeroutput", None)
    if out is not None:
        out["measured"] = list(session.config.stash.get(MEASURED, []))


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    node.config.stash[MEASURED].extend(getattr(node, "workeroutput", {}).get("measured", []))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    lines = config.stash.get(MEASURED, [])
    if lines:
        terminalreporter.section("measured")
        for line in lines:
            terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def liggghts() -> Path:
    exe = engine_binary()
    if not exe.exists():
        pytest.fail(f"{exe} missing: run `make engine` (the test command builds it)")
    return exe


def pytest_collection_modifyitems(config, items):
    # a test that asks for the engine must carry a tier marker, so `make test-fast` never runs it
    for item in items:
        if "liggghts" in getattr(item, "fixturenames", ()) and not any(item.get_closest_marker(t) for t in TIERS):
            raise pytest.UsageError(f"{item.nodeid} uses the engine but has no engine/slow/campaign/slurm marker")
