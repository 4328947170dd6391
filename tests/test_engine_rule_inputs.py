"""The engine rules' inputs cover every file engine/build.sh hashes into its build key (issue 21).

A file that changes the key but is not a rule input (engine/user.whitelist, src_superquadric/patches/*
before the fix: the glob was not recursive) leaves Snakemake with a stale binary after an edit. The
hashed files are found by running build.sh's own `find` commands (OUR_FILES, SQ_FILES), so a folder
added to the key later is covered by this test too; the rule inputs come from the parsed Snakefile.
No engine is run or built.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def hashed_files(name: str) -> set[str]:
    """The files of build.sh's `NAME=$(cd "$REPO" && find ...)`, run in the repository."""
    text = (ROOT / "engine" / "build.sh").read_text()
    m = re.search(rf'^\s*{name}=\$\((cd "\$REPO" && find .*?\| LC_ALL=C sort)\)\s*$', text, re.M | re.S)
    assert m, f"engine/build.sh has no {name}=$(cd \"$REPO\" && find ... | LC_ALL=C sort) any more: update this test"
    cmd = m.group(1).replace("\\\n", " ")
    out = subprocess.run(["bash", "-c", cmd], env={**os.environ, "REPO": str(ROOT)}, capture_output=True,
                         text=True, check=True).stdout
    files = set(out.split())
    assert files, f"{name} is empty"
    return files


@pytest.fixture(scope="module")
def rule_inputs() -> dict:
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    cwd = os.getcwd()
    os.chdir(ROOT)      # the rules glob relative to the working directory, as snakemake runs them
    try:
        with SnakemakeApi(OutputSettings(quiet=True)) as api:
            wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=ROOT / "Snakefile",
                              workdir=ROOT)._workflow
            return {r.name: {str(f) for f in r.input} for r in wf.rules if r.name.startswith("engine")}
    finally:
        os.chdir(cwd)


def test_hashed_files_include_the_known_ones():
    """The extraction from build.sh works (else the coverage test below would compare empty sets)."""
    ours = hashed_files("OUR_FILES")
    assert {"engine/build.sh", "engine/user.whitelist"} <= ours
    assert any(f.startswith("src_contact_model/") for f in ours)
    sq = hashed_files("SQ_FILES")
    assert "engine/superquadric.whitelist" in sq
    assert any(f.startswith("src_superquadric/patches/") for f in sq)


@pytest.mark.parametrize("rule, keys", [("engine", ["OUR_FILES"]),
                                        ("engine_superquadric", ["OUR_FILES", "SQ_FILES"])])
def test_engine_rule_inputs_cover_the_build_key(rule_inputs, rule, keys):
    hashed = set().union(*(hashed_files(k) for k in keys))
    missing = sorted(hashed - rule_inputs[rule])
    assert not missing, (f"rule {rule} (workflow/rules/engine.smk) lacks inputs that engine/build.sh hashes "
                         f"into its key, so editing them leaves a stale binary: {missing}")
