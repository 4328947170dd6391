#!/usr/bin/env python3
"""Write the deck interface from the registry analysis/setup/deck_registry.py (issue 22, section 2).

    .venv/bin/python tools/make_deck_interface.py            # (re)write the generated blocks
    .venv/bin/python tools/make_deck_interface.py --check    # exit 1 if a block differs from the registry

Each file keeps its hand-written text; only the block between its BEGIN GENERATED / END GENERATED
markers is written:
  inputs/lib/vars.in      the `variable NAME index DEFAULT  # doc` lines (the decks' defaults)
  inputs/lib/checks.in    the `shell ... checks.sh` line: every variable of vars.in, by name
  inputs/lib/checks.sh    the allowed values: numbers > 0, >= 0, integers >= 1, enumerated values;
                          the names of the records (what a packing and its shear, a checkpoint and its
                          resume must have the same of)
  docs/decks.md           the variables table; the records (a second block, marked "records")
tests/test_deck_interface.py runs the check (make deck-interface writes).
"""
from __future__ import annotations

import argparse
import re
import shlex
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from analysis.setup.deck_registry import PARAMS, records  # noqa: E402
from analysis.setup.deck_param import Param  # noqa: E402

TOOL = "tools/make_deck_interface.py"
BEGIN = "BEGIN GENERATED{} by " + TOOL + " from analysis/setup/deck_registry.py: edit the registry, not this block"
END = "END GENERATED{}"
# checks.in: what the decks set for the checks themselves (vars.in's hand-written part, the match stage)
CHECK_EXTRAS = "mu_slow=${mu_slow_chk} mu_fast=${mu_fast_chk} engine_key=${engine_key} made=${check_made}"


def _in_vars(params):
    return [p for p in params if p.where == "lib/vars.in"]


