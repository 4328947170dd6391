"""The campaign report's "Jams" section (issue 29, 4): the criterion (analysis/tables/jams.py), each run's
stored share and where its stored energy sits, how often each case and size jams, and the findings over
all runs, without the jammed ones and with the median force (analysis/tables/findings.py, ``jams`` of
findings.json). Every number comes from runs.csv and findings.json."""
from __future__ import annotations

import pandas as pd

from ..setup.specs import findings_spec
from ..tables.findings import (VERDICT_KEYS, force_ratio_key, jam_flags, log_distance_key, sawtooth_ratio_key,
                               share_ratio_key)
from ..tables.jams import PLACE
from .markdown import interval_cell, markdown_table, number

NAMES = {"finding1": "finding 1", "finding2": "finding 2", "finding3": "finding 3 (clouds)",
         "finding3_shares": "finding 3 (low-speed share)"}
COLS = ("all", "without_jams", "median_force")
WHY = {"without_jams": "without the jammed runs", "median_force": "with the median force"}


def _word(v) -> str:
    if isinstance(v, str):
        return v
    return {True: "holds", False: "does not hold", None: "not tested"}[v]


_SAME = object()      # (c) of a finding that uses no mean force: its verdict is (a)'s


def _three(a, b, c, fmt=_word) -> str:
    return " / ".join("= (a)" if x is _SAME else "n/a" if (x is None and fmt is not _word) else fmt(x) for x in (a, b, c))


def _get(variant: dict | None, key: tuple, field: str):
    """A group's (key = (size, seed)) or a size's interval verdicts' (seed 'all') ``field`` in a variant;
    _SAME where the variant does not re-test it, None where the group is not there."""
    if variant is None:
        return None
    if field in VERDICT_KEYS and field not in variant["tested"]:
        return _SAME
    if key[1] == "all":
        return next((iv["verdicts"].get(field) for iv in variant["intervals"] if iv["size"] == key[0]), None)
    g = next((g for g in variant["groups"] if (g["size"], g["seed"]) == key), None)
    return None if g is None else g.get(field)


def run_rows(runs: pd.DataFrame) -> list[list]:
    flags = jam_flags(runs)
    rows = []
    for (_, r), f in sorted(zip(runs.iterrows(), flags), key=lambda x: (x[0][1]["size"], x[0][1]["seed"], x[0][1]["case"])):
        if f is None:
            rows.append([r["size"], r["seed"], r["case"], "n/a", "n/a", "n/a", "n/a (no verdict)", "n/a", "n/a"])
            continue
        rows.append([r["size"], r["seed"], r["case"], number(r.get("jam_stored_end")), number(r.get("jam_work")),
                     number(r.get("jam_stored_share"), 3), "**yes**" if f else "no",
                     f"{r.get('jam_place')} ({number(r.get('jam_place_share'), 2)})", number(r.get("jam_proxy_over_books"), 3)])
    return rows


def frequency_rows(runs: pd.DataFrame, cases: list[str], sizes: list[str]) -> list[list]:
    """Per case: for each size, 'k of n seeds' jammed (n: the seeds with a jam verdict)."""
    runs_flags = list(zip(runs["case"], runs["size"], jam_flags(runs)))
    rows = []
    for c in cases:
        cells = []
        for s in sizes:
            g = [f for cc, ss, f in runs_flags if (cc, ss) == (c, s)]
            known = [f for f in g if f is not None]
            cell = f"{sum(known)} of {len(known)} seeds" if known else "no verdict" if g else "not run"
            if known and len(known) < len(g):
                cell += f" ({len(g) - len(known)} without a verdict)"
            cells.append(cell)
        rows.append([c, *cells])
    return rows


