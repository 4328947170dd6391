"""Time-step convergence of the findings (issue 21, 1b): the findings' metrics of the same packings sheared
at the campaign's dt and at smaller steps, side by side with their seed scatter.

Pure functions over the aggregated runs tables (``runs.csv`` of :func:`analysis.tables.aggregate.aggregate`), one per
time-step factor; the metrics are the findings' own columns and statistics (:mod:`analysis.tables.findings`,
:mod:`analysis.measures.stats`):

* per case: mean shear force per metre, sawtooth index, finding 3's lobe ratio, saddle ratio and separation
  (a run without a second cloud counts as lobe 0, saddle 1, separation 0, as in
  :func:`analysis.tables.findings.finding_intervals`), the low-speed share, the energy-book closure;
* the findings' ratios: finding 1's force ratios, finding 2's sawtooth ratio, the low-speed share ratio and
  the log-distance difference (ratios of seed means, as the campaign's intervals).

For a metric at each dt: the point value (statistic of all seeds), the seed scatter (sample standard
deviation of the statistic of each seed alone) and the bootstrap interval over seeds. The comparison of a
smaller step with the first (the campaign's): the difference of the point values, its paired bootstrap
interval (the same seeds, the same packings) and the verdict: **within the seed scatter** if |difference|
<= the pooled seed scatter sqrt((s_1^2 + s_2^2) / 2), else **beyond**.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..measures import stats as S
from ..readers.io import write_json, write_text
from ..report.markdown import markdown_table, markdown_to_html, number
from ..report.stamp import benchmark_cost, stamp_lines  # noqa: F401  (benchmark_cost: the study's cost)
from ..report.stamp import cost_lines as report_cost_lines
from ..setup.config import size_dt
from ..setup.specs import findings_spec
from ..tables.aggregate import per_seed_samples
from ..tables.findings import findings, ratio_metrics

# per-case metrics: (group, name, runs.csv column, fill of a missing value or None)
CASE_METRICS = (
    ("finding 1", "mean shear force [N/m]", "mean_shear_force_per_m", None),
    ("finding 2", "sawtooth index", "sawtooth_index", None),
    ("finding 3", "lobe ratio", "f3_lobe_ratio", 0.0),
    ("finding 3", "saddle ratio", "f3_saddle_ratio", 1.0),
    ("finding 3", "separation [decades]", "f3_separation", 0.0),
    ("low-speed share", "share below the low speed", "f3_share_below_low_speed", None),
    ("energy books", "closure (fraction of work in)", "budget_closure_fraction", None),
)


def factor_label(f: float) -> str:
    """The factor as the study's paths spell it ({results}/dtx<label>/)."""
    return f"{float(f):g}"


def study_metrics(spec: dict, cases: list[str]) -> list[dict]:
    """The metrics compared: each a dict(group, name, column, cases, statistic, fill). ``spec`` is
    :func:`analysis.setup.specs.findings_spec`; ratio metrics whose cases are not all in ``cases`` are left out."""
    out = []
    for group, name, col, fill in CASE_METRICS:
        for c in cases:
            out.append({"group": group, "name": f"{name}, {c}", "column": col, "cases": [c],
                        "statistic": S.mean_of(c), "fill": fill})
    for r in ratio_metrics(spec, "mean_shear_force_per_m"):      # the findings' ratios (analysis.tables.findings)
        if set(r["cases"]) <= set(cases):
            out.append({"group": r["group"], "name": r["label"], "column": r["column"],
                        "cases": list(dict.fromkeys(r["cases"])), "statistic": r["statistic"], "fill": None})
    return out