def _plain(doc: str) -> str:
    """A docs line as a deck comment: links and backticks removed."""
    doc = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", doc).replace("`", "").replace("\\|", "|")
    for u, a in ASCII.items():
        doc = doc.replace(u, a)
    return doc


# the decks are ASCII: the docs' signs spelled out
ASCII = {"×": "x", "≤": "<=", "≥": ">=", "−": "-", "·": "*", "→": "->", "±": "+-", "μ": "mu", "³": "3", "²": "2",
         "–": "-"}


def vars_block(params: list[Param]) -> list[str]:
    out = []
    for p in _in_vars(params):
        unit = f" [{p.unit}]" if p.unit not in ("–", "path") else ""
        line = f"variable {p.name:<11} index {p.default:<17} # {_plain(p.doc)}{_plain(unit)}"
        if line.rstrip().endswith("&"):
            raise ValueError(f"{p.name}: a deck line must not end with & (LIGGGHTS continues it)")
        out.append(line)
    return out


def _wrap(words: list[str], head: str, width: int = 110) -> list[str]:
    lines, cur = [], head
    for w in words:
        if len(cur) + 1 + len(w) > width and cur.strip():
            lines.append(cur)
            cur = "  " + w
        else:
            cur = f"{cur} {w}" if cur else w
    lines.append(cur)
    return [l + " &" for l in lines[:-1]] + [lines[-1]]


def checks_in_block(params: list[Param]) -> list[str]:
    words = [f"{p.name}=${{{p.name}}}" for p in _in_vars(params)] + CHECK_EXTRAS.split()
    return _wrap(words, "shell /bin/sh ${root}/inputs/lib/checks.sh ${check_stage} ${check_dir}/.deck_check.in ${deck}")


def checks_sh_block(params: list[Param]) -> list[str]:
    checked = [p for p in params if p.check is not None]
    loops = {k: [p.name for p in checked if p.check == k and not p.placed] for k in ("gt0", "ge0", "int1")}
    enums = [p.name for p in checked if p.enum() and not p.placed]
    out = ["# the variables the loops of the values check test (allowed_NAME: the text of the message)",
           f"gt0_vars={shlex.quote(' '.join(loops['gt0']))}      # numbers > 0",
           f"ge0_vars={shlex.quote(' '.join(loops['ge0']))}      # numbers >= 0",
           f"int1_vars={shlex.quote(' '.join(loops['int1']))}     # integers >= 1",
           f"enum_vars={shlex.quote(' '.join(enums))}     # one of values_NAME",
           "# placed (checks.sh tests them at their own place): "
           + " ".join(p.name for p in checked if p.placed)]
    for p in checked:
        if p.enum():
            out.append(f"values_{p.name}={shlex.quote(' '.join(v for v, _ in p.enum()))}")
        out.append(f"allowed_{p.name}={shlex.quote(p.check_message())}")
    rec = _records(params)
    out += ["# the records: what a packing writes to pack_vars.in and what its shear must have the same of; what a",
            "# checkpoint writes to run_vars.in and its resume must have the same of (registry: pack, resume); with",
            "# superquadric templates also sq_vars (in all three); template_vars are read from tdir/info.in",
            *(f"{k}={shlex.quote(' '.join(rec[r]))}" for k, r in RECORD_LISTS)]
    return out


RECORD_LISTS = (("pack_record", "pack_record"), ("pack_match", "pack_match"), ("resume_match", "resume_match"),
                ("sq_vars", "superquadric"), ("template_vars", "template"))


def _records(params: list[Param]) -> dict[str, list[str]]:
    """analysis.setup.deck_registry.records, refusing a recorded row checks.sh is not given (it could not record it)."""
    passed = {p.name for p in _in_vars(params)} | {w.split("=")[0] for w in CHECK_EXTRAS.split()}
    for p in params:
        if (p.pack or p.resume) and p.name not in passed:
            raise ValueError(f"{p.name}: recorded (pack={p.pack!r}, resume={p.resume}) but not passed to checks.sh: "
                             f"define it in lib/vars.in (where=\"lib/vars.in\") or add it to CHECK_EXTRAS of {TOOL}")
        if p.pack not in ("", "match", "record") or p.only not in ("", "superquadric"):
            raise ValueError(f"{p.name}: pack must be '', 'match' or 'record', only '' or 'superquadric'")
    return records(params)


def _cell(s: str) -> str:
    return s.replace("|", "\\|") if "\\|" not in s else s


def docs_block(params: list[Param]) -> list[str]:
    out = ["| variable | default | unit | allowed | config (pipeline) | meaning |", "|---|---|---|---|---|---|"]
    for p in params:
        cfg = f"`{p.config}`" if p.config and not p.config.startswith("(") else (p.config or "–")
        where = "" if p.where == "lib/vars.in" else f" (defined in `{p.where}`)"
        out.append(f"| `{p.name}` | {p.docs_default()} | {p.unit} | {p.allowed_doc()} | {cfg} | {p.doc}{where} |")
    return out


def _names(names: list[str]) -> str:
    return "`" + " ".join(names) + "`" if names else "–"


def docs_records_block(params: list[Param]) -> list[str]:
    from analysis.setup.deck_registry import RECORDED
    rec = _records(params)
    only_rec = [n for n in rec["pack_record"] if n not in rec["pack_match"]]
    extra = "; ".join(f"`{r.name}` {r.doc}" for r in RECORDED if r.source == "template")
    engine = "; ".join(f"`{r.name}` {r.doc}" for r in RECORDED if r.source == "engine")
    return ["| record | holds | must be the same |",
            "|---|---|---|",
            f"| `<pack_dir>/pack_vars.in` (`variable pack_<name> string <value>`) | {_names(rec['pack_record'])} | "
            f"in the shear: all but {_names(only_rec)} |",
            f"| `<run_dir>/restart/run_vars.in` (`run_<name>`) | {_names(rec['resume_match'])} | in a resume: all |",
            "",
            f"With superquadric templates both also hold {_names(rec['superquadric'])}, compared as the others. "
            f"From the template's `info.in`: {extra}. {engine[0].upper() + engine[1:]}. The lists are the registry's "
            "(`pack`, `resume` of each row; `RECORDED` for the values that are not deck variables)."]


FILES = [  # (path, comment prefix, suffix, block, marker name)
    ("inputs/lib/vars.in", "# ---- ", " ----", vars_block, ""),
    ("inputs/lib/checks.in", "# ---- ", " ----", checks_in_block, ""),
    ("inputs/lib/checks.sh", "# ---- ", " ----", checks_sh_block, ""),
    ("docs/decks.md", "<!-- ", " -->", docs_block, ""),
    ("docs/decks.md", "<!-- ", " -->", docs_records_block, "records"),
]


def splice(text: str, path: str, block: list[str], pre: str, post: str, name: str = "") -> str:
    tag = f" ({name})" if name else ""
    b, e = f"{pre}{BEGIN.format(tag)}{post}", f"{pre}{END.format(tag)}{post}"
    lines = text.split("\n")
    try:
        i = lines.index(b)
        j = lines.index(e, i)
    except ValueError:
        raise SystemExit(f"{path}: no '{b}' ... '{e}' markers (in this order)") from None
    return "\n".join(lines[:i + 1] + block + lines[j:])


def outputs(root: Path = REPO, params: list[Param] = PARAMS) -> dict[str, tuple[str, str]]:
    """path -> (text now, text the registry gives)."""
    res = {}
    for path, pre, post, fn, name in FILES:
        old = (root / path).read_text()
        new = res[path][1] if path in res else old
        res[path] = (old, splice(new, path, fn(params), pre, post, name))
    return res


def main(argv: list[str] | None = None, root: Path = REPO, params: list[Param] = PARAMS) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 on a difference")
    args = ap.parse_args(argv)
    bad = []
    for path, (old, new) in outputs(root, params).items():
        if old == new:
            continue
        if args.check:
            bad.append(path)
        else:
            (root / path).write_text(new)
            print(f"wrote {path}")
    if bad:
        print(f"differ from analysis/setup/deck_registry.py (rerun {TOOL}, or make deck-interface): " + ", ".join(bad),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
