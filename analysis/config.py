"""Configuration checks run by the Snakefile before any job starts.

``check_config`` first validates against the JSON schema (workflow/schemas/config.schema.yaml)
with messages that name the key, the value and what is allowed, then applies the checks a schema
cannot express. Any problem raises :class:`ConfigError` listing all of them.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import yaml

from .templates import block_props, superquadric_props

REPO = Path(__file__).resolve().parent.parent
SCHEMA_PATH = REPO / "workflow" / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A configuration value is not allowed; the message names key, value and what is allowed."""


def load_schema(path: str | Path = SCHEMA_PATH) -> dict:
    with open(path) as fh:
        return yaml.safe_load(fh)


def _key(path) -> str:
    return ".".join(str(p) for p in path) or "<top level>"


def _describe(err) -> str:
    """One line: key, value, what is allowed."""
    v = err.validator
    val = err.validator_value
    key = _key(err.absolute_path)
    inst = err.instance
    allowed = {
        "minimum": f"a number >= {val}",
        "exclusiveMinimum": f"a number > {val}",
        "maximum": f"a number <= {val}",
        "exclusiveMaximum": f"a number < {val}",
        "type": f"a value of type {val}",
        "enum": f"one of {val}",
        "pattern": f"a string matching {val!r}",
        "minItems": f"at least {val} item(s)",
        "maxItems": f"at most {val} item(s)",
        "uniqueItems": "items without duplicates",
        "minProperties": f"at least {val} entr(y/ies)",
        "const": f"{val!r}",
    }.get(v)
    if v == "required":
        missing = [k for k in val if isinstance(inst, dict) and k not in inst]
        return f"config key {key}: missing required key(s) {missing}"
    if v == "additionalProperties":
        return f"config key {key}: unknown key(s) ({err.message}); allowed keys are in {SCHEMA_PATH.name}"
    if allowed is None:
        return f"config key {key} = {inst!r}: {err.message}"
    return f"config key {key} = {inst!r} is not allowed; allowed: {allowed}"


def schema_errors(config: dict, schema: dict | None = None) -> list[str]:
    import jsonschema

    schema = load_schema() if schema is None else schema
    cls = jsonschema.validators.validator_for(schema)
    validator = cls(schema)
    errs = sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    return [_describe(e) for e in errs]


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
    if isinstance(w, list) and len(w) == 2 and _num(w[0]) and (w[1] is None or _num(w[1])):
        end = disp if w[1] is None else w[1]
        if _num(end) and not w[0] < end:
            out.append(f"config key analysis.fig5_window = {w!r} is not allowed; allowed: [start, end] with "
                       f"start < end (end null = loading.displacement = {disp!r})")
        elif _num(disp) and w[1] is not None and w[1] > disp * (1 + 1e-9):
            out.append(f"config key analysis.fig5_window = {w!r} is not allowed; allowed: end <= "
                       f"loading.displacement (= {disp!r})")
    if an.get("fig5_size") is not None and an.get("fig5_size") not in (config.get("block_sizes") or {}):
        out.append(f"config key analysis.fig5_size = {an['fig5_size']!r} is not allowed; "
                   f"allowed: names defined under block_sizes: {sorted(config.get('block_sizes') or {})}")
    return out


# ----------------------------------------------------------------------------- defaults, helpers
def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


@functools.lru_cache(maxsize=1)
def _schema_defaults() -> dict:
    return load_schema()


def schema_default(*path: str):
    """The schema's ``default:`` of a key (e.g. ``schema_default("analysis", "reference_case")``);
    the schema is the one place defaults are written."""
    node = _schema_defaults()
    for k in path:
        node = node["properties"][k] if "properties" in node and k in node["properties"] else None
        if node is None:
            raise KeyError(".".join(path))
        if "$ref" in node:
            node = _resolve(node["$ref"])
    return node["default"]


def _resolve(ref: str) -> dict:
    node = _schema_defaults()
    for k in ref.lstrip("#/").split("/"):
        node = node[k]
    return node


def _get(config: dict, *path: str):
    """config value at ``path``, or the schema default when the key is absent."""
    node: Any = config
    for k in path:
        if not isinstance(node, dict) or k not in node or node[k] is None:
            return schema_default(*path)
        node = node[k]
    return node


