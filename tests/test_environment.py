"""The project's Python entry points never fall back to the python3/pip on PATH.

A fresh machine's PATH python3 is not our environment (it has no numpy): every Python subprocess of a
test, tool or rule must use the environment's interpreter (sys.executable). These tests put a fake
`python3`/`python`/`pip`/`pip3` first on PATH that records that it was called and fails, then run the
entry points for real. Unit tier (seconds, no engine).
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
BARE = ("python3", "python", "pip", "pip3")


@pytest.fixture()
def poisoned_path(tmp_path):
    """(env, calls file): PATH starts with fakes of python3/python/pip/pip3 that log and exit 97."""
    fake = tmp_path / "fakebin"
    fake.mkdir()
    calls = tmp_path / "bare_calls.txt"
    for name in BARE:
        f = fake / name
        f.write_text(f'#!/bin/sh\necho "{name} $*" >> "{calls}"\nexit 97\n')
        f.chmod(0o755)
    env = dict(os.environ, PATH=f"{fake}{os.pathsep}{os.environ.get('PATH', '')}")
    env.pop("PYTHONPATH", None)
    return env, calls


def check(proc, calls: Path):
    assert not calls.exists(), f"a bare interpreter was called: {calls.read_text()}"
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


def test_fake_python3_is_what_path_finds(poisoned_path):
    env, calls = poisoned_path
    # the fixture works: a bare call is caught (so the checks below can fail)
    p = subprocess.run(["python3", "-c", "import numpy"], env=env, capture_output=True, text=True)
    assert p.returncode == 97 and calls.exists()


def test_tools_run_with_project_interpreter(poisoned_path, tmp_path):
    env, calls = poisoned_path
    out = tmp_path / "templates"
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "make_templates.py"), "--out", str(out), "--n", "2"],
                       env=env, capture_output=True, text=True, timeout=120)
    check(p, calls)
    assert list(out.glob("*/templates.in"))
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_contact.py"), "--help"], env=env,
                       capture_output=True, text=True, timeout=60)
    check(p, calls)
    # the console script of the installed package
    exe = Path(sys.executable).with_name("iceshear")
    assert exe.exists(), "pip install -e . should install the `iceshear` console script"
    p = subprocess.run([str(exe), "--help"], env=env, capture_output=True, text=True, timeout=60)
    check(p, calls)


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_workflow_rule_runs_with_project_interpreter(poisoned_path, tmp_path):
    """A real rule (templates: a Python job) runs through Snakemake with the poisoned PATH."""
    env, calls = poisoned_path
    work = tmp_path / "repo"
    ign = shutil.ignore_patterns(".git", "results", ".venv", ".snakemake", "__pycache__", ".pytest_cache",
                                 "bin", "lib", "*.egg-info")
    shutil.copytree(ROOT, work, ignore=ign)
    p = subprocess.run([str(SNAKEMAKE), "results/templates/small/templates.in", "--cores", "1",
                        "--configfile", "config/ci.yaml"], cwd=work, env=env,
                       capture_output=True, text=True, timeout=300)
    check(p, calls)
    assert (work / "results" / "templates" / "small" / "templates.in").exists()


# a subprocess argument list or shell string that starts a bare interpreter
_BARE_CALL = re.compile(r"""(\[\s*["'](python3?|pip3?)["']|["'](python3?|pip3?) -m |^\s*(python3?|pip3?) \S)""")


def test_no_bare_interpreter_in_sources():
    """Static companion of the runs above, for code paths they do not reach."""
    bad = []
    files = [*ROOT.glob("tests/*.py"), *ROOT.glob("tools/*.py"), *ROOT.glob("analysis/**/*.py"),
             *ROOT.glob("workflow/rules/*.smk"), ROOT / "Snakefile", ROOT / "Makefile"]
    for f in files:
        if f.name == Path(__file__).name:
            continue
        for k, line in enumerate(f.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if _BARE_CALL.search(code):
                bad.append(f"{f.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not bad, "bare python3/pip calls:\n" + "\n".join(bad)
