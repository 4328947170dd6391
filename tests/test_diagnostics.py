"""Diagnostics of a run (analysis/measures/diagnostics.py) on synthetic signals with known answers."""
import numpy as np
import pytest

from analysis.measures import diagnostics as D
from analysis.measures.two_clouds import EnergyMap, band_fraction, energy_share_above


def test_bump_spacing_from_the_template_grid():
    """Sphere spacing along the long side: (b - d) / (m - 1) with d = 2/3 a for resolution 2, ratio 2."""
    assert D.bump_spacing(0.04, 0.06, 2, 2) == pytest.approx((0.06 - 0.08 / 3) / 3, rel=1e-9)   # 11.1 mm
    # the perimeter layout's own spacing (smooth clumps: 24 spheres of r 10 mm, ratio 4: 5 mm), and none
    # for flat faces
    assert D.bump_spacing(0.04, 0.06, 2, 4, "perimeter", 0.01) == pytest.approx(0.005, rel=1e-9)
    assert np.isnan(D.bump_spacing(0.04, 0.06, 2, 2, block_model="superquadric"))
    assert D.bump_spacing(0.02, 0.03, 2, 2) == pytest.approx((0.03 - 0.04 / 3) / 3, rel=1e-9)   # 5.56 mm


def test_welch_finds_the_bump_wavenumber_and_keeps_the_variance():
    """F = 50 + 3 sin(2 pi d / 11.1 mm) + trend + noise: peak within half a bin of 90 cycles/m,
    power in the bump band >= 80 %, integral of the psd = variance 4.5 N^2 (+-5 %)."""
    rng = np.random.default_rng(0)
    d = np.linspace(0, 0.06, 6001)
    f = 50 + 200 * d + 3 * np.sin(2 * np.pi * d / 0.0111) + rng.normal(0, 0.1, d.size)
    k, psd = D.welch_spectrum(d, f, 0.004, 0.06, 0.03)
    assert abs(D.spectral_peak(k, psd) - 1 / 0.0111) <= 0.5 * (k[1] - k[0]) + 1e-9
    assert D.band_power_share(k, psd, 1 / 0.0111, 0.4) > 0.8
    assert psd[1:].sum() * (k[1] - k[0]) == pytest.approx(4.5 + 0.01, rel=0.05)


def test_welch_white_noise_has_no_bump():
    rng = np.random.default_rng(1)
    d = np.linspace(0, 0.06, 6001)
    k, psd = D.welch_spectrum(d, rng.normal(0, 1, d.size), 0.0, 0.06, 0.03)
    assert D.band_power_share(k, psd, 90.0, 0.2) < 0.05


def test_energy_shares():
    x = np.linspace(0, 0.06, 61)
    fr, vi, pl = 2 * x, 0.5 * x, 0.0 * x
    assert D.viscous_share(x, fr, vi, pl, 0.004, 0.06) == pytest.approx(0.2)
    diss = np.where(x < 0.004, 100 * x, 0.4 + 10 * (x - 0.004))    # 0.4 J before 4 mm, 0.56 J after
    assert D.startup_share(x, diss, 0.004) == pytest.approx(0.4 / 0.96)
    ve, fe = np.linspace(-3, 0, 4), np.array([0.0, 1.0])
    m = EnergyMap(ve, fe, np.array([[1.0], [1.0], [2.0]]))
    assert energy_share_above(m, 0.1) == pytest.approx(0.5)
    stick = EnergyMap(ve, fe, np.array([[0.9], [0.1], [0.0]]))
    assert band_fraction(stick, m, 1e-3, 1e-2) == pytest.approx(0.9)


def test_start_up():
    d = np.linspace(0, 0.06, 601)
    lid = 0.42 - 0.014 * (1 - np.exp(-d / 0.001))
    ke = 0.2 * np.exp(-((d - 0.001) / 0.0005) ** 2)
    s = D.start_up(d, lid, ke, 0.004)
    assert s.lid_drop == pytest.approx(0.014 * (1 - np.exp(-4)), rel=1e-3)
    assert s.ke_peak == pytest.approx(0.2, rel=1e-3) and s.ke_peak_displacement == pytest.approx(0.001)
    assert s.ke_at_window < 1e-6