def block_orientations(config: dict, size: str) -> int:
    """Number of template orientations of a block size (block_sizes.<size>.orientations, default 12)."""
    v = (config["block_sizes"][size] or {}).get("orientations")
    return int(v if v is not None else _resolve("#/definitions/size")["properties"]["orientations"]["default"])


def block_layout(config: dict, size: str) -> dict:
    """Sphere layout of a block size's clump: dict(layout, corner_radius) from block_sizes.<size>
    (defaults grid, 0 = the grid's radius; analysis/templates.py)."""
    b = config["block_sizes"][size] or {}
    props = _resolve("#/definitions/size")["properties"]
    return {"layout": str(b.get("layout") or props["layout"]["default"]),
            "corner_radius": float(b.get("corner_radius") or props["corner_radius"]["default"])}


def block_model(config: dict, size: str) -> str:
    """Block model of a block size: block_sizes.<size>.block_model, clump | superquadric (default clump)."""
    b = config["block_sizes"][size] or {}
    return str(b.get("block_model") or _resolve("#/definitions/size")["properties"]["block_model"]["default"])


def block_blockiness(config: dict, size: str) -> float:
    """Superquadric blockiness of a block size (block_sizes.<size>.blockiness, default 8)."""
    v = (config["block_sizes"][size] or {}).get("blockiness")
    return float(v if v is not None else _resolve("#/definitions/size")["properties"]["blockiness"]["default"])


def engine_binary(config: dict, size: str) -> str:
    """The engine that runs a block size: engine.binary for clumps, engine.binary_superquadric (the
    superquadric build, docs/superquadric.md) for superquadric blocks."""
    e = config["engine"]
    if block_model(config, size) == "superquadric":
        return str(e.get("binary_superquadric") or schema_default("engine", "binary_superquadric"))
    return str(e["binary"])


def box_flange(config: dict) -> float:
    """Flange width of the shear box [m] (box.flange; inputs/lib/walls.in)."""
    return float(_get(config, "box", "flange"))


def block_geometry(config: dict, size: str) -> dict:
    """Geometry and mass of a block size's template as analysis/templates.py builds it from config:
    d (sphere diameter), t (thickness), nsph (spheres per block), mass, rbound, area."""
    b = config["block_sizes"][size]
    if block_model(config, size) == "superquadric":
        sp = superquadric_props(float(b["width"]), float(b["height"]), float(config["box"].get("thickness") or 0.0),
                                float(config["material"]["density"]), block_blockiness(config, size),
                                int(b["resolution"]), float(b["ratio"]))
        sp.pop("pts")
        return sp
    bp = block_props(float(b["width"]), float(b["height"]), int(b["resolution"]),
                                      float(b["ratio"]), float(config["box"].get("thickness") or 0.0),
                                      float(config["material"]["density"]), **block_layout(config, size))
    bp.pop("pts")
    return bp


def stable_dt(config: dict, size: str) -> dict:
    """Time-step stability estimate of a block size: the critical step dt_c of the stiffest contact on
    the reduced mass of two sphere shares of a clump, and the accepted bound dt_safety x dt_c.
    Formula, reasoning and numbers: docs/pipeline.md, "Cross-value checks", item 1."""
    g = block_geometry(config, size)
    m = config["material"]
    k = max(float(m["normal_stiffness"]), float(m["tangential_stiffness"])) * g["t"]
    m_red = g["mass"] / g["nsph"] / 2.0
    zeta = float(m["damping_ratio"])
    omega = math.sqrt(k / m_red)
    dt_c = 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)
    f = float(_get(config, "numerics", "dt_safety"))
    return {"k": k, "m_red": m_red, "omega": omega, "zeta": zeta, "dt_c": dt_c, "safety": f,
            "dt_max": f * dt_c, "geometry": g}


def size_dt(config: dict, size: str) -> float:
    """Time step [s] of a block size: block_sizes.<size>.dt, or with ``dt: auto``
    numerics.dt_auto_fraction x the stability estimate dt_c of :func:`stable_dt` (docs/scaling.md)."""
    dt = config["block_sizes"][size]["dt"]
    if dt == "auto":
        return float(_get(config, "numerics", "dt_auto_fraction")) * stable_dt(config, size)["dt_c"]
    return float(dt)


