"""Configuration checks run by the Snakefile before any job starts.

``check_config`` first validates against the JSON schema (workflow/schemas/config.schema.yaml)
with messages that name the key, the value and what is allowed, then applies the checks a schema
cannot express. Any problem raises :class:`ConfigError` listing all of them.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "workflow" / "schemas" / "config.schema.yaml"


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
    if an.get("fig5_size") is not None and an.get("fig5_size") not in (config.get("block_sizes") or {}):
        out.append(f"config key analysis.fig5_size = {an['fig5_size']!r} is not allowed; "
                   f"allowed: names defined under block_sizes: {sorted(config.get('block_sizes') or {})}")
    return out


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
    if errs:
        raise ConfigError("invalid configuration:\n  - " + "\n  - ".join(errs))


def case_params(config: dict, case: str) -> dict[str, Any]:
    """Friction parameters of a case as the four numbers of the rate-dependent law.

    A constant case is mu_slow = mu_fast = mu (the law then does not depend on v).
    """
    c = config["friction_cases"][case]
    if c["law"] == "constant":
        return {"law": "constant", "mu_slow": float(c["mu"]), "mu_fast": float(c["mu"]),
                "v_low": 1e-6, "v_high": 1e-2}
    return {"law": c["law"], "mu_slow": float(c["mu_slow"]), "mu_fast": float(c["mu_fast"]),
            "v_low": float(c["v_low"]), "v_high": float(c["v_high"])}


DEFAULT_STYLES = {"mu0.1": ("red", "o"), "mu0.4": ("green", "s"), "mu0.7": ("blue", "D"), "ratedep": ("black", "^")}


def case_style(config: dict, case: str) -> dict[str, str]:
    st = dict((config.get("friction_cases", {}).get(case, {}) or {}).get("style", {}) or {})
    color, marker = DEFAULT_STYLES.get(case, ("grey", "x"))
    st.setdefault("color", color)
    st.setdefault("marker", marker)
    st.setdefault("label", case)
    return st
