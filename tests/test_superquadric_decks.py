"""The shear-box decks with flat-faced superquadric blocks (block_model superquadric, docs/decks.md
"Block models", docs/superquadric.md): inputs/pack.in + inputs/shear.in on the CI box (L 0.2 m,
H 0.13 m, small blocks, ~38 blocks) with bin/liggghts-superquadric, against the answers the clump decks
are tested against (tests/test_decks.py): all blocks inserted and kept, exact planarity, the block mass
of the template, the lid load on the pile, the energy books (to the clumps' 1 %); and the deck's errors for a model that
does not match the templates or the engine. Pack ~12 s, shear (4 mm) ~7 s on one core.
"""
from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from liggghts_run import REPO, shear_energy_books

pytestmark = pytest.mark.engine

SQ = Path(os.environ.get("ICESHEAR_LIGGGHTS_SQ", REPO / "bin" / "liggghts-superquadric"))
PLAIN = Path(os.environ.get("ICESHEAR_LIGGGHTS", REPO / "bin" / "liggghts"))
CI = {"L": 0.2, "H": 0.13, "size": "small"}
RHO = 917.0


def deck(exe: Path, name: str, out: Path, variables: dict, check: bool = True) -> str:
    out.mkdir(parents=True, exist_ok=True)
    cmd = [str(exe), "-in", str(REPO / "inputs" / name), "-var", "root", str(REPO), "-log", str(out / f"log.{name}")]
    for k, v in {**CI, **variables}.items():
        cmd += ["-var", k, str(v)]
    p = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=900)
    text = p.stdout.decode(errors="replace")
    if check:
        assert p.returncode == 0 and "ERROR" not in text, text[-3000:]
    return text


def info_vars(tdir: Path) -> dict:
    return {l.split()[1]: float(l.split()[3]) for l in (tdir / "info.in").read_text().splitlines()
            if l.startswith("variable")}


