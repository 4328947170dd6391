"""Shared test set-up: import paths and the engine binary fixture."""
import sys
from pathlib import Path

import pytest

_REPO = Path(__file__).resolve().parents[1]
for p in (_REPO / "tests", _REPO, _REPO / "engine" / "python"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from liggghts_run import engine_binary  # noqa: E402


@pytest.fixture(scope="session")
def liggghts() -> Path:
    exe = engine_binary()
    if not exe.exists():
        pytest.fail(f"{exe} missing: run `make engine` (the test command builds it)")
    return exe
