"""Scaling report (issue 16, docs/scaling.md): findings 1-3, the low-speed energy share, tau/sigma_n and
the cost of every scale of the scaling study that ran (config/studies/scaling.yaml, ``scales``), against scale.

The study's report rule (workflow/rules/scaling.smk, ``iceshear scaling-report``) passes each scale's
configuration as the workflow made it -> results/scaling/report.{md,html}, report/scaling.csv, report/fig_*.png.

Each configuration's output root holds the campaign's own tables (tables/runs.csv, pack/, shear/,
benchmarks/); the findings and their bootstrap intervals over seeds are computed by the main report's
functions (analysis.tables.findings, analysis/measures/stats.py) on that table, so the numbers are the ones
the configuration's own report shows. Compute functions return tables; the figures
(:mod:`analysis.studies.scaling_figures`) only draw them.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..readers.io import write_text
from ..report.markdown import finite_number, markdown_table, markdown_to_html
from ..report.stamp import benchmark_cost, cost_lines, stamp_lines
from ..setup.config import case_style, size_dt
from ..setup.specs import findings_spec
from ..tables.findings import findings, force_ratio_key, log_distance_key, sawtooth_ratio, sawtooth_ratio_key
from .scaling import run_cost
from .scaling_figures import SERIES_LABELS, draw_figures

LOOP_RE = re.compile(r"^Loop time of (\S+) on \d+ procs for (\d+) steps")


# ----------------------------------------------------------------------------- reading
def ordered_configs(cfgs: dict[str, dict]) -> dict[str, dict]:
    """The scales' configurations by series (the reference first) and then by scale."""
    sc = lambda c: c.get("scaling") or {}  # noqa: E731
    order = lambda kv: (list(SERIES_LABELS).index(sc(kv[1]).get("series", "reference")),  # noqa: E731
                        sc(kv[1]).get("block_factor", 1) * sc(kv[1]).get("box_factor", 1))
    return dict(sorted(cfgs.items(), key=order))


def log_steps(log: Path) -> tuple[int, float]:
    """(steps, loop seconds) summed over every ``run`` of a LIGGGHTS log."""
    steps, secs = 0, 0.0
    if log.exists():
        for line in log.read_text(errors="replace").splitlines():
            m = LOOP_RE.match(line)
            if m:
                secs += float(m.group(1))
                steps += int(m.group(2))
    return steps, secs


def read_benchmark(path: Path) -> dict:
    """Snakemake's benchmark file of one job: wall s, cpu_time s, max_rss MB."""
    if not path.exists():
        return {}
    t = pd.read_csv(path, sep="\t")
    return {"wall_s": float(t["s"].iloc[-1]), "cpu_s": float(t["cpu_time"].iloc[-1]),
            "max_rss_mb": float(t["max_rss"].iloc[-1])}


def read_pack_info(path: Path) -> dict:
    if not path.exists():
        return {}
    row = pd.read_csv(path).iloc[0]
    return {k: float(row[k]) for k in ("nblocks", "H", "phi", "L") if k in row}


# ----------------------------------------------------------------------------- per-scale tables
def run_table(root: Path, config: dict) -> pd.DataFrame:
    """Per shear run of a configuration: the runs.csv row with tau/sigma_n, the measured cost and the
    block count of its packing. Empty if the configuration has not run."""
    runs_csv = root / "tables" / "runs.csv"
    if not runs_csv.exists():
        return pd.DataFrame()
    runs = pd.read_csv(runs_csv)
    L = float(config["box"]["length"])
    sn = float(config["loading"]["sigma_n"])
    rho, g = float(config["material"]["density"]), float(config["material"]["gravity"])
    rows = []
    for _, r in runs.iterrows():
        run = f"{r['size']}/seed{int(r['seed'])}/{r['case']}"
        pk = read_pack_info(root / "pack" / str(r["size"]) / f"seed{int(r['seed'])}" / "pack_info.csv")
        bm = read_benchmark(root / "benchmarks" / "shear" / f"{run}.tsv")
        steps, loop_s = log_steps(root / "shear" / run / "log.liggghts")
        tau = float(r["mean_shear_force_per_m"]) / L            # [Pa]: force per metre over the box length
        sigma_plane = sn + rho * g * pk.get("phi", float("nan")) * pk.get("H", float("nan")) / 2.0
        nb = pk.get("nblocks", float("nan"))
        rows.append({**r.to_dict(), "tau": tau, "tau_over_sigma_n": tau / sn, "sigma_plane": sigma_plane,
                     "tau_over_sigma_plane": tau / sigma_plane, "blocks": nb, "steps": steps, "loop_s": loop_s,
                     **bm, "block_steps_per_s": nb * steps / bm["wall_s"] if bm.get("wall_s") else float("nan")})
    return pd.DataFrame(rows)