def jams_section(metrics: dict, runs: pd.DataFrame, config: dict) -> list[str]:
    jm = metrics.get("jams")
    L = ["## Jams: runs that end locked, and the findings without them", ""]
    if not jm:
        return L + ["findings.json was made before jams were measured (no `jams` block): rerun the metrics rule.", ""]
    sp = findings_spec(config)
    ref = sp["reference"]
    L += [f"**Criterion** (analysis/tables/jams.py): {jm['criterion']}. **Where**: {PLACE}.", ""]
    where = {}
    for c in jm["rests_on_jams"]:
        how = ", ".join(("not testable" if c[n] is None or str(c[n]).startswith(("too few", "cannot")) else "changes")
                        + " " + WHY[n] for n in c["rests_on"])
        where.setdefault(c["finding"], []).append(f"{c['size']} " + ("over seeds" if c["seed"] == "all" else f"seed {c['seed']}")
                                                  + f" ({how})")
    rests = [f"{NAMES[k]}: {'; '.join(where[k])}" for k in VERDICT_KEYS if k in where]
    unknown = jm.get("unknown_runs", [])
    if rests:
        L += ["**Verdicts that rest on jams** (the verdict changes, or cannot be taken, without the jammed runs or with "
              "the median force): " + "; ".join(rests) + ".", ""]
    elif len(unknown) == len(runs):
        L += ["**No run has a jam verdict**, so whether a verdict rests on a jam is not known; only the median "
              "force's column below says anything.", ""]
    else:
        L += ["**No verdict rests on jams**: every verdict is the same without the jammed runs and with the median force"
              + (f" ({len(unknown)} runs without a jam verdict are kept)." if unknown else "."), ""]
    if unknown:
        whys = sorted({u["reason"] for u in unknown})
        L += ["Runs without a jam verdict: " + "; ".join(
            f"{sum(u['reason'] == w for u in unknown)} run(s): {w}" for w in whys) + ".", ""]
    L += markdown_table(["size", "seed", "case", "stored at the end [J]", "work in [J]", "stored share", "jammed",
                         "where (place, its share)", "proxy / books"], run_rows(runs))
    sizes = [s for s in config.get("sizes", sorted(runs["size"].unique())) if s in set(runs["size"])] if len(runs) else []
    L += ["How often each case jams, per block size:", ""]
    L += markdown_table(["case", *sizes], frequency_rows(runs, [c for c in config["cases"] if c in set(runs["case"])], sizes))
    L += findings_rows(jm, sp, ref)
    return L


def findings_rows(jm: dict, sp: dict, ref: str) -> list[str]:
    v = jm["variants"]
    lab = jm["labels"]
    L = ["**The findings three ways**: (a) " + lab["all"] + ", (b) " + lab["without_jams"] + ", (c) " + lab["median_force"]
         + ". A cell reads (a) / (b) / (c); `= (a)`: the finding uses no mean force. Runs without a jam verdict are kept in (b).", ""]
    ex = jm["jammed_runs"]
    L += ["Left out of (b): " + (", ".join(f"{r['size']} seed {r['seed']} {r['case']} (stored share "
                                         f"{number(r['stored_share'], 3)})" for r in ex) if ex else "none (no run jammed)") + "."]
    L += [f"Note: {n}." for n in jm.get("notes", [])] + [""]
    ratio_keys = [f"{ref}/{c}" for c in sp["compared"]]
    changed = {(c["size"], c["seed"], c["finding"]) for c in jm["rests_on_jams"]}
    changed_f = {}
    for c in jm["rests_on_jams"]:
        changed_f.setdefault((c["size"], c["seed"]), []).append(NAMES[c["finding"]])
    rows = []
    for g in v["all"]["groups"]:
        key = (g["size"], g["seed"])
        ratios = [_three(*(((_get(v[n], key, "ratios") or {}).get(k) if v[n] else None) for n in COLS), fmt=number)
                  for k in ratio_keys]
        verdicts = [_three(*(_get(v[n], key, f) for n in COLS)) for f in VERDICT_KEYS]
        rows.append([g["size"], g["seed"], *ratios, *verdicts, ", ".join(changed_f.get(key, [])) or "no"])
    L += markdown_table(["size", "seed", *[f"F {k}" for k in ratio_keys], *[NAMES[f] for f in VERDICT_KEYS],
                         "rests on jams"], rows)
    keys = [force_ratio_key(ref, c) for c in sp["compared"]] + [sawtooth_ratio_key(ref, sp["baseline2"]),
            share_ratio_key(ref, sp["baseline3"]), log_distance_key(ref, sp["similar3"], sp["baseline3"])]
    rows = []
    for iv in v["all"]["intervals"]:
        s = iv["size"]
        for k in keys:
            cells = []
            for n in COLS:
                x = next((i for i in v[n]["intervals"] if i["size"] == s), None) if v[n] else None
                uses_force = k.startswith("force_ratio")
                cells.append(interval_cell(x["metrics"].get(k)) if x and (uses_force or n != "median_force") else
                             ("= (a)" if x else "n/a"))
            rows.append([s, k, *cells])
        for f in VERDICT_KEYS:
            got = [_get(v[n], (s, "all"), f) for n in COLS]
            rows.append([s, f"verdict, {NAMES[f]}" + (" — **rests on jams**" if (s, "all", f) in changed else ""),
                *[("= (a)" if x is _SAME else _word(x) if x is not None else "n/a") for x in got]])
    L += ["Over seeds, per block size (bootstrap intervals as above):", ""]
    L += markdown_table(["size", "metric", "(a) " + lab["all"], "(b) " + lab["without_jams"], "(c) median force"], rows)
    return L
