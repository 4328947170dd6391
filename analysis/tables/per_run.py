"""The tidy tables of one shear run (force.csv, histogram.csv, budget.csv, run_metrics.json): what the run
was run with, its per-metre histograms in the judged windows, finding 3's judgements of each, its
diagnostics and its energy books (:mod:`analysis.tables.energy_books`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..measures import diagnostics as D
from ..measures import metrics as M
from ..measures.two_clouds import band_fraction, energy_map, energy_share_above, judge_finding3
from ..readers.io import read_histogram, read_timeseries, write_json, write_table
from ..readers.units import (force_per_metre, histogram_per_metre, histogram_thickness, thickness_from_info,
                             thickness_from_pack_info)
from ..readers.window import snapshot_files, step_displacement, window_histogram
from ..setup.specs import diagnostics_spec, findings_spec
from .energy_books import add_external_work, read_deck_info, run_budget
from .jams import jam_summary

FORCE_COLUMNS = ["time", "displacement", "shear_force", "normal_force", "lid_y", "lid_angle"]


ID_COLUMNS = ["case", "size", "seed"]


# ----------------------------------------------------------------------------- histogram helpers


def marginal_over_logv(hist: pd.DataFrame, measure: str = "e_paper", contact: str | None = "pp") -> pd.DataFrame:
    h = hist[~hist["overflow"]]
    if contact is not None:
        h = h[h["contact"] == contact]
    return h.groupby("logv", as_index=False)[measure].sum().sort_values("logv")


def hist_bimodality(hist: pd.DataFrame, measure: str, contact: str | None, cfg_bi: dict) -> M.Bimodality:
    marg = marginal_over_logv(hist, measure, contact)
    return M.bimodality(marg["logv"], marg[measure], **cfg_bi)


def cloud_location(hist: pd.DataFrame, logv_lo: float, logv_hi: float, measure: str = "e_paper",
                   contact: str | None = "pp") -> tuple[float, float]:
    """Energy-weighted centre (log10 v, log10 F) of the bins with logv in [lo, hi]."""
    h = hist[~hist["overflow"]]
    if contact is not None:
        h = h[h["contact"] == contact]
    h = h[(h["logv"] >= logv_lo) & (h["logv"] <= logv_hi)]
    w = h[measure].to_numpy(float)
    if w.sum() <= 0:
        return float("nan"), float("nan")
    return float(np.average(h["logv"], weights=w)), float(np.average(h["logf"], weights=w))


# ----------------------------------------------------------------------------- per-metre, windows, Fig. 5


HIST_SOURCES = {"pairs": "histogram_pairs", "contacts": "histogram"}   # source -> file stem (judged first)


SOURCE_LABELS = {"pairs": "block pairs", "contacts": "sphere contacts"}


def run_state(rundir: Path) -> dict:
    """What a shear run was run with, from its ``run_state.json`` (written by ``iceshear run``,
    :func:`analysis.setup.jobs.run_deck`: the deck variables the pipeline gave it): ``dt`` [s], ``g`` [m/s2],
    ``tdir`` and ``pack_dir`` (the template and the packing folders: block mass, thickness, lid load), and
    ``thickness`` [m] (:func:`run_thickness` of those folders). The pipeline gives every shear all four
    (analysis/setup/deck_registry.py rows dt, g, tdir, pack_dir); a file without one of them is refused
    naming it, rather than taking a value from the config or the deck default (a second route)."""
    import json

    f = Path(rundir) / "run_state.json"
    if not f.is_file():
        raise FileNotFoundError(f"{f} missing: the run's dt, g and template are read from it (written by "
                                "`iceshear run` when the pipeline starts the shear); run the shear with the pipeline")
    try:
        v = json.loads(f.read_text()).get("variables")
    except (ValueError, AttributeError) as e:
        raise ValueError(f"{f}: not a run state (a JSON object with the run's 'variables'): {e}") from None
    if not isinstance(v, dict):
        raise ValueError(f"{f}: no 'variables' object (the deck variables `iceshear run` gave the shear); "
                         "rerun the shear with the pipeline")
    need = {"dt": "the time step", "g": "the gravity", "tdir": "the template folder", "pack_dir": "the packing folder"}
    missing = [k for k in need if v.get(k) in (None, "")]
    if missing:
        raise ValueError(f"{f}: no {', '.join(f'{k} ({need[k]})' for k in missing)} among its variables (the run "
                         "tables read them from the run, not from the config; analysis.setup.jobs.shear_vars gives "
                         "them to every shear): rerun the shear with the pipeline")
    out = {}
    for k in ("dt", "g"):
        try:
            out[k] = float(v[k])
        except (TypeError, ValueError):
            raise ValueError(f"{f}: {k} = {v[k]!r} is not a number") from None
    out["tdir"], out["pack_dir"] = Path(v["tdir"]), Path(v["pack_dir"])
    out["thickness"] = run_thickness(out["tdir"], out["pack_dir"])
    return out


def run_thickness(tdir: Path, pack_dir: Path) -> float:
    """The run's out-of-plane thickness t [m]: the template's info.in ``blk_t`` (what the decks used),
    else the packing's pack_info.csv."""
    t = None
    if (Path(tdir) / "info.in").exists():
        t = thickness_from_info(read_deck_info(Path(tdir) / "info.in"))
    if t is None:
        t = thickness_from_pack_info(Path(pack_dir) / "pack_info.csv")
    if t is None:
        raise ValueError(f"out-of-plane thickness unknown: no blk_t in {Path(tdir) / 'info.in'} (the template "
                         f"the run names) nor in {Path(pack_dir) / 'pack_info.csv'} (its packing)")
    return t