def _iv(metrics: dict, key: str) -> dict:
    iv = metrics.get(key) or {}
    return {"point": iv.get("point", float("nan")), "lo": iv.get("lo", float("nan")), "hi": iv.get("hi", float("nan")),
            "n_seeds": iv.get("n_seeds", 0)}


def scale_point(name: str, config: dict, runs: pd.DataFrame) -> dict:
    """One configuration's numbers: its factors, findings 1-3 per seed and with intervals (the main report's
    functions), low-speed shares, tau/sigma mean and spread over seeds per case, and cost."""
    sp = findings_spec(config)
    sc = config.get("scaling") or {}
    size = config["sizes"][0]
    b = config["block_sizes"][size]
    est = run_cost(config, size)
    ref, comp, b3, sim3 = sp["reference"], sp["comparable_to"], sp["baseline3"], sp["similar3"]
    pt = {"name": name, "series": sc.get("series", ""), "block_factor": sc.get("block_factor", 1.0),
          "box_factor": sc.get("box_factor", 1.0), "speed_factor": sc.get("speed_factor", 1.0),
          "load_rule": sc.get("load_rule", ""), "block_height": float(b["height"]), "sigma_n": config["loading"]["sigma_n"],
          "shear_velocity": config["loading"]["shear_velocity"], "dt": size_dt(config, size),
          "steps_estimate": est["steps"], "blocks_estimate": est["blocks"], "ran": not runs.empty,
          "seeds": sorted(int(s) for s in runs["seed"].unique()) if not runs.empty else [], "metrics": {}}
    if runs.empty:
        return pt
    f = findings(runs.drop(columns=[c for c in runs.columns if c not in _RUNS_COLUMNS(runs)]), config)
    iv = (f["intervals"] or [{}])[0]
    m = iv.get("metrics", {})
    pt["verdicts"] = iv.get("verdicts", {})
    pt["per_seed"] = [{"seed": g["seed"], "finding1": g["finding1"], "finding2": g["finding2"],
                       "finding3": g["finding3"], "finding3_shares": g["finding3_shares"],
                       "two_clouds": g["two_clouds"]} for g in f["groups"]]
    for c in sp["compared"]:
        pt["metrics"][force_ratio_key(ref, c)] = _iv(m, force_ratio_key(ref, c))
    pt["metrics"][sawtooth_ratio_key(ref, sp["baseline2"])] = _iv(m, sawtooth_ratio_key(ref, sp["baseline2"]))
    for k in ("lobe_ratio", "saddle_ratio", "separation", "share_below_low_speed"):
        for c in (ref, b3, sim3):
            pt["metrics"][f"{k} {c}"] = _iv(m, f"{k} {c}")
    pt["metrics"][log_distance_key(ref, sim3, b3)] = _iv(m, log_distance_key(ref, sim3, b3))
    _fill_points(pt["metrics"], f["groups"], sp)
    for c, g in runs.groupby("case"):
        for col in ("tau_over_sigma_n", "tau_over_sigma_plane", "mean_shear_force_per_m"):
            v = g[col].astype(float).to_numpy()
            pt["metrics"][f"{col} {c}"] = {"point": float(np.mean(v)), "std": float(np.std(v, ddof=1)) if len(v) > 1 else float("nan"),
                                          "lo": float(np.min(v)), "hi": float(np.max(v)), "n_seeds": len(v)}
    pt["cost"] = {"wall_s_mean": float(runs["wall_s"].mean()), "wall_s_max": float(runs["wall_s"].max()),
                  "cpu_s_mean": float(runs["cpu_s"].mean()), "steps_mean": float(runs["steps"].mean()),
                  "blocks": float(runs["blocks"].mean()),
                  "block_steps_per_s": float(runs["block_steps_per_s"].median()),
                  "block_steps_per_cpu_s": float((runs["blocks"] * runs["steps"] / runs["cpu_s"]).median())}
    pt["magnitude_like"] = _magnitude_like(pt, sp)
    pt["nature_like"] = _nature_like(pt, sp)
    return pt