def last_dump(path: Path) -> dict:
    lines = path.read_text().splitlines()
    i = max(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    a = np.array([[float(x) for x in l.split()] for l in lines[i + 1:] if l.strip()])
    return {c: a[:, k] for k, c in enumerate(cols)}


@pytest.fixture(scope="module")
def sq(tmp_path_factory):
    if not SQ.exists():
        pytest.fail(f"{SQ} missing: run `make engine-superquadric` (make test builds it)")
    base = tmp_path_factory.mktemp("sqdecks")
    subprocess.run([sys.executable, str(REPO / "tools" / "make_templates.py"), "--size", "small",
                    "--block-model", "superquadric", "--out", str(base)], check=True, stdout=subprocess.PIPE)
    tdir = base / "small_sq8"
    v = {"block_model": "superquadric", "tdir": tdir, "seed": 1}
    pack, shear = base / "pack", base / "shear"
    out_pack = deck(SQ, "pack.in", pack, {**v, "pack_dir": pack})
    deck(SQ, "shear.in", shear, {**v, "pack_dir": pack, "run_dir": shear, "mu": "ratedep", "d_shear": 0.004,
                                 "hist_win": 0})
    with open(pack / "pack_info.csv") as f:
        info = next(csv.DictReader(f))
    ts = np.genfromtxt(shear / "timeseries.csv", delimiter=",", names=True)
    return dict(base=base, tdir=tdir, pack=pack, shear=shear, info=info, ts=ts, out_pack=out_pack, v=v)


def test_superquadric_template_mass_is_rho_area_thickness(sq):
    """make_templates' density gives each block the mass rho x superellipse area x t (module docstring of
    analysis/setup/geometry.py); the engine computes the mass from its 3D volume. Exact in the engine (1e-15
    printed with mass[1]); the dump has 6 significant digits, so 1e-5 here."""
    iv = info_vars(sq["tdir"])
    a, b, t, n = iv["blk_a"], iv["blk_b"], iv["blk_t"], iv["blk_n"]
    area = a * b * math.gamma(1 + 1 / n) ** 2 / math.gamma(1 + 2 / n)
    assert iv["blk_mass"] == pytest.approx(RHO * area * t, rel=1e-9)
    d = last_dump(sq["pack"] / "dump" / "pack_final.dump")
    blocks = d["type"] == 1
    np.testing.assert_allclose(d["mass"][blocks], iv["blk_mass"], rtol=1e-5)
    # the lid: the clump lid's mass rho L_lid d_lid t (L_lid = L - 2 lid_gap)
    L_lid = CI["L"] - 2 * 0.001
    np.testing.assert_allclose(d["mass"][d["type"] == 2], RHO * L_lid * iv["blk_d"] * t, rtol=1e-5)


def test_superquadric_pack_keeps_every_block_planar(sq):
    info = sq["info"]
    nb = int(info["nblocks"])
    assert f"PACK inserted {nb} of {nb} blocks" in sq["out_pack"]
    assert 25 <= nb <= 45, info
    d = last_dump(sq["pack"] / "dump" / "pack_final.dump")
    assert (d["type"] == 1).sum() == nb and (d["type"] == 2).sum() == 1 == int(info["nlid"])
    # planar: z at the insertion's round-off (region |z| <= 1e-14), rotation about z only
    assert np.abs(d["z"]).max() < 1e-12
    assert np.all(d["quat2"] == 0.0) and np.all(d["quat3"] == 0.0)
    np.testing.assert_allclose(d["quat1"] ** 2 + d["quat4"] ** 2, 1.0, rtol=2e-6)   # 6 printed digits
    # orientations are spread (the random spin at insertion), not all at the template's zero angle
    ang = np.degrees(2 * np.arctan2(d["quat4"], d["quat1"]))[d["type"] == 1] % 180.0
    assert np.std(ang) > 20.0, ang
    # the blocks' shape is the template's (long side on x in the body frame), blockiness n
    iv = info_vars(sq["tdir"])
    np.testing.assert_allclose(d["shapex"][d["type"] == 1], iv["blk_b"] / 2, rtol=1e-5)   # 6 digits
    np.testing.assert_allclose(d["shapey"][d["type"] == 1], iv["blk_a"] / 2, rtol=1e-5)
    assert np.all(d["blockiness1"] == iv["blk_n"])
    # the lid's angle in pack_info is the quaternion's (compute planar/angle)
    lid = d["type"] == 2
    assert float(info["lid_angle"]) == pytest.approx(float(2 * np.arctan2(d["quat4"][lid], d["quat1"][lid])[0]),
                                                     abs=1e-5)


def test_superquadric_lid_load_and_planarity_in_shear(sq):
    """The lid's contact force on the pile is F_lid = sigma_n L t at rest (first 1 ms after
    re-consolidation, KE < ke_tol): fix gravity adds the lid's weight to its atom's force, which
    shear.in takes out (lid_fg). 1e-3: the lid is at rest to KE ~1e-8 J; measured 1e-4."""
    ts, F_lid = sq["ts"], float(sq["info"]["F_lid"])
    assert ts["normal_force"][0] == pytest.approx(F_lid, rel=1e-3)
    assert ts["max_abs_z"].max() < 1e-12
    assert ts["max_abs_wx"].max() == 0.0 and ts["max_abs_wy"].max() == 0.0
    assert ts["displacement"][-1] == pytest.approx(0.004, abs=1e-9)
    assert (sq["shear"] / "DONE").exists() and (sq["shear"] / "histogram_pairs.csv").exists()


def test_superquadric_energy_budget_closes(sq):
    """The books of tests/test_decks.py::test_energy_budget_closes, to the clumps' 1 %. Measured +0.06 %
    (before src_superquadric/patches/0001, missed contacts that were found late and deep put energy in:
    -0.8 % here, -14 % on the full-size box; docs/superquadric.md)."""
    ts, F_lid = sq["ts"], float(sq["info"]["F_lid"])
    w, closure = shear_energy_books(ts, F_lid)
    assert w[-1] > 0
    assert abs(closure[-1]) <= 0.01 * w[-1], (closure[-1], w[-1])


def test_block_model_must_match_templates_and_engine(sq, tmp_path):
    """Clear errors before anything runs: an unknown model, a model other than the templates', and
    superquadric blocks on the plain engine."""
    out = deck(SQ, "pack.in", tmp_path / "a", {**sq["v"], "block_model": "cube", "pack_dir": tmp_path / "a"},
               check=False)
    assert "ERROR: block_model = cube is not allowed (allowed: clump" in out
    out = deck(SQ, "pack.in", tmp_path / "b", {**sq["v"], "block_model": "clump", "pack_dir": tmp_path / "b"},
               check=False)
    assert "ERROR: block_model = clump, but tdir" in out and "holds superquadric templates" in out
    if PLAIN.exists():
        out = deck(PLAIN, "pack.in", tmp_path / "c", {**sq["v"], "pack_dir": tmp_path / "c"}, check=False)
        assert "ERROR: block_model = superquadric needs the superquadric engine build" in out
    for d in ("a", "b", "c"):
        assert not (tmp_path / d / "pack.restart").exists()


def test_shear_refuses_a_packing_of_another_contact_moment_model(sq, tmp_path):
    """sq_rolling sets the restart's contact-history layout: a shear with another value than its packing
    is refused by the packing record (LIGGGHTS itself would stop later, naming only its history model)."""
    r = tmp_path / "run"
    out = deck(SQ, "shear.in", r, {**sq["v"], "pack_dir": sq["pack"], "run_dir": r, "mu": "0.4",
                                    "sq_rolling": "off"}, check=False)
    assert "ERROR: packing" in out and "was made with sq_rolling=face, this shear has sq_rolling=off" in out
    out = deck(SQ, "shear.in", r, {**sq["v"], "pack_dir": sq["pack"], "run_dir": r, "mu": "0.4",
                                    "sq_rolling": "none"}, check=False)
    assert "ERROR: sq_rolling = none is not allowed (allowed: face" in out
