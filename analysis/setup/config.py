"""What a configuration says about a block size, a friction case and the time step.

Readers of config values with the schema's defaults (:mod:`analysis.setup.schema`): a block size's
layout, model and geometry (:mod:`analysis.setup.geometry`), the engine that runs it, the one time-step
stability formula (:func:`stable_dt`) and the time step it gives (:func:`size_dt`), a case's friction
parameters and plot style. The checks are in :mod:`analysis.setup.checks`, the findings' spec in
:mod:`analysis.setup.specs`.
"""
from __future__ import annotations

import math
from typing import Any

from .geometry import block_props, superquadric_props
from .schema import config_value, schema_default, size_default


class ConfigError(ValueError):
    """A configuration value is not allowed; the message names key, value and what is allowed."""


def merge_configs(base: dict, override: dict) -> dict:
    """``override`` over ``base`` as Snakemake merges --configfile: dicts key by key, the rest replaced."""
    out = dict(base)
    for k, v in override.items():
        out[k] = merge_configs(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


# ----------------------------------------------------------------------------- block sizes
def block_orientations(config: dict, size: str) -> int:
    """Number of template orientations of a block size (block_sizes.<size>.orientations, default 12)."""
    v = (config["block_sizes"][size] or {}).get("orientations")
    return int(v if v is not None else size_default("orientations"))


def block_layout(config: dict, size: str) -> dict:
    """Sphere layout of a block size's clump: dict(layout, corner_radius) from block_sizes.<size>
    (defaults grid, 0 = the grid's radius; analysis/setup/geometry.py)."""
    b = config["block_sizes"][size] or {}
    return {"layout": str(b.get("layout") or size_default("layout")),
            "corner_radius": float(b.get("corner_radius") or size_default("corner_radius"))}


def block_model(config: dict, size: str) -> str:
    """Block model of a block size: block_sizes.<size>.block_model, clump | superquadric (default clump)."""
    b = config["block_sizes"][size] or {}
    return str(b.get("block_model") or size_default("block_model"))


def block_blockiness(config: dict, size: str) -> float:
    """Superquadric blockiness of a block size (block_sizes.<size>.blockiness, default 8)."""
    v = (config["block_sizes"][size] or {}).get("blockiness")
    return float(v if v is not None else size_default("blockiness"))


def engine_binary(config: dict, size: str) -> str:
    """The engine that runs a block size: engine.binary for clumps, engine.binary_superquadric (the
    superquadric build, docs/superquadric.md) for superquadric blocks."""
    e = config["engine"]
    if block_model(config, size) == "superquadric":
        return str(e.get("binary_superquadric") or schema_default("engine", "binary_superquadric"))
    return str(e["binary"])


def box_flange(config: dict) -> float:
    """Flange width of the shear box [m] (box.flange; inputs/lib/walls.in)."""
    return float(config_value(config, "box", "flange"))


def block_geometry(config: dict, size: str) -> dict:
    """Geometry and mass of a block size's template as analysis/setup/templates.py builds it from config:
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


# ----------------------------------------------------------------------------- the time step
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
    f = float(config_value(config, "numerics", "dt_safety"))
    return {"k": k, "m_red": m_red, "omega": omega, "zeta": zeta, "dt_c": dt_c, "safety": f,
            "dt_max": f * dt_c, "geometry": g}


def size_dt(config: dict, size: str) -> float:
    """Time step [s] of a block size: block_sizes.<size>.dt, or with ``dt: auto``
    numerics.dt_auto_fraction x the stability estimate dt_c of :func:`stable_dt` (docs/scaling.md)."""
    dt = config["block_sizes"][size]["dt"]
    if dt == "auto":
        return float(config_value(config, "numerics", "dt_auto_fraction")) * stable_dt(config, size)["dt_c"]
    return float(dt)


def resolve_auto_dt(config: dict) -> dict:
    """A copy of ``config`` with every ``dt: auto`` replaced by its number (:func:`size_dt`), so the rules
    and decks see one time step per size."""
    sizes = {name: (dict(b, dt=size_dt(config, name)) if isinstance(b, dict) and b.get("dt") == "auto" else b)
             for name, b in (config.get("block_sizes") or {}).items()}
    return {**config, "block_sizes": sizes}


# ----------------------------------------------------------------------------- friction cases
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
