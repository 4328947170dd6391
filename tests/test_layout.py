"""The layout the docs describe is the tree's (issue 30, item 5): the README's "Layout" names every tracked
file (a folder ending in `/` taken as a whole) and only files that exist; docs/decks.md lists every file
of inputs/lib/; docs/pipeline.md's rule table is the rules of the rule files; no doc or config cites a
file outside the repository. Unit tier: reads files and `git ls-files` only."""
from __future__ import annotations

import fnmatch
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def tracked() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (subprocess.CalledProcessError, FileNotFoundError):
        pytest.skip("not a git work tree")
    return [f for f in out.splitlines() if (ROOT / f).exists()]


def section(text: str, heading: str) -> str:
    i = text.index(heading)
    j = text.find("\n## ", i + len(heading))
    return text[i:j if j >= 0 else len(text)]


def _is_path(tok: str) -> bool:
    return bool(re.fullmatch(r"[\w.+<>/-]+", tok)) and ("/" in tok or "." in tok) and not tok.startswith("-")


def layout_names(readme: str) -> list[str]:
    """The paths the README's Layout bullets name: a bullet `- `dir/`: ...` names its tokens relative to dir
    (`- top level: ...` to the root); a token ending in `/` is a folder."""
    names = []
    for b in layout_bullets(readme):
        toks = [t for t in re.findall(r"`([^`]+)`", b) if _is_path(t) or (ROOT / t).is_file()]
        base = ""
        if b.startswith("- `"):
            base, toks = toks[0], toks[1:]
            names.append(base)
        # relative to the bullet's folder; a name of the root (a cross-reference) as it is
        names += [base + t if (ROOT / (base + t)).exists() or not (ROOT / t).exists() else t for t in toks]
    return names


def layout_bullets(readme: str) -> list[str]:
    return [b.split("\n\n")[0] for b in re.split(r"\n(?=- )", section(readme, "## Layout\n"))[1:]]


def test_the_readme_layout_names_every_tracked_file_and_only_existing_ones():
    names = layout_names((ROOT / "README.md").read_text())
    files = tracked()
    missing = [n for n in names if not (ROOT / n).exists()]
    assert not missing, f"README Layout names paths that do not exist: {missing}"
    folders = [n for n in names if n.endswith("/")]
    named = set(names)
    # a bullet's own folder (analysis/, tests/, ...) is not a whole-folder entry: its files are listed
    heads = {b.split("`")[1] for b in layout_bullets((ROOT / "README.md").read_text()) if b.startswith("- `")}
    wholes = [f for f in folders if f not in heads]
    left_out = [f for f in files if f not in named and not any(f.startswith(w) for w in wholes)]
    assert not left_out, f"tracked files the README's Layout does not name (add them, or their folder): {left_out}"


def test_decks_md_lists_every_file_of_inputs_lib():
    text = (ROOT / "docs/decks.md").read_text()
    pats = [m for m in re.findall(r"`lib/([^`\s]+)`", text)]
    globs = [re.sub(r"<[^>]+>", "*", p) for p in pats]
    files = sorted(p.name for p in (ROOT / "inputs/lib").iterdir() if p.is_file())
    unlisted = [f for f in files if not any(fnmatch.fnmatch(f, g) for g in globs)]
    assert not unlisted, f"inputs/lib files docs/decks.md does not list: {unlisted}"
    stale = [p for p, g in zip(pats, globs) if not any(fnmatch.fnmatch(f, g) for f in files)]
    assert not stale, f"docs/decks.md names lib files that do not exist: {stale}"


def test_pipeline_md_rule_table_is_the_rule_files():
    text = (ROOT / "docs/pipeline.md").read_text()
    rows = dict(re.findall(r"^\| `((?:Snakefile|workflow/rules/\w+\.smk))` \| (.*) \|$", text, re.M))
    files = ["Snakefile", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "workflow/rules").glob("*.smk"))]
    assert sorted(rows) == sorted(files), "docs/pipeline.md's rule table lists other files than the rule files"
    for f in files:
        rules = re.findall(r"^[ \t]*(?:use )?rule (\w+)(?: as (\w+))?", (ROOT / f).read_text(), re.M)
        have = [alias or name for name, alias in rules]
        doc = re.findall(r"`(\w+)`", rows[f])
        assert sorted(doc) == sorted(have), f"docs/pipeline.md's row of {f} names the rules {doc}; the file has {have}"


OWNED_ELSEWHERE: tuple[str, ...] = ()


def test_no_doc_or_config_cites_a_file_outside_the_repository():
    # OWNED_ELSEWHERE: files being edited by others that still cite the shared note rate-state-dt (now
    # docs/measured/rate-state-dt/); drop them from the list when they are changed
    files = [f for f in tracked() if f.endswith((".md", ".yaml", ".in", ".py", ".sh", ".smk", ".h", ".cpp"))
             and f not in OWNED_ELSEWHERE]
    outside = re.compile(re.escape("../" + "shared/") + "|(?<![\\w/])" + re.escape("notes/" + "fig5"))
    bad = [f for f in files if outside.search((ROOT / f).read_text(errors="replace"))]
    assert not bad, f"cite files outside the repository (bring them into docs/measured/ or drop the citation): {bad}"


# ----------------------------------------------------------------------------- analysis/ by role (issue 30, item 3)
MAX_MODULE_LINES = 400


def test_no_analysis_module_is_over_400_lines():
    long = {str(p.relative_to(ROOT)): n for p in sorted((ROOT / "analysis").rglob("*.py"))
            if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f"modules over {MAX_MODULE_LINES} lines (split them by what they do): {long}"


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def private_names_across_modules(path: Path) -> list[str]:
    """``from analysis... import _x`` (or ``from . import _x``), and ``M._x`` of a module ``M`` imported from
    analysis: a private name used outside the module that defines it."""
    import ast

    tree = ast.parse(path.read_text(), str(path))
    bad, modules = [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").split(".")[0] == "analysis"):
            for a in node.names:
                if _private(a.name):
                    bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: imports {a.name} from "
                               f"{'.' * node.level}{node.module or ''}")
                modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            modules |= {a.asname or a.name for a in node.names if a.name.split(".")[0] == "analysis"}
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and _private(node.attr) and isinstance(node.value, ast.Name)
                and node.value.id in modules):
            bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: uses {node.value.id}.{node.attr}")
    return bad


def test_no_private_name_of_analysis_is_used_across_modules():
    files = [*sorted((ROOT / "analysis").rglob("*.py")), *sorted((ROOT / "tools").glob("*.py")),
             *sorted((ROOT / "tests").glob("*.py"))]
    bad = [b for f in files for b in private_names_across_modules(f)]
    assert not bad, "private names used across modules (make them public, named by what they do):\n" + "\n".join(bad)
