"""The shape study's report: do the findings depend on the block model? (docs/shape.md)

Inputs per block model (one entry of ``shape.models`` in config/studies/shape.yaml, merged over the study's
configuration: analysis.studies.variants.shape_variants): its campaign root (``results`` key: metrics/findings.json, tables/runs.csv,
pack/<size>/seed<k>/pack_info.csv, benchmarks/shear/...tsv, shear/.../timeseries.csv) and its roughness
drag runs (<roughness_root>/<size>/<model>/<bed>/mu<mu>/drag.csv). Pure functions build the rows;
:func:`build_markdown` words them; :func:`write_report` writes. The findings' numbers and intervals are
the campaign's own (analysis/tables/findings.py, analysis/measures/stats.py bootstrap); nothing is recomputed
except the drops' alignment with the bump period (analysis/measures/roughness.py).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..measures import metrics as M
from ..measures.roughness import drop_alignment, roughness_of_table
from ..report.campaign import finding_titles
from ..report.markdown import interval_cell, markdown_table, number
from ..setup.config import block_geometry
from ..setup.geometry import shape_metrics
from ..setup.specs import findings_spec
from ..tables.findings import force_ratio_key, sawtooth_ratio, sawtooth_ratio_key

DRAG_WINDOW_START = 0.005    # [m] of drive displacement: the drive's start-up (~0.2 mm) is long over
BIG_DROP = 0.2               # [-] a "big" drop (a sawtooth tooth) is at least this fraction of the mean force


# ----------------------------------------------------------------------------- inputs
def block_model_of(config: dict, size: str) -> str:
    """block_sizes.<size>.block_model (clump unless a variant names another model)."""
    return str((config["block_sizes"][size] or {}).get("block_model") or "clump")


def template_shape(config: dict, size: str) -> dict:
    """Analytic shape of a model's template (analysis/setup/geometry.py): a clump's shape metrics; for a
    superquadric block its blockiness and area error (flat faces: no bumps, no nesting angle)."""
    g = block_geometry(config, size)
    b = config["block_sizes"][size]
    if block_model_of(config, size) != "clump":
        return {"layout": f"superquadric, blockiness {g['blockiness']:g}", "nsph": 1,
                "area_error": g["area"] / (float(b["width"]) * float(b["height"])) - 1.0, "flat": True}
    sm = shape_metrics(float(b["width"]), float(b["height"]), g["d"], g["n"], g["m"], g["s_a"], g["s_b"])
    sm["nsph"] = g["nsph"]
    sm["layout"] = g["layout"]
    return sm


def roughness_rows(root: Path, size: str, model: str) -> list[dict]:
    """One row per drag run found under <root>/<size>/<model>/<bed>/mu<mu>/ (DONE written)."""
    rows = []
    for d in sorted((root / size / model).glob("*/mu*")):
        if not (d / "DONE").exists():
            continue
        info = pd.read_csv(d / "info.csv").iloc[0].to_dict()
        bed_period = float(info["bed_period"]) if info.get("bed") in ("fixed", "free") else None
        r = roughness_of_table(pd.read_csv(d / "drag.csv"), float(info["mu"]), DRAG_WINDOW_START,
                               mean_period=bed_period)
        rows.append({"bed": str(info["bed"]), **r.as_dict()})
    return rows


def run_costs(res: Path, size: str, cases: list[str] | None = None) -> pd.DataFrame:
    """Wall and CPU seconds of each shear run (of ``cases``, default all) from Snakemake's benchmark files."""
    rows = []
    for f in sorted((res / "benchmarks" / "shear" / size).glob("seed*/*.tsv")):
        if cases is not None and f.stem not in cases:
            continue
        t = pd.read_csv(f, sep="\t")
        rows.append({"seed": int(f.parent.name[4:]), "case": f.stem, "s": float(t["s"].iloc[0]),
                     "cpu_time": float(t["cpu_time"].iloc[0]) if "cpu_time" in t else float("nan")})
    return pd.DataFrame(rows)