def _fill_points(metrics: dict, groups: list[dict], sp: dict) -> None:
    """A metric whose interval could not be formed because a case of it did not run (the bootstrap pairs
    every compared case) gets the mean over seeds of its per-seed value from the findings' groups, without
    an interval (n_seeds 0 marks it)."""
    ref, b2 = sp["reference"], sp["baseline2"]

    def per_seed(get):
        v = np.array([get(g) for g in groups], dtype=float)
        return float(np.nanmean(v)) if np.isfinite(v).any() else float("nan")

    def fill(key, get):
        if key in metrics and not np.isfinite(metrics[key]["point"]):
            metrics[key] = {"point": per_seed(get), "lo": float("nan"), "hi": float("nan"), "n_seeds": 0}

    for c in sp["compared"]:
        fill(force_ratio_key(ref, c), lambda g, c=c: g["ratios"].get(f"{ref}/{c}", float("nan")))
    fill(sawtooth_ratio_key(ref, b2), lambda g: sawtooth_ratio(g["sawtooth_index"], ref, b2))
    for c in (ref, sp["baseline3"], sp["similar3"]):
        fill(f"share_below_low_speed {c}", lambda g, c=c: g["share_below_low_speed"].get(c, float("nan")))


def _RUNS_COLUMNS(runs: pd.DataFrame) -> list[str]:
    """runs.csv's own columns (the added ones are not the findings' business)."""
    added = {"tau", "tau_over_sigma_n", "sigma_plane", "tau_over_sigma_plane", "blocks", "steps", "loop_s",
             "wall_s", "cpu_s", "max_rss_mb", "block_steps_per_s"}
    return [c for c in runs.columns if c not in added]


def _magnitude_like(pt: dict, sp: dict) -> str:
    """Which constant case the reference's mean force is nearest to, as a ratio (|log10| of the ratio)."""
    ref = sp["reference"]
    r = {c: pt["metrics"][force_ratio_key(ref, c)]["point"] for c in sp["compared"]}
    r = {c: v for c, v in r.items() if np.isfinite(v) and v > 0}
    return min(r, key=lambda c: abs(math.log10(r[c]))) if r else ""


def _nature_like(pt: dict, sp: dict) -> str:
    """Which of baseline / similar the reference's low-speed share is nearer to (the paper's reading)."""
    d = pt["metrics"][log_distance_key(sp["reference"], sp["similar3"], sp["baseline3"])]["point"]
    if not np.isfinite(d):
        return ""
    return sp["similar3"] if d < 0 else sp["baseline3"]