def judged_selection(available) -> tuple[str, str]:
    """(source, window) finding 3 is judged on: block pairs if the run has them, else sphere contacts;
    the steady window if it could be made, else the whole run."""
    avail = set(available)
    for src in HIST_SOURCES:
        for win in ("steady", "whole"):
            if (src, win) in avail:
                return src, win
    raise ValueError("no histogram")


def run_histograms(rundir: Path, ts: pd.DataFrame, thickness: float, window: tuple[float, float | None],
                   tolerance: float) -> dict[tuple[str, str], tuple[pd.DataFrame, dict]]:
    """{(source, 'whole' | 'steady'): (per-metre histogram, window description)} of a run's histogram
    files (sphere contacts, block pairs) and their snapshots (analysis/readers/window.py)."""
    out = {}
    run_end = float(ts["displacement"].max())
    for source, stem in HIST_SOURCES.items():
        path = rundir / f"{stem}.csv"
        if not path.exists():
            continue
        t_file = histogram_thickness(rundir, path)
        final = histogram_per_metre(read_histogram(path), thickness, t_file)
        snaps = snapshot_files(rundir, stem)
        if snaps and "step" in ts.columns:
            steps = sorted(snaps)
            disp = dict(zip(steps, step_displacement(steps, ts["step"], ts["displacement"]).tolist()))
            tables = {s: histogram_per_metre(read_histogram(snaps[s]), thickness, t_file) for s in steps}
        else:
            disp, tables = {}, {}
        whole_w = {"kind": "whole", "start": 0.0, "end": run_end, "label": f"whole run (0–{run_end * 1e3:.3g} mm)"}
        out[(source, "whole")] = (final, whole_w)
        h, w = window_histogram(final, run_end, tables, disp, window[0], window[1], tolerance)
        if w.kind == "steady":
            out[(source, "steady")] = (h, w.as_dict())
        else:
            out[(source, "whole")] = (final, {**whole_w, "note": w.note})
    return out


def finding3_judgements(hists: dict, spec: dict, fast_speed: float) -> dict:
    """Finding 3 read from every (source, window) histogram of a run: the two-cloud test, the shares
    below the low speed and at >= fast_speed, and the stick part of the low-speed paper measure."""
    out = {}
    for (source, win), (h, w) in hists.items():
        pp = h[h["contact"] == "pp"]
        m = energy_map(pp, "e_paper")
        j = judge_finding3(m, spec["two_clouds"], spec["rebin"], spec["low_speed"])
        j["share_fast"] = energy_share_above(m, fast_speed)
        if "e_paper_stick" in pp.columns:
            lo = float(10 ** m.logv_edges[0])
            j["stick_share_below_low_speed"] = band_fraction(energy_map(pp, "e_paper_stick"), m, lo, spec["low_speed"])
        else:
            j["stick_share_below_low_speed"] = float("nan")
        j["window"] = w
        j["source"] = source
        out[f"{source}.{win}"] = j
    return out