def packing(res: Path, size: str) -> pd.DataFrame:
    """pack_info.csv of each packing (solid area fraction phi, specimen height H, ...)."""
    rows = [pd.read_csv(f).iloc[0].to_dict() | {"seed_dir": f.parent.name}
            for f in sorted((res / "pack" / size).glob("seed*/pack_info.csv"))]
    return pd.DataFrame(rows)


def energy_closure(res: Path, size: str, cases: list[str] | None = None) -> pd.DataFrame:
    """Energy books of each shear run (tables/runs.csv: budget_closure_fraction = (work in - change of
    stored - dissipated) / work in over the run; analysis/measures/metrics.py): seed, case, closure."""
    f = res / "tables" / "runs.csv"
    if not f.exists():
        return pd.DataFrame(columns=["seed", "case", "closure"])
    t = pd.read_csv(f)
    t = t[t["size"] == size]
    if cases is not None:
        t = t[t["case"].isin(cases)]
    return pd.DataFrame({"seed": t["seed"], "case": t["case"], "closure": t["budget_closure_fraction"]})


def bump_period(config: dict, size: str) -> float:
    """Sphere spacing along a clump's long side [m] (the period one face's bumps present); NaN else."""
    if block_model_of(config, size) != "clump":
        return float("nan")
    return float(block_geometry(config, size)["s_b"])


def run_alignment(ts: pd.DataFrame, config: dict, period: float) -> dict:
    """The sawtooth metric's force drops of one run (analysis.measures.metrics.sawtooth_index, the campaign's
    window and threshold) tested for the bump period (analysis.measures.roughness.drop_alignment)."""
    an = config["analysis"]
    d0, d1 = an["force_window"]
    st = an["sawtooth"]
    saw = M.sawtooth_index(ts["displacement"], ts["shear_force"], d0, d1, st["drop_threshold"], st["smooth_window"])
    out = drop_alignment(saw.drops, period)
    out["n_drops"] = saw.n_drops
    pos = np.sort([d for d, *_ in saw.drops])
    out["median_spacing"] = float(np.median(np.diff(pos))) if pos.size > 1 else float("nan")
    big = [dr for dr in saw.drops if dr[2] >= BIG_DROP * abs(saw.mean_force)]
    out["big"] = drop_alignment(big, period)["at_period"]
    return out


def alignment_rows(res: Path, config: dict, size: str, period: float) -> list[dict]:
    rows = []
    for f in sorted((res / "shear" / size).glob("seed*/*/timeseries.csv")):
        if not (f.parent / "DONE").exists() or f.parent.name not in config["cases"]:   # running, or not asked for
            continue
        a = run_alignment(pd.read_csv(f), config, period)
        rows.append({"seed": int(f.parent.parent.name[4:]), "case": f.parent.name, "n": a["n_drops"],
                     "R": a["at_period"]["R"], "p": a["at_period"]["p"], "R_median_others": a["comparison_R_median"],
                     "rank_fraction": a["rank_fraction"], "median_spacing": a["median_spacing"],
                     "n_big": a["big"]["n"], "R_big": a["big"]["R"], "p_big": a["big"]["p"]})
    return rows


def pooled_alignment(rows: list[dict]) -> dict:
    """Fisher's combination of the runs' Rayleigh p-values (chi-square with 2k degrees of freedom,
    closed form for even degrees), the number of runs with p < 0.05, the median and mean rank fraction
    and the mean rank's z against ranks uniform on (0, 1) (sd 1/sqrt(12 k)): the Rayleigh p-values
    assume independent drops, but drops come in bursts, which raises R at every period alike; the rank
    compares the bump period with its neighbours and is not fooled by that (z << 0: the bump period
    stands out)."""
    ps = np.array([r["p"] for r in rows if np.isfinite(r["p"]) and r["p"] > 0])
    if ps.size == 0:
        return {"k": 0, "p_fisher": float("nan"), "n_below_005": 0, "median_rank_fraction": float("nan"),
                "mean_rank_fraction": float("nan"), "rank_z": float("nan")}
    ranks = [r["rank_fraction"] for r in rows if np.isfinite(r["rank_fraction"])]
    x = -np.sum(np.log(ps))          # chi2 / 2 with 2k dof: P(chi2 >= 2x) = exp(-x) sum_{j<k} x^j / j!
    k = ps.size
    p = math.exp(-x) * sum(x ** j / math.factorial(j) for j in range(k))
    return {"k": int(k), "p_fisher": float(min(1.0, p)), "n_below_005": int(np.sum(ps < 0.05)),
            "median_rank_fraction": float(np.median(ranks)) if ranks else float("nan"),
            "mean_rank_fraction": float(np.mean(ranks)) if ranks else float("nan"),
            "rank_z": float((np.mean(ranks) - 0.5) * math.sqrt(12 * len(ranks))) if ranks else float("nan")}


