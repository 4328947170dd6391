"""The one resampler of the measures: a signal y(x) on a uniform grid of x (the force spectrum of the
diagnostics, :mod:`analysis.measures.diagnostics`; the drag test's periodogram and sinusoid fit,
:mod:`analysis.measures.roughness`)."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def uniform_resample(x: ArrayLike, y: ArrayLike, start: float, end: float,
                     min_samples: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """y(x) on a uniform grid over [start, end] at the median spacing of the samples in it (linear
    interpolation; non-finite samples dropped, x sorted). ValueError with fewer than ``min_samples``
    samples in [start, end] or when x does not advance there."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    sel = (x >= start) & (x <= end)
    if sel.sum() < min_samples:
        raise ValueError(f"fewer than {min_samples} samples in [{start}, {end}]")
    step = float(np.median(np.diff(x[sel])))
    if not step > 0:
        raise ValueError("displacement does not advance")
    g = np.arange(start, end + 0.5 * step, step)
    g = g[g <= end + 1e-12]
    return g, np.interp(g, x, y)
