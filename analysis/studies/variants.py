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
