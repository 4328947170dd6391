"""Bootstrap intervals (analysis/measures/stats.py) on samples of known distributions, seeded."""
import numpy as np
import pytest

from analysis.measures import stats as S


def test_interval_of_a_normal_mean_has_the_textbook_width():
    """n = 50 from N(10, 2): the 95 % interval of the mean is about 10 +- 1.96 * 2 / sqrt(50) = +-0.55
    (percentile bootstrap: the plug-in sd, so within 15 %)."""
    rng = np.random.default_rng(1)
    x = rng.normal(10.0, 2.0, 50)
    iv = S.bootstrap_interval({"a": x}, S.mean_of("a"), 20000, 0.95, np.random.default_rng(2))
    assert iv.point == pytest.approx(x.mean())
    half = 0.5 * (iv.hi - iv.lo)
    assert half == pytest.approx(1.96 * x.std() / np.sqrt(50), rel=0.15)
    assert iv.lo < iv.point < iv.hi


def test_coverage_of_a_ratio_of_means():
    """Paired samples with a true ratio of means 1.2: over 300 repetitions (n = 20) the 95 % interval
    covers it in 88-99 % of cases (the percentile bootstrap under-covers a little at small n)."""
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(300):
        base = rng.lognormal(0, 0.2, 20)
        s = {"den": 10 * base, "num": 12 * base * rng.lognormal(0, 0.1, 20) / np.exp(0.005)}
        iv = S.bootstrap_interval(s, S.ratio_of_means("num", "den"), 2000, 0.95, rng)
        hits += iv.lo <= 1.2 <= iv.hi
    assert 0.88 <= hits / 300 <= 0.99


def test_seeds_are_resampled_together():
    """num = 2 x den seed by seed: every paired resample gives exactly 2 (an unpaired one would not)."""
    den = np.array([1.0, 5.0, 20.0, 3.0])
    iv = S.bootstrap_interval({"num": 2 * den, "den": den}, S.ratio_of_means("num", "den"), 5000, 0.95,
                              np.random.default_rng(0))
    assert iv.lo == pytest.approx(2.0) and iv.hi == pytest.approx(2.0)


def test_reproducible_and_few_seeds():
    x = {"a": np.array([1.0, 2.0, 4.0])}
    a = S.bootstrap_interval(x, S.mean_of("a"), 1000, 0.95, np.random.default_rng(7))
    b = S.bootstrap_interval(x, S.mean_of("a"), 1000, 0.95, np.random.default_rng(7))
    assert a == b
    one = S.bootstrap_interval({"a": np.array([3.0])}, S.mean_of("a"))
    assert one.point == 3.0 and np.isnan(one.lo) and one.n_seeds == 1
    with pytest.raises(ValueError):
        S.bootstrap_interval({"a": np.ones(3), "b": np.ones(4)}, S.mean_of("a"))


def test_log_distance_difference_sign():
    s = {k: np.array([v]) for k, v in {"ref": 0.054, "sim": 0.102, "base": 0.027}.items()}
    assert S.log_distance_difference("ref", "sim", "base")({k: v[None, :] for k, v in s.items()})[0] < 0
    s["ref"] = np.array([0.03])
    assert S.log_distance_difference("ref", "sim", "base")({k: v[None, :] for k, v in s.items()})[0] > 0


def test_interval_within_and_verdict_words():
    iv = S.Interval(1.0, 0.8, 1.2, 8, 0.95)
    assert iv.within(0.7, 1.3) and not iv.within(0.9, 1.3)
    assert S.confident_verdict(True, 8, 3, 0.95) == "holds at 95 %"
    assert S.confident_verdict(False, 8, 3, 0.95) == "not shown at 95 %"
    assert S.confident_verdict(True, 2, 3, 0.95).startswith("too few seeds")
    assert S.confident_verdict(None, 8, 3, 0.95) == "cannot be tested"
