"""Configuration checks run by the Snakefile before any job starts.

``check_config`` first validates against the JSON schema (workflow/schemas/config.schema.yaml)
with messages that name the key, the value and what is allowed, then applies the checks a schema
cannot express. Any problem raises :class:`analysis.setup.config.ConfigError` listing all of them.
"""
from __future__ import annotations

from .config import ConfigError, box_flange, size_dt, stable_dt
from .schema import is_number, schema_default, schema_errors
from .specs import finding_case_errors

MIN_BLOCKS = 4            # box.length and box.target_height >= this many block long sides
MAX_OVERLAP = 0.05        # overlap estimate <= this fraction of the sphere diameter
MIN_WINDOW_SAMPLES = 10   # force window >= this many time-series samples


def semantic_errors(config: dict) -> list[str]:
    """Checks the schema cannot express."""
    out: list[str] = []
    cases = config.get("friction_cases", {}) or {}
    for name, c in cases.items():
        if not isinstance(c, dict):
            continue
        if c.get("law") == "rate_dependent":
            vl, vh = c.get("v_low"), c.get("v_high")
            if isinstance(vl, (int, float)) and isinstance(vh, (int, float)) and not vl < vh:
                out.append(f"config key friction_cases.{name}.v_low = {vl!r} is not allowed; "
                           f"allowed: v_low < v_high (= {vh!r})")
            ms, mf = c.get("mu_slow"), c.get("mu_fast")
            if (isinstance(ms, (int, float)) and isinstance(mf, (int, float)) and mf > ms
                    and not c.get("allow_mu_fast_above_slow", False)):
                out.append(f"config key friction_cases.{name}.mu_fast = {mf!r} is not allowed; "
                           f"allowed: mu_fast <= mu_slow (= {ms!r}), or set "
                           f"friction_cases.{name}.allow_mu_fast_above_slow: true")
        if c.get("law") == "rate_state" and c.get("evolution") == "slip_time":
            tc = c.get("t_c")
            if isinstance(tc, (int, float)) and not tc > 0:
                out.append(f"config key friction_cases.{name}.t_c = {tc!r} is not allowed; "
                           f"allowed: t_c > 0 s with evolution: slip_time")
        for k in ("mu", "mu_slow", "mu_fast"):
            if isinstance(c.get(k), (int, float)) and c[k] < 0:
                # also in the schema; kept so the semantic check alone is complete
                msg = f"config key friction_cases.{name}.{k} = {c[k]!r} is not allowed; allowed: a number >= 0"
                if msg not in out:
                    out.append(msg)
    for sel, table in (("cases", "friction_cases"), ("sizes", "block_sizes")):
        defined = config.get(table, {}) or {}
        for n in config.get(sel, []) or []:
            if n not in defined:
                out.append(f"config key {sel} contains {n!r}, which is not allowed; "
                           f"allowed: names defined under {table}: {sorted(defined)}")
    an = config.get("analysis", {}) or {}
    disp = (config.get("loading", {}) or {}).get("displacement")
    fw = an.get("force_window")
    if isinstance(fw, list) and len(fw) == 2 and all(isinstance(x, (int, float)) for x in fw):
        if not fw[0] < fw[1]:
            out.append(f"config key analysis.force_window = {fw!r} is not allowed; allowed: [start, end] with start < end")
        elif isinstance(disp, (int, float)) and fw[1] > disp * (1 + 1e-9):
            out.append(f"config key analysis.force_window = {fw!r} is not allowed; allowed: "
                       f"end <= loading.displacement (= {disp!r})")
    w = an.get("fig5_window")
    if isinstance(w, list) and len(w) == 2 and is_number(w[0]) and (w[1] is None or is_number(w[1])):
        end = disp if w[1] is None else w[1]
        if is_number(end) and not w[0] < end:
            out.append(f"config key analysis.fig5_window = {w!r} is not allowed; allowed: [start, end] with "
                       f"start < end (end null = loading.displacement = {disp!r})")
        elif is_number(disp) and w[1] is not None and w[1] > disp * (1 + 1e-9):
            out.append(f"config key analysis.fig5_window = {w!r} is not allowed; allowed: end <= "
                       f"loading.displacement (= {disp!r})")
    if an.get("fig5_size") is not None and an.get("fig5_size") not in (config.get("block_sizes") or {}):
        out.append(f"config key analysis.fig5_size = {an['fig5_size']!r} is not allowed; "
                   f"allowed: names defined under block_sizes: {sorted(config.get('block_sizes') or {})}")
    return out


