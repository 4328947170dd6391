"""Geometric roughness of a block model as numbers: pure functions (docs/shape.md).

The drag test (inputs/roughness/drag.in) presses one block onto a bed with a constant normal load Fn
and drags it along x at constant speed. From its output (``drag.csv``: interval means every ts_dt)
over a window of drive displacement [start, end]:

* **mean excess** = mean(Ft/Fn) - mu, Ft/Fn the ratio of the contact force the bed exerts on the block
  (against the motion) to the normal force; mean over displacement (trapezoid, as
  :func:`analysis.measures.metrics.mean_shear_force`) over whole periods of the bed (block length + clearance;
  the drag test's default covers one) or, without a bed, of the modulation;
* **modulation period** = 1 / the wavenumber of the highest local maximum of the periodogram of Ft/Fn
  (linear trend removed, Hann window, zero-padded 16x), among periods at most 2/3 of the window (at
  least 1.5 periods in the window); **amplitude** = that of the least-squares sinusoid at that period (with mean
  and trend), i.e. A of A sin(2 pi x / period + phase);
* **dissipation per unit slip** = (drive work + load work - change of kinetic energy) / (Fn x slip),
  and its excess over mu (a true rectangle on a flat face: mu exactly, excess 0).

All are 0 (excess, amplitude) for a true rectangle on a flat face.

The second part asks whether the force drops of the campaign's sawtooth metric
(:func:`analysis.measures.metrics.force_drops`) come at the bump period: the **Rayleigh test** of the drops'
phases 2 pi d / period (d the displacement at the drop's peak): R = |mean exp(i phase)| (1 = every drop at
the same phase of the bump period, ~1/sqrt(n) for phases at random) and its p-value
exp(sqrt(1 + 4n + 4(n^2 - (nR)^2)) - (1 + 2n)) (Zar, Biostatistical Analysis, eq. 27.4), with the
same statistic over a band of comparison periods, so the bump period's value is read against its
neighbours'.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .metrics import mean_shear_force
from .resample import uniform_resample

PAD = 16                 # zero padding of the periodogram (peak location to a fraction of a bin)
MIN_PERIODS = 1.5        # periods the window must hold for a modulation period to be reported


# ----------------------------------------------------------------------------- spectrum and fit
def modulation_period(x: ArrayLike, y: ArrayLike, start: float, end: float) -> float:
    """Period [m of x] of the highest periodogram peak of y(x) over [start, end] (linear trend removed,
    Hann window, zero-padded PAD x), among periods <= (end - start) / MIN_PERIODS; NaN if y is flat."""
    g, v = uniform_resample(x, y, start, end, min_samples=8)
    t = g - g.mean()
    v = v - np.polyval(np.polyfit(t, v, 1), t)
    if not np.any(np.abs(v) > 1e-12 * max(1.0, float(np.abs(y).max() if np.size(y) else 1.0))):
        return float("nan")
    step = g[1] - g[0]
    nfft = PAD * g.size
    spec = np.abs(np.fft.rfft(v * np.hanning(g.size), n=nfft)) ** 2
    k = np.fft.rfftfreq(nfft, d=step)
    ok = k >= MIN_PERIODS / (g[-1] - g[0])
    # local maxima only: the leakage tail of a longer period falls monotonically into the band
    peak = np.zeros_like(ok)
    peak[1:-1] = (spec[1:-1] > spec[:-2]) & (spec[1:-1] >= spec[2:])
    ok &= peak
    if not ok.any():
        return float("nan")
    i = int(np.argmax(np.where(ok, spec, -np.inf)))
    if 0 < i < spec.size - 1:                     # parabolic refinement on the log spectrum
        a, b, c = np.log(spec[i - 1:i + 2] + 1e-300)
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den < 0 else 0.0
        return float(1.0 / (k[i] + shift * (k[1] - k[0])))
    return float(1.0 / k[i])


def sinusoid_fit(x: ArrayLike, y: ArrayLike, period: float, start: float, end: float) -> tuple[float, float]:
    """Least-squares y ~ c0 + c1 x + A sin(2 pi x / period + phase) over [start, end]: (A, phase)."""
    g, v = uniform_resample(x, y, start, end, min_samples=8)
    if not (np.isfinite(period) and period > 0):
        return float("nan"), float("nan")
    w = 2 * math.pi / period
    M = np.column_stack([np.ones_like(g), g - g.mean(), np.sin(w * g), np.cos(w * g)])
    coef, *_ = np.linalg.lstsq(M, v, rcond=None)
    return float(math.hypot(coef[2], coef[3])), float(math.atan2(coef[3], coef[2]))


# ----------------------------------------------------------------------------- the drag test
@dataclass
class Roughness:
    mu: float                  # [-] the contact's friction coefficient
    fn: float                  # [N] mean normal force in the window
    mean_ratio: float          # [-] mean Ft/Fn
    mean_excess: float         # [-] mean Ft/Fn - mu
    std_ratio: float           # [-] standard deviation of Ft/Fn
    min_ratio: float           # [-]
    max_ratio: float           # [-]
    period: float              # [m] modulation period (NaN: no modulation)
    amplitude: float           # [-] amplitude of the Ft/Fn sinusoid at that period
    dissipation_per_slip: float    # [-] dissipated energy / (Fn x slip)
    dissipation_excess: float      # [-] dissipation_per_slip - mu
    lift_range: float          # [m] max - min of the block's height
    slip: float                # [m] the block's slip in the window
    start: float               # [m] window of drive displacement
    end: float
    end_mean: float            # [m] end of the whole modulation periods the mean is taken over

    def as_dict(self) -> dict:
        return asdict(self)


def friction_ratio(fx_contact: ArrayLike, fy_contact: ArrayLike) -> np.ndarray:
    """Ft/Fn of the bed's contact force on a block dragged along +x: Ft = -fx (against the motion),
    Fn = fy (the bed pushes up)."""
    fx, fy = np.asarray(fx_contact, float), np.asarray(fy_contact, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fy > 0, -fx / fy, np.nan)


def dissipation(time: ArrayLike, p_drive: ArrayLike, p_load: ArrayLike, ke: ArrayLike,
                t0: float, t1: float) -> float:
    """Energy dissipated [J] in (t0, t1]: sum of the interval-mean powers of drive and load times the
    interval, minus the change of kinetic energy. Rows are interval means ending at ``time``."""
    t, pd, pl, k = (np.asarray(a, float) for a in (time, p_drive, p_load, ke))
    idx = np.flatnonzero((t > t0 + 1e-12) & (t <= t1 + 1e-12))
    if idx.size < 2 or idx[0] < 1:
        raise ValueError(f"the time window ({t0}, {t1}] s needs >= 2 rows and a row before it")
    dt = t[idx] - t[idx - 1]
    return float(np.sum((pd[idx] + pl[idx]) * dt)) - (float(k[idx[-1]]) - float(k[idx[0] - 1]))


def roughness(drive: ArrayLike, slip: ArrayLike, lift: ArrayLike, fx_contact: ArrayLike, fy_contact: ArrayLike,
              time: ArrayLike, p_drive: ArrayLike, p_load: ArrayLike, ke: ArrayLike, mu: float,
              start: float, end: float, mean_period: float | None = None) -> Roughness:
    """The roughness metrics of one drag run over the drive displacement window [start, end] m.
    ``mean_period`` [m]: the mean is taken over whole multiples of it (the bed's period, block length +
    clearance, if it fits in the window), else over whole modulation periods."""
    d = np.asarray(drive, float)
    r = friction_ratio(fx_contact, fy_contact)
    fy = np.asarray(fy_contact, float)
    s, h, t = (np.asarray(a, float) for a in (slip, lift, time))
    sel = (d >= start) & (d <= end) & np.isfinite(r)
    if sel.sum() < 8:
        raise ValueError(f"fewer than 8 samples in the window [{start}, {end}] m of drive displacement")
    period = modulation_period(d, r, start, end)
    amp = sinusoid_fit(d, r, period, start, end)[0] if np.isfinite(period) else 0.0
    # the mean over a whole number of modulation periods (a part period biases it by up to
    # amplitude x period / (pi x window))
    unit = mean_period if (mean_period and np.isfinite(mean_period) and mean_period <= end - start) else period
    end_m = start + math.floor((end - start) / unit + 1e-9) * unit if np.isfinite(unit) else end
    mean_r = mean_shear_force(d, r, start, end_m)
    t0, t1 = float(np.interp(start, d, t)), float(np.interp(end, d, t))
    slip_w = float(np.interp(end, d, s) - np.interp(start, d, s))
    fn = mean_shear_force(d, fy, start, end)
    diss = dissipation(t, p_drive, p_load, ke, t0, t1) / (fn * slip_w) if slip_w > 0 and fn > 0 else float("nan")
    return Roughness(mu=float(mu), fn=fn, mean_ratio=mean_r, mean_excess=mean_r - mu,
                     std_ratio=float(np.std(r[sel])), min_ratio=float(r[sel].min()), max_ratio=float(r[sel].max()),
                     period=period, amplitude=amp, dissipation_per_slip=diss, dissipation_excess=diss - mu,
                     lift_range=float(h[sel].max() - h[sel].min()), slip=slip_w, start=float(start), end=float(end),
                     end_mean=float(end_m))


def roughness_of_table(df, mu: float, start: float, end: float | None = None,
                       mean_period: float | None = None) -> Roughness:
    """:func:`roughness` of a drag.csv table (pandas DataFrame); ``end`` None = the last row."""
    end = float(df["drive_displacement"].iloc[-1]) if end is None else end
    return roughness(df["drive_displacement"], df["slip"], df["lift"], df["fx_contact"], df["fy_contact"],
                     df["time"], df["p_drive"], df["p_load"], df["ke"], mu, start, end, mean_period)


# ----------------------------------------------------------------------------- drops vs bump period
@dataclass
class PhaseAlignment:
    period: float        # [m]
    n: int               # drops
    R: float             # mean resultant length of the phases 2 pi d / period (0..1)
    p: float             # Rayleigh p-value (uniform phases)

    def as_dict(self) -> dict:
        return asdict(self)


def rayleigh_p(n: int, R: float) -> float:
    """p-value of the Rayleigh test for n phases of mean resultant length R (Zar's approximation,
    accurate to ~1e-3 for n >= 10; exp(-n R^2) for large n)."""
    if n < 2:
        return float("nan")
    Rn = n * R
    return float(min(1.0, math.exp(math.sqrt(1 + 4 * n + 4 * (n * n - Rn * Rn)) - (1 + 2 * n))))


def phase_alignment(positions: ArrayLike, period: float) -> PhaseAlignment:
    """Rayleigh test of the phases 2 pi x / period of event positions x [m] (e.g. the displacements of
    force drops): R = 1 if every event falls at the same phase of the period."""
    x = np.asarray(positions, float)
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n == 0 or not period > 0:
        return PhaseAlignment(float(period), n, float("nan"), float("nan"))
    z = np.exp(2j * math.pi * x / period).mean()
    R = float(abs(z))
    return PhaseAlignment(float(period), n, R, rayleigh_p(n, R))


def drop_alignment(drops: Sequence[tuple[float, float, float]], period: float,
                   band: tuple[float, float] = (0.5, 2.0), n_periods: int = 61) -> dict:
    """Do force drops [(d_peak, d_trough, size), ...] come at ``period``? The Rayleigh test at the period
    and over ``n_periods`` comparison periods log-spaced over band x period: returns the test at the
    period, the comparison periods' R (median, 95th percentile) and the fraction of them with an R at
    least the period's (a rank: small = the period stands out)."""
    pos = [p for p, *_ in drops]
    at = phase_alignment(pos, period)
    periods = period * np.geomspace(band[0], band[1], n_periods)
    Rs = np.array([phase_alignment(pos, q).R for q in periods])
    ok = np.isfinite(Rs)
    return {"at_period": at.as_dict(),
            "comparison_R_median": float(np.median(Rs[ok])) if ok.any() else float("nan"),
            "comparison_R_p95": float(np.quantile(Rs[ok], 0.95)) if ok.any() else float("nan"),
            "rank_fraction": float(np.mean(Rs[ok] >= at.R)) if ok.any() and np.isfinite(at.R) else float("nan")}