def box_plan(points: list[dict], target: str = "box4", rate_from: tuple[str, ...] = ("box2", "s1")) -> dict:
    """Cost of a configuration that does not fit here from the measured block-steps per wall second of
    the nearest one that ran: blocks x steps per shear / rate, per run and for the whole configuration."""
    by = {p["name"]: p for p in points}
    t = by.get(target)
    src = next((by[n] for n in rate_from if n in by and by[n].get("cost")), None)
    if t is None or src is None:
        return {}
    rate, rate_cpu = src["cost"]["block_steps_per_s"], src["cost"]["block_steps_per_cpu_s"]
    # a shear also runs the re-consolidation before it: take the measured steps/estimated steps of the source
    overhead = src["cost"]["steps_mean"] / src["steps_estimate"]
    steps = t["steps_estimate"] * overhead
    per_run = t["blocks_estimate"] * steps / rate
    per_run_cpu = t["blocks_estimate"] * steps / rate_cpu
    cfg_runs = len(t.get("cases", [])) or 4
    return {"target": target, "rate_from": src["name"], "block_steps_per_s": rate, "block_steps_per_cpu_s": rate_cpu,
            "blocks": t["blocks_estimate"], "steps": steps, "run_s": per_run, "run_cpu_s": per_run_cpu,
            "runs": cfg_runs * len(t["seeds_planned"]) if t.get("seeds_planned") else None}


def scaling_table(points: list[dict]) -> pd.DataFrame:
    """Long table: one row per configuration x metric (point, lo, hi, std, n_seeds) with the factors."""
    rows = []
    for p in points:
        for k, v in p.get("metrics", {}).items():
            rows.append({"name": p["name"], "series": p["series"], "block_factor": p["block_factor"],
                         "box_factor": p["box_factor"], "speed_factor": p["speed_factor"],
                         "blocks": p.get("cost", {}).get("blocks", p["blocks_estimate"]),
                         "block_height": p["block_height"], "metric": k, **v})
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------- markdown
def _cell(v: dict | None) -> str:
    if not v:
        return "n/a"
    s = finite_number(v["point"])
    if "std" in v:
        return s + (f" ± {finite_number(v['std'], 2)}" if np.isfinite(v.get("std", float("nan"))) else "")
    if np.isfinite(v.get("lo", float("nan"))):
        s += f" [{finite_number(v['lo'])}, {finite_number(v['hi'])}]"
    return s


