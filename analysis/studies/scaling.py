"""Scale rules of the scaling study (issue 16; docs/scaling.md): how a configuration of the paper's
campaign becomes the same experiment with more blocks (a bigger box) or with bigger blocks.

Two factors and two rules:

* ``block`` s_b: every length of a block and of the box is multiplied by s_b (block sizes, box, flange,
  wall panels' depth, thickness if set, shear displacement and every analysis window in metres of shear), so the number of
  blocks stays the paper's; ``box`` s_L: the box, flange and displacement only (same blocks, ~s_L^2 of them).
* ``speed`` s_v: the shear speed is multiplied by s_v (1 = the paper's 0.02 m/s, so slip speeds and
  mu(v) keep their meaning; s_v = s_b is the second series).
* ``load``: ``constant`` keeps sigma_n; ``lithostatic`` scales it with rho g H (sigma_n x s_L s_b), so the
  lid's share of the stress at the shear plane, sigma_n / (sigma_n + rho g H / 2), stays the paper's.

Time: the shear's displacement / speed grows by T = s_L s_b / s_v; every shear interval in seconds (speed
ramp, dumps, checkpoints, progress, histogram writes) grows by T, so each happens at the same shear
displacement. The packing and the re-consolidation before the shear do not depend on the shear speed:
their times (settle_time, reconsolidation min/max) grow with the lengths, s_L s_b, which is more than the
sqrt(s_L s_b) of a fall under gravity, so a bigger pile has at least the paper's time to come to rest.
The time step is ``dt: auto`` (analysis.setup.config.size_dt); dt_c grows by s_b (m*/k = rho w h / (2 n_sph E)
grows by s_b^2, analysis.setup.config.stable_dt), so a shear takes T / s_b = s_L / s_v times the paper's steps. The time-series interval stays 1 ms (the schema's
1 kHz floor): more samples per metre at bigger T, never fewer.

The rest criterion (KE per block, deck variable ke_block) keeps the rms speed of a block at rest the
paper's (about 8e-4 m/s, 4 % of 0.02 m/s): ke_block x s_b^3. The histogram's force bins move by whole decades
with the contact force (sigma x d x t: x stress factor x s_b^2), so the paper's bins keep their place in
the distribution.

Every function is pure: numbers (or a config dict) in, numbers (or a new dict) out.
"""
from __future__ import annotations

import math
from typing import Any

from ..setup.config import block_geometry, size_dt

LOAD_RULES = ("constant", "lithostatic")
# a scale's series -> its loading rule: the block series scale sigma_n with rho g H (lithostatic); the box
# series keep the paper's sigma_n (issue 16: "the same blocks in boxes of 2x and 4x the paper's L and H ... at
# the same sigma_n")
SERIES_LOAD = {"reference": "lithostatic", "block": "lithostatic", "block_speed": "lithostatic", "box": "constant"}

# deck default of the rest criterion (inputs/lib/vars.in ke_block) and the engine's default force bins
# (fix contact/energy fbins, docs/commands/fix_contact_energy.md)
KE_BLOCK = 1.0e-8                 # [J]
FORCE_BINS = (1.0e-3, 1.0e4)      # [N]
# deck default of the STL wall panels' half extent in z (inputs/lib/vars.in zwall): scaled with the box, so
# the panels' two triangles keep the paper's shape (a 15 m x 0.08 m panel is a "bad mesh" to LIGGGHTS)
WALL_HALF_DEPTH = 0.04            # [m]

# numerics.* intervals in seconds scaled with the shear's duration (timeseries_interval is not: 1 kHz floor)
SHEAR_TIMED = ("dump_interval", "checkpoint_interval", "progress_interval", "histogram_interval")


def _check_factor(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0):
        raise ValueError(f"scale factor {name} = {value!r} is not allowed; allowed: a finite number > 0")
    return float(value)


def time_factor(block: float, box: float, speed: float) -> float:
    """Factor of the run's duration: displacement (x box x block) / speed (x speed)."""
    return _check_factor("block", block) * _check_factor("box", box) / _check_factor("speed", speed)


def sigma_n_factor(block: float, box: float, rule: str) -> float:
    """Factor of the lid pressure: ``constant`` 1; ``lithostatic`` the factor of rho g H (box x block)."""
    if rule not in LOAD_RULES:
        raise ValueError(f"load rule {rule!r} is not allowed; allowed: one of {list(LOAD_RULES)}")
    return 1.0 if rule == "constant" else _check_factor("block", block) * _check_factor("box", box)


def force_bin_shift(block: float, stress: float) -> int:
    """Whole decades the histogram's force bins move: a sphere contact's force ~ stress x d x t grows by
    stress x block^2 (d and t both scale with the block)."""
    return round(math.log10(_check_factor("stress", stress) * _check_factor("block", block) ** 2))


def ke_block(block: float, base: float = KE_BLOCK) -> float:
    """Rest criterion per block [J] at the paper's rest speed: the block's mass grows by block^3."""
    return base * _check_factor("block", block) ** 3


