"""Issue 22, section 2: the run interface declared once (analysis/setup/deck_registry.py).

(a) the generated blocks of inputs/lib/vars.in, checks.in, checks.sh and docs/decks.md are what the
    registry gives (tools/make_deck_interface.py --check);
(b) one row added to a copy of the registry reaches the defaults, the names checks.in passes, the
    allowed values of checks.sh (and checks.sh refuses a bad value of it) and the docs table;
(c) pack_vars/shear_vars, now a loop over the registry, give byte-identical variables (json.dumps, the
    Snakemake param) to the hand-written functions of main before the registry (commit 99b9ff2) for
    config.yaml and every configuration under config/, so no job of the campaign or the studies reruns.
Unit tier: no engine (checks.sh runs as a plain shell script, as the decks' `shell` runs it).
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest
import yaml

from analysis.setup.config import merge_configs
from analysis.setup.jobs import pack_vars, shear_vars
from analysis.setup.deck_param import BOTH, SHEAR, Param
from analysis.setup.deck_registry import PARAMS, param
from analysis.studies.variants import study_variants

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import make_deck_interface as MK  # noqa: E402

LEGACY = "99b9ff2"      # main before the registry: jobs.py's hand-written pack_vars/shear_vars


# ----------------------------------------------------------------------------- (a) generated == registry
def test_generated_blocks_are_the_registrys():
    assert MK.main(["--check"]) == 0


def test_check_sees_a_hand_edit(tmp_path):
    """The check compares the whole block: a default edited by hand in vars.in is a difference."""
    root = _copy_repo(tmp_path)
    f = root / "inputs/lib/vars.in"
    f.write_text(f.read_text().replace("variable sigma_n     index 5760 ", "variable sigma_n     index 5000 "))
    assert MK.main(["--check"], root=root) == 1
    assert MK.main([], root=root) == 0 and MK.main(["--check"], root=root) == 0
    assert "variable sigma_n     index 5760 " in f.read_text()


def test_vars_in_defaults_are_the_registrys():
    """Every `variable NAME index DEFAULT` of vars.in is a row with that default, and every row defined in
    vars.in is there (the hand-written part defines only string variables the decks set)."""
    got = dict(re.findall(r"^variable\s+(\S+)\s+index\s+(\S+)", (ROOT / "inputs/lib/vars.in").read_text(), re.M))
    assert got == {p.name: p.default for p in PARAMS if p.where == "lib/vars.in"}


def test_registry_config_keys_are_in_the_schema():
    """The config key of each row the pipeline sets names a key of the schema (docs column 'config')."""
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    defs = schema.get("definitions", {})

    def has(node, keys):
        for k in keys:
            if "$ref" in node:
                node = defs[node["$ref"].split("/")[-1]]
            props = node.get("properties") or {}
            if k in props:
                node = props[k]
            elif k.startswith("<") and (node.get("additionalProperties") or node.get("patternProperties")):
                extra = node.get("additionalProperties") or next(iter(node["patternProperties"].values()))
                node = extra if isinstance(extra, dict) else {}
            else:
                return False
        return True

    for p in PARAMS:
        if not p.config or p.config.startswith("("):
            continue
        key = re.split(r"[ \[]", p.config)[0]
        assert has(schema, key.split(".")), (p.name, p.config)


# ----------------------------------------------------------------------------- (b) a new row
def _copy_repo(tmp_path: Path) -> Path:
    """The files the generator writes and checks.sh reads, in a tmp root."""
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "inputs", root / "inputs")
    (root / "docs").mkdir(parents=True)
    shutil.copy(ROOT / "docs/decks.md", root / "docs/decks.md")
    (root / "engine").mkdir()
    shutil.copy(ROOT / "engine/user.whitelist", root / "engine/user.whitelist")
    return root


NEW_ROWS = [
    Param("foo_len", "0.25", "m", "a new length of the box", check="gt0", config="box.foo_len", decks=BOTH,
          value=lambda c: "0.25", pack="match", resume=True),
    Param("foo_mode", "sharp", "–", "a new switch of the shear", check=(("sharp", "a sharp one"), ("soft", "a soft one")),
          decks=SHEAR, value=lambda c: "soft", resume=True),
]


def _values(root: Path, params: list[Param], deck: str, **over) -> list[str]:
    """name=value of every row of vars.in (its defaults, with the paths of root), as checks.in passes them."""
    v = {p.name: p.default for p in params if p.where == "lib/vars.in"}
    v |= {"root": str(root), "tdir": str(root / "inputs/templates/small_n2_r2"), "y_split": "0.2",
          "pack_dir": str(root / "pack"), "run_dir": str(root / "run"), "tangential_shear": "rate_dependent",
          "dt": "5e-6", "mu_slow": "-", "mu_fast": "-", "engine_key": "-", "made": "-"}
    v |= over
    return [f"{k}={x}" for k, x in v.items()]


def _checks_sh(root: Path, params: list[Param], deck: str = "pack", stage: str = "values", check_dir: str = "check",
               **over) -> str:
    """Run a stage of checks.sh (values | match) as checks.in does; the verdict include it wrote (ERROR
    line or pass). The values stage of the pack deck writes the record <check_dir>/.partial/pack_vars.in."""
    out = root / check_dir / ".deck_check.in"
    subprocess.run(["/bin/sh", str(root / "inputs/lib/checks.sh"), stage, str(out), deck,
                    *_values(root, params, deck, **over)], check=True, timeout=60)
    return out.read_text()


def test_a_new_row_reaches_the_decks_the_checks_and_the_docs(tmp_path):
    root = _copy_repo(tmp_path)
    params = PARAMS + NEW_ROWS
    assert MK.main(["--check"], root=root, params=params) == 1        # the copy is the registry's without them
    assert MK.main([], root=root, params=params) == 0
    assert MK.main(["--check"], root=root, params=params) == 0

    vars_in = (root / "inputs/lib/vars.in").read_text()
    assert re.search(r"^variable foo_len\s+index 0\.25\s+# a new length of the box \[m\]$", vars_in, re.M)
    assert re.search(r"^variable foo_mode\s+index sharp\s+# a new switch of the shear$", vars_in, re.M)
    checks_in = (root / "inputs/lib/checks.in").read_text()
    assert "foo_len=${foo_len}" in checks_in and "foo_mode=${foo_mode}" in checks_in
    sh = (root / "inputs/lib/checks.sh").read_text()
    assert re.search(r"^gt0_vars='[^']*\bfoo_len'", sh, re.M) and "allowed_foo_len='a number > 0'" in sh
    assert re.search(r"^enum_vars='[^']*\bfoo_mode'", sh, re.M) and "values_foo_mode='sharp soft'" in sh
    docs = (root / "docs/decks.md").read_text()
    assert "| `foo_len` | 0.25 | m | > 0 | `box.foo_len` | a new length of the box |" in docs
    assert "| `foo_mode` | `sharp` | – | `sharp` \\| `soft` | – | a new switch of the shear |" in docs
    # everything else of the files is as before: the hand-written parts stay
    for path, (now, _) in MK.outputs(ROOT).items():
        new = (root / path).read_text()
        if path.endswith("checks.in"):      # one command, wrapped anew: compare its words
            assert [w for w in new.replace("&\n", " ").split() if "foo_" not in w] == now.replace("&\n", " ").split()
        else:                                # the rows' own lines, and their names in the lists
            lines = [l for l in new.splitlines() if not re.match(r"(variable foo_|allowed_foo_|values_foo_|\| `foo_)", l)]
            assert [re.sub(r" foo_\w+", "", l) for l in lines] == now.splitlines(), path

    # the generated checks run: defaults pass, a bad value of a new row is refused with its message
    assert "ERROR" not in _checks_sh(root, params)
    assert 'print "ERROR: foo_len = -1 is out of range (allowed: a number > 0)"' in _checks_sh(root, params, foo_len="-1")
    assert ('print "ERROR: foo_mode = blunt is not allowed (allowed: sharp = a sharp one, soft = a soft one)"'
            in _checks_sh(root, params, foo_mode="blunt"))
    # and the pipeline gives them to the decks of their rows
    from analysis.setup.deck_param import Ctx
    from analysis.setup.deck_registry import deck_vars
    ctx = Ctx(yaml.safe_load((ROOT / "config.yaml").read_text()), "small", 1, "t", case="ratedep", pack_dir="p")
    assert deck_vars("pack", ctx, params)["foo_len"] == "0.25" and "foo_mode" not in deck_vars("pack", ctx, params)
    assert deck_vars("shear", ctx, params)["foo_mode"] == "soft"


def _words(text: str, name: str) -> list[str]:
    """The words of the generated list NAME='...' of checks.sh."""
    return re.search(rf"^{name}='?([^'\n]*)'?$", text, re.M).group(1).split()


def test_a_new_row_reaches_the_records_of_packings_and_checkpoints(tmp_path):
    """The rows' pack/resume flags reach the lists checks.sh records and compares, and the docs' Records
    table; then checks.sh, run as the decks run it: a packing records foo_len, a shear with another foo_len
    is refused; the checkpoint records foo_len and foo_mode, a resume with another foo_mode is refused."""
    root = _copy_repo(tmp_path)
    params = PARAMS + NEW_ROWS
    assert MK.main([], root=root, params=params) == 0
    sh = (root / "inputs/lib/checks.sh").read_text()
    before = (ROOT / "inputs/lib/checks.sh").read_text()
    added = {"pack_record": ["foo_len"], "pack_match": ["foo_len"], "resume_match": ["foo_len", "foo_mode"]}
    for name, new in added.items():
        got, old = _words(sh, name), _words(before, name)
        assert set(got) - set(old) == set(new) and [w for w in got if w not in new] == old, name
    docs = (root / "docs/decks.md").read_text()
    pack_row = next(l for l in docs.splitlines() if l.startswith("| `<pack_dir>/pack_vars.in`"))
    run_row = next(l for l in docs.splitlines() if l.startswith("| `<run_dir>/restart/run_vars.in`"))
    assert " foo_len " in pack_row and "foo_mode" not in pack_row
    assert " foo_len " in run_row and " foo_mode " in run_row

    # the packing's record (pack.in's values stage writes it; lib/commit_pack.sh moves it into pack_dir)
    assert "ERROR" not in _checks_sh(root, params, check_dir="pack")
    (root / "pack/.partial/pack_vars.in").rename(root / "pack/pack_vars.in")
    rec = (root / "pack/pack_vars.in").read_text()
    assert "variable pack_foo_len string 0.25\n" in rec and "pack_foo_mode" not in rec
    key = re.search(r"^variable pack_engine_key string (\S+)$", rec, re.M).group(1)
    shear = dict(deck="shear", stage="match", check_dir="run", mu_slow="0.4", mu_fast="0.4", engine_key=key)
    msg = _checks_sh(root, params, **shear, foo_len="0.3")
    assert f'print "ERROR: packing {root}/pack was made with foo_len=0.25, this shear has foo_len=0.3 (' in msg
    # a shear that matches starts its checkpoint record
    assert "ERROR" not in _checks_sh(root, params, **shear)
    run_vars = (root / "run/restart/run_vars.in").read_text()
    assert "variable run_foo_len string 0.25\n" in run_vars and "variable run_foo_mode string sharp\n" in run_vars
    # its resume must have the same foo_mode
    (root / "run/restart/resume.in").write_text("variable resume_flag equal 1\n")
    msg = _checks_sh(root, params, **shear, foo_mode="soft")
    assert (f'print "ERROR: checkpoint {root}/run/restart was written with foo_mode=sharp, this run has foo_mode=soft: '
            "refusing to continue it") in msg
    assert "ERROR" not in _checks_sh(root, params, **shear)


def test_a_superquadric_only_row_reaches_the_superquadric_records(tmp_path):
    """A row with only="superquadric" (as sq_rolling) goes to sq_vars, which checks.sh adds to all three
    records with superquadric templates, and to the docs' sentence about them; not to the plain lists."""
    row = Param("foo_sq", "flat", "–", "a new superquadric switch", check=(("flat", "flat"), ("round", "round")),
                placed=True, pack="match", resume=True, only="superquadric")
    root = _copy_repo(tmp_path)
    params = PARAMS + [row]
    assert MK.main([], root=root, params=params) == 0
    sh = (root / "inputs/lib/checks.sh").read_text()
    assert _words(sh, "sq_vars") == ["sq_rolling", "foo_sq"]
    for name in ("pack_record", "pack_match", "resume_match"):
        assert "foo_sq" not in _words(sh, name), name
    docs = (root / "docs/decks.md").read_text()
    assert "With superquadric templates both also hold `sq_rolling foo_sq`, compared as the others." in docs