def build_markdown(points: list[dict], config: dict, figures: dict[str, str], plan: dict) -> str:
    sp = findings_spec(config)
    ref, comp, b2, b3, sim3 = sp["reference"], sp["comparable_to"], sp["baseline2"], sp["baseline3"], sp["similar3"]
    lab = lambda c: case_style(config, c)["label"]  # noqa: E731
    ran = [p for p in points if p["ran"]]
    out = ["# Scaling of the findings with the number of blocks and with block size", "",
           "Issue 16; scale rules, loading rule and time step: [docs/scaling.md](../../docs/scaling.md). "
           "Intervals are 95 % paired bootstrap intervals over seeds (analysis/measures/stats.py, as in the main report); "
           "τ/σ is mean ± standard deviation over seeds. Configurations that have not run are listed as such.", ""]
    out += ["## Scales", ""]
    out += markdown_table(["config", "series", "block long side [m]", "blocks", "σn [Pa]", "shear speed [m/s]", "dt [s]",
                   "shear steps (estimate)", "seeds run"],
                  [[p["name"], SERIES_LABELS.get(p["series"], p["series"]), finite_number(p["block_height"]),
                    finite_number(p.get("cost", {}).get("blocks", p["blocks_estimate"])), finite_number(p["sigma_n"]), finite_number(p["shear_velocity"]),
                    finite_number(p["dt"]), finite_number(p["steps_estimate"]), ", ".join(map(str, p["seeds"])) or "not run"] for p in points])
    if not ran:
        return "\n".join(out + ["No scaling configuration has run yet.", ""])
    out += ["## Findings per scale (verdicts on the intervals over seeds)", ""]
    out += markdown_table(["config", "finding 1", "finding 2", "finding 3 (two clouds)", "finding 3 (low-speed share)",
                   f"magnitude nearest", "low-speed share nearer"],
                  [[p["name"], *(p["verdicts"].get(k, "n/a") for k in ("finding1", "finding2", "finding3", "finding3_shares")),
                    lab(p["magnitude_like"]) if p["magnitude_like"] else "n/a",
                    lab(p["nature_like"]) if p["nature_like"] else "n/a"] for p in ran])
    out += ["Per seed (holds / does not hold / n.t. = not tested):", ""]
    yn = lambda v: {True: "holds", False: "no", None: "n.t."}.get(v, str(v))  # noqa: E731
    out += markdown_table(["config", "seed", "finding 1", "finding 2", "finding 3", "finding 3 shares",
                   f"two clouds {lab(ref)} / {lab(b3)} / {lab(sim3)}"],
                  [[p["name"], g["seed"], yn(g["finding1"]), yn(g["finding2"]), yn(g["finding3"]), yn(g["finding3_shares"]),
                    " / ".join(str(g["two_clouds"].get(c)) for c in (ref, b3, sim3))] for p in ran for g in p["per_seed"]])
    sections = [
        ("Finding 1: mean shear force ratios", [force_ratio_key(ref, c) for c in sp["compared"]], "fig_force_ratio"),
        ("Finding 2: sawtooth index ratio", [sawtooth_ratio_key(ref, b2)], "fig_sawtooth"),
        ("Finding 3: the two-cloud metrics", [f"{k} {c}" for k in ("lobe_ratio", "saddle_ratio", "separation")
                                              for c in (ref, b3, sim3)], "fig_two_clouds"),
        (f"Energy share below {sp['low_speed']:g} m/s (paper measure, steady window)",
         [f"share_below_low_speed {c}" for c in (ref, b3, sim3)]
         + [log_distance_key(ref, sim3, b3)], "fig_low_speed"),
        ("Mean shear strength τ/σn (lid) and τ/σ at the shear plane (lid + weight of the upper half), over seeds",
         [f"{k} {c}" for k in ("tau_over_sigma_n", "tau_over_sigma_plane") for c in config["cases"]], "fig_tau"),
    ]
    for title, keys, fig in sections:
        out += [f"## {title}", ""]
        out += markdown_table(["metric", *[p["name"] for p in ran]], [[k, *[_cell(p["metrics"].get(k)) for p in ran]] for k in keys])
        if fig in figures:
            out += [f"![{title}]({figures[fig]})", ""]
    out += ["## Cost (measured: Snakemake's benchmark files, steps from the LIGGGHTS logs)", ""]
    out += markdown_table(["config", "blocks", "steps per shear (incl. re-consolidation)", "wall s per shear (mean / max)",
                   "CPU s per shear", "block-steps per wall s (median)", "block-steps per CPU s"],
                  [[p["name"], finite_number(p["cost"]["blocks"]), finite_number(p["cost"]["steps_mean"]),
                    f"{finite_number(p['cost']['wall_s_mean'])} / {finite_number(p['cost']['wall_s_max'])}", finite_number(p["cost"]["cpu_s_mean"]),
                    finite_number(p["cost"]["block_steps_per_s"]), finite_number(p["cost"]["block_steps_per_cpu_s"])] for p in ran])
    if "fig_cost" in figures:
        out += [f"![cost]({figures['fig_cost']})", ""]
    if plan:
        out += [f"## Planned: {plan['target']} (through SLURM, docs/scaling.md)", "",
                f"{finite_number(plan['blocks'])} blocks x {finite_number(plan['steps'])} steps per shear (the shear's estimate x the measured "
                f"re-consolidation overhead of {plan['rate_from']}) at {plan['rate_from']}'s measured "
                f"{finite_number(plan['block_steps_per_s'])} block-steps per wall s ({finite_number(plan['block_steps_per_cpu_s'])} per CPU s): "
                f"**{finite_number(plan['run_s'] / 3600)} h per shear run on this loaded machine, {finite_number(plan['run_cpu_s'] / 3600)} h "
                f"of CPU**; {plan['runs'] or 'n'} shear runs; in parallel on a cluster (one core each) the wall time is one run's.", ""]
    out += ["## What scales and what does not", ""]
    out += closing_notes(ran, sp, lab)
    return "\n".join(out)