def _scaled(d: dict, keys, f: float) -> dict:
    return {k: d[k] * f for k in keys if d.get(k) is not None}


def scaled_config(base: dict, *, block: float = 1.0, box: float = 1.0, speed: float = 1.0,
                  load: str = "lithostatic", sizes: list[str] | None = None) -> dict:
    """The override (a --configfile over ``base``) that scales ``base`` by the factors: the block sizes in
    ``sizes`` (default base's ``sizes``) with ``dt: auto``, box, loading, the timed numerics, the
    analysis windows in metres of shear, the rest criterion and the force bins. Keys not touched by a
    rule are left out (they come from ``base``)."""
    sl, sb = box, block
    length = _check_factor("box", sl) * _check_factor("block", sb)
    T = time_factor(sb, sl, speed)
    sf = sigma_n_factor(sb, sl, load)
    sizes = list(base["sizes"] if sizes is None else sizes)
    bs = {}
    for name in sizes:
        b = base["block_sizes"][name]
        bs[name] = {**b, "width": b["width"] * sb, "height": b["height"] * sb, "dt": "auto"}
    bx = base["box"]
    box_out = {"length": bx["length"] * length, "target_height": bx["target_height"] * length,
               "thickness": bx["thickness"] * sb, "flange": bx.get("flange", 0.08) * length,
               "wall_half_depth": bx.get("wall_half_depth", WALL_HALF_DEPTH) * length}
    ld = base["loading"]
    loading = {"sigma_n": ld["sigma_n"] * sf, "shear_velocity": ld["shear_velocity"] * speed,
               "displacement": ld["displacement"] * length}
    if ld.get("ramp_time") is not None:
        loading["ramp_time"] = ld["ramp_time"] * T
    num = base["numerics"]
    numerics: dict[str, Any] = {"settle_time": num["settle_time"] * length, **_scaled(num, SHEAR_TIMED, T)}
    rc = num.get("reconsolidation")
    if rc:
        numerics["reconsolidation"] = {**rc, **_scaled(rc, ("min_time", "max_time"), length)}
    numerics["ke_block"] = ke_block(sb, float(num.get("ke_block", KE_BLOCK)))
    shift = force_bin_shift(sb, sf)
    lo, hi = num.get("histogram_force_range", FORCE_BINS)
    numerics["histogram_force_range"] = [lo * 10.0 ** shift, hi * 10.0 ** shift]
    an = base["analysis"]
    analysis: dict[str, Any] = {"force_window": [x * length for x in an["force_window"]]}
    if an.get("fig5_window") is not None:
        w = an["fig5_window"]
        analysis["fig5_window"] = [w[0] * length, None if w[1] is None else w[1] * length]
    analysis["sawtooth"] = {**an["sawtooth"], "smooth_window": an["sawtooth"]["smooth_window"] * length}
    if (an.get("diagnostics") or {}).get("spectrum_segment") is not None:
        analysis["diagnostics"] = {**an["diagnostics"],
                                   "spectrum_segment": an["diagnostics"]["spectrum_segment"] * length}
    return {"block_sizes": bs, "box": box_out, "loading": loading, "numerics": numerics, "analysis": analysis,
            "scaling": {"block_factor": float(sb), "box_factor": float(sl), "speed_factor": float(speed),
                        "load_rule": load}}


def run_cost(config: dict, size: str) -> dict:
    """Steps of one shear run of a size (ramp/2 + displacement / speed, over dt) and its block count
    estimate (the deck's floor(phi_est L H / block area), phi_est = 0.87): the block-steps a run costs."""
    ld = config["loading"]
    dt = size_dt(config, size)
    t = float(ld["displacement"]) / float(ld["shear_velocity"]) + 0.5 * float(ld.get("ramp_time", 0.0))
    g = block_geometry(config, size)
    nblocks = math.floor(PHI_EST * float(config["box"]["length"]) * float(config["box"]["target_height"]) / g["area"])
    steps = t / dt
    return {"dt": dt, "shear_time": t, "steps": steps, "blocks": nblocks, "block_steps": steps * nblocks}


PHI_EST = 0.87    # inputs/lib/vars.in phi_est: the deck's block count is floor(phi_est L H / block area)


def scale_overrides(base: dict, spec: dict) -> dict:
    """The keys one scale of the study changes over ``base`` (config/studies/scaling.yaml, ``scales.<name>``:
    series, block, box, speed factors; optional seeds and resources): :func:`scaled_config` with the
    series' loading rule, the series named, the scale's seeds and resources."""
    series = spec["series"]
    out = scaled_config(base, block=spec.get("block", 1), box=spec.get("box", 1), speed=spec.get("speed", 1),
                        load=SERIES_LOAD[series])
    out["scaling"]["series"] = series
    for k in ("seeds", "resources"):
        if k in spec:
            out[k] = spec[k]
    return out
