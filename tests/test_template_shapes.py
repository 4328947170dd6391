"""Smoother clumps of the template generator (analysis/setup/templates.py: --layout perimeter, --ratio,
--corner-radius) and the analytic shape of every template (area error, bump height, nesting angle,
sphere count) against direct geometry."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.setup.config import block_geometry
from analysis.setup.geometry import block_props, grid, shape_error, shape_metrics

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "make_templates.py"
LARGE = (0.04, 0.06)
CASES = [("grid", 2, 2.0, 0.0), ("grid", 3, 2.0, 0.0), ("grid", 2, 1.5, 0.0),
         ("perimeter", 2, 4.0, 0.010), ("perimeter", 2, 4.0, 0.005), ("perimeter", 2, 3.0, 0.008)]


def props(layout, n, ratio, rc):
    return block_props(*LARGE, n, ratio, 0.0, 917.0, layout, rc)


@pytest.mark.parametrize("layout,n,ratio,rc", CASES)
def test_outline_area_matches_a_raster(layout, n, ratio, rc):
    # the raster's error is first order in the cell size (cells cut by the outline, ~1e-3 of the area
    # at 2500 cells along the long side, halving when the cells halve): Richardson's extrapolation
    # 2 A(2h) - A(h) of rasters at 1500 and 3000 cells leaves < 1e-4 (measured 2e-5), tolerance 2e-4
    bp = props(layout, n, ratio, rc)
    sm = shape_metrics(*LARGE, bp["d"], bp["n"], bp["m"], bp["s_a"], bp["s_b"])
    a1, *_ = shape_error(*LARGE, bp["pts"], bp["d"], res=1500)
    a2, *_ = shape_error(*LARGE, bp["pts"], bp["d"], res=3000)
    block = LARGE[0] * LARGE[1]
    assert sm["area_outline"] / block == pytest.approx((2 * a2 - a1) / block, abs=2e-4)


def test_today_s_clump_numbers():
    # the numbers for the large 2 x 4 clump: d = 2/3 of the short side, corner radius 1/3,
    # 8 % of the area lost (analytic -8.10 %; the old raster of 2000 cells said -8.23 %)
    bp = props("grid", 2, 2.0, 0.0)
    sm = shape_metrics(*LARGE, bp["d"], bp["n"], bp["m"], bp["s_a"], bp["s_b"])
    assert bp["nsph"] == 8 and bp["d"] == pytest.approx(2 / 3 * 0.04)
    assert sm["corner_radius"] == pytest.approx(0.04 / 3) and sm["area_error"] == pytest.approx(-0.0810, abs=5e-4)
    assert sm["spacing_long"] == pytest.approx(0.0111111, rel=1e-5) and sm["notch_short"] == pytest.approx(1.786e-3, rel=1e-3)


@pytest.mark.parametrize("ratio", [1.0, 1.5, 2.0, 3.0])
def test_perimeter_of_a_two_row_clump_is_the_grid(ratio):
    g, p = props("grid", 2, ratio, 0.0), props("perimeter", 2, ratio, 0.0)
    assert np.allclose(g["pts"], p["pts"], rtol=0, atol=1e-15) and g["d"] == p["d"]


@pytest.mark.parametrize("ratio,rc", [(4.0, 0.010), (4.0, 0.005), (3.0, 0.008), (2.0, 0.0025), (6.0, 0.02)])
def test_perimeter_layout_geometry(ratio, rc):
    a, b = LARGE
    bp = props("perimeter", 2, ratio, rc)
    pts, d, n, m = bp["pts"], bp["d"], bp["n"], bp["m"]
    assert d == pytest.approx(2 * rc)
    assert bp["nsph"] == len(pts) == (2 * (n + m) - 4 if n > 1 else m)
    # the union's bounding box is exactly b x a; the spheres lie on the ring of centres only
    assert pts[:, 0].min() - d / 2 == pytest.approx(-b / 2) and pts[:, 0].max() + d / 2 == pytest.approx(b / 2)
    assert pts[:, 1].min() - d / 2 == pytest.approx(-a / 2) and pts[:, 1].max() + d / 2 == pytest.approx(a / 2)
    on_ring = (np.isclose(np.abs(pts[:, 0]), b / 2 - d / 2) | np.isclose(np.abs(pts[:, 1]), a / 2 - d / 2))
    assert on_ring.all()
    # spacing at most d / ratio along both sides, and the largest that is
    assert bp["s_b"] <= d / ratio * (1 + 1e-12) and bp["s_a"] <= d / ratio * (1 + 1e-12)
    assert (b - d) / (m - 2) > d / ratio and (n <= 2 or (a - d) / (n - 2) > d / ratio)


@pytest.mark.parametrize("d,s", [(0.0267, 0.0111), (0.02, 0.005), (0.01, 0.0025), (0.02, 0.02)])
def test_bump_height_and_nesting_angle_of_a_sliding_sphere(d, s):
    # a disc of diameter d slid over a row of equal discs s apart, always touching: the height of its
    # centre is max_j sqrt(d^2 - (x - x_j)^2); bump = max - min of it, and at the lowest point (the
    # notch) the contact normal is tilted from the vertical by the nesting angle
    xj = s * np.arange(-3, 4)
    x = np.linspace(0, s, 20001)
    h = np.sqrt(np.clip(d * d - (x[:, None] - xj[None, :]) ** 2, 0, None)).max(axis=1)
    sm = shape_metrics(0.04, 0.06, d, 2, 4, s, s)
    assert sm["bump_long"] == pytest.approx(h.max() - h.min(), rel=1e-6)
    i = int(np.argmin(h))
    tilt = math.degrees(math.atan2(min(abs(x[i] - xj)), h[i]))
    assert sm["nesting_deg_long"] == pytest.approx(tilt, abs=1e-3)


def test_the_tool_writes_a_perimeter_template_and_prints_its_shape(tmp_path):
    p = subprocess.run([sys.executable, str(TOOL), "--size", "large", "--layout", "perimeter", "--corner-radius",
                        "0.01", "--ratio", "4", "--out", str(tmp_path)], capture_output=True, text=True, check=True)
    out = tmp_path / "large_pc10mm_r4"
    info = {ln.split()[1]: float(ln.split()[3]) for ln in (out / "info.in").read_text().splitlines()
            if ln.startswith("variable")}
    assert info["blk_nsph"] == 24 and info["blk_d"] == pytest.approx(0.02)
    assert len(np.loadtxt(out / "rot00.txt")) == 24
    tin = (out / "templates.in").read_text()
    assert tin.count("nspheres 24 ") == 12 and "--layout perimeter --corner-radius 0.01" in tin
    for word in ("area error", "bump height", "nesting angle", "24 spheres"):
        assert word in p.stdout, (word, p.stdout)
    assert (out / "shape.txt").read_text().count("\n") == 2


@pytest.mark.parametrize("args,msg", [
    (["--layout", "perimeter", "--corner-radius", "0.03"], "allowed: 0 < d <= the short side"),
    (["--corner-radius", "0.005"], "with layout perimeter"),
    (["--ratio", "0.8"], "ratio >= 1"),
])
def test_bad_shape_options_are_refused(tmp_path, args, msg):
    p = subprocess.run([sys.executable, str(TOOL), "--size", "large", *args, "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode != 0 and msg in p.stderr, p.stderr
    assert not any(tmp_path.iterdir())


def test_config_checks_see_the_layout():
    cfg = {"block_sizes": {"large": {"width": 0.04, "height": 0.06, "resolution": 2, "ratio": 4,
                                     "layout": "perimeter", "corner_radius": 0.01}},
           "box": {"thickness": 0.0}, "material": {"density": 917.0}}
    g = block_geometry(cfg, "large")
    assert g["nsph"] == 24 and g["d"] == pytest.approx(0.02) and g["layout"] == "perimeter"
