# Validation, constants and helpers shared by the rules. The `analysis` package is installed in the
# environment (pip install -e ., done by tools/setup.sh), so no path set-up is needed here.
#
# `snakemake --lint` is clean except for one lint, answered here: "Specify a conda environment or
# container for each rule". The software of every rule is the project's venv (requirements.txt, the
# exact pins, + pyproject.toml) and our engine build (engine/build.sh); tools/setup.sh makes both on a
# Debian machine. A conda environment would be a second, untested description of the same software
# (conda channels are not reachable from the machines this is developed and tested on).
import copy
import hashlib
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

from snakemake.utils import validate

from analysis.setup.config import (ConfigError, block_blockiness, block_layout, block_model, block_orientations,
                                   engine_binary, resolve_auto_dt, size_dt)
from analysis.setup.checks import check_config
from analysis.setup.specs import specimen_selection
from analysis.setup.jobs import pack_vars, shear_vars

# the configuration as given (config.yaml + --configfile files + --config), before the schema's defaults and
# dt: auto are filled in: the base of a study's variants (analysis.studies.variants, variant_module below)
RAW_CONFIG = copy.deepcopy(config)

# ---- validate before any job is scheduled: a bad value stops the run here ------------------------
try:
    check_config(config)
except ConfigError as err:
    raise WorkflowError(f"CONFIG ERROR: {err}")
validate(config, "../schemas/config.schema.yaml")   # also fills schema defaults
config.update(resolve_auto_dt(config))   # dt: auto -> the number from the stability estimate (docs/scaling.md)

CASES, SIZES, SEEDS = config["cases"], config["sizes"], config["seeds"]
ENGINE = config["engine"]["binary"]
ENGINE_SQ = config["engine"]["binary_superquadric"]   # the superquadric build (block_model superquadric)
PY = sys.executable          # the environment's interpreter, never a bare python3
RES = config.get("results", "results")   # output root (config key results)
RUN = "{size}/seed{seed}/{case}"


def _alt(names):
    return "|".join(re.escape(str(n)) for n in names)


wildcard_constraints:
    case=_alt(CASES),
    size=_alt(SIZES),
    seed=r"\d+",


def runs():
    return [dict(case=c, size=s, seed=k) for s in SIZES for k in SEEDS for c in CASES]


def engine_benchmarks(shear_roots=None):
    """The benchmark files of every packing and of every shear under each of shear_roots (default: RES;
    the `benchmark:` paths of rules pack and shear): the input of a report's cost section."""
    return ([f"{RES}/benchmarks/pack/{s}/seed{k}.tsv" for s in SIZES for k in SEEDS]
            + [f"{root}/benchmarks/shear/{r['size']}/seed{r['seed']}/{r['case']}.tsv"
               for root in (shear_roots or [RES]) for r in runs()])


def engine_for(wc):
    """The engine of a block size: the plain build for clumps, the superquadric build for superquadric blocks."""
    return engine_binary(config, wc.size)


def job_cost(size, case=None) -> float:
    """Relative CPU cost of a pack or shear job of a block size (and case): its sphere-steps, i.e. blocks
    (box area / block area) x spheres per block (resolution^2 x aspect) / dt; rate_state costs more per step
    than the other laws (docs/benchmark.md), counted here as a tie-breaker only."""
    b = config["block_sizes"][size]
    cost = b["resolution"] ** 2 * (b["height"] / b["width"]) / (b["width"] * b["height"] * b["dt"])
    if case is not None and config["friction_cases"][case].get("law") == "rate_state":
        cost *= 1.01
    return cost


def job_priority(wc) -> int:
    """Snakemake priority (higher starts first): the longest jobs first, so that a campaign on a few cores
    does not end on a long shear started last. 100 = the costliest size's job; packs of a size go before
    its shears."""
    top = max(job_cost(s) for s in SIZES) * 1.01
    case = getattr(wc, "case", None)
    return int(round(100 * job_cost(wc.size, case) / top)) + (0 if case else 2)