# ----------------------------------------------------------------------------- judgements
def closest_to_rectangles(roughness: dict[str, list[dict]], bed: str = "fixed") -> tuple[str | None, dict]:
    """The model whose drag on ``bed`` is nearest a true rectangle's (all zero): the smallest sum over
    its mu values of |mean excess| + amplitude + |dissipation excess|; returns (model, scores)."""
    scores = {}
    for model, rows in roughness.items():
        rr = [r for r in rows if r["bed"] == bed]
        if rr:
            scores[model] = float(sum(abs(r["mean_excess"]) + (r["amplitude"] if np.isfinite(r["amplitude"]) else 0.0)
                                      + abs(r["dissipation_excess"]) for r in rr) / len(rr))
    return (min(scores, key=scores.get) if scores else None), scores


def intervals_overlap(a: dict | None, b: dict | None) -> bool | None:
    """Two bootstrap intervals (analysis.measures.stats.Interval dicts) overlap; None if either is missing."""
    if not a or not b or not all(np.isfinite([a["lo"], a["hi"], b["lo"], b["hi"]])):
        return None
    return bool(a["lo"] <= b["hi"] and b["lo"] <= a["hi"])


def dependence(findings: dict[str, dict], size: str) -> dict[str, dict]:
    """Per finding key: the verdicts of each model and whether the finding depends on the model: True if
    the confident verdicts (holds / not shown at the level) differ or a metric's intervals do not overlap
    between two models; False if every model has a confident verdict and they agree with overlapping
    intervals; None (undetermined) otherwise, e.g. too few seeds for a verdict."""
    ivs = {m: next((iv for iv in f.get("intervals", []) if iv["size"] == size), None) for m, f in findings.items()}
    ivs = {m: iv for m, iv in ivs.items() if iv}
    out = {}
    if not ivs:
        return out
    keys = sorted(set().union(*(iv["verdicts"] for iv in ivs.values())))
    for k in keys:
        verdicts = {m: iv["verdicts"].get(k) for m, iv in ivs.items()}
        metric_keys = [mk for mk in next(iter(ivs.values()))["metrics"] if _metric_for(k, mk)]
        disjoint = []
        models = list(ivs)
        for mk in metric_keys:
            for i in range(len(models)):
                for j in range(i + 1, len(models)):
                    ov = intervals_overlap(ivs[models[i]]["metrics"].get(mk), ivs[models[j]]["metrics"].get(mk))
                    if ov is False:
                        disjoint.append(f"{mk}: {models[i]} vs {models[j]}")
        confident = {m: v for m, v in verdicts.items() if isinstance(v, str) and v.startswith(("holds", "not shown"))}
        differ = len(set(confident.values())) > 1
        depends = True if (differ or disjoint) else (False if len(confident) == len(verdicts) else None)
        out[k] = {"verdicts": verdicts, "verdicts_differ": differ, "disjoint_intervals": disjoint, "depends": depends}
    return out


def _metric_for(verdict_key: str, metric_key: str) -> bool:
    prefix = {"finding1": ("force_ratio",), "finding2": ("sawtooth_ratio",),
              "finding3": ("lobe_ratio", "saddle_ratio", "separation"),
              "finding3_shares": ("share_ratio", "log_distance_difference")}.get(verdict_key, ())
    return metric_key.startswith(prefix)


