"""Metrics of the three findings and of the energy budget: pure, typed functions.

All functions take plain arrays (SI units) and return floats or small dataclasses; they are unit
tested on synthetic signals with known answers in tests/test_metrics.py.

Definitions (also in docs/pipeline.md):

* Mean shear force: displacement-weighted mean of F(d) over [d0, d1] (trapezoid rule), so the
  value does not depend on the sampling.
* Median shear force: the median of the same piecewise-linear F(d) over the same window, weighted by
  displacement (half of the window's length has F below it), so a jam's short excursion to a large
  force moves it by little where it moves the mean a lot.
* Sawtooth (roughness) index: force drops are found with a hysteresis ("zig-zag") pass: from each
  running maximum, a drop is registered when F falls more than h = drop_threshold * mean force
  below it; the drop runs to the lowest value reached before F rises again by h. Then
    drops_per_cm      = number of drops / window length [cm]
    mean_drop_rel     = mean drop size / mean force
    sawtooth_index    = sum of drop sizes / mean force / window length [cm]
                        (= drops_per_cm * mean_drop_rel: the fraction of the mean force lost in
                        drops per cm of shear; 0 for a curve without drops larger than h)
    hf_fluctuation    = std(F - moving average of F over smooth_window) / mean force
* Bimodality of the dissipated energy over log10 slip rate: the main peak is the bin of most
  energy; a second peak is a local maximum carrying >= min_prominence of the main peak's energy
  with a gap between them whose lowest bin holds <= max_gap_ratio of the smaller peak. The
  histogram is bimodal if such a peak exists; the gap bin splits the energy into a low-speed and a
  high-speed fraction. dip_depth = 1 - gap / smaller peak (1 = empty gap) measures separation.
* Energy budget: closure error = work in - change of stored energy - dissipated energy, over the
  whole run and in windows, as a fraction of work in.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike


# --------------------------------------------------------------------------- finding 1
def _window(displacement: ArrayLike, force: ArrayLike, start: float, end: float):
    d = np.asarray(displacement, dtype=float)
    f = np.asarray(force, dtype=float)
    if d.shape != f.shape:
        raise ValueError(f"displacement and force differ in shape: {d.shape} vs {f.shape}")
    ok = np.isfinite(d) & np.isfinite(f)
    d, f = d[ok], f[ok]
    order = np.argsort(d, kind="stable")
    d, f = d[order], f[order]
    m = (d > start) & (d < end)
    if m.sum() < 2:
        raise ValueError(f"fewer than 2 samples in the displacement window [{start}, {end}] m "
                         f"(data covers [{d.min() if d.size else np.nan}, {d.max() if d.size else np.nan}] m)")
    # exact window ends (interpolated) where the data reach them
    lo = [start] if d[0] <= start else []
    hi = [end] if d[-1] >= end else []
    dd = np.concatenate([lo, d[m], hi])
    ff = np.concatenate([np.interp(lo, d, f), f[m], np.interp(hi, d, f)])
    return dd, ff


def mean_shear_force(displacement: ArrayLike, force: ArrayLike, start: float = 0.01,
                     end: float = 0.06) -> float:
    """Displacement-weighted mean shear force [N] over [start, end] m."""
    d, f = _window(displacement, force, start, end)
    span = d[-1] - d[0]
    if span <= 0:
        return float(np.mean(f))
    return float(np.trapezoid(f, d) / span)


def median_shear_force(displacement: ArrayLike, force: ArrayLike, start: float = 0.01,
                       end: float = 0.06, rtol: float = 1e-12) -> float:
    """Displacement-weighted median shear force [N] over [start, end] m: the m at which F(d), linear
    between samples as :func:`mean_shear_force` takes it, lies below m over half the window's length
    (bisection to ``rtol`` of the force range)."""
    d, f = _window(displacement, force, start, end)
    span = d[-1] - d[0]
    if span <= 0:
        return float(np.median(f))
    seg = np.diff(d)
    lo_f, hi_f = np.minimum(f[:-1], f[1:]), np.maximum(f[:-1], f[1:])
    rise = hi_f - lo_f

    def below(m: float) -> float:       # length of the window where F < m
        frac = np.where(rise > 0, np.clip((m - lo_f) / np.where(rise > 0, rise, 1.0), 0.0, 1.0),
                        (lo_f < m).astype(float))
        return float(np.sum(seg * frac))

    a, b = float(f.min()), float(f.max())
    tol = rtol * max(b - a, abs(b), 1e-300)
    while b - a > tol:
        m = 0.5 * (a + b)
        if below(m) < 0.5 * span:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


# --------------------------------------------------------------------------- finding 2
@dataclass
class Sawtooth:
    n_drops: int
    drops_per_cm: float
    mean_drop_rel: float
    max_drop_rel: float
    sawtooth_index: float
    hf_fluctuation: float
    mean_force: float
    threshold: float          # [N] absolute drop threshold h used
    drops: list = field(default_factory=list)   # [(d_peak, d_trough, size N), ...]

    def as_dict(self, with_drops: bool = False) -> dict:
        d = asdict(self)
        if not with_drops:
            d.pop("drops")
        return d


def force_drops(displacement: np.ndarray, force: np.ndarray, threshold: float) -> list[tuple[float, float, float]]:
    """Zig-zag drop detection with hysteresis ``threshold`` [N]; returns (d_peak, d_trough, size)."""
    drops = []
    if force.size == 0:
        return drops
    i_peak = 0
    i_trough = None
    state = "up"  # looking for a drop from the running max
    for i in range(1, force.size):
        fi = force[i]
        if state == "up":
            if fi >= force[i_peak]:
                i_peak = i
            elif force[i_peak] - fi > threshold:
                state, i_trough = "down", i
        else:  # in a drop: follow the minimum until F rises by threshold
            if fi <= force[i_trough]:
                i_trough = i
            elif fi - force[i_trough] > threshold:
                drops.append((float(displacement[i_peak]), float(displacement[i_trough]),
                              float(force[i_peak] - force[i_trough])))
                state, i_peak = "up", i
    if state == "down":
        drops.append((float(displacement[i_peak]), float(displacement[i_trough]),
                      float(force[i_peak] - force[i_trough])))
    return drops


def _moving_average(d: np.ndarray, f: np.ndarray, width: float) -> np.ndarray:
    """Centred moving average over ~``width`` of displacement (2k+1 samples at the median spacing;
    NaN where the window is not full). Exact for a linear signal."""
    step = float(np.median(np.diff(d))) if d.size > 1 else 0.0
    k = max(1, int(round(width / 2 / step))) if step > 0 else 1
    out = np.full(f.shape, np.nan)
    if f.size < 2 * k + 1:
        return out
    cs = np.concatenate([[0.0], np.cumsum(f)])
    out[k:f.size - k] = (cs[2 * k + 1:] - cs[:f.size - 2 * k]) / (2 * k + 1)
    return out


def sawtooth_index(displacement: ArrayLike, force: ArrayLike, start: float = 0.01, end: float = 0.06,
                   drop_threshold: float = 0.05, smooth_window: float = 0.002) -> Sawtooth:
    """Roughness of a force-displacement curve (see module docstring)."""
    d, f = _window(displacement, force, start, end)
    fmean = mean_shear_force(d, f, start, end)
    scale = abs(fmean) if fmean != 0 else 1.0
    h = drop_threshold * scale
    drops = force_drops(d, f, h)
    length_cm = (d[-1] - d[0]) * 100.0
    sizes = np.array([s for *_, s in drops])
    n = len(drops)
    ma = _moving_average(d, f, smooth_window)
    resid = (f - ma)[np.isfinite(ma)]
    hf = float(np.std(resid) / scale) if resid.size > 1 else float("nan")
    return Sawtooth(
        n_drops=n,
        drops_per_cm=n / length_cm if length_cm > 0 else float("nan"),
        mean_drop_rel=float(sizes.mean() / scale) if n else 0.0,
        max_drop_rel=float(sizes.max() / scale) if n else 0.0,
        sawtooth_index=float(sizes.sum() / scale / length_cm) if length_cm > 0 else float("nan"),
        hf_fluctuation=hf,
        mean_force=fmean,
        threshold=h,
        drops=drops,
    )


# --------------------------------------------------------------------------- finding 3
@dataclass
class Bimodality:
    bimodal: bool
    peak_logv: float              # main peak (bin centre, log10 m/s)
    second_peak_logv: float       # NaN if none
    gap_logv: float               # NaN if none
    peak_ratio: float             # second / main peak energy (0 if none)
    dip_depth: float              # 1 - gap / smaller peak (0 if none)
    fraction_below_gap: float     # energy fraction at log v below the gap bin (NaN if none)
    fraction_above_gap: float     # energy fraction above the gap bin (NaN if none)
    fraction_in_gap: float
    total_energy: float

    def as_dict(self) -> dict:
        return asdict(self)


def bimodality(logv: ArrayLike, energy: ArrayLike, min_prominence: float = 0.1,
               max_gap_ratio: float = 0.5) -> Bimodality:
    """Two separated maxima of energy over log10 slip rate, with a low-energy gap between."""
    x = np.asarray(logv, dtype=float)
    e = np.asarray(energy, dtype=float)
    ok = np.isfinite(x) & np.isfinite(e)
    x, e = x[ok], e[ok]
    order = np.argsort(x)
    x, e = x[order], np.clip(e[order], 0, None)
    total = float(e.sum())
    nan = float("nan")
    if e.size == 0 or total <= 0:
        return Bimodality(False, nan, nan, nan, 0.0, 0.0, nan, nan, nan, total)
    i = int(np.argmax(e))
    # local maxima (plateaus count once, at their first bin)
    n = e.size
    cand = [j for j in range(n) if j != i and e[j] > 0
            and (j == 0 or e[j] > e[j - 1]) and (j == n - 1 or e[j] >= e[j + 1])]
    best = None
    for j in cand:
        lo, hi = sorted((i, j))
        if hi - lo < 2:
            continue
        between = e[lo + 1:hi]
        k = lo + 1 + int(np.argmin(between))
        smaller = min(e[i], e[j])
        if e[j] >= min_prominence * e[i] and e[k] <= max_gap_ratio * smaller:
            score = e[j] * (1 - e[k] / smaller)
            if best is None or score > best[0]:
                best = (score, j, k)
    if best is None:
        return Bimodality(False, float(x[i]), nan, nan, 0.0, 0.0, nan, nan, nan, total)
    _, j, k = best
    smaller = min(e[i], e[j])
    return Bimodality(
        bimodal=True,
        peak_logv=float(x[i]),
        second_peak_logv=float(x[j]),
        gap_logv=float(x[k]),
        peak_ratio=float(e[j] / e[i]),
        dip_depth=float(1 - e[k] / smaller),
        fraction_below_gap=float(e[:k].sum() / total),
        fraction_above_gap=float(e[k + 1:].sum() / total),
        fraction_in_gap=float(e[k] / total),
        total_energy=total,
    )


# --------------------------------------------------------------------------- energy budget
@dataclass
class Budget:
    work_in: float
    delta_stored: float
    dissipated: float
    closure_error: float
    closure_fraction: float       # closure_error / work_in
    terms: dict                   # each term's change over the run [J]
    windows: list                 # per-window dicts

    def as_dict(self) -> dict:
        return asdict(self)


def energy_budget(time: ArrayLike, work_in: Mapping[str, ArrayLike], stored: Mapping[str, ArrayLike],
                  dissipated: Mapping[str, ArrayLike], n_windows: int = 10) -> Budget:
    """Close the books of one run.

    ``work_in``, ``stored`` and ``dissipated`` map term names to *cumulative* (work, dissipation)
    or *current* (stored energy) time series sampled at ``time``; only their changes over the run
    (or window) enter. closure = sum(delta work) - sum(delta stored) - sum(delta dissipated).
    """
    t = np.asarray(time, dtype=float)
    if t.size < 2:
        raise ValueError("energy budget needs at least two samples")

    def total(series: Mapping[str, ArrayLike]) -> np.ndarray:
        acc = np.zeros_like(t)
        for name, s in series.items():
            a = np.asarray(s, dtype=float)
            if a.shape != t.shape:
                raise ValueError(f"term {name!r} has shape {a.shape}, time has {t.shape}")
            acc = acc + a
        return acc

    W, S, D = total(work_in), total(stored), total(dissipated)
    terms = {f"work_in.{k}": float(np.asarray(v, float)[-1] - np.asarray(v, float)[0]) for k, v in work_in.items()}
    terms |= {f"stored.{k}": float(np.asarray(v, float)[-1] - np.asarray(v, float)[0]) for k, v in stored.items()}
    terms |= {f"dissipated.{k}": float(np.asarray(v, float)[-1] - np.asarray(v, float)[0]) for k, v in dissipated.items()}

    def closure(a: int, b: int) -> tuple[float, float, float, float]:
        dw, ds, dd = W[b] - W[a], S[b] - S[a], D[b] - D[a]
        return float(dw), float(ds), float(dd), float(dw - ds - dd)

    dw, ds, dd, err = closure(0, t.size - 1)
    windows = []
    edges = np.linspace(t[0], t[-1], max(int(n_windows), 1) + 1)
    idx = np.unique(np.clip(np.searchsorted(t, edges, side="left"), 0, t.size - 1))
    for a, b in zip(idx[:-1], idx[1:]):
        w, s, dis, e = closure(int(a), int(b))
        windows.append({"t_start": float(t[a]), "t_end": float(t[b]), "work_in": w, "delta_stored": s,
                        "dissipated": dis, "closure_error": e,
                        "closure_fraction": e / w if w != 0 else float("nan"),
                        "closure_fraction_of_total": e / dw if dw != 0 else float("nan")})
    return Budget(work_in=dw, delta_stored=ds, dissipated=dd, closure_error=err,
                  closure_fraction=err / dw if dw != 0 else float("nan"), terms=terms, windows=windows)