def resolve_auto_dt(config: dict) -> dict:
    """A copy of ``config`` with every ``dt: auto`` replaced by its number (:func:`size_dt`), so the rules
    and decks see one time step per size."""
    sizes = {name: (dict(b, dt=size_dt(config, name)) if isinstance(b, dict) and b.get("dt") == "auto" else b)
             for name, b in (config.get("block_sizes") or {}).items()}
    return {**config, "block_sizes": sizes}


FINDING_CASE_KEYS = ("reference_case", "finding1.comparable_to", "finding1.well_below", "finding2.baseline",
                     "finding3.baseline", "finding3.similar")


def findings_spec(config: dict) -> dict:
    """The cases and thresholds of the three findings, from config.analysis (schema defaults where
    absent); the one place analysis/ reads them. Raises ConfigError if a named case is not defined
    under friction_cases (a defined case that is not run makes its finding "cannot be tested")."""
    an = (config or {}).get("analysis") or {}

    def get(*path):
        return _get({"analysis": an}, "analysis", *path)

    spec = {
        "reference": get("reference_case"),
        "comparable_to": get("finding1", "comparable_to"),
        "comparable_tolerance": float(get("finding1", "comparable_tolerance")),
        "well_below": list(get("finding1", "well_below")),
        "well_below_ratio": float(get("finding1", "well_below_ratio")),
        "baseline2": get("finding2", "baseline"),
        "baseline3": get("finding3", "baseline"),
        "similar3": get("finding3", "similar"),
        "two_clouds": {k: float(get("finding3", k))
                       for k in ("sigma", "min_lobe_ratio", "max_saddle_ratio", "min_separation")},
        "rebin": int(get("finding3", "rebin")),
        "low_speed": float(get("finding3", "low_speed")),
        "fig5_window": fig5_window({"analysis": an}),
        "bootstrap": {k: get("bootstrap", k) for k in ("n_resamples", "level", "rng_seed", "min_seeds")},
    }
    spec["compared"] = list(dict.fromkeys([spec["comparable_to"], *spec["well_below"]]))
    defined = (config or {}).get("friction_cases")
    if defined is not None:
        errs = finding_case_errors(config)
        if errs:
            raise ConfigError("invalid configuration:\n  - " + "\n  - ".join(errs))
    return spec


def fig5_window(config: dict) -> tuple[float, float | None]:
    """(start, end) [m] of shear displacement of Fig. 5 and finding 3 (analysis.fig5_window; end None =
    the end of the run)."""
    w = _get({"analysis": (config or {}).get("analysis") or {}}, "analysis", "fig5_window")
    return float(w[0]), (None if w[1] is None else float(w[1]))


def diagnostics_spec(config: dict) -> dict:
    """analysis.diagnostics with schema defaults: fast_speed [m/s], spectrum_segment [m], bump_band [-]."""
    an = {"analysis": (config or {}).get("analysis") or {}}
    return {k: float(_get(an, "analysis", "diagnostics", k)) for k in ("fast_speed", "spectrum_segment", "bump_band")}


def finding_case_errors(config: dict) -> list[str]:
    """Every case name the findings and figures use must be defined under friction_cases."""
    an = config.get("analysis") or {}
    defined = config.get("friction_cases") or {}
    out = []
    named: list[tuple[str, Any]] = []
    for key in FINDING_CASE_KEYS:
        try:
            v = _get({"analysis": an}, "analysis", *key.split("."))
        except KeyError:
            continue
        for i, n in enumerate(v if isinstance(v, list) else [v]):
            named.append((f"analysis.{key}" + (f".{i}" if isinstance(v, list) else ""), n))
    if an.get("specimen_case") is not None:
        named.append(("analysis.specimen_case", an["specimen_case"]))
    for key, n in named:
        if n not in defined:
            out.append(f"config key {key} = {n!r} is not allowed; allowed: a case defined under "
                       f"friction_cases: {sorted(defined)}")
    return out


def specimen_selection(config: dict) -> tuple[str, int]:
    """(case, seed) of the specimens of Fig. 2: analysis.specimen_case (default: the reference case)."""
    an = config.get("analysis") or {}
    case = an.get("specimen_case") or findings_spec(config)["reference"]
    return case, int(an.get("specimen_seed", 1))