def closing_notes(ran: list[dict], sp: dict, lab) -> list[str]:
    """Statements read off the numbers: each finding's point value at the smallest and largest scale of
    each series that ran."""
    ref, comp, b2, b3, sim3 = sp["reference"], sp["comparable_to"], sp["baseline2"], sp["baseline3"], sp["similar3"]
    out = []
    by_series: dict[str, list[dict]] = {}
    base = [p for p in ran if p["series"] == "reference"]
    for p in ran:
        if p["series"] != "reference":
            by_series.setdefault(p["series"], []).append(p)
    for s, ps in by_series.items():
        ps = base + sorted(ps, key=lambda p: (p["block_factor"] * p["box_factor"]))
        names = " → ".join(p["name"] for p in ps)
        line = lambda k: " → ".join(finite_number(p["metrics"].get(k, {}).get("point")) for p in ps)  # noqa: E731
        out += [f"**{SERIES_LABELS[s]}** ({names}):", "",
                f"- force {lab(ref)}/{lab(comp)}: {line(force_ratio_key(ref, comp))}; "
                + "; ".join(f"{lab(ref)}/{lab(c)}: {line(force_ratio_key(ref, c))}" for c in sp["well_below"]),
                f"- sawtooth ratio {lab(ref)}/{lab(b2)}: {line(sawtooth_ratio_key(ref, b2))}",
                f"- two clouds, lobe ratio {lab(ref)}: {line(f'lobe_ratio {ref}')}; saddle ratio {lab(ref)}: "
                f"{line(f'saddle_ratio {ref}')}",
                f"- share below {sp['low_speed']:g} m/s, {lab(ref)} / {lab(b3)} / {lab(sim3)}: "
                f"{line(f'share_below_low_speed {ref}')} / {line(f'share_below_low_speed {b3}')} / "
                f"{line(f'share_below_low_speed {sim3}')}",
                f"- τ/σn {lab(ref)}: {line(f'tau_over_sigma_n {ref}')}; {lab(comp)}: {line(f'tau_over_sigma_n {comp}')}; "
                f"{lab(sim3)}: {line(f'tau_over_sigma_n {sim3}')}",
                f"- magnitude nearest: {' → '.join(lab(p['magnitude_like']) if p['magnitude_like'] else 'n/a' for p in ps)}; "
                f"low-speed share nearer: {' → '.join(lab(p['nature_like']) if p['nature_like'] else 'n/a' for p in ps)}",
                ""]
    return out


# ----------------------------------------------------------------------------- command
def write_report(cfgs: dict[str, dict], stamp: dict, bench: list[str], outdir: Path, md_path: Path,
                 html_path: Path) -> dict:
    """The report over every scale (``cfgs``: name -> configuration; a scale whose root has no runs table is
    listed as not run): tables, figures and scaling.csv into ``outdir``, the stamped Markdown and HTML."""
    cfgs = ordered_configs(cfgs)
    points = []
    for name, cfg in cfgs.items():
        p = scale_point(name, cfg, run_table(Path(cfg["results"]), cfg))
        p["seeds_planned"], p["cases"] = list(cfg["seeds"]), list(cfg["cases"])
        points.append(p)
    outdir.mkdir(parents=True, exist_ok=True)
    table = scaling_table(points)
    table.to_csv(outdir / "scaling.csv", index=False)
    any_cfg = next(iter(cfgs.values()))
    rel = Path(outdir).resolve().relative_to(Path(md_path).resolve().parent)
    figs = {k: str(rel / v) for k, v in draw_figures(table, points, any_cfg, outdir).items()}
    md = build_markdown(points, any_cfg, figs, box_plan(points)).split("\n")
    kinds = [(f"{n}: {k}", f"/{n}/benchmarks/{k}/") for n in cfgs for k in ("pack", "shear")]
    md = md[:2] + stamp_lines(stamp) + md[2:] + [""] + cost_lines(benchmark_cost(bench) if bench else None, kinds)
    write_text("\n".join(md), md_path)
    write_text(markdown_to_html("\n".join(md), "iceshear scaling report"), html_path)
    return {"ran": sum(p["ran"] for p in points), "scales": len(points)}
