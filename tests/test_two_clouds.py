"""Unit tests of analysis/measures/two_clouds.py (the 2D test of finding 3) on synthetic energy maps.

Maps are built on the engine's default grid (log v: -9..0 in 90 bins of 0.1 decade; log F: -3..4 in
70 bins) from Gaussian clouds with known energies, so each verdict is known in advance.
"""
import numpy as np
import pandas as pd
import pytest

from analysis.measures.two_clouds import (EnergyMap, energy_map, energy_share_below, key_saddles, local_maxima,
                                          rebin, two_clouds, two_clouds_at_two_widths)

VE = np.linspace(-9, 0, 91)
FE = np.linspace(-3, 4, 71)


def cloud_map(clouds, noise=0.0, seed=0) -> EnergyMap:
    """clouds: (energy J, logv, logf, sigma_v, sigma_f) Gaussians integrated per bin (midpoint rule)."""
    lv, lf = 0.5 * (VE[1:] + VE[:-1]), 0.5 * (FE[1:] + FE[:-1])
    V, F = np.meshgrid(lv, lf, indexing="ij")
    e = np.zeros_like(V)
    for E, v0, f0, sv, sf in clouds:
        g = np.exp(-0.5 * ((V - v0) / sv) ** 2 - 0.5 * ((F - f0) / sf) ** 2)
        e += E * g / g.sum()
    if noise:
        e *= np.random.default_rng(seed).lognormal(0.0, noise, e.shape)
    return EnergyMap(VE.copy(), FE.copy(), e)


def test_narrow_fast_peak_and_broad_slow_cloud_is_found():
    """The issue's case that the old 1D criterion missed: a slow cloud with 30 % of the energy, 0.5
    decade wide (+-1 sigma), beside a narrow fast peak, the gap between them 1e4 below the peak."""
    m = cloud_map([(0.7, -1.5, 1.0, 0.1, 0.1), (0.3, -4.0, 2.0, 0.25, 0.25)])
    d = m.density
    between = (m.logv_centres > -4.0) & (m.logv_centres < -1.5)
    assert d[between].max(axis=1).min() < 1e-4 * d.max()
    r = two_clouds(m)
    assert r.found and r.slow_high_load
    assert r.lobe["logv"] == pytest.approx(-4.0, abs=0.1) and r.partner["logv"] == pytest.approx(-1.5, abs=0.1)
    assert two_clouds_at_two_widths(m)["verdict"] == "holds"


def test_one_broad_cloud_is_not_two():
    m = cloud_map([(1.0, -2.5, 1.5, 0.8, 0.5)])
    r = two_clouds(m)
    assert not r.found and len(r.peaks) == 1
    assert two_clouds_at_two_widths(m)["verdict"] == "absent"


def test_one_cloud_with_bin_noise_is_not_two():
    """Multiplicative 30 % bin noise makes many single-bin maxima; smoothing at 0.3 decade removes them."""
    m = cloud_map([(1.0, -2.0, 1.0, 0.6, 0.4)], noise=0.3, seed=3)
    assert len(local_maxima(m.density)) > 5
    assert two_clouds_at_two_widths(m)["verdict"] == "absent"


def test_shallow_dip_is_one_region():
    """Two overlapping clouds whose saddle stays above 80 % of the lower one: one region (the paper:
    the zones 'don't meet')."""
    m = cloud_map([(0.5, -2.6, 1.0, 0.35, 0.4), (0.5, -1.6, 1.0, 0.35, 0.4)])
    r = two_clouds(m)
    assert not r.found
    if r.lobe is not None:
        assert r.saddle_ratio > 0.8


def test_faint_lobe_below_threshold_is_ignored():
    m = cloud_map([(1.0, -1.5, 1.0, 0.2, 0.2), (0.002, -4.0, 2.0, 0.3, 0.3)])
    assert not two_clouds(m, min_lobe_ratio=0.01).found
    assert two_clouds(m, min_lobe_ratio=1e-4).found


def test_close_peaks_fail_separation():
    m = cloud_map([(0.5, -2.0, 0.0, 0.1, 0.1), (0.5, -2.0, 2.0, 0.1, 0.1)])   # same v, other F
    r = two_clouds(m, min_separation=0.5)
    assert r.saddle_ratio < 0.05 and r.separation == pytest.approx(0.0) and not r.found


def test_key_saddle_of_two_peaks_on_a_line():
    d = np.array([[0, 5, 2, 3, 0]], dtype=float)
    s = key_saddles(d, [(0, 1), (0, 3)])
    assert s == {(0, 3): (2.0, (0, 1), (0, 2))}     # level, higher peak, saddle cell


def test_rebin_keeps_energy_and_edges():
    m = cloud_map([(1.0, -2.0, 1.0, 0.5, 0.5)])
    r = rebin(m, 2)
    assert r.energy.sum() == pytest.approx(m.energy.sum(), rel=1e-12)
    assert r.energy.shape == (45, 35) and r.logv_edges[0] == -9 and r.logv_edges[-1] == 0


def test_energy_map_from_histogram_table_and_force_scale():
    rows = []
    for iv in range(0, 4):
        for jf in range(0, 3):
            lo_v = -np.inf if iv == 0 else -3 + (iv - 1)
            lo_f = -np.inf if jf == 0 else 0 + (jf - 1)
            rows.append(("pp", iv, jf, lo_v, lo_v + 1 if iv else -3, lo_f, lo_f + 1 if jf else 0, float(iv * 10 + jf), 0.0))
            rows.append(("pw", iv, jf, lo_v, lo_v + 1 if iv else -3, lo_f, lo_f + 1 if jf else 0, 1.0, 0.0))
    h = pd.DataFrame(rows, columns=["contact", "iv", "if", "logv_lo", "logv_hi", "logf_lo", "logf_hi",
                                    "e_paper", "e_friction"])
    m = energy_map(h, "e_paper", force_scale=100.0)
    assert m.energy.shape == (3, 2)                       # under/overflow bins dropped
    np.testing.assert_allclose(m.logv_edges, [-3, -2, -1, 0])
    np.testing.assert_allclose(m.logf_edges, [2, 3, 4])   # N per 10 mm -> N/m: +2 decades
    assert m.energy[0, 0] == 11 + 1 and m.energy[2, 1] == 32 + 1


def test_energy_share_below():
    m = cloud_map([(0.25, -4.0, 1.0, 0.2, 0.2), (0.75, -1.5, 1.0, 0.2, 0.2)])
    assert energy_share_below(m, 1e-3) == pytest.approx(0.25, abs=1e-3)
