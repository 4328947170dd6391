"""Block templates from config: tools/make_templates.py with its defaults still writes the committed
inputs/templates/* byte for byte, and width, height, density and orientations given on its command
line (the pipeline passes them from config.yaml) reach the files."""
import filecmp
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis import cli
from analysis.setup.config import block_geometry

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "make_templates.py"


def test_defaults_reproduce_committed_templates(tmp_path):
    subprocess.run([sys.executable, str(TOOL), "--out", str(tmp_path), "--n", "2", "3"], check=True,
                   capture_output=True)
    committed = ROOT / "inputs" / "templates"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in committed.iterdir())
    for d in committed.iterdir():
        names = sorted(p.name for p in d.iterdir())
        assert sorted(p.name for p in (tmp_path / d.name).iterdir()) == names, d
        # shallow=False: compare contents, not stat signatures
        _, mismatch, errors = filecmp.cmpfiles(d, tmp_path / d.name, names, shallow=False)
        assert mismatch == [] and errors == [], (d, mismatch, errors)


def test_config_values_reach_the_templates(tmp_path):
    out = tmp_path / "tiny"
    assert cli.main(["templates", "--tool", str(TOOL), "--size", "tiny", "--n", "2", "--ratio", "2",
                     "--width", "0.01", "--height", "0.015", "--density", "900", "--orientations", "6",
                     "--out", str(out)]) == 0
    tin = (out / "templates.in").read_text()
    assert tin.count("particletemplate/multisphere") == 6
    assert "density constant 900 " in tin and "numberbased ${dist_seed} 6 " in tin
    assert sorted(p.name for p in out.glob("rot*.txt")) == [f"rot{k:02d}.txt" for k in range(6)]
    info = {ln.split()[1]: float(ln.split()[3]) for ln in (out / "info.in").read_text().splitlines()
            if ln.startswith("variable")}
    assert info["blk_a"] == 0.01 and info["blk_b"] == 0.015
    assert info["blk_mass"] == pytest.approx(900 * 0.01 * 0.015 * info["blk_t"], rel=1e-9)
    # 6 orientations 30 degrees apart: rot01 is rot00 turned by 30 degrees
    r0, r1 = np.loadtxt(out / "rot00.txt"), np.loadtxt(out / "rot01.txt")
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    assert np.allclose(r1[:, 0], c * r0[:, 0] - s * r0[:, 1], atol=1e-12)
    # the config checks see the same geometry the tool writes
    cfg = {"block_sizes": {"tiny": {"width": 0.01, "height": 0.015, "resolution": 2, "ratio": 2}},
           "box": {"thickness": 0.0}, "material": {"density": 900.0}}
    g = block_geometry(cfg, "tiny")
    assert g["mass"] == pytest.approx(info["blk_mass"], rel=1e-9) and g["nsph"] == info["blk_nsph"]


def test_unknown_size_needs_width_and_height(tmp_path):
    p = subprocess.run([sys.executable, str(TOOL), "--size", "tiny", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "give --width and --height" in p.stderr


def test_templates_rule_passes_config(tmp_path):
    """The Snakemake templates rule hands every block value of config.yaml to the tool."""
    import yaml

    snakemake = Path(sys.executable).with_name("snakemake")
    if not snakemake.exists():
        pytest.skip("no snakemake")
    over = tmp_path / "x.yaml"
    over.write_text(yaml.safe_dump({
        "block_sizes": {"tiny": {"width": 0.01, "height": 0.015, "resolution": 2, "ratio": 2, "dt": 2.5e-6,
                                 "orientations": 6}},
        "material": {"density": 900.0}, "sizes": ["tiny"]}))
    p = subprocess.run([str(snakemake), "results/templates/tiny/templates.in", "-n", "-p", "--cores", "1",
                        "--forceall", "--configfile", str(over)], cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "--size tiny" in p.stdout and "--width 0.01 --height 0.015 --density 900.0 --orientations 6" in p.stdout, p.stdout


def test_superquadric_volume_and_area_limits():
    """analysis.setup.geometry's superquadric formulas against their closed forms: blockiness 2 is the
    ellipsoid (4/3 pi abc) and the ellipse (pi a b / 4 of the full sides); n -> infinity the box and
    the rectangle; and the block's mass is rho x area x t for any n (the density makes it so)."""
    import math
    from analysis.setup.geometry import superellipse_area, superquadric_props, superquadric_volume
    assert superquadric_volume(0.03, 0.02, 0.01, 2.0) == pytest.approx(4 / 3 * math.pi * 0.03 * 0.02 * 0.01, rel=1e-12)
    assert superellipse_area(0.04, 0.06, 2.0) == pytest.approx(math.pi * 0.02 * 0.03, rel=1e-12)
    assert superquadric_volume(0.03, 0.02, 0.01, 1e4) == pytest.approx(8 * 0.03 * 0.02 * 0.01, rel=1e-3)
    assert superellipse_area(0.04, 0.06, 1e4) == pytest.approx(0.04 * 0.06, rel=1e-3)
    for n in (4.0, 8.0, 10.0):
        sp = superquadric_props(0.04, 0.06, 0.0, 917.0, n)
        assert sp["t"] == pytest.approx(0.08 / 3, rel=1e-12)          # the grid clump's d: 2/3 of the short side
        assert sp["density"] * sp["volume"] == pytest.approx(917.0 * sp["area"] * sp["t"], rel=1e-12)
        assert sp["area"] < 0.04 * 0.06 and math.hypot(0.02, 0.03) > sp["top"] > 0.03
    with pytest.raises(ValueError, match="blockiness = 12"):
        superquadric_props(0.04, 0.06, blockiness=12.0)