def paired_runs(runs_by_factor: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """One table of the runs of every factor with the case renamed ``<factor>|<case>``, so that
    :func:`analysis.tables.aggregate.per_seed_samples` pairs the factors by seed (the same packing)."""
    parts = []
    for lab, r in runs_by_factor.items():
        r = r.copy()
        r["case"] = lab + "|" + r["case"].astype(str)
        parts.append(r)
    return pd.concat(parts, ignore_index=True)


def level_summary(samples: dict, statistic, nres: int, level: float, rng) -> dict:
    """point, seed scatter (sd of the per-seed statistic, ddof 1), per-seed values, bootstrap interval."""
    vals = S.per_seed(samples, statistic)
    n = int(vals.size)
    iv = S.bootstrap_interval(samples, statistic, nres, level, rng)
    fin = vals[np.isfinite(vals)]
    sd = float(np.std(fin, ddof=1)) if fin.size >= 2 else float("nan")
    return {"point": iv.point, "scatter": sd, "per_seed": vals.tolist(), "n_seeds": n, "lo": iv.lo, "hi": iv.hi}


def pooled_scatter(s1: float, s2: float) -> float:
    """The seed scatter of two steps together, sqrt((s1^2 + s2^2) / 2) (NaN if either is not finite)."""
    return math.sqrt(0.5 * (s1 * s1 + s2 * s2)) if np.isfinite(s1) and np.isfinite(s2) else float("nan")


def within_scatter(diff: float, s1: float, s2: float) -> bool | None:
    """|diff| <= the pooled seed scatter (:func:`pooled_scatter`); None if any is not finite."""
    pooled = pooled_scatter(s1, s2)
    if not (np.isfinite(diff) and np.isfinite(pooled)):
        return None
    return bool(abs(diff) <= pooled)


def compare_metric(runs: pd.DataFrame, metric: dict, labels: list[str], bootstrap: dict) -> dict:
    """One metric of one size at every factor (``labels``, the first is the baseline) and each other factor
    against the first. ``runs``: :func:`paired_runs` of one size."""
    nres, level = int(bootstrap["n_resamples"]), float(bootstrap["level"])
    rng = np.random.default_rng(int(bootstrap["rng_seed"]))
    keys = [f"{lab}|{c}" for lab in labels for c in metric["cases"]]
    samples = per_seed_samples(runs, metric["column"], keys, fill=metric["fill"])
    out = {"group": metric["group"], "name": metric["name"], "column": metric["column"], "levels": {},
           "comparisons": {}}
    if not samples:
        return out
    stat = {lab: S.on_prefix(metric["statistic"], f"{lab}|") for lab in labels}
    for lab in labels:
        out["levels"][lab] = level_summary(samples, stat[lab], nres, level, rng)
    base = labels[0]
    for lab in labels[1:]:
        d = S.bootstrap_interval(samples, S.difference(stat[base], stat[lab]), nres, level, rng)
        a, b = out["levels"][base], out["levels"][lab]
        out["comparisons"][lab] = {"difference": d.point, "lo": d.lo, "hi": d.hi,
                                   "pooled_scatter": pooled_scatter(a["scatter"], b["scatter"]),
                                   "relative": d.point / a["point"] if a["point"] else float("nan"),
                                   "within_scatter": within_scatter(d.point, a["scatter"], b["scatter"]),
                                   "interval_contains_zero": (bool(d.lo <= 0 <= d.hi)
                                                              if np.isfinite(d.lo) and np.isfinite(d.hi) else None)}
    return out


def finding_verdicts(runs: pd.DataFrame, config: dict) -> dict:
    """The campaign's own findings on one factor's runs (:func:`analysis.tables.findings.findings`): per finding, the
    verdict on the bootstrap intervals per size and the number of size x seed groups where it holds."""
    m = findings(runs, config)
    out = {}
    for iv in m["intervals"]:
        groups = [g for g in m["groups"] if g["size"] == iv["size"]]
        out[iv["size"]] = {k: {"intervals": v,
                               "holds_seeds": sum(1 for g in groups if g.get(k) is True),
                               "n_seeds": len(groups)}
                           for k, v in iv["verdicts"].items()}
    return out


def study(runs_by_factor: dict[str, pd.DataFrame], factors: list[float], config: dict) -> dict:
    """The whole comparison: per size, every metric at every factor and against the first factor, the
    findings' verdicts per factor, and the tally of verdicts."""
    sp = findings_spec(config)
    labels = [factor_label(f) for f in factors]
    metrics = study_metrics(sp, list(config["cases"]))
    all_runs = paired_runs({lab: runs_by_factor[lab] for lab in labels})
    out = {"factors": [float(f) for f in factors], "labels": labels, "cases": list(config["cases"]),
           "seeds": list(config["seeds"]), "bootstrap": sp["bootstrap"], "sizes": {}}
    for size, g in all_runs.groupby("size", sort=True):
        dt = size_dt(config, size)
        res = [compare_metric(g, m, labels, sp["bootstrap"]) for m in metrics]
        verdicts = {lab: finding_verdicts(runs_by_factor[lab][runs_by_factor[lab]["size"] == size], config)
                    .get(size, {}) for lab in labels}
        tally = {lab: {"within": sum(1 for r in res if (r["comparisons"].get(lab) or {}).get("within_scatter") is True),
                       "beyond": [r["name"] for r in res if (r["comparisons"].get(lab) or {}).get("within_scatter") is False],
                       "untestable": [r["name"] for r in res if (r["comparisons"].get(lab) or {}).get("within_scatter") is None]}
                 for lab in labels[1:]}
        out["sizes"][size] = {"dt": {lab: f * dt for lab, f in zip(labels, factors)}, "metrics": res,
                              "findings": verdicts, "tally": tally}
    return out


# ----------------------------------------------------------------------------- report
def convergence_sentence(size: str, dt: str, lab: str, t: dict) -> str:
    """What a size's verdict tally says: beyond (some metric moves by more than the seed scatter), none
    testable (no seed scatter: fewer than 2 seeds, so nothing is shown either way), or independent to
    within the scatter (every testable metric within; the untestable ones are named above)."""
    if t["beyond"]:
        return (f"So at dt = {dt} s the metrics above marked **beyond** depend on the time step by more than the "
                "seed-to-seed spread: halving it moves them further than another specimen does.")
    if not t["within"]:
        return (f"So nothing is shown about dt = {dt} s for {size} blocks: no metric has a seed scatter to be "
                "judged against (it needs at least 2 seeds); the changes above are single specimens'.")
    return (f"So at dt = {dt} s the findings' metrics of {size} blocks that can be tested are independent of the "
            f"time step to within their seed scatter (dt × {lab} moves none of them by more).")


def level_cell(lv: dict | None) -> str:
    if not lv:
        return "n/a"
    txt = f"{number(lv['point'])} ± {number(lv['scatter'], 2)}"
    if np.isfinite(lv["lo"]):
        txt += f" [{number(lv['lo'])}, {number(lv['hi'])}]"
    return txt


def _verdict_cell(cmp: dict | None) -> str:
    if not cmp:
        return "n/a"
    return {True: "within", False: "**beyond**", None: "cannot be tested"}[cmp["within_scatter"]]


def _percent(x) -> str:
    return f"{number(x * 100, 2)} %" if np.isfinite(x) else "n/a"


def cost_lines(cost: pd.DataFrame, labels: list[str]) -> list[str]:
    """CPU seconds per job from the benchmark files: the packings, and the shears of each factor."""
    return report_cost_lines(cost, [("packing", "/benchmarks/pack/")]
                             + [(f"shear, dt × {lab}", f"/dtx{lab}/benchmarks/shear/") for lab in labels])


def build_markdown(result: dict, config: dict, stamp: dict, cost: pd.DataFrame | None = None) -> str:
    labels = result["labels"]
    base, others = labels[0], labels[1:]
    bs = result["bootstrap"]
    level = float(bs["level"])
    L = ["# Time-step convergence of the findings (issue 21, 1b)", ""]
    L += stamp_lines(stamp)
    L += [f"Cases {', '.join(result['cases'])}; block sizes {', '.join(result['sizes'])}; seeds "
          f"{', '.join(map(str, result['seeds']))}; box L = {config['box']['length']} m, H = "
          f"{config['box']['target_height']} m, shear {config['loading']['displacement']} m at "
          f"{config['loading']['shear_velocity']} m/s. Each seed's packing (made at the size's dt) is sheared — "
          "re-consolidation and shear — at every time step below.", "",
          f"A cell reads mean ± seed scatter [{level * 100:g} % bootstrap interval over seeds]: the mean is the "
          "statistic of all seeds (a ratio metric: the ratio of the seed means), the seed scatter the sample "
          "standard deviation of the statistic of each seed alone, the interval the paired percentile bootstrap "
          f"({bs['n_resamples']} resamples, analysis/measures/stats.py). Δ = the value at the smaller step − at the "
          "campaign's, with its paired interval (the same seeds and packings). Verdict: **within** the seed "
          "scatter if |Δ| ≤ sqrt((s₁² + s₂²)/2) of the two steps' seed scatters, else **beyond**.", ""]
    for size, r in result["sizes"].items():
        dts = r["dt"]
        L += [f"## {size} blocks: dt = " + ", ".join(f"{number(dts[lab])} s (× {lab})" for lab in labels), ""]
        for lab in others:
            t = r["tally"][lab]
            n = t["within"] + len(t["beyond"]) + len(t["untestable"])
            L += [f"**Verdict, dt × {lab} against dt × {base}:** {t['within']} of {n} metrics within the seed "
                  "scatter" + (f"; beyond it: {', '.join(t['beyond'])}" if t["beyond"] else "")
                  + (f"; cannot be tested: {', '.join(t['untestable'])}" if t["untestable"] else "") + ".", "",
                  convergence_sentence(size, number(dts[base]), lab, t), ""]
        groups = list(dict.fromkeys(m["group"] for m in r["metrics"]))
        for grp in groups:
            rows = []
            for m in (m for m in r["metrics"] if m["group"] == grp):
                row = [m["name"], *[level_cell(m["levels"].get(lab)) for lab in labels]]
                for lab in others:
                    c = m["comparisons"].get(lab)
                    row += ([f"{number(c['difference'])} [{number(c['lo'])}, {number(c['hi'])}]",
                             _percent(c["relative"]), number(c["pooled_scatter"], 2), _verdict_cell(c)]
                            if c else ["n/a"] * 4)
                rows.append(row)
            head = ["metric", *[f"dt × {lab} ({number(dts[lab])} s)" for lab in labels]]
            for lab in others:
                head += [f"Δ (× {lab} − × {base})", "Δ / value", "pooled scatter", "verdict"]
            L += [f"### {grp}", ""] + markdown_table(head, rows)
        L += ["### The findings' verdicts at each step (the campaign's machinery: analysis.tables.findings)", ""]
        names = list(dict.fromkeys(k for lab in labels for k in r["findings"].get(lab, {})))
        rows = [[k, *[(f"{r['findings'][lab][k]['intervals']}; holds for {r['findings'][lab][k]['holds_seeds']} "
                       f"of {r['findings'][lab][k]['n_seeds']} seeds") if k in r["findings"].get(lab, {}) else "n/a"
                      for lab in labels]] for k in names]
        L += markdown_table(["finding", *[f"dt × {lab}" for lab in labels]], rows)
    L += cost_lines(cost, labels)
    return "\n".join(L)


def write_report(result: dict, config: dict, stamp: dict, cost: pd.DataFrame | None, md_path, html_path,
                 json_path) -> None:
    md = build_markdown(result, config, stamp, cost)
    write_text(md, md_path)
    write_text(markdown_to_html(md, "iceshear: time-step convergence"), html_path)
    payload = {**result, "stamp": stamp}
    if cost is not None:
        payload["cost"] = cost.to_dict(orient="records")
    write_json(payload, json_path)
