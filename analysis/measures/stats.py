"""Bootstrap intervals over seeds (specimens) of the findings' metrics: pure functions.

A seed is one specimen (packing) on which every friction case runs, so the cases of one seed are
paired: a resample draws n seeds with replacement and takes **all cases of each drawn seed** together.
The statistic of a resample is computed from the case arrays of that resample (e.g. the ratio of the
mean forces of two cases), vectorised over resamples. The interval is the percentile interval of the
resampled statistic (Efron's percentile bootstrap) at ``level``; the point value is the statistic of
the seeds as they are.

With n seeds there are at most C(2n-1, n) distinct resamples (3 for n = 2): intervals from few seeds
are reported but not used for a verdict (``min_seeds``, config analysis.bootstrap).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable, Mapping

import numpy as np

Statistic = Callable[[Mapping[str, np.ndarray]], np.ndarray]


@dataclass
class Interval:
    point: float
    lo: float
    hi: float
    n_seeds: int
    level: float

    def as_dict(self) -> dict:
        return asdict(self)

    def within(self, lo: float, hi: float) -> bool:
        """The whole interval lies in [lo, hi]."""
        return bool(np.isfinite(self.lo) and np.isfinite(self.hi) and lo <= self.lo and self.hi <= hi)


def bootstrap_interval(samples: Mapping[str, np.ndarray], statistic: Statistic, n_resamples: int = 10000,
                       level: float = 0.95, rng: np.random.Generator | None = None) -> Interval:
    """Paired percentile bootstrap over seeds.

    ``samples``: case -> values per seed (same seeds, same order, equal lengths; NaN allowed, a
    resample whose statistic is NaN is dropped). ``statistic``: maps case -> array of shape
    (resamples, n) to an array of shape (resamples,)."""
    arrays = {k: np.asarray(v, dtype=float) for k, v in samples.items()}
    lengths = {a.shape for a in arrays.values()}
    if len(lengths) != 1 or len(next(iter(lengths))) != 1:
        raise ValueError(f"samples must be 1D arrays of one length, got shapes {sorted(lengths)}")
    n = next(iter(lengths))[0]
    point = float(np.asarray(statistic({k: a[None, :] for k, a in arrays.items()}))[0]) if n else float("nan")
    if n < 2:
        return Interval(point, float("nan"), float("nan"), n, level)
    rng = rng if rng is not None else np.random.default_rng(0)
    idx = rng.integers(0, n, size=(int(n_resamples), n))
    stats = np.asarray(statistic({k: a[idx] for k, a in arrays.items()}), dtype=float)
    stats = stats[np.isfinite(stats)]
    if stats.size == 0:
        return Interval(point, float("nan"), float("nan"), n, level)
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(stats, [a, 1.0 - a])
    return Interval(point, float(lo), float(hi), n, level)


# ----------------------------------------------------------------------------- the findings' statistics
def mean_of(case: str) -> Statistic:
    """The mean over seeds of one case's metric."""
    return lambda s: np.mean(s[case], axis=-1)


def ratio_of_means(numerator: str, denominator: str) -> Statistic:
    """mean(numerator) / mean(denominator) over the (resampled) seeds."""
    def stat(s):
        den = np.mean(s[denominator], axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(den != 0, np.mean(s[numerator], axis=-1) / den, np.nan)
    return stat


def log_distance_difference(reference: str, similar: str, baseline: str) -> Statistic:
    """|log10(m_ref / m_similar)| - |log10(m_ref / m_baseline)| of the seed means m: below zero the
    reference is nearer (as a ratio) to ``similar`` than to ``baseline``."""
    def stat(s):
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.mean(s[reference], axis=-1)
            return (np.abs(np.log10(r / np.mean(s[similar], axis=-1)))
                    - np.abs(np.log10(r / np.mean(s[baseline], axis=-1))))
    return stat


def confident_verdict(ok: bool | None, n_seeds: int, min_seeds: int, level: float) -> str:
    """Words for a verdict taken on intervals: 'holds at 95 %', 'not shown at 95 %', or too few seeds."""
    if ok is None:
        return "cannot be tested"
    if n_seeds < min_seeds:
        return f"too few seeds ({n_seeds} < {min_seeds}) for a verdict at {level * 100:g} %"
    return f"holds at {level * 100:g} %" if ok else f"not shown at {level * 100:g} %"


# ----------------------------------------------------------------------------- combining statistics
def on_prefix(statistic: Statistic, prefix: str) -> Statistic:
    """``statistic`` of the samples whose keys start with ``prefix`` (the prefix removed): one sample
    mapping can then hold several sets of the same cases, e.g. ``"dt1|ratedep"`` and ``"dt0.5|ratedep"``,
    paired by seed."""
    return lambda s: statistic({k[len(prefix):]: v for k, v in s.items() if k.startswith(prefix)})


def difference(first: Statistic, second: Statistic) -> Statistic:
    """second - first, per resample (e.g. a metric at dt/2 minus the same metric at dt on the same seeds)."""
    return lambda s: np.asarray(second(s), dtype=float) - np.asarray(first(s), dtype=float)


def per_seed(samples: Mapping[str, np.ndarray], statistic: Statistic) -> np.ndarray:
    """The statistic of each seed alone (a "resample" of one seed per row): the seed-to-seed values
    whose spread is the seed scatter."""
    return np.asarray(statistic({k: np.asarray(v, dtype=float)[:, None] for k, v in samples.items()}), dtype=float)