def test_a_recorded_row_must_be_passed_to_the_checks():
    """A row recorded in pack_vars.in / run_vars.in that checks.sh is not given is refused by the generator."""
    bad = Param("foo_x", None, "–", "defined elsewhere", where="lib/friction_<mu>.in", resume=True)
    with pytest.raises(ValueError, match="foo_x: recorded .* not passed to checks.sh"):
        MK.checks_sh_block(PARAMS + [bad])


def test_the_committed_checks_keep_their_messages(tmp_path):
    """The messages of the checks that are now generated are the hand-written ones of before (the deck
    error tests run them through the engine; here without it, every generated kind once)."""
    root = _copy_repo(tmp_path)
    cases = {
        "energy=2": "energy = 2 is not allowed (allowed: 0 = no fix contact/energy, 1 = fix contact/energy)",
        "tdamp=no": "tdamp = no is not allowed (allowed: on = tangential dashpot of sticking contacts, off = none)",
        "recon=2": "recon = 2 is not allowed (allowed: 0 = shear the packing as it is, 1 = re-consolidate it "
                   "with this case's friction first)",
        "hist_pairs=maybe": "hist_pairs = maybe is not allowed (allowed: yes = also the block-pair histogram, "
                            "no = sphere contacts only)",
        "integrator=rigid": "integrator = rigid is not allowed (allowed: planar = fix multisphere/planar, "
                            "multisphere = stock fix multisphere)",
        "block_model=cube": "block_model = cube is not allowed (allowed: clump = multisphere clumps, superquadric = "
                            "flat-faced superquadric blocks; inputs/lib/block_<model>.in)",
        "nres=0": "nres = '0' is not allowed (allowed: an integer >= 1: spheres along the short side)",
        "ratio=0": "ratio = 0 is out of range (allowed: a number > 0: sphere diameter / spacing)",
        "check_every=1.5": "check_every = '1.5' is not allowed (allowed: an integer >= 1 (steps))",
        "L=abc": "L = 'abc' is not a number (allowed: a number > 0)",
        "zeta=-1": "zeta = -1 is out of range (allowed: a number >= 0)",
        "ke_block=0": "ke_block = 0 is out of range (allowed: a number > 0)",
    }
    assert "ERROR" not in _checks_sh(root, PARAMS)
    for kv, msg in cases.items():
        k, v = kv.split("=")
        assert f'print "ERROR: {msg}"' in _checks_sh(root, PARAMS, **{k: v}), kv