def res(rule_name, key):
    """A rule's resource from config['resources'] (the one place they are set; profiles do not repeat them)."""
    r = config["resources"]
    return r.get(rule_name, {}).get(key, r["default"][key])


def specimen_runs(wc):
    """Fig. 2 draws the dumps of the specimen runs: their markers are inputs, so a re-run shear
    (new dumps, new marker) makes the figure stale and it is rebuilt."""
    case, seed = specimen_selection(config)
    if case not in CASES or seed not in SEEDS:
        return []
    return [f"{RES}/shear/{s}/seed{seed}/{case}/complete.json" for s in SIZES]


def engine_tree(folder):
    """Every file below folder, recursively: inputs of the engine rules (engine/build.sh hashes
    subfolders too, e.g. src_superquadric/patches/)."""
    return sorted(str(p) for p in Path(folder).rglob("*") if p.is_file())


def run_tables_config(size):
    """The run-tables job's config of a block size: analysis, block, snapshot tolerance (the run's time
    step, gravity, template, packing and thickness: its run_state.json, analysis.tables.per_run.run_state)."""
    return {"analysis": config["analysis"],
            "block": config["block_sizes"][size],
            # a window edge matches a histogram snapshot within half a histogram interval
            "snapshot_tolerance": 0.5 * config["numerics"]["histogram_interval"]
            * config["loading"]["shear_velocity"]}


# ---- the report stamp of every study (commit, config hash, command; CPU time: the benchmark files) -------------
def git_commit() -> str:
    """HEAD of the work tree, '-dirty' (as git describe) if tracked files differ from it (the report's stamp)."""
    def git(*a):
        return subprocess.run(["git", *a], capture_output=True, text=True, cwd=workflow.basedir).stdout.strip()
    dirty = "-dirty" if git("status", "--porcelain", "--untracked-files=no") else ""
    return f"{git('rev-parse', 'HEAD') or 'unknown'}{dirty}"


CONFIG_HASH = hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:16]
COMMAND = " ".join(shlex.quote(a) for a in [Path(sys.argv[0]).name, *sys.argv[1:]])


def stamp_json(wc=None) -> str:
    """The stamp a study's report rule passes to its command (``--stamp``), as JSON."""
    return json.dumps({"commit": git_commit(), "config_hash": CONFIG_HASH, "command": COMMAND})


# ---- the default target: `rule all` (Snakefile) makes the target of the configuration's `study` -------------
# Each study's rule file registers a function (wildcards -> files) under its name; the campaign (no `study`
# key) is "campaign" (workflow/rules/analysis.smk). rule all never branches on the study.
STUDY_TARGETS = {}


def study_target(wc=None):
    """The files of the configuration's study (key `study`, default the campaign)."""
    name = config.get("study", "campaign")
    if name not in STUDY_TARGETS:
        raise WorkflowError(f"CONFIG ERROR: study {name!r} has no registered target (known: {', '.join(sorted(STUDY_TARGETS))})")
    return STUDY_TARGETS[name](wc)


# ---- a study's variants: the whole campaign workflow again, with the variant's configuration -------------
# A variant is a Snakemake module of this workflow (the Snakefile) given the study's configuration with the
# variant's keys merged over it and its own output root; its rules are used under the prefix `<name>_`
# (all but `all` and the engine builds, so every variant's jobs use this workflow's engine). The variant's
# configuration is checked and validated like any other (the module runs common.smk). The keys that make a
# study (analysis.studies.variants.STUDY_KEYS) are dropped from it, so a variant is a plain campaign.


def variant_module(name: str, cfg: dict) -> None:
    """Register the campaign workflow with configuration ``cfg`` as module ``name`` and use its rules as
    ``<name>_<rule>``."""
    workflow.module(name, snakefile=workflow.main_snakefile, config=cfg)
    workflow.userule(rules=["*"], from_module=name, exclude_rules=["all", "engine", "engine_superquadric"],
                     name_modifier=f"{name}_*")(lambda: None)


def rule_name(text: str) -> str:
    """A variant's name as a rule-name part (letters, digits, _)."""
    return re.sub(r"\W", "_", str(text))
