"""The types of the deck registry (:mod:`analysis.setup.deck_registry`): a deck variable's row
(:class:`Param`), a recorded value that is not a deck variable (:class:`Recorded`), and what a job's
variables are computed from (:class:`Ctx`)."""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable

BOTH, PACK, SHEAR = ("pack", "shear"), ("pack",), ("shear",)


@dataclass(frozen=True)
class Ctx:
    """What a job's variables are computed from."""
    config: dict
    size: str
    seed: int
    tdir: str
    case: str | None = None
    pack_dir: str | None = None
    dt_shear: float | None = None   # a time step of the shear alone (the dt-convergence study); None: the size's

    @property
    def dt(self) -> float:
        from .config import size_dt
        return size_dt(self.config, self.size) if self.dt_shear is None else float(self.dt_shear)

    @property
    def case_params(self) -> dict:
        from .config import case_params
        return case_params(self.config, self.case)


@dataclass(frozen=True)
class Param:
    name: str
    default: str | None          # the deck's default as written in vars.in (None: defined elsewhere, see `where`)
    unit: str                    # SI unit, "–" for none, "path", "steps"
    doc: str                     # one line of documentation (markdown; vars.in gets it without the markup)
    check: Any = None            # "gt0" | "ge0" | "int1" | ((value, meaning), ...) | None (hand-written or none)
    message: str | None = None   # the "allowed: ..." text of the error message (default from check)
    allowed: str | None = None   # the docs' "allowed" column (default from check); "+ " prefix: appended
    placed: bool = False         # checks.sh tests it at its own place (order, conditions), not in the loops
    config: str = ""             # the config key the pipeline takes it from (docs), "" = not set by the pipeline
    decks: tuple = ()            # the decks the pipeline gives it to
    value: Callable[[Ctx], Any] | None = None   # the pipeline's value; None = omit (the deck default)
    doc_default: str | None = None   # the default as the docs show it (default: from `default`)
    where: str = "lib/vars.in"   # the file that defines it (`variable NAME index ...`)
    # the records checks.sh writes and compares (docs/decks.md "Records"):
    pack: str = ""               # the packing's pack_vars.in: "match" = recorded, and its shear must have the same;
                                 # "record" = recorded only; "" = not recorded
    resume: bool = False         # a checkpoint's run_vars.in records it, and its resume must have the same
    only: str = ""               # "superquadric": recorded and compared only with superquadric templates

    # ---------------------------------------------------------------- derived texts
    def enum(self) -> tuple | None:
        return self.check if isinstance(self.check, tuple) else None

    def check_message(self) -> str | None:
        if self.message:
            return self.message
        if self.enum():
            return ", ".join(f"{v} = {m}" for v, m in self.enum())
        return {"gt0": "a number > 0", "ge0": "a number >= 0", "int1": "an integer >= 1"}.get(self.check)

    def allowed_doc(self) -> str:
        base = {"gt0": "> 0", "ge0": "≥ 0", "int1": "integer ≥ 1"}.get(self.check, "")
        if self.enum():
            base = " \\| ".join(f"`{v}`" for v, _ in self.enum())
        extra = self.allowed or ""
        if extra.startswith("+ "):
            return f"{base}, {extra[2:]}" if base else extra[2:]
        return extra or base or "–"

    def docs_default(self) -> str:
        if self.doc_default is not None:
            return self.doc_default
        d = self.default or ""
        d = d.replace("${root}/", "")
        d = re.sub(r"\$\{(\w+)\}", r"<\1>", d)
        return f"`{d}`" if not _isnum(d) else d


def _isnum(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class Recorded:
    """A value the records carry that is not a deck variable (no ``-var``): checks.sh reads it, as the flags
    of a Param row say, from the template (``template``: ``${tdir}/info.in``) or it is the build key of the
    running engine (``engine``)."""
    name: str
    source: str                  # "template" | "engine"
    doc: str
    pack: str = "match"          # as Param.pack
    resume: bool = True          # as Param.resume
