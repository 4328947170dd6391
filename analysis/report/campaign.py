"""Markdown + HTML report: the paper's three findings with numbers per size x seed, whether each
holds, where we differ from the paper and why, and one energy-budget line per run."""
from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from ..readers.io import write_text
from ..setup.config import case_style
from ..setup.specs import findings_spec
from ..tables.findings import force_ratio, force_ratio_key, log_distance_key, sawtooth_ratio_key, share_ratio_key
from ..tables.per_run import SOURCE_LABELS
from .jams_section import jams_section
from .markdown import interval_cell, markdown_table, markdown_to_html, number
from .stamp import benchmark_cost, cost_lines, stamp_lines


def finding_titles(config: dict) -> dict[int, str]:
    """The paper's three findings, worded with the labels of the cases config.analysis names."""
    sp = findings_spec(config)
    lab = lambda c: case_style(config, c)["label"]  # noqa: E731
    ref = lab(sp["reference"])
    return {
        1: f"Finding 1 (force magnitude): {ref} friction gives shear forces comparable to {lab(sp['comparable_to'])}, "
           f"well below {' and '.join(lab(c) for c in sp['well_below'])}.",
        2: f"Finding 2 (sawtooth): the {ref} force curve shows a sawtooth, clearest of all cases and "
           f"absent for {lab(sp['baseline2'])}.",
        3: f"Finding 3 (two dissipation regimes): {ref} dissipation splits into a low-speed/high-force "
           f"and a high-speed/low-force cloud; similar for {lab(sp['similar3'])}, not for {lab(sp['baseline3'])}.",
    }


def _verdict(v) -> str:
    return {True: "**holds**", False: "**does not hold**", None: "**cannot be tested (case missing)**"}[v]


# The paper's own words (Lishman & Polojärvi 2015, Discussion and conclusions, the three findings; and
# its reading of Fig. 5), quoted so the report can set our numbers beside them.
PAPER_FINDINGS = {
    1: "Forces required to move the shear box, or to deform the ice ensemble, are comparable between the "
       "rate-dependent model and the lowest value (μ = 0.1) of constant friction. [...] Overall forces with "
       "μ = 0.4 and μ = 0.7 are considerably higher.",
    2: "These forces show a noticeable sawtooth behaviour in the rate-dependent case which is not present with "
       "μ = 0.1. In fact, this sawtooth behaviour seems clearer in the rate-dependent case than in any other.",
    3: "The energy dissipation in the rate-dependent case appears to be divided between two separate regimes: one "
       "at low speed/high load and one at high speed/low load. Somewhat similar behaviour is seen with high "
       "constant friction, but not with the low friction case.",
}
PAPER_FIG5_READING = ("It seems noteworthy that the plot for rate-dependent friction is most similar to that for "
                      "μ = 0.7; i.e. the dark, high-energy section of the graph extends to lower speeds than that "
                      "for μ = 0.1. [...] a low-speed cloud around {v = 1e-4, F = 1e2} and a high-speed cloud "
                      "around {v = 1e-2, F = 1e1}. These high-energy zones don't meet on the plot; they are "
                      "separated by a lower-energy zone.")


def _intervals_table(metrics: dict, keys: list[str], verdict_key: str) -> list[str]:
    rows = []
    for iv in metrics.get("intervals", []):
        rows.append([iv["size"], next((v["n_seeds"] for v in iv["metrics"].values() if v), 0),
                     *[interval_cell(iv["metrics"].get(k)) for k in keys], iv["verdicts"].get(verdict_key, "n/a")])
    level = metrics["intervals"][0]["level"] if metrics.get("intervals") else 0.95
    few = any(str(iv["verdicts"].get(verdict_key, "")).startswith("too few seeds") for iv in metrics.get("intervals", []))
    hint = (" For verdicts at this level, the statistics configuration runs 8 seeds: `snakemake --cores 2 "
            "--configfile config/studies/stats.yaml` → results/stats/report (docs/pipeline.md)." if few else "")
    return ([f"Over seeds, per block size: point value and {level * 100:g} % bootstrap interval (paired over seeds, "
             f"percentile; analysis/measures/stats.py).{hint}", ""]
            + markdown_table(["size", "seeds", *keys, "verdict on the intervals"], rows))


