"""Rate-dependent ice-ice friction law of Lishman & Polojarvi (2015), eq. 1.

    v <= v_low            mu = mu_slow
    v_low < v < v_high    mu log-linear in v between mu_slow and mu_fast
    v >= v_high           mu = mu_fast

With the paper's values (0.7, 0.1, 1e-6 m/s, 1e-2 m/s) the middle branch is
mu = 0.1 - 0.15 log10(100 v).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def friction_coefficient(v: ArrayLike, mu_slow: float = 0.7, mu_fast: float = 0.1,
                         v_low: float = 1e-6, v_high: float = 1e-2) -> np.ndarray | float:
    """Friction coefficient at sliding speed ``v`` [m/s] (vectorised; |v| is used).

    Returns a float for scalar input, else an ndarray of the input's shape.
    """
    if not (v_low > 0 and v_high > v_low):
        raise ValueError(f"need 0 < v_low < v_high, got v_low={v_low}, v_high={v_high}")
    va = np.abs(np.asarray(v, dtype=float))
    with np.errstate(divide="ignore"):
        logv = np.log10(va)  # -inf at v = 0 -> clipped to mu_slow below
    frac = (np.log10(v_high) - logv) / (np.log10(v_high) - np.log10(v_low))  # 0 at v_high, 1 at v_low
    mu = mu_fast + (mu_slow - mu_fast) * np.clip(frac, 0.0, 1.0)
    if np.ndim(v) == 0:
        return float(mu)
    return mu
