"""The analysis's reading of a configuration: the cases and thresholds of the three findings, the Fig. 5
window, the diagnostics' numbers and the figures' selections (config.analysis with the schema's defaults);
the one place analysis/ reads them.
"""
from __future__ import annotations

from typing import Any

from .config import ConfigError
from .schema import config_value

FINDING_CASE_KEYS = ("reference_case", "finding1.comparable_to", "finding1.well_below", "finding2.baseline",
                     "finding3.baseline", "finding3.similar")


def findings_spec(config: dict) -> dict:
    """The cases and thresholds of the three findings, from config.analysis (schema defaults where
    absent); the one place analysis/ reads them. Raises ConfigError if a named case is not defined
    under friction_cases (a defined case that is not run makes its finding "cannot be tested")."""
    an = (config or {}).get("analysis") or {}

    def get(*path):
        return config_value({"analysis": an}, "analysis", *path)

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
    w = config_value({"analysis": (config or {}).get("analysis") or {}}, "analysis", "fig5_window")
    return float(w[0]), (None if w[1] is None else float(w[1]))


def diagnostics_spec(config: dict) -> dict:
    """config analysis.diagnostics with schema defaults: fast_speed [m/s], spectrum_segment [m], bump_band [-]."""
    an = {"analysis": (config or {}).get("analysis") or {}}
    return {k: float(config_value(an, "analysis", "diagnostics", k)) for k in ("fast_speed", "spectrum_segment", "bump_band")}


def finding_case_errors(config: dict) -> list[str]:
    """Every case name the findings and figures use must be defined under friction_cases."""
    an = config.get("analysis") or {}
    defined = config.get("friction_cases") or {}
    out = []
    named: list[tuple[str, Any]] = []
    for key in FINDING_CASE_KEYS:
        try:
            v = config_value({"analysis": an}, "analysis", *key.split("."))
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