def _f3_cell(g: dict, c: str) -> str:
    v = g["two_clouds"].get(c)
    if not isinstance(v, str):
        return "n/a"
    cl = g["clouds"].get(c) or {}
    txt = v
    lobe, partner = cl.get("lobe"), cl.get("partner")
    if lobe and lobe[0] == lobe[0]:
        txt += (f"; clouds ({number(lobe[0], 2)}, {number(lobe[1], 2)}) & ({number(partner[0], 2)}, {number(partner[1], 2)}); "
                f"lobe {number(g['lobe_ratio'].get(c), 2)}, saddle {number(g['saddle_ratio'].get(c), 2)}, "
                f"Δlog v {number(g['separation'].get(c), 2)}")
    return txt


def build_markdown(metrics: dict, runs: pd.DataFrame, config: dict, figures: dict[str, str],
                   fig_dir_rel: str = ".") -> str:
    cases = config["cases"]
    sp = findings_spec(config)
    titles = finding_titles(config)
    ratio_keys = [f"{sp['reference']}/{c}" for c in sp["compared"]]
    lab = {c: case_style(config, c)["label"] for c in cases}
    ref, b3, sim3 = sp["reference"], sp["baseline3"], sp["similar3"]
    L = []
    L += ["# iceshear: rate-dependent ice friction in a 2D DEM shear box", ""]
    L += [f"Campaign: cases {', '.join(cases)}; block sizes {', '.join(config['sizes'])}; seeds "
          f"{', '.join(map(str, config['seeds']))}. Box L = {config['box']['length']} m, target H = "
          f"{config['box']['target_height']} m; σn = {config['loading']['sigma_n']} Pa; shear "
          f"{config['loading']['shear_velocity']} m/s to {config['loading']['displacement']} m. "
          f"Reproduces Lishman & Polojärvi (POAC 2015).", ""]
    if len(runs) and "thickness" in runs:
        th = runs.groupby("size")["thickness"].first()
        L += ["**Units.** Forces are per metre of out-of-plane thickness (N/m), as in the paper's 2D model: the "
              "engine's forces (N per model thickness t) divided by t = " +
              ", ".join(f"{number(t * 1e3, 3)} mm ({s})" for s, t in th.items()) +
              ". Fig. 5 force axes are log10 of N/m, energies J/m.", ""]
    L += ["## Figures", ""]
    for key, cap in (("fig1", "Fig. 1: friction law μ(v) and the constant cases."),
                     ("fig2", f"Fig. 2: initial and final state of a specimen of each block size "
                              f"({', '.join(config['sizes'])})."),
                     ("fig4", "Fig. 4: shear force per metre vs displacement (paper's encoding)."),
                     ("fig5_paper", "Fig. 5: the paper's measure |Ft|·v·Δt over log slip rate × log tangential force per "
                                    "metre, on the histogram finding 3 is judged on (panel titles: block pairs or sphere "
                                    "contacts, steady window or whole run), with the smoothed map's peaks, the two clouds "
                                    "tested, their saddle, and the paper's cloud centres (red +)."),
                     ("fig5_paper_whole", "Fig. 5 over the whole run (start-up included)."),
                     ("fig5_friction", "Fig. 5 (companion): true frictional (slip) dissipation."),
                     ("fig5_stick_slip", "Fig. 5 (companion): stick and slip parts of the paper's measure.")):
        if key in figures:
            L += [f"![{cap}]({fig_dir_rel}/{os.path.basename(figures[key])})", "", f"*{cap}*", ""]

    groups = metrics.get("groups", [])
    # ---- finding 1
    L += ["## " + titles[1], "", f"**The paper:** “{PAPER_FINDINGS[1]}”", "",
          "**Reference points on our axes:** the paper gives no numbers; “comparable” is read as "
          f"{ref}/{sp['comparable_to']} = 1 ± {sp['comparable_tolerance']:g}, “considerably higher” as "
          f"{ref}/each of {', '.join(sp['well_below'])} ≤ {sp['well_below_ratio']:g}.", "",
          f"Criterion: {metrics['criteria']['finding1']}. Mean shear force over "
          f"{config['analysis']['force_window'][0]}–{config['analysis']['force_window'][1]} m of displacement.", ""]
    rows = []
    for g in groups:
        rows.append([g["size"], g["seed"], *[number(g["mean_shear_force"].get(c)) for c in cases],
                     *[number(g["ratios"].get(k)) for k in ratio_keys],
                     _verdict(g["finding1"])])
    L += markdown_table(["size", "seed", *[f"F̄ {lab[c]} [N/m]" for c in cases], *ratio_keys, "finding 1"], rows)
    L += _intervals_table(metrics, [force_ratio_key(ref, c) for c in sp["compared"]], "finding1")
    # ---- finding 2
    L += ["## " + titles[2], "", f"**The paper:** “{PAPER_FINDINGS[2]}”", "",
          f"**Reference points on our axes:** none numeric; read as sawtooth_index({ref}) / "
          f"sawtooth_index({sp['baseline2']}) > 1, and {ref}'s the largest.", "",
          f"Criterion: {metrics['criteria']['finding2']}. Sawtooth index = sum of "
          f"force drops larger than {config['analysis']['sawtooth']['drop_threshold']:g} × mean force, divided by the "
          "mean force, per cm of shear; HF = std of force minus its moving average "
          f"({config['analysis']['sawtooth']['smooth_window']} m) / mean force.", ""]
    rows = []
    for g in groups:
        rows.append([g["size"], g["seed"],
                     *[f"{number(g['sawtooth_index'].get(c))} ({number(g['drops_per_cm'].get(c), 2)}/cm, HF {number(g['hf_fluctuation'].get(c), 2)})"
                       for c in cases],
                     _verdict(g["finding2"]), {True: "yes", False: "no", None: "n/a"}[g["finding2_clearest"]]])
    L += markdown_table(["size", "seed", *[f"{lab[c]}: index (drops, HF)" for c in cases], "finding 2", "clearest of all"], rows)
    L += _intervals_table(metrics, [sawtooth_ratio_key(ref, sp["baseline2"])], "finding2")
    # ---- finding 3
    L += ["## " + titles[3], "", f"**The paper:** “{PAPER_FINDINGS[3]}” And, reading its Fig. 5: “{PAPER_FIG5_READING}”", "",
          "**Reference points on our axes** (log10 v [m/s], log10 F [N/m]): the paper's clouds at (−4, 2) and "
          "(−2, 1), red + in Fig. 5.", "",
          f"Criterion (2D test, analysis/measures/two_clouds.py): {metrics['criteria']['finding3']}. A cell reads "
          "verdict; the two clouds (log v, log F) tested; lobe = the smaller cloud's smoothed density / the map's "
          "maximum; saddle = the lowest level on the best path to the higher cloud / the lobe's density; Δlog v "
          f"their distance in decades. 'undetermined' = the verdict differs between the bin widths.", ""]
    rows = []
    for g in groups:
        rows.append([g["size"], g["seed"], *[_f3_cell(g, c) for c in cases],
                     ", ".join(sorted({SOURCE_LABELS.get(v, v) for v in g["f3_source"].values() if isinstance(v, str)})),
                     ", ".join(sorted({f"{v}" for v in g["f3_window"].values() if isinstance(v, str)})),
                     _verdict(g["finding3"]) if g["finding3"] is not None else f"**{g['finding3_status']}**"])
    L += markdown_table(["size", "seed", *[lab[c] for c in cases], "histogram", "window", "finding 3"], rows)
    L += _intervals_table(metrics, [f"{k} {c}" for k in ("lobe_ratio", "saddle_ratio") for c in (ref, b3)], "finding3")
    L += [f"**Low-speed share** (the paper's “extends to lower speeds than μ = 0.1”, “most similar to μ = 0.7”): "
          f"{metrics['criteria']['finding3_shares']}.", ""]
    rows = []
    for g in groups:
        d = g["finding3_shares_detail"]
        rows.append([g["size"], g["seed"], *[number(g["share_below_low_speed"].get(c), 3) for c in cases],
                     {True: "yes", False: "no", None: "n/a"}[d["above_baseline"]],
                     {True: "yes", False: "no", None: "n/a"}[d["nearer_similar"]], _verdict(g["finding3_shares"])])
    L += markdown_table(["size", "seed", *[f"share < {sp['low_speed']:g} m/s, {lab[c]}" for c in cases],
                 f"{ref} > {b3}", f"nearer {sim3}", "low-speed comparison"], rows)
    L += _intervals_table(metrics, [share_ratio_key(ref, b3), log_distance_key(ref, sim3, b3)],
                          "finding3_shares")
    rows = [[g["size"], g["seed"], *[("bimodal" if g["bimodal_1d"].get(c) else "unimodal")
                                     if g["bimodal_1d"].get(c) is not None else "n/a" for c in cases]] for g in groups]
    L += ["Secondary, not a verdict: the old 1D test (two maxima of e_paper over log v, whole run, sphere "
          "contacts, single-bin maxima); kept for comparison with earlier reports.", ""]
    L += markdown_table(["size", "seed", *[lab[c] for c in cases]], rows)

    # ---- start-up and diagnostics
    w0, w1 = sp["fig5_window"]
    L += ["## Start-up: the collapse before the steady window", "",
          f"The steady window starts at {w0 * 1e3:g} mm of shear (analysis.fig5_window). Lid drop = lid height at "
          "the start − its lowest value before the window; KE peak = the bodies' largest kinetic energy; start-up "
          "share = the part of the run's contact dissipation (friction + viscous + plastic) spent before the window.", ""]
    rows = []
    for _, r in runs.sort_values(["size", "seed", "case"]).iterrows():
        rows.append([r["size"], r["seed"], r["case"], number(r.get("startup_lid_drop", float("nan")) * 1e3, 3),
                     number(r.get("startup_ke_peak")), number(r.get("startup_ke_peak_displacement", float("nan")) * 1e3, 3),
                     number(r.get("diag_startup_share"), 3)])
    L += markdown_table(["size", "seed", "case", "lid drop [mm]", "KE peak [J]", "at [mm]", "start-up share"], rows)
    fast = config["analysis"].get("diagnostics", {}).get("fast_speed", 0.1)
    L += ["## Why the fast energy is where it is", "",
          f"Share of the paper measure at v ≥ {fast:g} m/s (judged window and whole run); viscous share of the "
          "contact dissipation in the window; the shear-force spectrum's peak (Welch, cycles per metre of shear, "
          "± half its resolution) beside the clump bump wavenumber 1 / sphere spacing along a block's long side, "
          "and the share of the force variance within the bump band.", ""]
    rows = []
    for _, r in runs.sort_values(["size", "seed", "case"]).iterrows():
        bs = r.get("diag_bump_spacing", float("nan"))
        rows.append([r["size"], r["seed"], r["case"], number(r.get("f3_share_fast"), 3), number(r.get("f3_whole_share_fast"), 3),
                     number(r.get("diag_viscous_share_window"), 3),
                     f"{number(r.get('diag_spectrum_peak'), 3)} ± {number(0.5 * r.get('diag_spectrum_resolution', float('nan')), 2)}",
                     f"{number(1 / bs if bs == bs and bs else float('nan'), 3)} ({number(bs * 1e3, 3)} mm)",
                     number(r.get("diag_bump_band_share"), 3)])
    L += markdown_table(["size", "seed", "case", f"share ≥ {fast:g} m/s (window)", "(whole run)", "viscous share",
                 "force spectrum peak [1/m]", "bump wavenumber [1/m]", "variance in bump band"], rows)

    L += memory_section(groups, runs, config, sp["reference"], lab)
    L += jams_section(metrics, runs, config)

    # ---- energy budget
    L += ["## Energy budget per run (issue 6)", "",
          "Closure error = work in − Δ stored − dissipated, as a fraction of work in; target |error| ≤ "
          f"{config['analysis']['budget_tolerance'] * 100:g} %.", ""]
    tol = config["analysis"]["budget_tolerance"]
    for _, r in runs.sort_values(["size", "seed", "case"]).iterrows():
        cf = r.get("budget_closure_fraction")
        ok = (not pd.isna(cf)) and abs(cf) <= tol
        L.append(f"- {r['size']} seed {r['seed']} {r['case']}: work in {number(r.get('budget_work_in'))} J, "
                 f"Δstored {number(r.get('budget_delta_stored'))} J, dissipated {number(r.get('budget_dissipated'))} J, "
                 f"closure {number(cf * 100 if not pd.isna(cf) else cf)} % ({'closed' if ok else 'NOT closed'}); "
                 f"histogram vs totals (friction) {number(r.get('hist_vs_totals_rel_diff'))}")
    L.append("")

    # ---- differences
    L += ["## Where our results differ from the paper, and why that may be", ""]
    for g in groups:
        for k in (1, 2, 3):
            v = g[f"finding{k}"]
            if v is False:
                L.append(f"- {g['size']} seed {g['seed']}: finding {k} does not hold here (numbers above).")
            elif v is None:
                why = g.get("finding3_status") if k == 3 else "cannot be tested (a case was not run)"
                L.append(f"- {g['size']} seed {g['seed']}: finding {k}: {why}.")
    L += [
        "- Blocks are rigid clumps of spheres, not polygons: corners are rounded and edges scalloped, so "
        "interlocking and contact geometry differ from the paper's block model.",
        "- Forces are per metre of out-of-plane thickness (our engine's forces divided by the model thickness); "
        "the paper's 2D model is per metre, so newtons per metre compare directly, up to the paper's unstated "
        "contact law details.",
        "- Fig. 5 and finding 3 use block-pair interactions when the engine writes them (histogram_pairs.csv), "
        "else sphere–sphere contacts (labelled): a block–block contact spread over several sphere pairs puts "
        "its force into smaller per-contact bins, shifting clouds to lower log F than block-pair binning.",
        "- The paper sums over the whole simulation; our judged window leaves out the start-up collapse (the "
        "specimen consolidated with μ_pack settling under its own friction), which the paper does not mention.",
        "- The paper shows one specimen per size and two seeds; with so few realisations a finding that holds "
        "for one seed and not the other is within the specimen-to-specimen scatter.",
        "",
    ]
    return "\n".join(L)