# ----------------------------------------------------------------------------- (c) the jobs' variables
def _legacy_jobs():
    try:
        src = subprocess.run(["git", "show", f"{LEGACY}:analysis/jobs.py"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout
    except (subprocess.CalledProcessError, FileNotFoundError):
        pytest.skip(f"no git history with {LEGACY} (a shallow clone)")
    mod = types.ModuleType("_legacy_analysis.jobs")
    mod.__package__ = _legacy_package()
    exec(compile(src, f"{LEGACY}:analysis/jobs.py", "exec"), mod.__dict__)
    return mod


def _legacy_package() -> str:
    """A package for the legacy jobs.py's relative imports (``.io``, ``.config``: the flat analysis/ of
    then), holding today's modules under the old names: io = analysis.readers.io, config = the names of
    analysis.setup's schema, config, specs and checks together."""
    from analysis.readers import io
    from analysis.setup import checks, config, schema, specs

    name = "_legacy_analysis"
    if name not in sys.modules:
        pkg = types.ModuleType(name)
        pkg.__path__ = []
        flat = types.ModuleType(f"{name}.config")
        for m in (schema, config, specs, checks):
            flat.__dict__.update({k: v for k, v in vars(m).items() if not k.startswith("__")})
        sys.modules[name], sys.modules[f"{name}.io"], sys.modules[f"{name}.config"] = pkg, io, flat
    return name


def _configs():
    base = yaml.safe_load((ROOT / "config.yaml").read_text())
    yield "config.yaml", base
    for f in sorted((ROOT / "config").rglob("*.yaml")):
        cfg = base
        parent = f.parent.with_suffix(".yaml")          # a config/<x>/y.yaml would go on config/<x>.yaml
        if f.parent != ROOT / "config" and parent.exists():
            cfg = merge_configs(cfg, yaml.safe_load(parent.read_text()))
        cfg = merge_configs(cfg, yaml.safe_load(f.read_text()) or {})
        yield str(f.relative_to(ROOT)), cfg
        for v, vc in study_variants(cfg).items():     # a study's variants (its scales, ...) as the workflow makes them
            yield f"{f.relative_to(ROOT)}:{v}", vc


def test_jobs_variables_are_byte_identical_to_before_the_registry():
    old = _legacy_jobs()
    n = 0
    for name, cfg in _configs():
        for size in cfg["block_sizes"]:
            for seed in cfg.get("seeds", [1])[:1]:
                a, b = pack_vars(cfg, size, seed, "T"), old.pack_vars(cfg, size, seed, "T")
                assert json.dumps(a) == json.dumps(b), (name, size)
                for case in cfg["friction_cases"]:
                    a = shear_vars(cfg, case, size, seed, "T", "P")
                    b = old.shear_vars(cfg, case, size, seed, "T", "P")
                    assert json.dumps(a) == json.dumps(b), (name, case, size)
                    n += 1
    assert n >= 40


def test_the_optional_rows_are_exercised():
    """The comparison above covers the rows the pipeline gives only sometimes (else it proves little)."""
    seen = set()
    for _, cfg in _configs():
        for size in cfg["block_sizes"]:
            seen |= set(pack_vars(cfg, size, 1, "T"))
            for case in cfg["friction_cases"]:
                seen |= set(shear_vars(cfg, case, size, 1, "T", "P"))
    optional = {"zwall", "ke_block", "hist_fmin", "hist_fmax", "block_model"}
    assert optional <= seen, optional - seen


def test_dt_safety_is_given_only_when_it_is_not_the_decks_default():
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    assert "dt_safety" not in pack_vars(cfg, "small", 1, "T")
    cfg["numerics"]["dt_safety"] = 0.3
    assert pack_vars(cfg, "small", 1, "T")["dt_safety"] == "0.3"
    assert param("dt_safety").default == "0.5"


# ----------------------------------------------------------------------------- (d) the contact style, once
CONTACT_USERS = {"inputs/lib/contact.in": ["pair"], "inputs/lib/walls.in": ["wall"],
                 "inputs/lib/convert_pack.in": ["pair", "wall"]}
CONTACT_COMMAND = re.compile(r"^\s*(pair_style|pair_coeff|fix\s+\S+\s+all\s+wall/gran)\b", re.M)
STYLE = "inputs/lib/contact_style.in"


def test_the_contact_style_is_written_once():
    """`model ... tangential ...`, `pair_style`, `pair_coeff` and the walls' `fix ... wall/gran` are written in
    lib/contact_style.in only (no other file of the decks, inputs/*.in and inputs/lib/*.in); contact.in,
    walls.in and convert_pack.in include it at the stages they need, each stage set just before."""
    decks = sorted([*(ROOT / "inputs").glob("*.in"), *(ROOT / "inputs/lib").glob("*.in")])
    spelled = [str(f.relative_to(ROOT)) for f in decks if re.search(r"^[^#]*\bmodel \$\{normal_model\}", f.read_text(), re.M)]
    assert spelled == [STYLE]
    commands = {str(f.relative_to(ROOT)) for f in decks if CONTACT_COMMAND.search(f.read_text())}
    assert commands == {STYLE}
    for f, stages in CONTACT_USERS.items():
        lines = [l.split() for l in (ROOT / f).read_text().splitlines() if l.strip() and not l.lstrip().startswith("#")]
        got = [lines[k - 1][3] for k, l in enumerate(lines)
               if l == ["include", "${root}/" + STYLE] and lines[k - 1][:3] == ["variable", "contact_stage", "string"]]
        assert got == stages and sum(l[:2] == ["include", "${root}/" + STYLE] for l in lines) == len(stages), (f, got)
    labels = re.findall(r"^label contact_(\w+)$", (ROOT / STYLE).read_text(), re.M)
    assert set(stages for v in CONTACT_USERS.values() for stages in v) <= set(labels)


# the contact lines before lib/contact_style.in (commit 7e19792^): what the engine must still execute
BEFORE = {"pair": ["pair_style gran model ${normal_model} tangential ${tangential_now} ${contact_extra} "
                   "tangential_damping ${tdamp}", "pair_coeff * *"],
          "wall": ["fix wallc all wall/gran model ${normal_model} tangential ${tangential_now} ${contact_extra} "
                   "mesh n_meshes 2 meshes lowm upm tangential_damping ${tdamp}"]}


@pytest.mark.engine
def test_contact_style_executes_the_words_of_before(liggghts, tmp_path):
    """The engine executes, at each stage of lib/contact_style.in, the commands the decks had before it, word
    for word after substitution (`echo screen` prints each command as substituted, before it runs), for a
    clump's empty contact_extra and a superquadric's keywords, taking tangential_now when it is included
    (lib/convert_pack.in switches it between the stages). No box is made, so the first command of a stage
    stops the run with an ERROR after its echo: one run per stage, checked up to that command; pair_coeff
    is checked as a word of the file."""
    text = (ROOT / STYLE).read_text()
    assert "\npair_coeff * *\n" in text
    for extra in ("", "rolling_friction face surface superquadric"):
        for tm in ("rate_dependent", "rate_state"):
            var = {"normal_model": "evp", "tangential_now": tm, "contact_extra": extra, "tdamp": "off"}
            for stage, want in BEFORE.items():
                deck = tmp_path / f"{stage}.in"
                deck.write_text("\n".join([*(f'variable {k} string "{v}"' for k, v in var.items()),
                                           f"variable contact_stage string {stage}", "echo screen",
                                           f"include {ROOT / STYLE}", ""]))
                out = subprocess.run([str(liggghts), "-in", str(deck), "-log", "none"], cwd=tmp_path,
                                     capture_output=True, text=True, timeout=60).stdout
                cmd = want[0]
                for k, v in var.items():
                    cmd = cmd.replace("${%s}" % k, v)
                got = [l.split() for l in out.splitlines() if l.split()[:1] == cmd.split()[:1]]
                assert got and got[-1] == cmd.split(), (stage, extra, tm, out[-2000:])
