"""Per-run tidy tables, the aggregate tables, and the metrics table of the findings."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from . import metrics as M
from .io import read_histogram, read_timeseries, read_table, write_json, write_table

FORCE_COLUMNS = ["time", "displacement", "shear_force", "normal_force", "lid_y", "lid_angle"]
ID_COLUMNS = ["case", "size", "seed"]


# ----------------------------------------------------------------------------- energy budget
def budget_terms(ts: pd.DataFrame) -> tuple[dict, dict, dict, list[str]]:
    """Pick the budget's terms from a run's timeseries (contract names, with fall-backs).

    Returns (work_in, stored, dissipated, notes). Work in: ``wall_work`` (the walls, including a
    mesh lid), ``lid_work`` (a body lid loaded by an external force) if the deck prints it,
    gravity as ``gravity_work`` or as -(pe - pe0) from ``pe``. Stored: ``ke`` (bodies), elastic
    spring energy (``elastic`` or ``elastic_n`` + ``elastic_t``). Dissipated: friction
    (``friction`` or ``friction_pp`` + ``friction_pw``), ``viscous``, ``plastic``.
    """
    c = set(ts.columns)
    notes: list[str] = []
    col = lambda name: ts[name].to_numpy(dtype=float)  # noqa: E731
    work: dict = {}
    for name in ("wall_work", "lid_work", "lid_moment_work", "gravity_work"):
        if name in c:
            work[name] = col(name)
    if "gravity_work" not in c:
        if "pe" in c:
            pe = col("pe")
            work["gravity"] = -(pe - pe[0])
        else:
            notes.append("no gravity term (neither gravity_work nor pe in timeseries)")
    if "lid_work" not in c and "wall_work" in c:
        notes.append("lid work assumed inside wall_work (no lid_work column)")
    stored: dict = {}
    if "ke" in c:
        stored["ke"] = col("ke")
    elif {"ke_trans", "ke_rot"} <= c:
        stored["ke"] = col("ke_trans") + col("ke_rot")
    else:
        notes.append("no kinetic energy column")
    if "elastic" in c:
        stored["elastic"] = col("elastic")
    elif {"elastic_n", "elastic_t"} <= c:
        stored["elastic"] = col("elastic_n") + col("elastic_t")
    else:
        notes.append("no elastic energy column")
    diss: dict = {}
    if "friction" in c:
        diss["friction"] = col("friction")
    elif {"friction_pp", "friction_pw"} <= c:
        diss["friction"] = col("friction_pp") + col("friction_pw")
    else:
        notes.append("no friction dissipation column")
    for name in ("viscous", "plastic"):
        if name in c:
            diss[name] = col(name)
        else:
            notes.append(f"no {name} column")
    if not work:
        notes.append("no work-in column at all")
    return work, stored, diss, notes


def run_budget(ts: pd.DataFrame, n_windows: int = 10) -> tuple[M.Budget | None, list[str]]:
    work, stored, diss, notes = budget_terms(ts)
    if not work:
        return None, notes
    return M.energy_budget(ts["time"].to_numpy(float), work, stored, diss, n_windows=n_windows), notes


def read_deck_info(path: str | Path) -> dict[str, float]:
    """``variable NAME equal VALUE`` lines of a template info.in -> {NAME: VALUE}."""
    out = {}
    for line in Path(path).read_text().splitlines():
        parts = line.split("#")[0].split()
        if len(parts) >= 4 and parts[0] == "variable" and parts[2] in ("equal", "index", "string"):
            try:
                out[parts[1]] = float(parts[3])
            except ValueError:
                pass
    return out


def add_external_work(ts: pd.DataFrame, rundir: Path, tdir: Path | None, pack_dir: Path | None,
                      gravity: float, dt: float) -> tuple[pd.DataFrame, list[str]]:
    """Add the work terms the deck does not print, from state functions (exact at sample times):

    * ``lid_work`` = -F_lid (lid_y - lid_y0): the lid is a free body loaded by a constant downward
      force F_lid = sigma_n L t (pack_info.csv); a uniform force per lid sphere has no moment;
    * ``pe`` = g sum m_i y_i over the block spheres (type 1) from the dumps, interpolated in time
      between dumps (so window closures are exact only at dump times; the whole-run value is exact
      when the first and last dumps are the run's ends).
    """
    from .io import dump_files, read_dump_snapshots

    notes: list[str] = []
    ts = ts.copy()
    if "lid_work" not in ts.columns and "lid_y" in ts.columns and pack_dir is not None:
        info = Path(pack_dir) / "pack_info.csv"
        if info.exists():
            F = float(pd.read_csv(info)["F_lid"].iloc[0])
            y = ts["lid_y"].to_numpy(float)
            ts["lid_work"] = -F * (y - y[0])
            notes.append(f"lid work from -F_lid*dy_lid with F_lid = {F:.6g} N (pack_info.csv)")
        else:
            notes.append("no pack_info.csv: lid work unknown")
    if "pe" not in ts.columns and "gravity_work" not in ts.columns and tdir is not None and gravity > 0:
        info = read_deck_info(Path(tdir) / "info.in") if (Path(tdir) / "info.in").exists() else {}
        files = dump_files(Path(rundir) / "dump")
        if "blk_mass" in info and "blk_nsph" in info and files:
            m = info["blk_mass"] / info["blk_nsph"]
            if "step" in ts.columns:   # dumps are named by absolute step; the deck's time may start at 0
                s0, t0 = float(ts["step"].iloc[0]), float(ts["time"].iloc[0])
                step_time = lambda st: t0 + (st - s0) * dt  # noqa: E731
            else:
                step_time = lambda st: st * dt  # noqa: E731
            times, pes = [], []
            for f in files:
                for step, atoms, _ in read_dump_snapshots(f):
                    blocks = atoms[atoms["type"] == 1] if "type" in atoms else atoms
                    times.append(step_time(step))
                    pes.append(gravity * m * float(blocks["y"].sum()))
            order = np.argsort(times)
            t_d, pe_d = np.asarray(times)[order], np.asarray(pes)[order]
            ts["pe"] = np.interp(ts["time"].to_numpy(float), t_d, pe_d)
            notes.append(f"gravity from the potential energy in {len(t_d)} dumps (interpolated between dumps)")
        else:
            notes.append("gravity potential energy unknown (no dumps or template info)")
    return ts, notes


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
    :func:`analysis.jobs.run_deck`: the deck variables the pipeline gave it): ``dt`` [s], ``g`` [m/s2]
    (a variable the pipeline left out has the deck's default, analysis/params.py), ``tdir`` and
    ``pack_dir`` (the template and the packing folders: block mass, thickness, lid load), and
    ``thickness`` [m] (:func:`run_thickness` of those folders)."""
    import json

    from .params import param

    f = Path(rundir) / "run_state.json"
    if not f.is_file():
        raise FileNotFoundError(f"{f} missing: the run's dt, g and template are read from it (written by "
                                "`iceshear run` when the pipeline starts the shear); run the shear with the pipeline")
    v = json.loads(f.read_text()).get("variables", {})
    missing = [k for k in ("tdir", "pack_dir") if not v.get(k)]
    if missing:
        raise ValueError(f"{f}: no {' and '.join(missing)} among its variables (the shear's template and packing "
                         "folders, analysis.jobs.shear_vars); rerun the shear with the pipeline")
    out = {k: float(v.get(k, param(k).default)) for k in ("dt", "g")}
    out["tdir"], out["pack_dir"] = Path(v["tdir"]), Path(v["pack_dir"])
    out["thickness"] = run_thickness(out["tdir"], out["pack_dir"])
    return out


def run_thickness(tdir: Path, pack_dir: Path) -> float:
    """The run's out-of-plane thickness t [m]: the template's info.in ``blk_t`` (what the decks used),
    else the packing's pack_info.csv."""
    from .units import thickness_from_info, thickness_from_pack_info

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
    files (sphere contacts, block pairs) and their snapshots (analysis/window.py)."""
    from .units import histogram_per_metre, histogram_thickness
    from .window import snapshot_files, step_displacement, window_histogram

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


def fig5_judgements(hists: dict, spec: dict, fast_speed: float) -> dict:
    """Finding 3 read from every (source, window) histogram of a run: the two-cloud test, the shares
    below the low speed and at >= fast_speed, and the stick part of the low-speed paper measure."""
    from .fig5 import band_fraction, energy_map, energy_share_above, judge_finding3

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
    """The "why the fast energy is where it is" numbers of a run (analysis/diagnostics.py)."""
    from . import diagnostics as D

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
    from .config import diagnostics_spec, findings_spec
    from .units import force_per_metre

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
        saw = M.sawtooth_index(ts["displacement"], ts["shear_force"], d0, d1, st["drop_threshold"], st["smooth_window"])
        out["sawtooth"] = saw.as_dict()
    except (KeyError, ValueError) as e:
        out["mean_shear_force"] = float("nan")
        out["sawtooth"] = None
        out.setdefault("problems", []).append(f"force metrics: {e}")
    out["mean_shear_force_per_m"] = out["mean_shear_force"] / thickness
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
        out["fig5"] = fig5_judgements(hists, spec, diag["fast_speed"])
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
    write_json(out, outdir / "run_metrics.json")
    return out


# ----------------------------------------------------------------------------- aggregate
def aggregate(run_dirs: list[str | Path], outdir: str | Path) -> None:
    """Concatenate the per-run tables: force.parquet, histogram.parquet, budget.csv, runs.csv."""
    import json

    outdir = Path(outdir)
    forces, hists, budgets, rows = [], [], [], []
    for d in map(Path, run_dirs):
        forces.append(read_table(d / "force.csv"))
        if (d / "histogram.csv").exists():
            hists.append(read_table(d / "histogram.csv"))
        b = read_table(d / "budget.csv")
        if len(b):
            budgets.append(b)
        m = json.loads((d / "run_metrics.json").read_text())
        rows.append(flatten_run_metrics(m))
    write_table(pd.concat(forces, ignore_index=True), outdir / "force.parquet")
    write_table(pd.concat(hists, ignore_index=True) if hists else pd.DataFrame(columns=ID_COLUMNS),
                outdir / "histogram.parquet")
    write_table(pd.concat(budgets, ignore_index=True) if budgets else pd.DataFrame(columns=ID_COLUMNS),
                outdir / "budget.csv")
    write_table(pd.DataFrame(rows), outdir / "runs.csv")


F3_COLUMNS = ("verdict", "lobe_ratio", "saddle_ratio", "separation", "slow_high_load", "share_below_low_speed",
              "share_fast", "stick_share_below_low_speed")


def flatten_run_metrics(m: dict) -> dict:
    row = {k: m.get(k, float("nan")) for k in ("case", "size", "seed", "thickness", "mean_shear_force",
                                                "mean_shear_force_per_m", "max_displacement", "simulated_time")}
    saw = m.get("sawtooth") or {}
    for k in ("n_drops", "drops_per_cm", "mean_drop_rel", "max_drop_rel", "sawtooth_index", "hf_fluctuation"):
        row[k] = saw.get(k, float("nan"))
    bi = (m.get("bimodality") or {})
    for key in ("e_paper.pp", "e_friction.pp"):
        b = bi.get(key) or {}
        p = key.replace(".", "_")
        for k in ("bimodal", "dip_depth", "peak_logv", "second_peak_logv", "gap_logv",
                  "fraction_below_gap", "fraction_above_gap"):
            row[f"{p}_{k}"] = b.get(k, float("nan"))
    fig5 = m.get("fig5") or {}
    key = m.get("finding3_judged")
    j = fig5.get(key) or {}
    for k in F3_COLUMNS:
        row[f"f3_{k}"] = j.get(k, float("nan"))
    for part in ("lobe", "partner"):
        for ax in ("logv", "logf"):
            row[f"f3_{part}_{ax}"] = (j.get(part) or {}).get(ax, float("nan"))
    for ax in ("logv", "logf"):
        row[f"f3_saddle_{ax}"] = (j.get("lobe") or {}).get(f"saddle_{ax}", float("nan"))
    w = j.get("window") or {}
    row["f3_source"] = j.get("source", "")
    row["f3_window"] = w.get("kind", "")
    row["f3_window_start"] = w.get("start", float("nan"))
    row["f3_window_end"] = w.get("end", float("nan"))
    row["f3_window_label"] = w.get("label", "")
    whole = fig5.get(f"{j.get('source', '')}.whole") or {}
    for k in ("verdict", "share_below_low_speed", "share_fast"):
        row[f"f3_whole_{k}"] = whole.get(k, float("nan"))
    dg = m.get("diagnostics") or {}
    for k in ("bump_spacing", "spectrum_peak", "spectrum_resolution", "bump_band_share", "viscous_share_window",
              "viscous_share_run", "startup_share"):
        row[f"diag_{k}"] = dg.get(k, float("nan"))
    su = dg.get("start_up") or {}
    for k in ("lid_drop", "lid_drop_total", "ke_peak", "ke_peak_displacement", "ke_at_window"):
        row[f"startup_{k}"] = su.get(k, float("nan"))
    bud = m.get("budget") or {}
    for k in ("work_in", "delta_stored", "dissipated", "closure_error", "closure_fraction"):
        row[f"budget_{k}"] = bud.get(k, float("nan"))
    hv = m.get("hist_vs_totals") or {}
    row["hist_vs_totals_rel_diff"] = hv.get("rel_diff", float("nan"))
    return row


# ----------------------------------------------------------------------------- findings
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
    :func:`analysis.config.findings_spec` (schema defaults where absent).
    """
    from .config import findings_spec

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
    for (size, seed), g in runs.groupby(["size", "seed"], sort=True):
        by = g.set_index("case")
        mf = {c: _f(v) for c, v in _col(by, "mean_shear_force_per_m", "mean_shear_force").items()}
        ratios = M.force_ratios(mf, numerator=ref, denominators=sp["compared"])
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
        out["groups"].append({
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
    out["intervals"] = finding_intervals(runs, sp)
    return out


def per_seed_samples(runs: pd.DataFrame, metric: str, cases: list[str], fill: float | None = None) -> dict[str, np.ndarray]:
    """case -> metric per seed, seeds that ran every one of ``cases`` only (paired)."""
    if metric not in runs.columns:
        return {}
    t = runs.pivot(index="seed", columns="case", values=metric)
    if not set(cases) <= set(t.columns):
        return {}
    t = t[cases].astype(float)
    if fill is not None:
        t = t.fillna(fill)
    t = t.dropna()
    return {c: t[c].to_numpy() for c in cases}


def finding_intervals(runs: pd.DataFrame, sp: dict) -> list[dict]:
    """Per block size: each finding's metric with its bootstrap interval over seeds (analysis/stats.py),
    and the verdict taken on the intervals. A run without a second cloud counts as lobe ratio 0 and
    saddle ratio 1 (no dip at all)."""
    from . import stats as S

    bs = sp["bootstrap"]
    level, nres, min_seeds = float(bs["level"]), int(bs["n_resamples"]), int(bs["min_seeds"])
    ref, comp, below, b2, b3, sim3 = (sp[k] for k in ("reference", "comparable_to", "well_below", "baseline2",
                                                       "baseline3", "similar3"))
    tc = sp["two_clouds"]
    force = "mean_shear_force_per_m" if "mean_shear_force_per_m" in runs.columns else "mean_shear_force"
    out = []
    for size, g in runs.groupby("size", sort=True):
        rng = np.random.default_rng(int(bs["rng_seed"]))
        boot = lambda s, stat: S.bootstrap_interval(s, stat, nres, level, rng) if s else None  # noqa: E731
        res: dict = {"size": size, "level": level, "min_seeds": min_seeds, "metrics": {}, "verdicts": {}}
        m = res["metrics"]
        fs = per_seed_samples(g, force, [ref, *sp["compared"]])
        fr = {c: boot(fs, S.ratio_of_means(ref, c)) for c in sp["compared"]}
        for c, iv in fr.items():
            m[f"force_ratio {ref}/{c}"] = iv.as_dict() if iv else None
        n = len(next(iter(fs.values()))) if fs else 0
        tol = float(sp["comparable_tolerance"])
        ok1 = None if not fs else bool(fr[comp].within(1 - tol, 1 + tol) and
                                       all(fr[c].within(-np.inf, sp["well_below_ratio"]) for c in below))
        res["verdicts"]["finding1"] = S.confident_verdict(ok1, n, min_seeds, level)
        ss = per_seed_samples(g, "sawtooth_index", [ref, b2])
        iv = boot(ss, S.ratio_of_means(ref, b2))
        m[f"sawtooth_ratio {ref}/{b2}"] = iv.as_dict() if iv else None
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
        iv_r = boot(sh, S.ratio_of_means(ref, b3))
        iv_d = boot(sh, S.log_distance_difference(ref, sim3, b3))
        m[f"share_ratio {ref}/{b3}"] = iv_r.as_dict() if iv_r else None
        m[f"log_distance_difference {ref}: {sim3} - {b3}"] = iv_d.as_dict() if iv_d else None
        ok_s = None if iv_r is None else bool(np.isfinite(iv_r.lo) and iv_r.lo > 1.0 and np.isfinite(iv_d.hi) and iv_d.hi < 0)
        res["verdicts"]["finding3_shares"] = S.confident_verdict(ok_s, iv_r.n_seeds if iv_r else 0, min_seeds, level)
        out.append(res)
    return out