def memory_section(groups: list, runs: pd.DataFrame, config: dict, ref: str, lab: dict) -> list[str]:
    """Rate-and-state cases (law rate_state: friction with memory) against the memory-free reference
    law, on the paper's three measures, per size x seed; empty if no such case ran."""
    rs_cases = [c for c in config["cases"]
                if (config["friction_cases"].get(c) or {}).get("law") == "rate_state"]
    if not rs_cases or ref not in config["cases"]:
        return []
    L = ["## Memory: rate-and-state against the memory-free law", "",
         f"Cases with a per-contact state (law rate_state, docs/commands/tangential_model_rate_state.md) "
         f"against {lab[ref]} ({ref}), the same packings: mean shear force and its ratio, sawtooth index, "
         "Fig. 5 two-cloud verdict (the 2D test of finding 3) and the 1D main peak of the paper's measure "
         "(log10 v [m/s], pp contacts).", ""]
    peak = {}
    if len(runs) and "e_paper_pp_peak_logv" in runs:
        for _, r in runs.iterrows():
            peak[(r["size"], int(r["seed"]), r["case"])] = r["e_paper_pp_peak_logv"]
    rows = []
    for c in rs_cases:
        for g in groups:
            fr, fc = g["mean_shear_force"].get(ref), g["mean_shear_force"].get(c)
            ratio = force_ratio(g["mean_shear_force"], c, ref)
            mod = {k: (g["two_clouds"].get(k) or "n/a") for k in (ref, c)}
            rows.append([g["size"], g["seed"], c, number(fr), number(fc), number(ratio),
                         number(g["sawtooth_index"].get(ref)), number(g["sawtooth_index"].get(c)),
                         f"{mod[ref]} / {mod[c]}",
                         f"{number(peak.get((g['size'], int(g['seed']), ref)), 3)} / {number(peak.get((g['size'], int(g['seed']), c)), 3)}"])
    unit = groups[0].get("force_unit", "N") if groups else "N"
    L += markdown_table(["size", "seed", "case", f"F̄ {ref} [{unit}]", f"F̄ case [{unit}]", f"case/{ref}",
                 f"sawtooth {ref}", "sawtooth case", f"two clouds {ref} / case", f"peak log v {ref} / case"], rows)
    return L