# ----------------------------------------------------------------------------- words
def build_markdown(models: dict[str, dict], size: str, campaign_alignment: list[dict] | None = None) -> str:
    """``models``: name -> dict(config, shape, roughness rows, findings (findings.json or None), costs,
    packing, alignment rows). ``campaign_alignment``: [dict(label, rows, period)] of other campaigns."""
    names = list(models)
    any_cfg = next(iter(models.values()))["config"]
    titles = finding_titles(any_cfg)
    sp = findings_spec(any_cfg)
    L = ["# Shape study: do the findings depend on the block model?", "",
         f"Block size {size}; block models {', '.join(names)}; cases {', '.join(any_cfg['cases'])}; seeds "
         f"{', '.join(map(str, any_cfg['seeds']))}. Definitions: docs/shape.md.", ""]
    for m in names:
        f = models[m]["findings"]
        seeds = sorted({g["seed"] for g in (f or {}).get("groups", []) if g["size"] == size})
        L += [f"- **{m}**: campaign results from `{models[m]['config']['results']}`" +
              (f", seeds {', '.join(map(str, seeds))}" if seeds else " (not run yet)") + "."]
    L += [""]
    # ---- shape
    L += ["## The block models", ""]
    rows = []
    for m in names:
        sh = models[m]["shape"]
        if sh.get("flat"):
            rows.append([m, models[m]["model"], sh["layout"], "1 body", "n/a", f"{100 * sh['area_error']:+.2f} %",
                         "0 (flat faces)", "0"])
        elif sh:
            rows.append([m, models[m]["model"], sh["layout"], sh["nsph"], number(sh["corner_radius"] * 1e3),
                         f"{100 * sh['area_error']:+.2f} %", f"{number(sh['bump_long'] * 1e3)} / {number(sh['bump_short'] * 1e3)}",
                         f"{sh['nesting_deg_long']:.1f} / {sh['nesting_deg_short']:.1f}"])
        else:
            rows.append([m, models[m]["model"], "n/a", "n/a", "n/a", "n/a", "0 (flat faces)", "0"])
    L += markdown_table(["model", "block model", "layout", "spheres", "corner radius [mm]", "outline area error",
                 "bump height long / short side [mm]", "nesting angle long / short [deg]"], rows)
    # ---- roughness
    L += ["## Roughness (drag test, inputs/roughness/drag.in)", "",
          f"Window from {DRAG_WINDOW_START * 1e3:g} mm of drive displacement to the end; a true rectangle on a flat "
          "face: excess 0, amplitude 0, dissipation excess 0.", ""]
    rows = []
    for m in names:
        for r in sorted(models[m]["roughness"], key=lambda r: (r["bed"], r["mu"])):
            rows.append([m, r["bed"], number(r["mu"]), f"{r['mean_excess']:+.4f}", number(r["amplitude"]),
                         number(r["period"] * 1e3) if np.isfinite(r["period"]) else "none", number(r["std_ratio"]),
                         f"{number(r['min_ratio'])} … {number(r['max_ratio'])}", f"{r['dissipation_excess']:+.4f}",
                         number(r["lift_range"] * 1e3)])
    L += markdown_table(["model", "bed", "μ", "mean Ft/Fn − μ", "amplitude", "period [mm]", "std Ft/Fn", "Ft/Fn range",
                 "dissipation/(Fn·slip) − μ", "lift range [mm]"], rows)
    best, scores = closest_to_rectangles({m: models[m]["roughness"] for m in names})
    if best:
        L += [f"**Closest to the paper's rectangles** (smallest mean of |excess| + amplitude + |dissipation excess| "
              f"over μ on the fixed bed): **{best}** (" + ", ".join(f"{m} {number(s)}" for m, s in scores.items()) + ").", ""]
    # ---- cost and packing
    L += ["## Cost per run and packing density", ""]
    rows = []
    for m in names:
        c, p = models[m]["costs"], models[m]["packing"]
        rows.append([m, len(c), number(c["s"].median()) if len(c) else "n/a",
                     f"{number(c['s'].min())} … {number(c['s'].max())}" if len(c) else "n/a",
                     number(c["cpu_time"].median()) if len(c) else "n/a",
                     number(p["phi"].mean()) if len(p) and "phi" in p else "n/a",
                     f"{number(p['phi'].min())} … {number(p['phi'].max())}" if len(p) and "phi" in p else "n/a",
                     int(p["nspheres"].iloc[0]) if len(p) and "nspheres" in p else "n/a"])
    L += markdown_table(["model", "shear runs", "median wall time [s]", "range [s]", "median CPU time [s]", "mean φ",
                 "φ range", "spheres"], rows)
    L += ["Wall and CPU times are Snakemake's benchmark of each shear job on the shared 2-core machine (other "
          "jobs running; CPU time depends less on the load): compare them between models only roughly. "
          "φ = the packing's solid area fraction (pack_info.csv).", ""]
    # ---- energy books
    L += ["## Energy books", "",
          "Closure of each shear run's energy books, (work in − change of stored − dissipated) / work in over the run "
          "(analysis/measures/metrics.py; the campaign's clumps close to 0.1 %). A model whose books do not close creates or "
          "loses energy that the contact tallies do not see: its dissipation histograms (Fig. 5, finding 3) then "
          "include that energy, and its forces the agitation it causes.", ""]
    rows = []
    for m in names:
        e = models[m].get("energy")
        if e is None or not len(e):
            rows.append([m, 0, "n/a", "n/a", "n/a"])
            continue
        c = e["closure"].astype(float) * 100
        by_case = "; ".join(f"{k} {number(g.median())}" for k, g in c.groupby(e["case"]))
        rows.append([m, len(e), f"{number(c.min())} … {number(c.max())}", number(c.abs().median()), by_case])
    L += markdown_table(["model", "shear runs", "closure range [%]", "median |closure| [%]", "median per case [%]"], rows)
    # ---- findings
    L += ["## Findings per block model", ""]
    keys = {1: [force_ratio_key(sp["reference"], c) for c in sp["compared"]],
            2: [sawtooth_ratio_key(sp["reference"], sp["baseline2"])],
            3: [f"{k} {c}" for k in ("lobe_ratio", "saddle_ratio") for c in (sp["reference"], sp["baseline3"])]}
    vkey = {1: "finding1", 2: "finding2", 3: "finding3"}
    for i in (1, 2, 3):
        L += [f"### {titles[i]}", ""]
        rows = []
        for m in names:
            f = models[m]["findings"]
            iv = next((x for x in (f or {}).get("intervals", []) if x["size"] == size), None)
            groups = [g for g in (f or {}).get("groups", []) if g["size"] == size]
            per_seed = [g.get(vkey[i]) for g in groups]
            held = f"{sum(1 for v in per_seed if v)} of {len(per_seed)}" if per_seed else "n/a"
            if iv is None:
                rows.append([m, "not run", "n/a", *["n/a"] * len(keys[i]), "n/a"])
                continue
            rows.append([m, held, "; ".join(f"seed {g['seed']}: {_seed_value(g, i, sp)}" for g in groups),
                         *[interval_cell(iv["metrics"].get(k)) for k in keys[i]], iv["verdicts"].get(vkey[i], "n/a")])
        L += markdown_table(["model", "held per seed", "per seed", *keys[i], "verdict on the intervals"], rows)
    dep = dependence({m: models[m]["findings"] for m in names if models[m]["findings"]}, size)
    if dep:
        L += ["### Which findings depend on the block model", "",
              "A finding depends on the model if its verdicts on the intervals (holds / not shown) differ between "
              "models, or one of its metrics' intervals do not overlap between two models; undetermined if a model "
              "has too few seeds for a verdict and no intervals are disjoint.", ""]
        rows = [[k, "; ".join(f"{m}: {v}" for m, v in d["verdicts"].items()),
                 {True: "yes", False: "no", None: "undetermined"}[d["depends"]],
                 "; ".join(d["disjoint_intervals"]) or "none"] for k, d in dep.items()]
        L += markdown_table(["finding", "verdicts", "depends on the model", "disjoint intervals"], rows)
    # ---- drops vs bump period
    L += ["## Do the sawtooth's force drops come at the bump period?", "",
          "Rayleigh test of the drops' phases 2π d / s (d: shear displacement at the drop's peak, s: the sphere "
          "spacing along a block's long side); R = 1: all drops at one phase, ~1/√n at random; rank = the fraction "
          "of 61 comparison periods (0.5–2 s) with an R at least as large (small: s stands out). Pooled: Fisher's "
          "combination of the runs' p-values (drops come in bursts, which raises R at every period alike: read the "
          "p-values beside the rank, which compares the bump period with its neighbours).", ""]
    blocks = [(c["label"], c["rows"], c["period"]) for c in campaign_alignment or []]
    blocks += [(f"shape study, {m}", models[m]["alignment"], models[m]["bump_period"]) for m in names]
    for label, rows_a, period in blocks:
        if not rows_a:
            continue
        pool = pooled_alignment(rows_a)
        L += [f"**{label}** (s = {number(period * 1e3)} mm): {pool['n_below_005']} of {pool['k']} runs with p < 0.05; "
              f"Fisher's pooled p = {number(pool['p_fisher'])}; rank median {number(pool['median_rank_fraction'])}, mean "
              f"{number(pool['mean_rank_fraction'])} (z = {number(pool['rank_z'], 2)} against uniform ranks; ≪ 0 would "
              "mean the bump period stands out).", ""]
        big = pooled_alignment([{"p": r["p_big"], "rank_fraction": float("nan")} for r in rows_a])
        L += [f"Big drops only (≥ {BIG_DROP:g} × the mean force): {big['n_below_005']} of {big['k']} runs with "
              f"p < 0.05; Fisher's pooled p = {number(big['p_fisher'])}.", ""]
        L += markdown_table(["seed", "case", "drops", "median spacing [mm]", "R", "p", "median R of the others", "rank",
                     "big drops", "R big", "p big"],
                    [[r["seed"], r["case"], r["n"], number(r["median_spacing"] * 1e3), number(r["R"]), number(r["p"]),
                      number(r["R_median_others"]), number(r["rank_fraction"]), r["n_big"], number(r["R_big"]),
                      number(r["p_big"])]
                     for r in sorted(rows_a, key=lambda r: (r["case"], r["seed"]))])
    return "\n".join(L) + "\n"


