"""The configuration's JSON schema (workflow/schemas/config.schema.yaml): loading it, its errors worded
for a user (key, value, what is allowed), and its ``default:`` values, the one place defaults are written.
"""
from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[2]
SCHEMA_PATH = REPO / "workflow" / "schemas" / "config.schema.yaml"


def load_schema(path: str | Path = SCHEMA_PATH) -> dict:
    with open(path) as fh:
        return yaml.safe_load(fh)


def dotted_key(path) -> str:
    """A config key path as the messages spell it: ``a.b.0``, or ``<top level>``."""
    return ".".join(str(p) for p in path) or "<top level>"


def describe_error(err) -> str:
    """One line of a jsonschema error: key, value, what is allowed."""
    v = err.validator
    val = err.validator_value
    key = dotted_key(err.absolute_path)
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
    return [describe_error(e) for e in errs]


# ----------------------------------------------------------------------------- defaults
def is_number(x) -> bool:
    """An int or float, not a bool."""
    return isinstance(x, (int, float)) and not isinstance(x, bool)


@functools.lru_cache(maxsize=1)
def cached_schema() -> dict:
    return load_schema()


def schema_default(*path: str):
    """The schema's ``default:`` of a key (e.g. ``schema_default("analysis", "reference_case")``);
    the schema is the one place defaults are written."""
    node = cached_schema()
    for k in path:
        node = node["properties"][k] if "properties" in node and k in node["properties"] else None
        if node is None:
            raise KeyError(".".join(path))
        if "$ref" in node:
            node = resolve_ref(node["$ref"])
    return node["default"]


def resolve_ref(ref: str) -> dict:
    """The schema node a ``$ref`` (``#/definitions/...``) names."""
    node = cached_schema()
    for k in ref.lstrip("#/").split("/"):
        node = node[k]
    return node


def size_default(key: str):
    """The schema's default of a block size's key (``#/definitions/size``)."""
    return resolve_ref("#/definitions/size")["properties"][key]["default"]


def config_value(config: dict, *path: str):
    """config value at ``path``, or the schema default when the key is absent."""
    node: Any = config
    for k in path:
        if not isinstance(node, dict) or k not in node or node[k] is None:
            return schema_default(*path)
        node = node[k]
    return node