# the campaign's jobs by kind, for the cost section (a substring of their benchmark file's path)
COST_KINDS = [("packing", "/benchmarks/pack/"), ("shear, small blocks", "/benchmarks/shear/small/"),
              ("shear, large blocks", "/benchmarks/shear/large/")]


def with_stamp_and_cost(md: str, stamp: dict | None, cost: pd.DataFrame | None) -> str:
    """The report with its stamp (commit, config hash, command) under the title and the CPU time of its
    engine jobs (Snakemake's benchmark files) at the end; either left out when not given."""
    lines = md.rstrip("\n").split("\n")
    if stamp:
        lines = lines[:2] + stamp_lines(stamp) + lines[2:]
    tail = cost_lines(cost, COST_KINDS)
    return "\n".join(lines + ([""] + tail if tail else [])) + "\n"


def write_report(metrics: dict, runs: pd.DataFrame, config: dict, figures: dict[str, str],
                 md_path: str | Path, html_path: str | Path, stamp: dict | None = None,
                 bench: list[str] | None = None) -> None:
    md_path = Path(md_path)
    rel = os.path.relpath(Path(next(iter(figures.values()))).parent, md_path.parent) if figures else "."
    md = with_stamp_and_cost(build_markdown(metrics, runs, config, figures, rel), stamp,
                             benchmark_cost(bench) if bench else None)
    write_text(md, md_path)
    write_text(markdown_to_html(md), html_path)