def fig4_panels(config: dict) -> list[tuple[str, int]]:
    """Panels (size, seed) of Fig. 4: analysis.fig4_panels (the paper's layout) followed by every
    size x seed of the campaign not in it, so a new size or seed always gets a panel."""
    an = config.get("analysis") or {}
    panels = [(str(s), int(k)) for s, k in (an.get("fig4_panels") or [])]
    for s in config.get("sizes", []):
        for k in config.get("seeds", []):
            if (s, int(k)) not in panels:
                panels.append((s, int(k)))
    return panels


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
    if _num(disp) and _num(flange) and not disp < flange:
        out.append(f"config key loading.displacement = {disp!r} is not allowed; allowed: displacement < "
                   f"box.flange (= {flange!r} m): the flanges of the upper and lower box (inputs/lib/walls.in) "
                   f"close the gap that opens at the shear plane only while the offset is below their width")
    if _num(disp) and _num(L) and not disp < L / 2:
        out.append(f"config key loading.displacement = {disp!r} is not allowed; allowed: displacement < "
                   f"box.length / 2 (= {L / 2:g} m): beyond it less than half of the specimen stays sheared")
    # the velocity ramp must end before the shear does; re-consolidation limits in order
    ramp = ld.get("ramp_time")
    if _num(ramp) and _num(disp) and _num(v) and v > 0 and not ramp < disp / v:
        out.append(f"config key loading.ramp_time = {ramp!r} is not allowed; allowed: 0 <= ramp_time < "
                   f"displacement / shear_velocity (= {disp / v:g} s): the speed ramp must end before the shear")
    rc = num.get("reconsolidation") or {}
    if _num(rc.get("min_time")) and _num(rc.get("max_time")) and not rc["min_time"] <= rc["max_time"]:
        out.append(f"config key numerics.reconsolidation.min_time = {rc['min_time']!r} is not allowed; allowed: "
                   f"min_time <= max_time (= {rc['max_time']!r} s)")
    fa, fs = num.get("dt_auto_fraction"), num.get("dt_safety", schema_default("numerics", "dt_safety"))
    if _num(fa) and _num(fs) and fa > fs:
        out.append(f"config key numerics.dt_auto_fraction = {fa!r} is not allowed; allowed: <= numerics.dt_safety "
                   f"(= {fs!r}): dt: auto must lie inside the accepted bound")
    for name in config.get("sizes") or []:
        b = sizes.get(name)
        if isinstance(b, dict) and b.get("dt") == "auto":
            try:
                b = dict(b, dt=size_dt(config, name))
            except (TypeError, ValueError, KeyError):
                continue   # the schema reports missing/ill-typed keys
        if not isinstance(b, dict) or not all(_num(b.get(k)) for k in ("width", "height", "resolution", "ratio", "dt")):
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
            if _num(val) and val < MIN_BLOCKS * h * (1 - 1e-9):
                out.append(f"config key {key} = {val!r} is not allowed with block size {name!r}; allowed: "
                           f"{key} >= {MIN_BLOCKS} x block_sizes.{name}.height (= {MIN_BLOCKS * h:g} m): each half "
                           f"of the specimen must hold at least {MIN_BLOCKS // 2} block lengths")
        if not all(_num(mat.get(k)) for k in ("density", "normal_stiffness", "tangential_stiffness", "damping_ratio")):
            continue
        if not (_num(box.get("thickness", 0.0)) and mat["density"] > 0 and mat["normal_stiffness"] > 0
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
            if _num(num.get(k)) and num[k] < dt * (1 - 1e-9):
                out.append(f"config key numerics.{k} = {num[k]!r} is not allowed; allowed: >= the time step "
                           f"block_sizes.{name}.dt (= {dt!r} s)")
        # (6) contacts stiff enough: overlap under the load << sphere size
        g_acc = mat.get("gravity", 0.0) if _num(mat.get("gravity")) else 0.0
        sn = ld.get("sigma_n") if _num(ld.get("sigma_n")) else 0.0
        if _num(H):
            delta = (sn + mat["density"] * g_acc * H) * h / mat["normal_stiffness"]
            d = st["geometry"]["d"]
            if delta > MAX_OVERLAP * d:
                out.append(f"config key material.normal_stiffness = {mat['normal_stiffness']!r} is not allowed with "
                           f"block size {name!r}; allowed: overlap estimate (loading.sigma_n + density x gravity x "
                           f"box.target_height) x block height / normal_stiffness = {delta:.3g} m <= {MAX_OVERLAP:g} x "
                           f"sphere diameter (= {MAX_OVERLAP * d:.3g} m)")
    # (7) the force window spans enough shear to average over
    fw = an.get("force_window")
    if isinstance(fw, list) and len(fw) == 2 and all(_num(x) for x in fw) and fw[0] < fw[1]:
        sw = (an.get("sawtooth") or {}).get("smooth_window")
        if _num(sw) and not sw < fw[1] - fw[0]:
            out.append(f"config key analysis.sawtooth.smooth_window = {sw!r} is not allowed; allowed: < the force "
                       f"window's length (analysis.force_window {fw!r}: {fw[1] - fw[0]:g} m)")
        ts = num.get("timeseries_interval")
        if _num(v) and v > 0 and _num(ts) and (fw[1] - fw[0]) / v < MIN_WINDOW_SAMPLES * ts:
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


MIN_BLOCKS = 4            # box.length and box.target_height >= this many block long sides
MAX_OVERLAP = 0.05        # overlap estimate <= this fraction of the sphere diameter
MIN_WINDOW_SAMPLES = 10   # force window >= this many time-series samples


def merge_configs(base: dict, override: dict) -> dict:
    """``override`` over ``base`` as Snakemake merges --configfile: dicts key by key, the rest replaced."""
    out = dict(base)
    for k, v in override.items():
        out[k] = merge_configs(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def check_config(config: dict, schema: dict | None = None) -> None:
    """Raise ConfigError naming every bad key (schema first, then semantic checks)."""
    errs = schema_errors(config, schema)
    errs += [e for e in semantic_errors(config) if e not in errs]
    errs += [e for e in finding_case_errors(config) if e not in errs]
    errs += [e for e in cross_value_errors(config) if e not in errs]
    if errs:
        raise ConfigError("invalid configuration:\n  - " + "\n  - ".join(errs))


def case_params(config: dict, case: str) -> dict[str, Any]:
    """Friction parameters of a case as the four numbers of the rate-dependent law.

    A constant case is mu_slow = mu_fast = mu (the law then does not depend on v).
    """
    c = config["friction_cases"][case]
    if c["law"] == "rate_state":
        # mu_slow = mu_fast = mu0 only fill the rate_dependent parameters the deck always defines
        # (unused by rate_state); the law's own numbers are under rs
        rs = {k: float(c[k]) for k in ("mu0", "A", "B", "V0", "Dc", "t_c", "mu_max", "v_init_min")}
        rs["law"] = {"aging": 0, "slip_time": 1}[c["evolution"]]
        return {"law": "rate_state", "mu_slow": rs["mu0"], "mu_fast": rs["mu0"], "v_low": 1e-6,
                "v_high": 1e-2, "rs": rs}
    if c["law"] == "constant":
        return {"law": "constant", "mu_slow": float(c["mu"]), "mu_fast": float(c["mu"]),
                "v_low": 1e-6, "v_high": 1e-2}
    return {"law": c["law"], "mu_slow": float(c["mu_slow"]), "mu_fast": float(c["mu_fast"]),
            "v_low": float(c["v_low"]), "v_high": float(c["v_high"])}


# fall-back encoding of a case without friction_cases.<name>.style, by its position under friction_cases
FALLBACK_COLORS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:grey")
FALLBACK_MARKERS = ("v", "P", "X", "*", "h", "<", ">")


def case_style(config: dict, case: str) -> dict[str, str]:
    cases = config.get("friction_cases", {}) or {}
    st = dict((cases.get(case, {}) or {}).get("style", {}) or {})
    i = list(cases).index(case) if case in cases else 0
    color, marker = FALLBACK_COLORS[i % len(FALLBACK_COLORS)], FALLBACK_MARKERS[i % len(FALLBACK_MARKERS)]
    st.setdefault("color", color)
    st.setdefault("marker", marker)
    st.setdefault("label", case)
    return st
