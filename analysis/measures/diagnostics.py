"""Why the fast energy is where it is: diagnostics of one run, pure functions.

* **Force spectrum** of the shear force against displacement (Welch: Hann segments of
  ``segment`` m, half overlapping, linear trend removed per segment), in cycles per metre of shear,
  to compare with the clump **bump wavenumber** 1 / (sphere spacing along a block's long side):
  5.6 mm (small) and 11.1 mm (large) with today's templates, from the template geometry
  (:func:`bump_spacing`, the template geometry of :mod:`analysis.setup.geometry`).
* **Energy shares**: the viscous share of the dissipation, the start-up share (dissipated before the
  window start), and the share of the paper measure at v >= fast_speed (:func:`analysis.measures.two_clouds.energy_share_above`).
* **Start-up**: the lid's drop and the kinetic-energy peak (the collapse when the friction switches
  from mu_pack to the case's value).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..setup.geometry import block_props
from .resample import uniform_resample


# ----------------------------------------------------------------------------- geometry
def bump_spacing(width: float, height: float, resolution: int, ratio: float, layout: str = "grid",
                 corner_radius: float = 0.0, block_model: str = "clump") -> float:
    """Sphere spacing [m] along a block's long side: the period of the bumps one clump face presents
    to another sliding along it (analysis.setup.geometry.block_props, either layout; small 2 x 3 cm grid:
    5.56 mm, large: 11.1 mm). NaN for a flat-faced block (block_model superquadric) or one sphere row."""
    if block_model != "clump":
        return float("nan")
    bp = block_props(float(width), float(height), int(resolution), float(ratio), layout=layout,
                     corner_radius=float(corner_radius))
    return float(bp["s_b"]) if bp["m"] > 1 else float("nan")


# ----------------------------------------------------------------------------- spectrum
def welch_spectrum(displacement: ArrayLike, force: ArrayLike, start: float, end: float,
                   segment: float) -> tuple[np.ndarray, np.ndarray]:
    """(wavenumber [cycles/m], power spectral density [N² m]) of F(d) over [start, end] m. Segments
    of ``segment`` m (the window length if shorter), Hann-windowed, 50 % overlap, linear trend
    removed (on the grid of :func:`analysis.measures.resample.uniform_resample`); one-sided and normalised
    so that sum(psd) * dk = the variance of the detrended signal."""
    d, f = uniform_resample(displacement, force, start, end)
    step = d[1] - d[0]
    nseg = int(min(max(8, round(segment / step)), d.size))
    hop = max(1, nseg // 2)
    w = np.hanning(nseg)
    u = (w ** 2).sum()
    t = np.arange(nseg)
    acc, count = None, 0
    for a in range(0, d.size - nseg + 1, hop):
        seg = f[a:a + nseg]
        seg = seg - np.polyval(np.polyfit(t, seg, 1), t)
        spec = np.abs(np.fft.rfft(seg * w)) ** 2 / (u / step)
        acc = spec if acc is None else acc + spec
        count += 1
    psd = acc / count
    psd[1:-1 if nseg % 2 == 0 else None] *= 2.0      # one-sided
    return np.fft.rfftfreq(nseg, d=step), psd


def spectral_peak(k: np.ndarray, psd: np.ndarray) -> float:
    """Wavenumber [cycles/m] of the highest spectral density above the zero bin."""
    if k.size < 2:
        return float("nan")
    return float(k[1 + int(np.argmax(psd[1:]))])


def band_power_share(k: np.ndarray, psd: np.ndarray, k0: float, rel_halfwidth: float = 0.2) -> float:
    """Fraction of the (non-zero-wavenumber) power within k0 (1 ± rel_halfwidth)."""
    nz = k > 0
    tot = float(psd[nz].sum())
    if tot <= 0 or not np.isfinite(k0):
        return float("nan")
    sel = nz & (np.abs(k - k0) <= rel_halfwidth * k0)
    return float(psd[sel].sum() / tot)


# ----------------------------------------------------------------------------- energy shares
def value_at(x: ArrayLike, y: ArrayLike, x0: float) -> float:
    """y at x0 by linear interpolation in x (sorted)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    order = np.argsort(x)
    return float(np.interp(x0, x[order], y[order]))


def increment(x: ArrayLike, cumulative: ArrayLike, start: float, end: float) -> float:
    """Change of a cumulative series between x = start and x = end."""
    return value_at(x, cumulative, end) - value_at(x, cumulative, start)


def viscous_share(x: ArrayLike, friction: ArrayLike, viscous: ArrayLike, plastic: ArrayLike,
                  start: float, end: float) -> float:
    """Viscous (dashpot) part of all contact dissipation between start and end."""
    f, v, p = (increment(x, s, start, end) for s in (friction, viscous, plastic))
    tot = f + v + p
    return v / tot if tot > 0 else float("nan")


def startup_share(x: ArrayLike, dissipated: ArrayLike, window_start: float) -> float:
    """Fraction of the run's dissipation (a cumulative series) spent before ``window_start``."""
    x = np.asarray(x, float)
    tot = increment(x, dissipated, float(np.nanmin(x)), float(np.nanmax(x)))
    return increment(x, dissipated, float(np.nanmin(x)), window_start) / tot if tot > 0 else float("nan")


# ----------------------------------------------------------------------------- start-up
@dataclass
class StartUp:
    lid_drop: float               # [m] lid_y at the start - its lowest value up to the window start
    lid_drop_total: float         # [m] lid_y at the start - its lowest value over the run
    ke_peak: float                # [J] largest kinetic energy of the bodies
    ke_peak_displacement: float   # [m] where it occurs
    ke_at_window: float           # [J] kinetic energy at the window start

    def as_dict(self) -> dict:
        return asdict(self)


def start_up(displacement: ArrayLike, lid_y: ArrayLike, ke: ArrayLike, window_start: float) -> StartUp:
    d, y, k = (np.asarray(a, float) for a in (displacement, lid_y, ke))
    early = d <= window_start
    if not early.any():
        early = d <= d.min()
    i = int(np.nanargmax(k))
    return StartUp(lid_drop=float(y[0] - np.nanmin(y[early])), lid_drop_total=float(y[0] - np.nanmin(y)),
                   ke_peak=float(k[i]), ke_peak_displacement=float(d[i]),
                   ke_at_window=value_at(d, k, window_start))