def run_diagnostics(ts: pd.DataFrame, window: dict, block: dict | None, diag: dict) -> dict:
    """The "why the fast energy is where it is" numbers of a run (analysis/measures/diagnostics.py)."""
    d = ts["displacement"].to_numpy(float)
    w0, w1 = float(window["start"]), float(window["end"])
    out: dict = {"window": [w0, w1]}
    spacing = (D.bump_spacing(block["width"], block["height"], block["resolution"], block["ratio"],
                              block.get("layout") or "grid", block.get("corner_radius") or 0.0,
                              block.get("block_model") or "clump") if block else float("nan"))
    out["bump_spacing"] = spacing
    out["bump_wavenumber"] = 1.0 / spacing if spacing == spacing else float("nan")
    try:
        k, psd = D.welch_spectrum(d, ts["shear_force"], w0, w1, diag["spectrum_segment"])
        out["spectrum_peak"] = D.spectral_peak(k, psd)
        out["spectrum_resolution"] = float(k[1] - k[0]) if k.size > 1 else float("nan")
        out["bump_band_share"] = D.band_power_share(k, psd, out["bump_wavenumber"], diag["bump_band"])
    except ValueError as e:
        out["spectrum_problem"] = str(e)
    cols = set(ts.columns)
    if {"friction", "viscous", "plastic"} <= cols:
        fr, vi, pl = (ts[c].to_numpy(float) for c in ("friction", "viscous", "plastic"))
        out["viscous_share_window"] = D.viscous_share(d, fr, vi, pl, w0, w1)
        out["viscous_share_run"] = D.viscous_share(d, fr, vi, pl, float(d.min()), float(d.max()))
        out["startup_share"] = D.startup_share(d, fr + vi + pl, w0)
    if {"lid_y", "ke"} <= cols:
        out["start_up"] = D.start_up(d, ts["lid_y"], ts["ke"], w0).as_dict()
    return out


# ----------------------------------------------------------------------------- per run


