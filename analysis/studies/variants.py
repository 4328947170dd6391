"""A study's variants: each is the campaign again with some configuration keys changed, in its own output root
(workflow/rules/common.smk runs each as a Snakemake module of the workflow; diagnostics, scaling, shape)."""
from __future__ import annotations

import copy

from ..setup.config import merge_configs

# the keys that make a configuration a study; a variant drops them, so it is a plain campaign
STUDY_KEYS = ("study", "diagnostics", "scales", "shape", "bench")


def variant_config(base: dict, overrides: dict | None, results: str) -> dict:
    """The configuration of a variant: ``base`` (the study's configuration as given: config.yaml and the
    study's file merged, before schema defaults) without the study keys, ``overrides`` merged over it as
    --configfile merges, and the output root ``results``."""
    out = {k: v for k, v in copy.deepcopy(base).items() if k not in STUDY_KEYS}
    return {**merge_configs(out, copy.deepcopy(overrides or {})), "results": results}


def diagnostics_variants(study: dict) -> dict[str, dict]:
    """The diagnostics study's variants (``diagnostics.variants``), each in ``<results>/<variant>``."""
    root = study.get("results", "results")
    return {v: variant_config(study, o, f"{root}/{v}") for v, o in (study.get("diagnostics") or {}).get("variants", {}).items()}


def scaling_variants(study: dict) -> dict[str, dict]:
    """The scaling study's scales (``scales``): the scale rules applied to the study's configuration
    (:func:`analysis.studies.scaling.scale_overrides`), each in ``<results>/<scale>``."""
    from .scaling import scale_overrides

    root = study.get("results", "results")
    base = variant_config(study, {}, root)
    return {n: variant_config(study, scale_overrides(base, s), f"{root}/{n}") for n, s in (study.get("scales") or {}).items()}


def shape_variants(study: dict) -> dict[str, dict]:
    """The shape study's block models (``shape.models``), each in ``<results>/<model>``."""
    root = study.get("results", "results")
    return {m: variant_config(study, o, f"{root}/{m}") for m, o in (study.get("shape") or {}).get("models", {}).items()}


def study_variants(study: dict) -> dict[str, dict]:
    """Every variant configuration of a study's configuration (none for the campaign or the dt study)."""
    return {**diagnostics_variants(study), **scaling_variants(study), **shape_variants(study)}