def _seed_value(g: dict, finding: int, sp: dict) -> str:
    """One seed's number of a finding (findings.json group): 1 the force ratio to comparable_to, 2 the
    sawtooth ratio to the baseline, 3 the reference's two-cloud verdict."""
    ref = sp["reference"]
    if finding == 1:
        return number(g["ratios"].get(f"{ref}/{sp['comparable_to']}"))
    if finding == 2:
        return number(sawtooth_ratio(g["sawtooth_index"], ref, sp["baseline2"]))
    return str(g["two_clouds"].get(ref))


def collect(config: dict, name: str, size: str, roughness_root: Path) -> dict:
    """Everything the report needs of one model (reads files; missing parts are empty)."""
    res = Path(config["results"])
    fj = res / "metrics" / "findings.json"
    period = bump_period(config, size)
    return {"config": config, "model": block_model_of(config, size), "shape": template_shape(config, size),
            "roughness": roughness_rows(roughness_root, size, name),
            "findings": json.loads(fj.read_text()) if fj.exists() else None,
            "costs": run_costs(res, size, config["cases"]), "packing": packing(res, size), "bump_period": period,
            "energy": energy_closure(res, size, config["cases"]),
            "alignment": alignment_rows(res, config, size, period) if np.isfinite(period) else []}


def write_report(md: str, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(md)
    tmp.replace(out)
