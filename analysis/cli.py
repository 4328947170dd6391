"""Thin command-line entry points called by the Snakefile: ``python -m analysis.cli <command>``.

Each command reads its inputs, calls the library, and writes its outputs atomically.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd


def _cfg(s: str) -> dict:
    if s.startswith("@"):
        return json.loads(Path(s[1:]).read_text())
    return json.loads(s)


def cmd_templates(a) -> int:
    """Run tools/make_templates.py into a temporary folder, then move the result into place."""
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        cmd = [sys.executable, a.tool, "--size", a.size, "--n", str(a.n), "--ratio", str(a.ratio), "--out", str(tmp)]
        if a.thickness:
            cmd += ["--thickness", str(a.thickness)]
        for flag in ("width", "height", "density", "orientations", "layout", "corner_radius", "block_model",
                     "blockiness"):
            if getattr(a, flag) is not None:
                cmd += [f"--{flag.replace('_', '-')}", str(getattr(a, flag))]
        subprocess.check_call(cmd)
        made = [p for p in tmp.iterdir() if p.is_dir()]
        if len(made) != 1:
            raise SystemExit(f"make_templates wrote {len(made)} folders into {tmp}, expected 1")
        if out.exists():
            shutil.rmtree(out)
        os.replace(made[0], out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


def cmd_run(a) -> int:
    from .setup.jobs import run_deck

    variables = json.loads(a.vars)
    return run_deck(a.engine, a.deck, a.rundir, variables, a.marker, expect=a.expect, resume=not a.no_resume,
                    dir_var=a.dir_var)


def cmd_run_tables(a) -> int:
    from .tables.per_run import run_tables

    run_tables(a.rundir, a.case, a.size, a.seed, _cfg(a.config), a.outdir)
    return 0


def cmd_aggregate(a) -> int:
    from .tables.aggregate import aggregate

    aggregate(a.rundirs, a.outdir)
    return 0


def cmd_figures(a) -> int:
    from .readers.io import read_table, read_timeseries
    from .report import figures as F

    cfg = _cfg(a.config)
    out = Path(a.outdir)
    F.fig1_friction_law(cfg, out / "fig1_friction_law")
    force = read_table(Path(a.tables) / "force.parquet")
    hist = read_table(Path(a.tables) / "histogram.parquet")
    F.fig4_force(force, cfg, out / "fig4_force_displacement")
    draw_fig5(F, hist, cfg, out)
    from .setup.specs import specimen_selection

    case, seed = specimen_selection(cfg)
    specimens = []
    for size in cfg["sizes"]:            # one specimen row per block size of the campaign
        rundir = Path(a.shear_root) / size / f"seed{seed}" / case
        sp = {"size": size, "seed": seed, "case": case, "rundir": None, "force": None}
        if size in cfg["sizes"] and seed in cfg["seeds"] and case in cfg["cases"] and (rundir / "timeseries.csv").exists():
            sp["rundir"] = rundir
            sp["force"] = read_timeseries(rundir / "timeseries.csv")
            geo = rundir / "geometry.json"
            if geo.exists():
                sp["geometry"] = json.loads(geo.read_text())
        specimens.append(sp)
    F.fig2_specimens(cfg, specimens, out / "fig2_specimens")
    return 0


FIG5_FIGURES = {   # figure name -> (measure, window, judged, what it shows)
    "fig5_energy_paper": ("e_paper", "judged", True, "the paper's measure |Ft|·v·Δt, the window finding 3 is judged on"),
    "fig5_energy_paper_whole": ("e_paper", "whole", True, "the paper's measure |Ft|·v·Δt, the whole run (start-up included)"),
    "fig5_energy_friction": ("e_friction", "judged", False, "true slip dissipation"),
}


def draw_fig5(F, hist, cfg: dict, out: Path) -> None:
    """Fig. 5 and its companions: the maps finding 3 judges (peaks, saddle, the paper's cloud centres),
    the whole run, the slip dissipation, and the stick / slip parts of the paper measure."""
    an = cfg["analysis"]
    size, seed = an["fig5_size"], int(an["fig5_seed"])
    for name, (measure, window, judge, what) in FIG5_FIGURES.items():
        panels = F.fig5_panels_for(hist, cfg, measure, window, judge)
        F.fig5_maps(panels, out / name, f"Fig. 5: energy over slip rate and tangential force per metre, {what} "
                    f"({size} blocks, seed {seed}); red + = the paper's cloud centres", f"{measure} per bin [J/m]",
                    {"measure": measure, "window": window, "size": size, "seed": seed, "contact": "pp",
                     "force_unit": "N/m", "energy_unit": "J/m"})
    parts = []
    for measure in ("e_paper_stick", "e_paper_slip"):
        parts.append(F.fig5_panels_for(hist, cfg, measure, "judged", judge=False))
    panels = [p for pair in zip(*parts) for p in pair]      # rows = cases, columns = stick | slip
    for p, measure in zip(panels, ["e_paper_stick", "e_paper_slip"] * len(cfg["cases"])):
        p["title"] = f"{'stick' if measure.endswith('stick') else 'slip'} part — {p['title']}"
    F.fig5_maps(panels, out / "fig5_stick_slip", "Fig. 5 companion: stick and slip parts of the paper measure "
                f"({size} blocks, seed {seed}; no panel where the engine wrote no stick/slip columns)",
                "energy per bin [J/m]", {"measures": ["e_paper_stick", "e_paper_slip"], "size": size, "seed": seed,
                                         "contact": "pp", "force_unit": "N/m", "energy_unit": "J/m"})


def cmd_metrics(a) -> int:
    from .readers.io import read_table, write_json, write_table
    from .tables.findings import findings

    cfg = _cfg(a.config)
    runs = read_table(a.runs)
    m = findings(runs, cfg)
    write_json(m, a.out)
    rows = []
    jv, rests = m["jams"]["variants"], {}
    for c in m["jams"]["rests_on_jams"]:
        rests.setdefault((c["size"], c["seed"]), []).append(c["finding"])

    def other(name: str, key: tuple, k: str):   # a verdict of variant (b) or (c) (findings.jam_variants)
        v = jv.get(name)
        if v is None:
            return None
        if key[1] == "all":
            return next((iv["verdicts"].get(k) for iv in v["intervals"] if iv["size"] == key[0]), None)
        return next((g.get(k) for g in v["groups"] if (g["size"], g["seed"]) == key), None)

    def jam_cols(key: tuple, suffix: str = "") -> dict:
        return {**{f"{k}{suffix}_without_jams": other("without_jams", key, k)
                   for k in ("finding1", "finding2", "finding3", "finding3_shares")},
                f"finding1{suffix}_median_force": other("median_force", key, "finding1"),   # (c) re-tests finding 1 only
                "rests_on_jams": " ".join(rests.get(key, []))}

    for g in m["groups"]:
        rows.append({"size": g["size"], "seed": g["seed"], **{f"ratio_{k}": v for k, v in g["ratios"].items()},
                     "finding1": g["finding1"], "finding2": g["finding2"], "finding3": g["finding3"],
                     "finding3_status": g["finding3_status"], "finding3_shares": g["finding3_shares"],
                     **{f"two_clouds_{c}": v for c, v in g["two_clouds"].items()},
                     **{f"share_below_low_speed_{c}": v for c, v in g["share_below_low_speed"].items()},
                     **jam_cols((g["size"], g["seed"]))})
    for iv in m["intervals"]:      # one row per size: the verdicts on the bootstrap intervals over seeds
        rows.append({"size": iv["size"], "seed": "all", **{f"{k}_confidence": v for k, v in iv["verdicts"].items()},
                     **jam_cols((iv["size"], "all"), "_confidence")})
    write_table(pd.DataFrame(rows), Path(a.out).with_suffix(".csv"))
    return 0


def cmd_report(a) -> int:
    from .readers.io import read_table
    from .report.campaign import write_report

    cfg = _cfg(a.config)
    metrics = json.loads(Path(a.metrics).read_text())
    runs = read_table(a.runs)
    figs = {}
    for key, name in (("fig1", "fig1_friction_law"), ("fig2", "fig2_specimens"), ("fig4", "fig4_force_displacement"),
                      ("fig5_paper", "fig5_energy_paper"), ("fig5_paper_whole", "fig5_energy_paper_whole"),
                      ("fig5_friction", "fig5_energy_friction"), ("fig5_stick_slip", "fig5_stick_slip")):
        p = Path(a.figdir) / f"{name}.png"
        if p.exists():
            figs[key] = str(p)
    write_report(metrics, runs, cfg, figs, a.md, a.html, json.loads(a.stamp) if a.stamp else None, a.bench)
    return 0


def cmd_dt_convergence(a) -> int:
    """The time-step convergence study's report from the runs table of each factor (same order)."""
    from .readers.io import read_table
    from .studies import dt_convergence as D

    cfg = _cfg(a.config)
    factors = [float(f) for f in a.factors]
    if len(a.runs) != len(factors):
        raise SystemExit(f"iceshear dt-convergence: {len(a.runs)} --runs for {len(factors)} --factors")
    runs = {D.factor_label(f): read_table(r) for f, r in zip(factors, a.runs)}
    result = D.study(runs, factors, cfg)
    cost = D.benchmark_cost(a.bench) if a.bench else None
    D.write_report(result, cfg, json.loads(a.stamp), cost, a.md, a.html, a.json)
    return 0


def cmd_diagnostics_summary(a) -> int:
    """The diagnostics study's report: the variants' runs tables side by side, stamped, with the study's cost."""
    from .readers.io import write_json, write_text
    from .report.markdown import markdown_to_html
    from .report.stamp import benchmark_cost
    from .studies import diagnostics_summary as DS

    cfg = _cfg(a.config)
    variants = DS.read_variants(a.variants, a.runs)
    table = DS.summary_table(variants)
    kw = {k: cfg[k] for k in ("baseline", "drive", "damping") if k in cfg}
    if "fast_speed" in cfg:
        kw["fast_speed"] = float(cfg["fast_speed"])
    base = kw.get("baseline", "v0.02")
    scatter = DS.seed_scatter(variants[base]) if base in variants else None
    cost = benchmark_cost(a.bench) if a.bench else None
    stamp = json.loads(a.stamp)
    md = DS.summary_markdown(table, scatter=scatter, stamp=stamp, bootstrap=cfg.get("bootstrap", {}), cost=cost, **kw)
    write_text(md, a.md)
    write_text(markdown_to_html(md, "iceshear: diagnostics"), a.html)
    write_json({"stamp": stamp, "variants": list(variants), "runs": table.to_dict(orient="records"),
                "fast_share": DS.intervals(table, "f3_share_fast", cfg.get("bootstrap", {})).to_dict(orient="records"),
                "cost": cost.to_dict(orient="records") if cost is not None else []}, a.json)
    print(f"{a.md}: {len(variants)} variants ({', '.join(variants)})")
    return 0


def cmd_scaling_report(a) -> int:
    """The scaling study's report over every scale's configuration (as the workflow made them)."""
    from .studies.scaling_report import write_report

    r = write_report(_cfg(a.configs), json.loads(a.stamp), a.bench, Path(a.outdir), Path(a.md), Path(a.html))
    print(f"[scaling] {r['ran']} of {r['scales']} scales ran; report: {a.md}")
    return 0


def cmd_shape_report(a) -> int:
    """The shape study's report over every block model's configuration (as the workflow made them)."""
    from .studies.shape_study import write_study_report

    s = write_study_report(_cfg(a.configs), a.size, Path(a.roughness_root), json.loads(a.stamp), a.bench,
                           Path(a.md), Path(a.html), Path(a.json), a.campaign)
    print(f"[shape] {len(s['models'])} models; report: {a.md}")
    return 0


def cmd_bench_report(a) -> int:
    """The benchmark's stamped report from tools/bench_contact.py's output."""
    from .studies.bench_report import write_bench_report

    write_bench_report(Path(a.txt), json.loads(a.stamp), a.bench, Path(a.md), Path(a.html))
    return 0


def stamped_report_args(s, outputs: tuple[str, ...],
                        bench: str = "Snakemake benchmark files of the study's jobs (cost)") -> None:
    """The arguments every study's stamped report takes: its jobs' benchmark files, the stamp, the outputs."""
    s.add_argument("--bench", nargs="*", default=[], help=bench)
    s.add_argument("--stamp", required=True, help='JSON {"commit", "config_hash", "command"}')
    for k in outputs:
        s.add_argument(f"--{k}", required=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="iceshear", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True)

    s = sub.add_parser("templates", help="block templates via tools/make_templates.py")
    s.add_argument("--tool", default="tools/make_templates.py")
    s.add_argument("--size", required=True)
    s.add_argument("--n", type=int, required=True)
    s.add_argument("--ratio", type=float, required=True)
    s.add_argument("--thickness", type=float, default=0.0)
    s.add_argument("--width", type=float, default=None, help="short side [m] (config block_sizes.<size>.width)")
    s.add_argument("--height", type=float, default=None, help="long side [m] (config block_sizes.<size>.height)")
    s.add_argument("--density", type=float, default=None, help="[kg/m3] (config material.density)")
    s.add_argument("--orientations", type=int, default=None, help="(config block_sizes.<size>.orientations)")
    s.add_argument("--layout", default=None, help="grid | perimeter (config block_sizes.<size>.layout)")
    s.add_argument("--corner-radius", dest="corner_radius", type=float, default=None,
                   help="[m] (config block_sizes.<size>.corner_radius)")
    s.add_argument("--block-model", dest="block_model", default=None,
                   help="clump | superquadric (config block_sizes.<size>.block_model)")
    s.add_argument("--blockiness", type=float, default=None, help="superquadric blockiness (config block_sizes.<size>.blockiness)")
    s.add_argument("--out", required=True)
    s.set_defaults(func=cmd_templates)

    s = sub.add_parser("run", help="run a deck restartably; write the marker on success")
    s.add_argument("--engine", required=True)
    s.add_argument("--deck", required=True)
    s.add_argument("--rundir", required=True)
    s.add_argument("--vars", required=True, help="JSON object of deck variables")
    s.add_argument("--marker", required=True)
    s.add_argument("--expect", nargs="*", default=[])
    s.add_argument("--no-resume", action="store_true")
    s.add_argument("--dir-var", default="outdir", help="deck variable that names the run folder")
    s.set_defaults(func=cmd_run)

    s = sub.add_parser("run-tables", help="per-run tidy tables and metrics (dt, g, template, packing and thickness: "
                                          "the run's run_state.json)")
    for k in ("rundir", "case", "size", "config", "outdir"):
        s.add_argument(f"--{k}", required=True)
    s.add_argument("--seed", type=int, required=True)
    s.set_defaults(func=cmd_run_tables)

    s = sub.add_parser("aggregate", help="concatenate per-run tables")
    s.add_argument("--outdir", required=True)
    s.add_argument("rundirs", nargs="+")
    s.set_defaults(func=cmd_aggregate)

    s = sub.add_parser("figures", help="figures 1, 2, 4, 5")
    for k in ("config", "tables", "shear_root", "outdir"):
        s.add_argument(f"--{k.replace('_', '-')}", dest=k, required=True)
    s.set_defaults(func=cmd_figures)

    s = sub.add_parser("metrics", help="findings table")
    for k in ("config", "runs", "out"):
        s.add_argument(f"--{k}", required=True)
    s.set_defaults(func=cmd_metrics)

    s = sub.add_parser("report", help="Markdown + HTML report")
    for k in ("config", "metrics", "runs", "figdir", "md", "html"):
        s.add_argument(f"--{k}", required=True)
    s.add_argument("--stamp", help='JSON {"commit", "config_hash", "command"} (the report\'s stamp)')
    s.add_argument("--bench", nargs="*", default=[], help="Snakemake benchmark files of the engine jobs (cost)")
    s.set_defaults(func=cmd_report)

    s = sub.add_parser("dt-convergence", help="the time-step convergence study's report (results/dt_convergence/report.md)")
    s.add_argument("--config", required=True)
    s.add_argument("--factors", nargs="+", required=True, help="time-step factors, the first the campaign's (1)")
    s.add_argument("--runs", nargs="+", required=True, help="tables/runs.csv of each factor, in --factors order")
    stamped_report_args(s, ("md", "html", "json"))
    s.set_defaults(func=cmd_dt_convergence)

    s = sub.add_parser("diagnostics-summary", help="the diagnostics study's report (results/diagnostics/report.md): "
                                                   "the variants side by side")
    s.add_argument("--variants", nargs="+", required=True, help="variant names, in --runs order")
    s.add_argument("--runs", nargs="+", required=True, help="tables/runs.csv of each variant")
    s.add_argument("--config", default="{}", help='JSON {"baseline", "drive", "damping", "fast_speed", "bootstrap"}')
    stamped_report_args(s, ("md", "html", "json"))
    s.set_defaults(func=cmd_diagnostics_summary)

    s = sub.add_parser("scaling-report", help="the scaling study's report (results/scaling/report.md)")
    s.add_argument("--configs", required=True, help="JSON {scale: its configuration}")
    s.add_argument("--outdir", required=True, help="folder of the figures and scaling.csv")
    stamped_report_args(s, ("md", "html"))
    s.set_defaults(func=cmd_scaling_report)

    s = sub.add_parser("shape-report", help="the shape study's report (results/shape/report.md)")
    s.add_argument("--configs", required=True, help="JSON {model: its configuration}")
    s.add_argument("--size", default="large")
    s.add_argument("--roughness-root", dest="roughness_root", required=True, help="the drag tests' root")
    s.add_argument("--campaign", default=None, help="a campaign root: its drops against the bump period too")
    stamped_report_args(s, ("md", "html", "json"))
    s.set_defaults(func=cmd_shape_report)

    s = sub.add_parser("bench-report", help="the benchmark's report (results/bench/report.md)")
    s.add_argument("--txt", required=True, help="tools/bench_contact.py's --out file")
    stamped_report_args(s, ("md", "html"), bench="the Snakemake benchmark file of the benchmark job (CPU time)")
    s.set_defaults(func=cmd_bench_report)

    a = p.parse_args(argv)
    return int(a.func(a) or 0)


if __name__ == "__main__":
    sys.exit(main())
