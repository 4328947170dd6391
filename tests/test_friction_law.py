
import numpy as np
import pytest


from analysis.measures.friction import friction_coefficient


def test_paper_branches():
    assert friction_coefficient(1e-8) == pytest.approx(0.7)
    assert friction_coefficient(1e-6) == pytest.approx(0.7)
    assert friction_coefficient(1e-2) == pytest.approx(0.1)
    assert friction_coefficient(1.0) == pytest.approx(0.1)
    assert friction_coefficient(0.0) == pytest.approx(0.7)


def test_matches_paper_eq1b():
    v = np.logspace(-6, -2, 41)
    np.testing.assert_allclose(friction_coefficient(v), 0.1 - 0.15 * np.log10(100 * v), atol=1e-12)


def test_vectorised_shape_and_sign():
    v = np.array([[1e-7, -1e-4], [1e-3, 5e-2]])
    mu = friction_coefficient(v)
    assert mu.shape == v.shape
    assert mu[0, 1] == pytest.approx(0.4)          # |v| is used; log-midpoint gives the midpoint mu
    assert isinstance(friction_coefficient(1e-4), float)


def test_monotone_and_custom_parameters():
    v = np.logspace(-9, 1, 200)
    mu = friction_coefficient(v, mu_slow=0.5, mu_fast=0.2, v_low=1e-5, v_high=1e-3)
    assert np.all(np.diff(mu) <= 1e-15)
    assert mu[0] == pytest.approx(0.5) and mu[-1] == pytest.approx(0.2)
    assert friction_coefficient(1e-4, 0.5, 0.2, 1e-5, 1e-3) == pytest.approx(0.35)


def test_constant_case_is_flat():
    v = np.logspace(-8, 0, 50)
    np.testing.assert_allclose(friction_coefficient(v, 0.4, 0.4), 0.4)


@pytest.mark.parametrize("vl,vh", [(1e-2, 1e-6), (0.0, 1e-2), (1e-3, 1e-3)])
def test_bad_speeds(vl, vh):
    with pytest.raises(ValueError):
        friction_coefficient(1e-4, v_low=vl, v_high=vh)
