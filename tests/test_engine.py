"""The engine: our LIGGGHTS build, its patches, its cache, and agreement with Debian's binary."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tarfile
from pathlib import Path

import pytest

from liggghts_run import DECKS, REPO, run_deck, thermo_blocks

pytestmark = pytest.mark.engine

STOCK = Path("/usr/bin/liggghts")
PATCHES = sorted((REPO / "engine" / "patches").glob("*.patch"))


def engine_prefix() -> Path:
    return (REPO / "engine" / "src.current").resolve().parent


def test_help_names_our_sub_models(liggghts):
    out = subprocess.run([str(liggghts), "-h"], capture_output=True, text=True, errors="replace").stdout
    normal = out.split("* Normal models for pair gran:")[1].split("* Tangential")[0]
    tangential = out.split("* Tangential models for pair gran:")[1].split("* Cohesion")[0]
    assert re.search(r"\bevp\b", normal)
    assert re.search(r"\brate_dependent\b", tangential)
    assert "contact/energy" in out


def test_our_combinations_are_whitelisted(liggghts):
    # the fast templated path exists only for whitelisted combinations
    style = (REPO / "engine" / "src.current" / "style_contact_model.h").read_text()
    for line in (REPO / "engine" / "user.whitelist").read_text().splitlines():
        if line.strip():
            assert line.strip() in style


def test_stock_tutorial_same_thermo_as_debian_binary(liggghts, tmp_path):
    if not STOCK.exists():
        pytest.fail(f"{STOCK} missing: tools/setup.sh installs Debian's liggghts package")
    ours = thermo_blocks(run_deck(DECKS / "stock_packing.in", tmp_path / "ours"))
    stock = thermo_blocks(run_deck(DECKS / "stock_packing.in", tmp_path / "stock", binary=STOCK))
    assert len(ours) == len(stock) == 3
    for a, b in zip(ours, stock):
        assert a.keys() == b.keys()
        for col in a:
            # same source, same compiler family: the printed thermo agrees to its 6 digits
            assert a[col] == pytest.approx(b[col], rel=1e-6, abs=1e-12), col


def _pristine_tree(tmp_path: Path) -> Path:
    prefix = engine_prefix()
    src_sha = (prefix / "SOURCE_SHA256").read_text().strip()
    cache = Path(os.environ.get("ICESHEAR_CACHE", Path.home() / ".cache" / "iceshear"))
    tarball = cache / "src" / "liggghts_3.8.0+repack1.orig.tar.xz"
    if os.environ.get("LIGGGHTS_SRC"):
        tarball = Path(os.environ["LIGGGHTS_SRC"])
    if tarball.is_dir():
        return tarball
    digest = subprocess.run(["sha256sum", str(tarball)], capture_output=True, text=True).stdout.split()[0]
    assert digest == src_sha, "the engine was built from another source than the cached tarball"
    with tarfile.open(tarball) as tf:
        tf.extractall(tmp_path)
    (top,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    return top


def test_patches_are_applied_by_the_build(tmp_path):
    """Build tree == pristine source + engine/patches applied now, file by file."""
    pristine = _pristine_tree(tmp_path / "pristine")
    patched = tmp_path / "patched"
    shutil.copytree(pristine / "src", patched / "src")
    touched = []
    for p in PATCHES:
        subprocess.run(["patch", "-d", str(patched), "-p1", "--batch", "--silent", "-i", str(p)], check=True)
        touched += [line.split()[1].split("/", 1)[1] for line in p.read_text().splitlines()
                    if line.startswith("+++ ")]
    assert touched, "no patches found"
    built = REPO / "engine" / "src.current"
    for rel in touched:
        name = Path(rel).name
        assert (built / name).read_bytes() == (patched / rel).read_bytes(), f"{name} differs from patched"
        assert (built / name).read_bytes() != (pristine / rel).read_bytes(), f"{name} is unpatched"
    # and our sub-models are compiled from the files in src_contact_model/
    for f in (REPO / "src_contact_model").iterdir():
        assert (built / f.name).read_bytes() == f.read_bytes(), f.name


def test_rebuild_with_nothing_changed_is_a_cache_hit(liggghts):
    out = subprocess.run(["bash", str(REPO / "engine" / "build.sh")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "up to date" in out.stderr and "compile" not in out.stderr


def test_bad_liggghts_src_is_a_clear_error(tmp_path):
    env = dict(os.environ, LIGGGHTS_SRC=str(tmp_path / "nowhere"), ICESHEAR_CACHE=str(tmp_path / "cache"))
    out = subprocess.run(["bash", str(REPO / "engine" / "build.sh")], capture_output=True, text=True, env=env)
    assert out.returncode != 0
    assert "LIGGGHTS_SRC" in out.stderr and "does not exist" in out.stderr


def test_tampered_tarball_is_rejected(tmp_path):
    cache = tmp_path / "cache"
    (cache / "src").mkdir(parents=True)
    (cache / "src" / "liggghts_3.8.0+repack1.orig.tar.xz").write_bytes(b"not the real tarball")
    env = dict(os.environ, ICESHEAR_CACHE=str(cache))
    out = subprocess.run(["bash", str(REPO / "engine" / "build.sh")], capture_output=True, text=True, env=env)
    assert out.returncode != 0
    assert "SHA-256" in out.stderr and "c18721d9" in out.stderr
