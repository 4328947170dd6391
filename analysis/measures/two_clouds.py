"""Finding 3 in the paper's own terms: two clouds in the (log v, log F) energy map of Fig. 5.

The paper (Lishman & Polojärvi 2015, Fig. 5 and finding 3) reads its maps by eye: for rate-dependent
friction "two separate regions of high energy interactions - a low-speed cloud around {v = 1e-4,
F = 1e2} and a high-speed cloud around {v = 1e-2, F = 1e1}. These high-energy zones don't meet on the
plot; they are separated by a lower-energy zone." The test here makes that reading a number:

1. the histogram's energy per bin becomes a density per decade² (bins may differ in width), smoothed
   with a Gaussian of ``sigma`` decades in both log v and log F (a drawn map is read at that scale, and
   single-bin noise must not make peaks);
2. local maxima of the smoothed map (8 neighbours) above ``min_lobe_ratio`` times the global maximum
   are candidate clouds;
3. each candidate's saddle is the highest level at which it connects to a higher peak (flooding the map
   from the top: the topographic "key col");
4. two clouds exist if a candidate's saddle is below ``max_saddle_ratio`` of its own density and it
   lies at least ``min_separation`` decades of log v from the peak it connects to.

The verdict is asked at the histogram's own bin width and at twice it (``rebin``): a finding that
depends on the bin width is reported as undetermined. Pure functions, no plotting
(:mod:`analysis.report.figures` draws what is judged here).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class EnergyMap:
    """Energy [J] per (log10 v, log10 F) bin; edges in decades (finite bins only)."""
    logv_edges: np.ndarray
    logf_edges: np.ndarray
    energy: np.ndarray            # shape (len(logv_edges) - 1, len(logf_edges) - 1)

    @property
    def logv_centres(self) -> np.ndarray:
        return 0.5 * (self.logv_edges[1:] + self.logv_edges[:-1])

    @property
    def logf_centres(self) -> np.ndarray:
        return 0.5 * (self.logf_edges[1:] + self.logf_edges[:-1])

    @property
    def density(self) -> np.ndarray:
        """Energy per decade² [J]."""
        return self.energy / np.outer(np.diff(self.logv_edges), np.diff(self.logf_edges))


def energy_map(hist: pd.DataFrame, measure: str = "e_paper", force_scale: float = 1.0) -> EnergyMap:
    """The finite bins of a histogram table (fix contact/energy's format: iv, if, logv_lo, logv_hi,
    logf_lo, logf_hi and energy columns; rows of several contact kinds are summed) as a map.
    ``force_scale`` multiplies the force axis (e.g. 1/thickness for N per metre): it shifts the F
    edges by log10(force_scale) decades and leaves the energies as they are."""
    h = hist[np.isfinite(hist["logv_lo"]) & np.isfinite(hist["logv_hi"])
             & np.isfinite(hist["logf_lo"]) & np.isfinite(hist["logf_hi"])]
    if h.empty:
        raise ValueError("histogram has no finite bins")
    v = h.groupby("iv")[["logv_lo", "logv_hi"]].first().sort_index()
    f = h.groupby("if")[["logf_lo", "logf_hi"]].first().sort_index()
    ve = np.append(v["logv_lo"].to_numpy(), v["logv_hi"].to_numpy()[-1])
    fe = np.append(f["logf_lo"].to_numpy(), f["logf_hi"].to_numpy()[-1]) + np.log10(force_scale)
    e = np.zeros((len(v), len(f)))
    iv = np.searchsorted(v.index.to_numpy(), h["iv"].to_numpy())
    jf = np.searchsorted(f.index.to_numpy(), h["if"].to_numpy())
    np.add.at(e, (iv, jf), h[measure].to_numpy(dtype=float))
    return EnergyMap(ve, fe, e)


def rebin(m: EnergyMap, factor: int = 2) -> EnergyMap:
    """Merge ``factor`` x ``factor`` adjacent bins (energy is summed; a ragged last row/column is dropped)."""
    nv, nf = (m.energy.shape[0] // factor) * factor, (m.energy.shape[1] // factor) * factor
    e = m.energy[:nv, :nf].reshape(nv // factor, factor, nf // factor, factor).sum(axis=(1, 3))
    return EnergyMap(m.logv_edges[:nv + 1:factor], m.logf_edges[:nf + 1:factor], e)


def _gauss1d(a: np.ndarray, sigma_bins: float, axis: int) -> np.ndarray:
    if sigma_bins <= 0:
        return a
    r = int(np.ceil(3 * sigma_bins))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_bins) ** 2)
    k /= k.sum()
    return np.apply_along_axis(lambda x: np.convolve(x, k, mode="same"), axis, a)


def smoothed_density(m: EnergyMap, sigma: float) -> np.ndarray:
    """Energy density per decade², smoothed by a Gaussian of ``sigma`` decades along both axes
    (zero outside the map). Uniform bin widths are assumed along each axis (the engine's are)."""
    dv = float(np.mean(np.diff(m.logv_edges)))
    df = float(np.mean(np.diff(m.logf_edges)))
    return _gauss1d(_gauss1d(m.density, sigma / dv, 0), sigma / df, 1)


def local_maxima(d: np.ndarray) -> list[tuple[int, int]]:
    """Cells not lower than any of their 8 neighbours and above zero (plateaus: one cell each)."""
    p = np.pad(d, 1, constant_values=-np.inf)
    n0, n1 = d.shape
    nb = [p[1 + a:1 + a + n0, 1 + b:1 + b + n1] for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]
    is_max = (d > 0) & np.all([d >= x for x in nb], axis=0)
    out, seen = [], np.zeros_like(is_max)
    for i, j in zip(*np.nonzero(is_max)):
        if not seen[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2].any():
            out.append((int(i), int(j)))
        seen[i, j] = True
    return out


def key_saddles(d: np.ndarray, peaks: list[tuple[int, int]]
                ) -> dict[tuple[int, int], tuple[float, tuple[int, int], tuple[int, int]]]:
    """For each peak but the highest: (saddle level, the higher peak it meets there, the saddle cell).
    Flooding from the top with a union-find over 8-connected cells; when two regions meet, the one
    with the lower peak records the current level and cell as its saddle."""
    n0, n1 = d.shape
    parent = np.full(n0 * n1, -1)
    top = {}                                  # root -> index of the region's highest cell

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    peak_set = {i * n1 + j for i, j in peaks}
    out: dict[tuple[int, int], tuple[float, tuple[int, int], tuple[int, int]]] = {}
    flat = d.ravel()
    for a in np.argsort(-flat, kind="stable"):
        if flat[a] <= 0:
            break
        parent[a] = a
        top[a] = a
        i, j = divmod(int(a), n1)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                ii, jj = i + di, j + dj
                if (di or dj) and 0 <= ii < n0 and 0 <= jj < n1 and parent[ii * n1 + jj] >= 0:
                    ra, rb = find(a), find(ii * n1 + jj)
                    if ra == rb:
                        continue
                    hi, lo = (ra, rb) if flat[top[ra]] >= flat[top[rb]] else (rb, ra)
                    if top[lo] in peak_set and top[lo] != a:
                        out[divmod(int(top[lo]), n1)] = (float(flat[a]), divmod(int(top[hi]), n1), (i, j))
                    parent[lo] = hi
    return out


@dataclass
class TwoClouds:
    found: bool
    peaks: list[dict] = field(default_factory=list)     # candidate clouds: logv, logf, density
    lobe: dict | None = None          # the second cloud (the best candidate), with its saddle
    partner: dict | None = None       # the higher cloud it connects to
    lobe_ratio: float = float("nan")      # lobe density / global maximum
    saddle_ratio: float = float("nan")    # saddle / lobe density
    separation: float = float("nan")      # |log v lobe - log v partner| [decades]
    slow_high_load: bool | None = None    # the slower cloud carries the higher force (the paper's picture)

    def as_dict(self) -> dict:
        return asdict(self)


def two_clouds(m: EnergyMap, sigma: float = 0.3, min_lobe_ratio: float = 0.01,
               max_saddle_ratio: float = 0.8, min_separation: float = 0.5) -> TwoClouds:
    """The 2D test of finding 3 on one map (see the module docstring for the criteria)."""
    d = smoothed_density(m, sigma)
    if not np.any(d > 0):
        return TwoClouds(found=False)
    lv, lf = m.logv_centres, m.logf_centres
    dmax = float(d.max())
    peaks = [p for p in local_maxima(d) if d[p] >= min_lobe_ratio * dmax]
    desc = lambda p: {"logv": float(lv[p[0]]), "logf": float(lf[p[1]]), "density": float(d[p])}  # noqa: E731
    res = TwoClouds(found=False, peaks=[desc(p) for p in sorted(peaks, key=lambda p: -d[p])])
    best = None
    for p, (saddle, q, cell) in key_saddles(d, peaks).items():
        sep = abs(float(lv[p[0]] - lv[q[0]]))
        ok = saddle <= max_saddle_ratio * d[p] and sep >= min_separation
        score = (ok, float(d[p]))
        if best is None or score > best[0]:
            best = (score, p, q, saddle, sep, cell)
    if best is None:
        return res
    (ok, _), p, q, saddle, sep, cell = best
    slow, fast = (p, q) if lv[p[0]] < lv[q[0]] else (q, p)
    res.found = bool(ok)
    res.lobe = {**desc(p), "saddle": float(saddle), "saddle_logv": float(lv[cell[0]]),
                "saddle_logf": float(lf[cell[1]])}
    res.partner = desc(q)
    res.lobe_ratio = float(d[p] / dmax)
    res.saddle_ratio = float(saddle / d[p])
    res.separation = sep
    res.slow_high_load = bool(lf[slow[1]] > lf[fast[1]])
    return res


def two_clouds_at_two_widths(m: EnergyMap, factor: int = 2, **criteria) -> dict:
    """The verdict at the map's own bin width and at ``factor`` times it: 'holds' / 'absent' when both
    agree, 'undetermined' when they do not."""
    a, b = two_clouds(m, **criteria), two_clouds(rebin(m, factor), **criteria)
    verdict = ("holds" if a.found else "absent") if a.found == b.found else "undetermined"
    return {"verdict": verdict, "native": a.as_dict(), f"rebinned_x{factor}": b.as_dict(),
            "bin_width": {"logv": float(np.mean(np.diff(m.logv_edges))), "logf": float(np.mean(np.diff(m.logf_edges)))}}


def energy_share_below(m: EnergyMap, v_cut: float = 1e-3) -> float:
    """Fraction of the map's energy in bins whose upper log v edge is at or below log10(v_cut)
    (v_cut should be a bin edge; the paper's 'low-speed' regime is v < 1e-3 m/s)."""
    tot = float(m.energy.sum())
    if tot <= 0:
        return float("nan")
    below = m.logv_edges[1:] <= np.log10(v_cut) + 1e-9
    return float(m.energy[below].sum() / tot)


def energy_share_above(m: EnergyMap, v_cut: float = 0.1) -> float:
    """Fraction of the map's energy in bins whose lower log v edge is at or above log10(v_cut)."""
    tot = float(m.energy.sum())
    if tot <= 0:
        return float("nan")
    above = m.logv_edges[:-1] >= np.log10(v_cut) - 1e-9
    return float(m.energy[above].sum() / tot)


def band_fraction(part: EnergyMap, whole: EnergyMap, v_lo: float, v_hi: float) -> float:
    """Share of ``whole``'s energy with v in [v_lo, v_hi) that ``part`` holds (e.g. the stick part of
    the paper measure below 1e-3 m/s); the maps must share their bins."""
    if part.energy.shape != whole.energy.shape:
        raise ValueError("maps of different bins")
    sel = (whole.logv_edges[:-1] >= np.log10(v_lo) - 1e-9) & (whole.logv_edges[1:] <= np.log10(v_hi) + 1e-9)
    tot = float(whole.energy[sel].sum())
    return float(part.energy[sel].sum() / tot) if tot > 0 else float("nan")


def judge_finding3(m: EnergyMap, two_clouds_criteria: dict, rebin_factor: int = 2,
                   low_speed: float = 1e-3) -> dict:
    """Everything finding 3 reads from one run's map: the two-cloud verdict at two bin widths (with
    the native width's numbers) and the energy share below ``low_speed``."""
    r = two_clouds_at_two_widths(m, factor=rebin_factor, **two_clouds_criteria)
    n = r["native"]
    return {"verdict": r["verdict"], "found_native": n["found"],
            "found_rebinned": r[f"rebinned_x{rebin_factor}"]["found"],
            "lobe_ratio": n["lobe_ratio"], "saddle_ratio": n["saddle_ratio"], "separation": n["separation"],
            "slow_high_load": n["slow_high_load"], "lobe": n["lobe"], "partner": n["partner"],
            "peaks": n["peaks"], "share_below_low_speed": energy_share_below(m, low_speed),
            "bin_width": r["bin_width"], "criteria": dict(two_clouds_criteria), "rebin": rebin_factor}