def run_tables(rundir: str | Path, case: str, size: str, seed: int, config: dict, outdir: str | Path) -> dict:
    """Tidy tables of one shear run: force.csv, histogram.csv, budget.csv, run_metrics.json.

    What the run was run with (time step, gravity, template, packing, thickness) is read from its
    run_state.json (:func:`run_state`). ``config`` needs ``analysis``; optional ``block``
    (block_sizes.<size>, for the bump spacing) and ``snapshot_tolerance`` [m] (window edges vs histogram
    snapshots). Forces meant for comparison are per metre of thickness (``*_per_m``, N/m); histograms in
    the tidy table are per metre (log10 F in N/m, energies J/m) with ``source`` and ``window`` columns.
    """
    rundir, outdir = Path(rundir), Path(outdir)
    an = config["analysis"]
    spec = findings_spec({"analysis": an})
    state = run_state(rundir)
    ts = read_timeseries(rundir / "timeseries.csv")
    ts, ext_notes = add_external_work(ts, rundir, state["tdir"], state["pack_dir"], state["g"], state["dt"])
    thickness = state["thickness"]
    ids = {"case": case, "size": size, "seed": int(seed)}

    force = ts[[c for c in FORCE_COLUMNS if c in ts.columns]].copy()
    for c in ("shear_force", "normal_force"):
        if c in force.columns:
            force[f"{c}_per_m"] = force_per_metre(force[c], thickness)
    for k, v in ids.items():
        force[k] = v
    write_table(force, outdir / "force.csv")

    out: dict = dict(ids)
    out["thickness"] = thickness
    d0, d1 = an["force_window"]
    st = an["sawtooth"]
    try:
        out["mean_shear_force"] = M.mean_shear_force(ts["displacement"], ts["shear_force"], d0, d1)
        out["median_shear_force"] = M.median_shear_force(ts["displacement"], ts["shear_force"], d0, d1)   # same window
        saw = M.sawtooth_index(ts["displacement"], ts["shear_force"], d0, d1, st["drop_threshold"], st["smooth_window"])
        out["sawtooth"] = saw.as_dict()
    except (KeyError, ValueError) as e:
        out["mean_shear_force"] = out["median_shear_force"] = float("nan")
        out["sawtooth"] = None
        out.setdefault("problems", []).append(f"force metrics: {e}")
    out["mean_shear_force_per_m"] = out["mean_shear_force"] / thickness
    out["median_shear_force_per_m"] = out["median_shear_force"] / thickness
    out["max_displacement"] = float(ts["displacement"].max()) if "displacement" in ts else float("nan")
    out["simulated_time"] = float(ts["time"].iloc[-1] - ts["time"].iloc[0])

    tol = float(config.get("snapshot_tolerance", 1e-4))
    hists = run_histograms(rundir, ts, thickness, spec["fig5_window"], tol)
    diag = diagnostics_spec({"analysis": an})
    if hists:
        tidy = []
        for (source, win), (h, _w) in hists.items():
            t = h.copy()
            t["source"], t["window"] = source, win
            for k, v in ids.items():
                t[k] = v
            tidy.append(t)
        write_table(pd.concat(tidy, ignore_index=True), outdir / "histogram.csv")
        whole = hists[("contacts", "whole")][0] if ("contacts", "whole") in hists else next(iter(hists.values()))[0]
        bi = {}
        for measure in ("e_paper", "e_friction"):
            for contact in ("pp", "pw", None):
                bi[f"{measure}.{contact or 'all'}"] = hist_bimodality(whole, measure, contact, an["bimodality"]).as_dict()
        out["bimodality"] = bi       # secondary: the old 1D test (whole run, sphere contacts)
        b = bi["e_paper.pp"]
        if b["bimodal"]:
            out["clouds"] = {"low_speed": cloud_location(whole, -np.inf, b["gap_logv"] - 1e-9),
                             "high_speed": cloud_location(whole, b["gap_logv"] + 1e-9, np.inf)}
        out["fig5"] = finding3_judgements(hists, spec, diag["fast_speed"])
        src, win = judged_selection(hists)
        out["finding3_judged"] = f"{src}.{win}"
        tot = whole.groupby("contact")[["e_paper", "e_friction"]].sum()
        out["hist_totals"] = {f"{m}.{c}": float(tot.loc[c, m]) for c in tot.index for m in tot.columns}
        out["hist_units"] = "log10 F in N/m, energies in J/m (per metre of thickness)"
        if "friction" in ts.columns:
            ef = float(whole["e_friction"].sum()) * thickness          # J/m -> J of the model
            tf = float(ts["friction"].iloc[-1])
            out["hist_vs_totals"] = {"hist_e_friction": ef, "timeseries_friction": tf,
                                     "rel_diff": (ef - tf) / tf if tf else float("nan")}
        judged_window = hists[(src, win)][1]
    else:
        out["bimodality"] = None
        out.setdefault("problems", []).append("no histogram.csv")
        judged_window = {"start": spec["fig5_window"][0],
                         "end": spec["fig5_window"][1] if spec["fig5_window"][1] is not None else out["max_displacement"]}
    if judged_window.get("kind") == "whole":     # diagnostics always over the configured window
        judged_window = {"start": spec["fig5_window"][0],
                         "end": spec["fig5_window"][1] if spec["fig5_window"][1] is not None else out["max_displacement"]}
    out["diagnostics"] = run_diagnostics(ts, judged_window, config.get("block"), diag)

    budget, notes = run_budget(ts, an["budget_windows"])
    out["budget_notes"] = ext_notes + notes
    if budget is not None:
        bd = budget.as_dict()
        out["budget"] = {k: v for k, v in bd.items() if k != "windows"}
        win = pd.DataFrame(bd["windows"])
        for k, v in ids.items():
            win[k] = v
        win["window"] = np.arange(len(win))
        write_table(win, outdir / "budget.csv")
    else:
        out["budget"] = None
        write_table(pd.DataFrame(columns=["window", *ID_COLUMNS]), outdir / "budget.csv")
    out["jam"], out["jam_reason"] = run_jam(rundir, ts)
    write_json(out, outdir / "run_metrics.json")
    return out


def run_jam(rundir: Path, ts: pd.DataFrame) -> tuple[dict | None, str | None]:
    """The run's ``jam`` block (:func:`analysis.tables.jams.jam_summary`: jammed, stored share, stored
    energy and work at the end [J], the place holding most of it and its share, the contacts' spring
    energy over the books', the places) and None; or None and why not: a run without the books (energy
    off: no elastic energy or wall work in timeseries.csv) or without the contacts at the end."""
    if "elastic" not in ts.columns or "wall_work" not in ts.columns or not np.any(ts["wall_work"].to_numpy(float) != 0):
        return None, "no energy books (timeseries.csv has no elastic energy or wall work: energy off)"
    need = [rundir / "contacts" / "pairs_final.dump", rundir / "contacts" / "walls_final.dump",
            rundir / "dump" / "shear_final.dump"]
    missing = [str(f.relative_to(rundir)) for f in need if not f.is_file()]
    if missing:
        return None, f"no contacts at the end ({', '.join(missing)} missing: a run made before the deck wrote them)"
    try:
        j, places = jam_summary(rundir)
    except (OSError, ValueError, KeyError, IndexError) as e:
        return None, f"the contacts at the end could not be read: {e}"
    j["places"] = places.to_dict(orient="records")
    return j, None