# ----------------------------------------------------------------------------- cross-value checks
def cross_value_errors(config: dict) -> list[str]:
    """Values each valid alone but impossible or unstable together (formulas: docs/pipeline.md,
    "Cross-value checks"). Size checks apply to the sizes in ``sizes`` (the ones that run)."""
    out: list[str] = []
    sizes = config.get("block_sizes") or {}
    box = config.get("box") or {}
    ld = config.get("loading") or {}
    mat = config.get("material") or {}
    num = config.get("numerics") or {}
    an = config.get("analysis") or {}
    disp, v = ld.get("displacement"), ld.get("shear_velocity")
    L, H = box.get("length"), box.get("target_height")
    # (1) the upper box's flanges must cover the shear plane over the whole displacement
    try:
        flange = box_flange(config)
    except (TypeError, ValueError):
        flange = None
    if is_number(disp) and is_number(flange) and not disp < flange:
        out.append(f"config key loading.displacement = {disp!r} is not allowed; allowed: displacement < "
                   f"box.flange (= {flange!r} m): the flanges of the upper and lower box (inputs/lib/walls.in) "
                   f"close the gap that opens at the shear plane only while the offset is below their width")
    if is_number(disp) and is_number(L) and not disp < L / 2:
        out.append(f"config key loading.displacement = {disp!r} is not allowed; allowed: displacement < "
                   f"box.length / 2 (= {L / 2:g} m): beyond it less than half of the specimen stays sheared")
    # the velocity ramp must end before the shear does; re-consolidation limits in order
    ramp = ld.get("ramp_time")
    if is_number(ramp) and is_number(disp) and is_number(v) and v > 0 and not ramp < disp / v:
        out.append(f"config key loading.ramp_time = {ramp!r} is not allowed; allowed: 0 <= ramp_time < "
                   f"displacement / shear_velocity (= {disp / v:g} s): the speed ramp must end before the shear")
    rc = num.get("reconsolidation") or {}
    if is_number(rc.get("min_time")) and is_number(rc.get("max_time")) and not rc["min_time"] <= rc["max_time"]:
        out.append(f"config key numerics.reconsolidation.min_time = {rc['min_time']!r} is not allowed; allowed: "
                   f"min_time <= max_time (= {rc['max_time']!r} s)")
    fa, fs = num.get("dt_auto_fraction"), num.get("dt_safety", schema_default("numerics", "dt_safety"))
    if is_number(fa) and is_number(fs) and fa > fs:
        out.append(f"config key numerics.dt_auto_fraction = {fa!r} is not allowed; allowed: <= numerics.dt_safety "
                   f"(= {fs!r}): dt: auto must lie inside the accepted bound")
    for name in config.get("sizes") or []:
        b = sizes.get(name)
        if isinstance(b, dict) and b.get("dt") == "auto":
            try:
                b = dict(b, dt=size_dt(config, name))
            except (TypeError, ValueError, KeyError):
                continue   # the schema reports missing/ill-typed keys
        if not isinstance(b, dict) or not all(is_number(b.get(k)) for k in ("width", "height", "resolution", "ratio", "dt")):
            continue   # the schema reports missing/ill-typed keys
        w, h, dt = b["width"], b["height"], b["dt"]
        # (1b) keys of one block model only: a value that would be silently ignored is an error
        if b.get("block_model") == "superquadric":
            for key, default in (("layout", "grid"), ("corner_radius", 0.0)):
                if b.get(key) not in (None, default):
                    out.append(f"config key block_sizes.{name}.{key} = {b[key]!r} is not allowed with block_model "
                               f"superquadric; allowed: leave it out ({key} shapes a clump's spheres; a superquadric "
                               f"block is shaped by blockiness)")
        elif b.get("blockiness") is not None:
            out.append(f"config key block_sizes.{name}.blockiness = {b['blockiness']!r} is not allowed with block_model "
                       f"{b.get('block_model') or 'clump'}; allowed: blockiness only with block_model superquadric")
        # (2) width is the short side
        if not w <= h:
            out.append(f"config key block_sizes.{name}.width = {w!r} is not allowed; allowed: width (short side) "
                       f"<= height (long side, = {h!r})")
            continue
        # (3) the box holds the blocks: L and H each at least MIN_BLOCKS long sides
        for key, val in (("box.length", L), ("box.target_height", H)):
            if is_number(val) and val < MIN_BLOCKS * h * (1 - 1e-9):
                out.append(f"config key {key} = {val!r} is not allowed with block size {name!r}; allowed: "
                           f"{key} >= {MIN_BLOCKS} x block_sizes.{name}.height (= {MIN_BLOCKS * h:g} m): each half "
                           f"of the specimen must hold at least {MIN_BLOCKS // 2} block lengths")
        if not all(is_number(mat.get(k)) for k in ("density", "normal_stiffness", "tangential_stiffness", "damping_ratio")):
            continue
        if not (is_number(box.get("thickness", 0.0)) and mat["density"] > 0 and mat["normal_stiffness"] > 0
                and 0 <= mat["damping_ratio"] <= 1 and b["resolution"] >= 1 and b["ratio"] >= 1):
            continue
        try:
            st = stable_dt(config, name)
        except (TypeError, ValueError, KeyError):
            continue
        # (4) time step inside the contact's stability limit
        if dt > st["dt_max"] * (1 + 1e-9):
            out.append(f"config key block_sizes.{name}.dt = {dt!r} is not allowed; allowed: dt <= "
                       f"{st['dt_max']:.3g} s = numerics.dt_safety ({st['safety']:g}) x dt_c, dt_c = 2/omega x "
                       f"(sqrt(1+zeta^2) - zeta) = {st['dt_c']:.3g} s, omega = sqrt(k/m*) with k = max(normal, "
                       f"tangential stiffness) x thickness = {st['k']:.4g} N/m, m* = block mass / spheres / 2 = "
                       f"{st['m_red']:.4g} kg, zeta = {st['zeta']:g} (docs/pipeline.md)")
        # (5) output intervals at least one step
        for k in ("timeseries_interval", "histogram_interval", "checkpoint_interval", "dump_interval",
                  "progress_interval"):
            if is_number(num.get(k)) and num[k] < dt * (1 - 1e-9):
                out.append(f"config key numerics.{k} = {num[k]!r} is not allowed; allowed: >= the time step "
                           f"block_sizes.{name}.dt (= {dt!r} s)")
        # (6) contacts stiff enough: overlap under the load << sphere size
        g_acc = mat.get("gravity", 0.0) if is_number(mat.get("gravity")) else 0.0
        sn = ld.get("sigma_n") if is_number(ld.get("sigma_n")) else 0.0
        if is_number(H):
            delta = (sn + mat["density"] * g_acc * H) * h / mat["normal_stiffness"]
            d = st["geometry"]["d"]
            if delta > MAX_OVERLAP * d:
                out.append(f"config key material.normal_stiffness = {mat['normal_stiffness']!r} is not allowed with "
                           f"block size {name!r}; allowed: overlap estimate (loading.sigma_n + density x gravity x "
                           f"box.target_height) x block height / normal_stiffness = {delta:.3g} m <= {MAX_OVERLAP:g} x "
                           f"sphere diameter (= {MAX_OVERLAP * d:.3g} m)")
    # (7) the force window spans enough shear to average over
    fw = an.get("force_window")
    if isinstance(fw, list) and len(fw) == 2 and all(is_number(x) for x in fw) and fw[0] < fw[1]:
        sw = (an.get("sawtooth") or {}).get("smooth_window")
        if is_number(sw) and not sw < fw[1] - fw[0]:
            out.append(f"config key analysis.sawtooth.smooth_window = {sw!r} is not allowed; allowed: < the force "
                       f"window's length (analysis.force_window {fw!r}: {fw[1] - fw[0]:g} m)")
        ts = num.get("timeseries_interval")
        if is_number(v) and v > 0 and is_number(ts) and (fw[1] - fw[0]) / v < MIN_WINDOW_SAMPLES * ts:
            out.append(f"config key analysis.force_window = {fw!r} is not allowed; allowed: a window lasting at least "
                       f"{MIN_WINDOW_SAMPLES} samples: (end - start) / loading.shear_velocity >= {MIN_WINDOW_SAMPLES} x "
                       f"numerics.timeseries_interval (= {MIN_WINDOW_SAMPLES * ts:g} s)")
    # (8) fix multisphere/planar runs serial only
    eng = config.get("engine") or {}
    ranks = eng.get("mpi_ranks", 1)
    if eng.get("integrator", schema_default("engine", "integrator")) == "planar" and isinstance(ranks, int) and ranks > 1:
        out.append(f"config key engine.mpi_ranks = {ranks!r} is not allowed with engine.integrator = 'planar'; "
                   f"allowed: 1 (fix multisphere/planar is serial), or engine.integrator: multisphere")
    return out


def check_config(config: dict, schema: dict | None = None) -> None:
    """Raise ConfigError naming every bad key (schema first, then semantic checks)."""
    errs = schema_errors(config, schema)
    errs += [e for e in semantic_errors(config) if e not in errs]
    errs += [e for e in finding_case_errors(config) if e not in errs]
    errs += [e for e in cross_value_errors(config) if e not in errs]
    if errs:
        raise ConfigError("invalid configuration:\n  - " + "\n  - ".join(errs))
