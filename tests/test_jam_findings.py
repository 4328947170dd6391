"""Jams in the pipeline (issue 29, 4): the median shear force over the mean's window, a run's jam block
(null with a reason without books or contacts), runs.csv's jam columns, the findings over all runs /
without the jammed runs / with the median force (analysis/tables/findings.py) on small synthetic run
tables whose answers are known, and the report's Jams section built from them.

Tolerances: the median is a bisection to 1e-12 of the force range, checked to 1e-9 relative; ratios of
the synthetic tables are exact quotients, checked to 1e-12 relative; (a) must equal the findings of the
same table without jam columns exactly (same code, same bootstrap seed)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.measures.metrics import mean_shear_force, median_shear_force
from analysis.report.campaign import build_markdown
from analysis.report.jams_section import jams_section
from analysis.report.markdown import number
from analysis.tables.aggregate import flatten_run_metrics
from analysis.tables.findings import findings
from analysis.tables.jams import JAM_SHARE
from analysis.tables.per_run import run_jam

CASES = ["mu0.1", "mu0.4", "mu0.7", "ratedep"]
CFG = {"cases": CASES, "sizes": ["large"], "seeds": list(range(1, 9))}


# ----------------------------------------------------------------------------- the median force
def test_median_force_same_window_as_the_mean():
    d = np.linspace(0.0, 0.07, 701)
    ramp = 10.0 * d / 0.07                      # F = 10 d / 0.07: over 0.01-0.06 m, median = mean = 5
    assert median_shear_force(d, ramp, 0.01, 0.06) == pytest.approx(5.0, rel=1e-9)
    assert median_shear_force(d, ramp, 0.01, 0.06) == pytest.approx(mean_shear_force(d, ramp, 0.01, 0.06), rel=1e-9)
    assert median_shear_force(d, np.full_like(d, 2.5), 0.01, 0.06) == 2.5


def test_median_force_is_not_moved_by_a_jam():
    d = np.linspace(0.0, 0.07, 7001)
    f = np.full_like(d, 3.0)
    f[(d > 0.05) & (d < 0.055)] = 300.0         # a jam over 10 % of the window at 100 x the force
    # the mean moves by ~10 x (to 1 %: the jump is linear over one sample at each end)
    assert mean_shear_force(d, f, 0.01, 0.06) == pytest.approx(3.0 + 0.1 * 297.0, rel=1e-2)
    assert median_shear_force(d, f, 0.01, 0.06) == pytest.approx(3.0, rel=1e-9)


def test_median_force_independent_of_sampling():
    rng = np.random.default_rng(3)
    d = np.linspace(0.0, 0.07, 401)
    f = 100.0 + 20.0 * rng.standard_normal(d.size)
    fine = np.linspace(0.0, 0.07, 4001)          # the same piecewise-linear curve, sampled 10 x finer
    assert median_shear_force(fine, np.interp(fine, d, f), 0.01, 0.06) == pytest.approx(
        median_shear_force(d, f, 0.01, 0.06), rel=1e-9)


# ----------------------------------------------------------------------------- a run's jam block
def test_run_jam_null_with_a_reason(tmp_path):
    off = pd.DataFrame({"displacement": [0.0, 0.01], "elastic": [0.0, 0.0], "wall_work": [0.0, 0.0]})
    j, why = run_jam(tmp_path, off)
    assert j is None and "energy off" in why
    on = off.assign(wall_work=[0.0, 1.0], elastic=[0.0, 0.01])
    j, why = run_jam(tmp_path, on)
    assert j is None and "contacts/pairs_final.dump" in why and "no contacts at the end" in why


def test_runs_csv_jam_columns():
    jam = {"jammed": True, "stored_share": 0.57, "stored_end": 24.0, "work": 42.0, "place": "upper box: side right",
           "place_share": 0.6, "proxy_over_books": 1.01, "places": []}
    row = flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2, "median_shear_force_per_m": 5.0, "jam": jam})
    assert row["jam_jammed"] is True and row["jam_stored_share"] == 0.57 and row["jam_reason"] == ""
    assert row["median_shear_force_per_m"] == 5.0
    row = flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2, "jam": None, "jam_reason": "energy off"})
    assert row["jam_jammed"] is None and np.isnan(row["jam_stored_share"]) and row["jam_reason"] == "energy off"
    assert "made before" in flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2})["jam_reason"]


# ----------------------------------------------------------------------------- the findings three ways
def seed_rows(n_seeds=8, jam=("ratedep", 3), jam_factor=10.0, rng_seed=5) -> pd.DataFrame:
    """8 seeds with small scatter where every finding-1 ratio holds (ratedep/mu0.1 1.05, /mu0.4 0.42,
    /mu0.7 0.3); one run (``jam``: case, seed) jams: its mean force x ``jam_factor``, its median x 1.02."""
    rng = np.random.default_rng(rng_seed)
    rows = []
    for k in range(1, n_seeds + 1):
        base = 100 * rng.lognormal(0, 0.05)
        for c, f, saw in (("mu0.1", base, 0.1), ("mu0.4", 2.5 * base, 0.2), ("mu0.7", 3.5 * base, 0.25),
                          ("ratedep", 1.05 * base, 0.3)):
            e = rng.lognormal(0, 0.03)
            jammed = (c, k) == jam
            rows.append({"case": c, "size": "large", "seed": k, "mean_shear_force_per_m": f * e * (jam_factor if jammed else 1),
                         "median_shear_force_per_m": f * e * (1.02 if jammed else 1.0), "sawtooth_index": saw * e,
                         "hf_fluctuation": 0.1, "drops_per_cm": 1.0, "f3_verdict": "absent",
                         "f3_share_below_low_speed": {"mu0.1": 0.027, "mu0.4": 0.06, "mu0.7": 0.10, "ratedep": 0.054}[c] * e,
                         "jam_jammed": jammed, "jam_stored_share": 0.57 if jammed else 0.002 * e,
                         "jam_stored_end": 24.0 if jammed else 0.01, "jam_work": 42.0,
                         "jam_place": "upper box: side right at the shear plane" if jammed else "block-block at the shear plane",
                         "jam_place_share": 0.8 if jammed else 0.4, "jam_proxy_over_books": 1.01, "jam_reason": ""})
    return pd.DataFrame(rows)


def test_all_runs_variant_is_todays_findings():
    """(a) is the findings of the same table without the jam and median columns, to the bit."""
    runs = seed_rows()
    plain = runs.drop(columns=[c for c in runs if c.startswith("jam_") or c.startswith("median_")])
    a, b = findings(runs, {}), findings(plain, {})
    assert json.dumps(a["groups"], default=str) == json.dumps(b["groups"], default=str)
    assert json.dumps(a["intervals"], default=str) == json.dumps(b["intervals"], default=str)
    assert b["jams"]["notes"] and b["jams"]["variants"]["median_force"] is None
    assert b["jams"]["variants"]["without_jams"] == b["jams"]["variants"]["all"] and not b["jams"]["rests_on_jams"]


def test_a_jam_that_decides_finding_1():
    """ratedep seed 3 jams (mean force x 10): over all runs finding 1 fails there and is not shown over
    seeds; without the jammed run and with the median it holds. Finding 2 does not rest on it."""
    runs = seed_rows()
    jm = findings(runs, {})["jams"]
    v = jm["variants"]
    assert [(r["size"], r["seed"], r["case"]) for r in jm["jammed_runs"]] == [("large", 3, "ratedep")]
    assert jm["jammed_runs"][0]["stored_share"] == 0.57 and jm["unknown_runs"] == []
    g = {n: next(g for g in v[n]["groups"] if g["seed"] == 3) for n in ("all", "median_force")}
    assert g["all"]["finding1"] is False and g["median_force"]["finding1"] is True
    assert not any(x["seed"] == 3 for x in v["without_jams"]["groups"] if x["finding1"] is not None)
    r3 = runs[runs["seed"] == 3].set_index("case")["median_shear_force_per_m"]
    assert g["median_force"]["ratios"]["ratedep/mu0.7"] == pytest.approx(r3["ratedep"] / r3["mu0.7"], rel=1e-12)
    iv = {n: v[n]["intervals"][0] for n in ("all", "without_jams", "median_force")}
    assert iv["all"]["verdicts"]["finding1"] == "not shown at 95 %"
    assert iv["without_jams"]["verdicts"]["finding1"] == "holds at 95 %"
    assert iv["median_force"]["verdicts"]["finding1"] == "holds at 95 %"
    assert iv["without_jams"]["metrics"]["force_ratio ratedep/mu0.1"]["n_seeds"] == 7
    assert iv["without_jams"]["metrics"]["sawtooth_ratio ratedep/mu0.1"]["n_seeds"] == 7
    assert v["median_force"]["tested"] == ["finding1"]
    over = [c for c in jm["rests_on_jams"] if c["seed"] == "all"]
    assert len(over) == 1 and over[0]["finding"] == "finding1" and over[0]["rests_on"] == ["without_jams", "median_force"]
    at3 = {c["finding"]: c for c in jm["rests_on_jams"] if c["seed"] == 3}
    assert at3["finding1"]["all"] is False and at3["finding1"]["without_jams"] is None and at3["finding1"]["median_force"] is True
    # the reference case jammed: at seed 3 no finding can be tested without it; the median re-tests finding 1 only
    assert set(at3) == {"finding1", "finding2", "finding3", "finding3_shares"}
    assert all(at3[k]["rests_on"] == ["without_jams"] and at3[k]["without_jams"] is None for k in ("finding2", "finding3"))
    assert not [c for c in jm["rests_on_jams"] if c["seed"] not in (3, "all")]
    # a jam of a case finding 1 alone compares (mu0.4): findings 2 and 3 do not rest on it
    jm = findings(seed_rows(jam=("mu0.4", 5), jam_factor=0.3), {})["jams"]
    assert {c["finding"] for c in jm["rests_on_jams"]} == {"finding1"} and jm["rests"]["finding2"] is False


def test_no_jam_nothing_rests_on_jams():
    jm = findings(seed_rows(jam=("none", 0)), {})["jams"]
    assert jm["jammed_runs"] == [] and not jm["rests_on_jams"] and not any(jm["rests"].values())
    # too few seeds either way is no verdict to rest on jams
    jm = findings(seed_rows(n_seeds=2, jam=("mu0.4", 2)), {})["jams"]
    assert all(c["seed"] != "all" for c in jm["rests_on_jams"])


# ----------------------------------------------------------------------------- the report's section
def test_jams_section_from_the_tables():
    runs = seed_rows()
    m = findings(runs, {})
    md = "\n".join(jams_section(m, runs, CFG))
    assert f"{JAM_SHARE * 100:g} %" in md and "JAM_SHARE" in md              # the criterion from the module
    jam_row = next(ln for ln in md.splitlines() if ln.startswith("| large | 3 | ratedep |"))
    assert "**yes**" in jam_row and "upper box: side right at the shear plane (0.8)" in jam_row
    assert number(0.57, 3) in jam_row and number(24.0) in jam_row
    assert "| ratedep | 1 of 8 seeds |" in md and "| mu0.7 | 0 of 8 seeds |" in md
    assert "**Verdicts that rest on jams**" in md
    assert ("finding 1: large seed 3 (not testable without the jammed runs, changes with the median force); large over "
            "seeds (changes without the jammed runs, changes with the median force)") in md
    assert "Left out of (b): large seed 3 ratedep" in md
    assert "| large | verdict, finding 1 — **rests on jams** | not shown at 95 % | holds at 95 % | holds at 95 % |" in md
    assert "| large | verdict, finding 2 | holds at 95 % | holds at 95 % | = (a) |" in md
    none = "\n".join(jams_section(findings(seed_rows(jam=("none", 0)), {}), seed_rows(jam=("none", 0)), CFG))
    assert "**No verdict rests on jams**" in none and "none (no run jammed)" in none


def test_campaign_report_has_the_section():
    import yaml

    cfg = {**yaml.safe_load((Path(__file__).resolve().parents[1] / "config.yaml").read_text()), **CFG}
    runs = seed_rows()
    md = build_markdown(findings(runs, cfg), runs, cfg, {})
    assert "## Jams: runs that end locked" in md and md.index("## Jams") < md.index("## Energy budget")
    old = findings(runs, cfg)
    old.pop("jams")                                   # a findings.json made before the block
    assert "made before jams were measured" in build_markdown(old, runs, cfg, {})
