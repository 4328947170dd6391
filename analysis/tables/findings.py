"""The paper's three findings from the aggregated runs table: per size x seed and with bootstrap intervals
over seeds. The one place the findings' ratios are computed (force ratios of finding 1, the sawtooth ratio
of finding 2, the low-speed share ratio and log-distance difference of finding 3) and named."""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from ..measures import stats as S
from ..setup.specs import findings_spec
from .aggregate import per_seed_samples
from .jams import JAM_SHARE, criterion_text


def _f(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def _col(by: pd.DataFrame, name: str, fallback: str | None = None) -> dict:
    src = name if name in by.columns else fallback
    if src is None or src not in by.columns:
        return {c: float("nan") for c in by.index}
    return {c: by.loc[c, src] for c in by.index}


# ----------------------------------------------------------------------------- the findings' ratios
def force_ratios(mean_forces: Mapping[str, float], numerator: str,
                 denominators: Sequence[str]) -> dict[str, float]:
    """Finding 1's ratios of mean shear forces: {'<numerator>/<denominator>': ..., ...}; NaN where a case is
    missing or its force is 0. (The case names come from config: analysis.setup.specs.findings_spec.)"""
    out = {}
    num = mean_forces.get(numerator, np.nan)
    for den in denominators:
        d = mean_forces.get(den, np.nan)
        out[f"{numerator}/{den}"] = float(num / d) if (np.isfinite(num) and np.isfinite(d) and d != 0) else float("nan")
    return out


def force_ratio(mean_forces: Mapping[str, float], numerator: str, denominator: str) -> float:
    """One ratio of :func:`force_ratios`."""
    return force_ratios(mean_forces, numerator, [denominator])[f"{numerator}/{denominator}"]


def sawtooth_ratio(sawtooth_index: Mapping[str, float], reference: str, baseline: str) -> float:
    """Finding 2's ratio of one size x seed: sawtooth index of ``reference`` / that of ``baseline``; NaN where
    a case is missing or the baseline's index is 0 or NaN."""
    a, b = _f(sawtooth_index.get(reference)), _f(sawtooth_index.get(baseline))
    return a / b if (b == b and b != 0) else float("nan")


def force_ratio_key(reference: str, case: str) -> str:
    """The name of finding 1's ratio among the intervals' metrics (findings.json)."""
    return f"force_ratio {reference}/{case}"


def sawtooth_ratio_key(reference: str, baseline: str) -> str:
    """The name of finding 2's ratio among the intervals' metrics."""
    return f"sawtooth_ratio {reference}/{baseline}"


def share_ratio_key(reference: str, baseline: str) -> str:
    """The name of the low-speed share ratio (finding 3) among the intervals' metrics."""
    return f"share_ratio {reference}/{baseline}"


def log_distance_key(reference: str, similar: str, baseline: str) -> str:
    """The name of the low-speed shares' log-distance difference (finding 3) among the intervals' metrics."""
    return f"log_distance_difference {reference}: {similar} - {baseline}"


def ratio_metrics(sp: dict, force_column: str = "mean_shear_force_per_m") -> list[dict]:
    """The findings' ratios over seeds, each a dict: ``key`` (its name in findings.json), ``label`` (in
    words), ``group`` (the finding), ``column`` (of runs.csv), ``cases`` and ``statistic`` (of the seed
    samples, :mod:`analysis.measures.stats`): finding 1's force ratios, finding 2's sawtooth ratio, the
    low-speed share ratio and the log-distance difference. ``sp``: :func:`analysis.setup.specs.findings_spec`."""
    ref, b2, b3, sim3 = sp["reference"], sp["baseline2"], sp["baseline3"], sp["similar3"]
    out = [{"key": force_ratio_key(ref, c), "label": f"force ratio {ref}/{c}", "group": "finding 1",
            "column": force_column, "cases": [ref, c], "statistic": S.ratio_of_means(ref, c)} for c in sp["compared"]]
    out.append({"key": sawtooth_ratio_key(ref, b2), "label": f"sawtooth ratio {ref}/{b2}", "group": "finding 2",
                "column": "sawtooth_index", "cases": [ref, b2], "statistic": S.ratio_of_means(ref, b2)})
    out.append({"key": share_ratio_key(ref, b3), "label": f"share ratio {ref}/{b3}", "group": "low-speed share",
                "column": "f3_share_below_low_speed", "cases": [ref, b3], "statistic": S.ratio_of_means(ref, b3)})
    out.append({"key": log_distance_key(ref, sim3, b3), "label": f"log-distance difference {ref}: {sim3} - {b3}",
                "group": "low-speed share", "column": "f3_share_below_low_speed", "cases": [ref, sim3, b3],
                "statistic": S.log_distance_difference(ref, sim3, b3)})
    return out


def two_cloud_finding(verdicts: dict, reference: str, baseline: str) -> tuple[bool | None, str]:
    """Finding 3 from the per-case two-cloud verdicts ('holds' / 'absent' / 'undetermined'): holds if
    the reference has two clouds and the baseline has not; None with the reason otherwise."""
    r, b = verdicts.get(reference), verdicts.get(baseline)
    if not isinstance(r, str) or not isinstance(b, str) or not r or not b:
        return None, "cannot be tested (case missing)"
    if "undetermined" in (r, b):
        return None, "undetermined (the verdict depends on the bin width)"
    return bool(r == "holds" and b == "absent"), f"{reference}: {r}, {baseline}: {b}"


def low_speed_comparison(shares: dict, reference: str, similar: str, baseline: str) -> dict:
    """The paper's reading of Fig. 5: rate-dependent "is most similar to μ = 0.7; i.e. the dark,
    high-energy section of the graph extends to lower speeds than that for μ = 0.1". Stated as:
    (a) share below the low speed: reference > baseline, and (b) the reference's share is nearer,
    as a ratio (|log10|), to ``similar``'s than to ``baseline``'s. holds = (a) and (b)."""
    s = {k: _f(shares.get(k)) for k in (reference, similar, baseline)}
    if any(not np.isfinite(v) for v in s.values()) or min(s.values()) <= 0:
        return {"shares": s, "above_baseline": None, "nearer_similar": None, "holds": None}
    above = bool(s[reference] > s[baseline])
    d_sim = abs(math.log10(s[reference] / s[similar]))
    d_base = abs(math.log10(s[reference] / s[baseline]))
    nearer = bool(d_sim < d_base)
    return {"shares": s, "above_baseline": above, "nearer_similar": nearer, "log_distance_similar": d_sim,
            "log_distance_baseline": d_base, "holds": above and nearer}


def _bool(v):
    return None if (isinstance(v, float) and math.isnan(v)) else bool(v in (True, "True", 1, 1.0))


def findings(runs: pd.DataFrame, config: dict) -> dict:
    """Evaluate the paper's three findings per size x seed from the aggregated runs table, and per
    size with bootstrap intervals over seeds (:func:`finding_intervals`).

    The cases compared and the thresholds come from ``config['analysis']`` through
    :func:`analysis.setup.specs.findings_spec` (schema defaults where absent).
    """
    sp = findings_spec(config)
    ref, comp, below = sp["reference"], sp["comparable_to"], sp["well_below"]
    tol, wb = sp["comparable_tolerance"], sp["well_below_ratio"]
    b2, b3, sim3 = sp["baseline2"], sp["baseline3"], sp["similar3"]
    tc = sp["two_clouds"]
    out = {"spec": sp, "criteria": {
        "finding1": f"{ref}/{comp} within 1 +- {tol:g}; " + " and ".join(f"{ref}/{c}" for c in below) + f" <= {wb:g}"
                    " (mean shear force per metre over analysis.force_window)",
        "finding2": f"sawtooth_index({ref}) > sawtooth_index({b2}) (holds); "
                    "and the largest of all cases (clearest, as in the paper)",
        "finding3": f"two clouds in the (log v, log F per metre) map of the paper measure (block pairs if the "
                    f"run has them, else sphere contacts; steady window) for {ref} and not for {b3}, at the "
                    f"histogram's bin width and at x{sp['rebin']} (smoothing {tc['sigma']:g} decade, lobe >= "
                    f"{tc['min_lobe_ratio']:g} of the maximum, saddle <= {tc['max_saddle_ratio']:g} of the lobe, "
                    f"clouds >= {tc['min_separation']:g} decade of log v apart); {sim3} reported alongside",
        "finding3_shares": f"energy share below {sp['low_speed']:g} m/s: {ref} > {b3}, and nearer (as a ratio) "
                           f"to {sim3} than to {b3}",
        "finding3_1d": "secondary, not a verdict: the old 1D bimodality of e_paper over log v "
                       "(whole run, sphere contacts)",
    }, "groups": []}
    out["groups"] = finding_groups(runs, sp)
    out["intervals"] = finding_intervals(runs, sp)
    out["jams"] = jam_variants(runs, sp, out["groups"], out["intervals"])
    return out


def force_column(runs: pd.DataFrame, statistic: str = "mean") -> str | None:
    """The runs table's column of the shear force ``statistic`` ('mean' or 'median' over
    analysis.force_window): per metre if the table has it, else the raw one; None if neither."""
    for c in (f"{statistic}_shear_force_per_m", f"{statistic}_shear_force"):
        if c in runs.columns:
            return c
    return None


def finding_groups(runs: pd.DataFrame, sp: dict, force: str | None = None) -> list[dict]:
    """The findings per size x seed (:func:`findings`' ``groups``); finding 1 on the force column
    ``force`` (default: the mean force, :func:`force_column`)."""
    force = force or force_column(runs) or "mean_shear_force"
    ref, comp, below = sp["reference"], sp["comparable_to"], sp["well_below"]
    tol, wb = sp["comparable_tolerance"], sp["well_below_ratio"]
    b2, b3, sim3 = sp["baseline2"], sp["baseline3"], sp["similar3"]
    groups = []
    for (size, seed), g in runs.groupby(["size", "seed"], sort=True):
        by = g.set_index("case")
        mf = {c: _f(v) for c, v in _col(by, force).items()}
        ratios = force_ratios(mf, numerator=ref, denominators=sp["compared"])
        r_comp = ratios[f"{ref}/{comp}"]
        r_below = [ratios[f"{ref}/{c}"] for c in below]
        f1 = None if any(math.isnan(r) for r in (r_comp, *r_below)) else bool(
            abs(r_comp - 1) <= tol and all(r <= wb for r in r_below))
        saw = {c: _f(by.loc[c, "sawtooth_index"]) for c in by.index}
        hf = {c: _f(by.loc[c, "hf_fluctuation"]) for c in by.index}
        drops = {c: _f(by.loc[c, "drops_per_cm"]) for c in by.index}
        if ref in saw and b2 in saw and not math.isnan(saw[ref]):
            f2 = bool(saw[ref] > saw[b2])
            f2_clearest = bool(all(saw[ref] >= v for v in saw.values() if not math.isnan(v)))
        else:
            f2 = f2_clearest = None
        verdicts = {c: (v if isinstance(v, str) else None) for c, v in _col(by, "f3_verdict").items()}
        f3, f3_status = two_cloud_finding(verdicts, ref, b3)
        shares = {c: _f(v) for c, v in _col(by, "f3_share_below_low_speed").items()}
        cmp3 = low_speed_comparison(shares, ref, sim3, b3)
        bim = {c: _bool(v) for c, v in _col(by, "e_paper_pp_bimodal").items()}
        groups.append({
            "size": size, "seed": int(seed), "mean_shear_force": mf, "force_unit": "N/m", "ratios": ratios,
            "finding1": f1, "sawtooth_index": saw, "hf_fluctuation": hf, "drops_per_cm": drops,
            "finding2": f2, "finding2_clearest": f2_clearest,
            "two_clouds": verdicts, "finding3": f3, "finding3_status": f3_status,
            "lobe_ratio": {c: _f(v) for c, v in _col(by, "f3_lobe_ratio").items()},
            "saddle_ratio": {c: _f(v) for c, v in _col(by, "f3_saddle_ratio").items()},
            "separation": {c: _f(v) for c, v in _col(by, "f3_separation").items()},
            "clouds": {c: {"lobe": (_f(by.loc[c, "f3_lobe_logv"]) if "f3_lobe_logv" in by else float("nan"),
                                    _f(by.loc[c, "f3_lobe_logf"]) if "f3_lobe_logf" in by else float("nan")),
                           "partner": (_f(by.loc[c, "f3_partner_logv"]) if "f3_partner_logv" in by else float("nan"),
                                       _f(by.loc[c, "f3_partner_logf"]) if "f3_partner_logf" in by else float("nan"))}
                       for c in by.index},
            "f3_source": {c: v for c, v in _col(by, "f3_source").items()},
            "f3_window": {c: v for c, v in _col(by, "f3_window_label").items()},
            "share_below_low_speed": shares, "finding3_shares": cmp3["holds"], "finding3_shares_detail": cmp3,
            "bimodal_1d": bim,
        })
    return groups


def finding_intervals(runs: pd.DataFrame, sp: dict, force: str | None = None) -> list[dict]:
    """Per block size: each finding's metric with its bootstrap interval over seeds (analysis/measures/stats.py),
    and the verdict taken on the intervals. A run without a second cloud counts as lobe ratio 0 and
    saddle ratio 1 (no dip at all)."""
    bs = sp["bootstrap"]
    level, nres, min_seeds = float(bs["level"]), int(bs["n_resamples"]), int(bs["min_seeds"])
    ref, comp, below, b2, b3, sim3 = (sp[k] for k in ("reference", "comparable_to", "well_below", "baseline2",
                                                       "baseline3", "similar3"))
    tc = sp["two_clouds"]
    force = force or force_column(runs) or "mean_shear_force"
    ratio = {r["key"]: r["statistic"] for r in ratio_metrics(sp, force)}
    out = []
    for size, g in runs.groupby("size", sort=True):
        rng = np.random.default_rng(int(bs["rng_seed"]))
        boot = lambda s, stat: S.bootstrap_interval(s, stat, nres, level, rng) if s else None  # noqa: E731
        res: dict = {"size": size, "level": level, "min_seeds": min_seeds, "metrics": {}, "verdicts": {}}
        m = res["metrics"]
        fs = per_seed_samples(g, force, [ref, *sp["compared"]])
        fr = {c: boot(fs, ratio[force_ratio_key(ref, c)]) for c in sp["compared"]}
        for c, iv in fr.items():
            m[force_ratio_key(ref, c)] = iv.as_dict() if iv else None
        n = len(next(iter(fs.values()))) if fs else 0
        tol = float(sp["comparable_tolerance"])
        ok1 = None if not fs else bool(fr[comp].within(1 - tol, 1 + tol) and
                                       all(fr[c].within(-np.inf, sp["well_below_ratio"]) for c in below))
        res["verdicts"]["finding1"] = S.confident_verdict(ok1, n, min_seeds, level)
        ss = per_seed_samples(g, "sawtooth_index", [ref, b2])
        iv = boot(ss, ratio[sawtooth_ratio_key(ref, b2)])
        m[sawtooth_ratio_key(ref, b2)] = iv.as_dict() if iv else None
        res["verdicts"]["finding2"] = S.confident_verdict(
            None if iv is None else bool(np.isfinite(iv.lo) and iv.lo > 1.0), iv.n_seeds if iv else 0, min_seeds, level)
        lobe = per_seed_samples(g, "f3_lobe_ratio", [ref, b3, sim3], fill=0.0)
        sad = per_seed_samples(g, "f3_saddle_ratio", [ref, b3, sim3], fill=1.0)
        sep = per_seed_samples(g, "f3_separation", [ref, b3, sim3], fill=0.0)
        ivs = {}
        for name, s in (("lobe_ratio", lobe), ("saddle_ratio", sad), ("separation", sep)):
            for c in (ref, b3, sim3):
                iv = boot(s, S.mean_of(c))
                ivs[(name, c)] = iv
                m[f"{name} {c}"] = iv.as_dict() if iv else None
        ok3 = None
        if all(ivs.get((k, c)) for k in ("lobe_ratio", "saddle_ratio", "separation") for c in (ref, b3)):
            r_ok = (ivs[("lobe_ratio", ref)].lo >= tc["min_lobe_ratio"] and ivs[("saddle_ratio", ref)].hi <= tc["max_saddle_ratio"]
                    and ivs[("separation", ref)].lo >= tc["min_separation"])
            b_no = (ivs[("lobe_ratio", b3)].hi < tc["min_lobe_ratio"] or ivs[("saddle_ratio", b3)].lo > tc["max_saddle_ratio"]
                    or ivs[("separation", b3)].hi < tc["min_separation"])
            ok3 = bool(r_ok and b_no)
        res["verdicts"]["finding3"] = S.confident_verdict(ok3, ivs[("lobe_ratio", ref)].n_seeds if ivs.get(("lobe_ratio", ref)) else 0,
                                                          min_seeds, level)
        sh = per_seed_samples(g, "f3_share_below_low_speed", [ref, b3, sim3])
        for c in (ref, b3, sim3):
            iv = boot(sh, S.mean_of(c))
            m[f"share_below_low_speed {c}"] = iv.as_dict() if iv else None
        iv_r = boot(sh, ratio[share_ratio_key(ref, b3)])
        iv_d = boot(sh, ratio[log_distance_key(ref, sim3, b3)])
        m[share_ratio_key(ref, b3)] = iv_r.as_dict() if iv_r else None
        m[log_distance_key(ref, sim3, b3)] = iv_d.as_dict() if iv_d else None
        ok_s = None if iv_r is None else bool(np.isfinite(iv_r.lo) and iv_r.lo > 1.0 and np.isfinite(iv_d.hi) and iv_d.hi < 0)
        res["verdicts"]["finding3_shares"] = S.confident_verdict(ok_s, iv_r.n_seeds if iv_r else 0, min_seeds, level)
        out.append(res)
    return out


# ----------------------------------------------------------------------------- with and without jams (issue 29, 4)
VERDICT_KEYS = ("finding1", "finding2", "finding3", "finding3_shares")
VARIANTS = {"all": "all runs", "without_jams": "without jammed runs",
            "median_force": "median force (finding 1; the others use no mean force)"}


def jam_flags(runs: pd.DataFrame) -> list[bool | None]:
    """Each run's jam verdict from runs.csv's ``jam_jammed`` (analysis/tables/jams.py): True, False, or
    None where the run has none (no books, no contacts at the end, or a table made before jams)."""
    if "jam_jammed" not in runs.columns:
        return [None] * len(runs)
    return [None if (v is None or (isinstance(v, float) and math.isnan(v))) else _bool(v) for v in runs["jam_jammed"]]


def _variant(groups: list[dict], intervals: list[dict], force: str | None, runs: pd.DataFrame,
             tested=VERDICT_KEYS) -> dict:
    """A variant's findings, compact: per size x seed the forces finding 1 compares (``force``: per case, the
    statistic of ``force_column``), ratios and verdicts; per size the intervals; ``tested``: the verdicts it
    re-tests (the others are (a)'s)."""
    keep = ("size", "seed", "ratios", "sawtooth_index", *VERDICT_KEYS, "finding2_clearest")
    return {"force_column": force, "n_runs": int(len(runs)), "tested": list(tested),
            "groups": [{**{k: g[k] for k in keep}, "force": g["mean_shear_force"]} for g in groups],
            "intervals": [{"size": iv["size"], "verdicts": iv["verdicts"], "metrics": iv["metrics"]} for iv in intervals]}


def _run_list(t: pd.DataFrame, jammed: bool) -> list[dict]:
    """size, seed, case of each run of ``t``, with its stored share and place (jammed) or why it has no verdict."""
    out = []
    for _, r in t.iterrows():
        x = {"size": r["size"], "seed": int(r["seed"]), "case": r["case"]}
        if jammed:
            x.update(stored_share=_f(r.get("jam_stored_share")), place=r.get("jam_place"))
        else:
            x["reason"] = r.get("jam_reason") if isinstance(r.get("jam_reason"), str) else "no jam columns in runs.csv"
        out.append(x)
    return out


def jam_variants(runs: pd.DataFrame, sp: dict, groups: list[dict], intervals: list[dict]) -> dict:
    """Each finding's ratios and verdicts (a) over all runs (``groups``, ``intervals``: :func:`findings`'),
    (b) over the runs that did not jam (a run without a jam verdict is kept), (c) with the median shear
    force over the same window in place of the mean (finding 1: the others use no mean force, their
    verdicts are (a)'s). A verdict **rests on jams** where (b) or (c) differs from (a) (a size x seed
    whose compared case jammed is not testable in (b): that differs too)."""
    flags = jam_flags(runs)
    jammed = runs[[f is True for f in flags]]
    unknown = runs[[f is None for f in flags]]
    kept = runs[[f is not True for f in flags]].reset_index(drop=True)
    mean_col, med_col = force_column(runs), force_column(runs, "median")
    v = {"all": _variant(groups, intervals, mean_col, runs)}
    v["without_jams"] = (v["all"] if not len(jammed) else
                         _variant(finding_groups(kept, sp), finding_intervals(kept, sp), mean_col, kept))
    has_med = med_col is not None and bool(np.isfinite(pd.to_numeric(runs[med_col], errors="coerce")).any())
    v["median_force"] = (_variant(finding_groups(runs, sp, med_col), finding_intervals(runs, sp, med_col), med_col, runs,
                                  tested=("finding1",)) if has_med else None)
    out = {"criterion": criterion_text(), "jam_share": JAM_SHARE, "labels": VARIANTS,
           "jammed_runs": _run_list(jammed, True), "unknown_runs": _run_list(unknown, False),
           "variants": v, "notes": []}
    if not has_med:
        out["notes"].append("no median force in runs.csv (runs made before it): variant (c) not computed")
    if len(unknown) == len(runs):
        out["notes"].append("no run has a jam verdict: (b) is (a)")
    out["rests_on_jams"] = verdict_changes(v)
    out["rests"] = {k: any(c["finding"] == k for c in out["rests_on_jams"]) for k in VERDICT_KEYS}
    return out


def verdict_changes(variants: dict) -> list[dict]:
    """Where a verdict of (a) differs in (b) or (c): one entry per finding and size x seed (``seed`` a
    number) or size (``seed`` 'all': the verdicts on the intervals over seeds), with the three verdicts
    and ``rests_on`` (the variants it differs in)."""
    out = []
    keyed = {n: ({(g["size"], g["seed"]): g for g in x["groups"]} | {(iv["size"], "all"): iv["verdicts"]
                                                                      for iv in x["intervals"]}) if x else None
             for n, x in variants.items()}
    for key, ga in keyed["all"].items():
        for k in VERDICT_KEYS:
            a = ga.get(k)
            if _verdict_kind(a) is None:      # no verdict over all runs: nothing to rest on jams
                continue
            got = {n: (keyed[n].get(key) or {}).get(k) if (keyed[n] is not None and k in variants[n]["tested"]) else a
                   for n in ("without_jams", "median_force")}
            diff = [n for n, x in got.items() if _verdict_kind(x) != _verdict_kind(a)]
            if diff:
                out.append({"finding": k, "size": key[0], "seed": key[1], "all": a, **got, "rests_on": diff})
    return out


def _verdict_kind(v):
    """A verdict to compare: True / False, an interval verdict's words; None for no verdict (not testable, or
    too few seeds for one, whatever the count)."""
    if v is None or v == "cannot be tested" or (isinstance(v, str) and v.startswith("too few seeds")):
        return None
    return v
