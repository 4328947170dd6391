"""The paper's figures from the tidy tables (PNG + PDF + a JSON sidecar describing the panels).

The sidecar (``<fig>.json``) is built from the matplotlib objects after drawing: for each panel its
title, status ('ok' or 'not run') and the lines/images actually on it, so tests can check the
figure without looking at pixels.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from ..measures.friction import friction_coefficient  # noqa: E402
from ..measures.rate_state import RateState  # noqa: E402
from ..measures.two_clouds import energy_map, judge_finding3, smoothed_density  # noqa: E402
from ..readers.io import atomic_path, first_last_snapshots, write_json  # noqa: E402
from ..setup.config import case_params, case_style  # noqa: E402
from ..setup.specs import findings_spec, fig4_panels  # noqa: E402
from ..tables.per_run import SOURCE_LABELS, judged_selection  # noqa: E402

NOT_RUN = "not run"


def _save(fig, prefix: str | Path, panels: list[dict], extra: dict | None = None) -> None:
    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        with atomic_path(prefix.with_suffix(f".{ext}")) as tmp:
            fig.savefig(tmp, format=ext, dpi=150, bbox_inches="tight")
    write_json({"figure": prefix.name, "panels": panels, **(extra or {})}, prefix.with_suffix(".json"))
    plt.close(fig)


def _describe_axes(ax, status: str, **meta) -> dict:
    lines = []
    for ln in ax.get_lines():
        lab = ln.get_label()
        if lab.startswith("_"):
            continue
        lines.append({"label": lab, "color": mcolors.to_hex(ln.get_color()), "marker": str(ln.get_marker()),
                      "n_points": int(len(ln.get_xdata()))})
    return {"title": ax.get_title(), "status": status, "lines": lines, "n_images": len(ax.collections),
            "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(), **meta}


def _not_run(ax, what: str) -> None:
    ax.text(0.5, 0.5, f"{what}\n{NOT_RUN}", ha="center", va="center", transform=ax.transAxes,
            fontsize=11, color="0.4")
    ax.set_xticks([])
    ax.set_yticks([])


# ----------------------------------------------------------------------------- Fig 1
def fig1_friction_law(config: dict, prefix: str | Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    v = np.logspace(-8, 0, 400)
    for case in config["cases"]:
        p = case_params(config, case)
        st = case_style(config, case)
        if p["law"] == "constant":
            ax.axhline(p["mu_slow"], color=st["color"], ls="--", label=st["label"])
        elif p["law"] == "rate_state":
            # memory: no single mu(v); its steady state (regularised), the curve the law relaxes to
            rs = p["rs"]
            law = RateState(mu0=rs["mu0"], a=rs["A"], b=rs["B"], v0=rs["V0"], dc=rs["Dc"], tc=rs["t_c"])
            ax.plot(v, law.mu_ss(v), color=st["color"], lw=2, ls="-.", label=st["label"] + " (steady state)")
        else:
            ax.plot(v, friction_coefficient(v, p["mu_slow"], p["mu_fast"], p["v_low"], p["v_high"]),
                    color=st["color"], lw=2, label=st["label"])
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed v [m/s]")
    ax.set_ylabel("friction coefficient μ [-]")
    ax.set_ylim(0, 1.6 if any(case_params(config, c)["law"] == "rate_state" for c in config["cases"]) else 0.8)
    ax.set_title("Friction law (eq. 1) and constant cases")
    ax.legend(loc="lower left", fontsize=8)
    # constant lines are drawn with axhline: describe them too
    _save(fig, prefix, [_describe_axes(ax, "ok")])


# ----------------------------------------------------------------------------- Fig 2
def superquadric_outline(x: float, y: float, hx: float, hy: float, n: float, theta: float,
                         npts: int = 96) -> np.ndarray:
    """In-plane outline of a superquadric block (|u/hx|^n + |v/hy|^n = 1 in its body frame, turned by
    theta about z, centred at x, y): an (npts, 2) polygon [m]."""
    t = np.linspace(0.0, 2.0 * np.pi, npts, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    u = hx * np.sign(c) * np.abs(c) ** (2.0 / n)
    v = hy * np.sign(s) * np.abs(s) ** (2.0 / n)
    ct, st = np.cos(theta), np.sin(theta)
    return np.column_stack([x + ct * u - st * v, y + st * u + ct * v])


def _draw_specimen(ax, snap, box: dict, disp: float, lid_y: float | None, title: str) -> None:
    step, atoms, bounds = snap
    cmap = plt.get_cmap("tab20")
    if "shapex" in atoms:
        # superquadric blocks (docs/superquadric.md): their outlines, coloured by atom id
        theta = 2.0 * np.arctan2(atoms["quat4"].to_numpy(float), atoms["quat1"].to_numpy(float))
        polys = [Polygon(superquadric_outline(x, y, hx, hy, n, th)) for x, y, hx, hy, n, th in
                 zip(atoms["x"], atoms["y"], atoms["shapex"], atoms["shapey"], atoms["blockiness2"], theta)]
        colors = [cmap(int(i) % 20) for i in atoms["id"]]
        ax.add_collection(PatchCollection(polys, facecolor=colors, edgecolor="k", linewidths=0.2))
    else:
        r = atoms["radius"].to_numpy(float) if "radius" in atoms else np.full(len(atoms), 0.005)
        mol = atoms["mol"].to_numpy() if "mol" in atoms else np.zeros(len(atoms))
        circles = [Circle((x, y), rr) for x, y, rr in zip(atoms["x"], atoms["y"], r)]
        colors = [cmap(int(m) % 20) for m in mol]
        ax.add_collection(PatchCollection(circles, facecolor=colors, edgecolor="k", linewidths=0.2))
    L, H = box["length"], box["height"]
    x0, y0 = box.get("x0", 0.0), box.get("y0", 0.0)
    ax.add_patch(Rectangle((x0, y0), L, H / 2, fill=False, lw=1.5, color="k"))
    ax.add_patch(Rectangle((x0 + disp, y0 + H / 2), L, H / 2 + 0.05 * H, fill=False, lw=1.5, color="0.3"))
    if lid_y is not None and np.isfinite(lid_y):
        ax.plot([x0 + disp, x0 + disp + L], [lid_y, lid_y], color="tab:brown", lw=3, label="lid")
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.05 * L, x0 + 1.2 * L)
    ax.set_ylim(y0 - 0.05 * H, y0 + 1.25 * H)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def fig2_specimens(config: dict, specimens: list[dict], prefix: str | Path) -> None:
    """specimens: [{size, seed, case, rundir, force (DataFrame or None), geometry (dict or None)}]."""
    fig, axes = plt.subplots(len(specimens), 2, figsize=(9, 4.2 * len(specimens)), squeeze=False, layout="constrained")
    panels = []
    for row, sp in zip(axes, specimens):
        snaps = first_last_snapshots(Path(sp["rundir"]) / "dump") if sp.get("rundir") else None
        for k, (ax, label) in enumerate(zip(row, ("initial", "final"))):
            title = f"{sp['size']} blocks, seed {sp['seed']}, {sp['case']}: {label}"
            if snaps is None:
                ax.set_title(title, fontsize=9)
                _not_run(ax, f"{sp['size']} blocks")
                panels.append({"title": title, "status": NOT_RUN, "size": sp["size"], "state": label})
                continue
            force = sp.get("force")
            disp, lid = 0.0, None
            if force is not None and len(force):
                rec = force.iloc[0 if k == 0 else -1]
                disp = float(rec.get("displacement", 0.0))
                lid = float(rec["lid_y"]) if "lid_y" in rec else None
            geo = sp.get("geometry") or {"length": config["box"]["length"], "height": config["box"]["target_height"]}
            _draw_specimen(ax, snaps[k], geo, disp, lid, title)
            panels.append({"title": title, "status": "ok", "size": sp["size"], "state": label,
                           "n_spheres": int(len(snaps[k][1])), "timestep": int(snaps[k][0])})
    _save(fig, prefix, panels)


# ----------------------------------------------------------------------------- Fig 4
def fig4_force(force: pd.DataFrame, config: dict, prefix: str | Path, layout=None) -> None:
    """One panel per (size, seed): ``layout``, by default analysis.setup.specs.fig4_panels (the paper's
    layout from config, then every size x seed of the campaign not in it)."""
    layout = list(layout if layout is not None else fig4_panels(config))
    ncol = 2 if len(layout) <= 4 else 3
    nrow = max(1, int(np.ceil(len(layout) / ncol)))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5 * ncol, 3.75 * nrow), squeeze=False, layout="constrained")
    for ax in axes.flat[len(layout):]:
        ax.set_visible(False)
    dmax = config["loading"]["displacement"]
    panels = []
    letters = [chr(ord("a") + i) if i < 26 else str(i + 1) for i in range(len(layout))]
    for ax, (size, seed), letter in zip(axes.flat, layout, letters):
        title = f"({letter}) {size} blocks, seed {seed}"
        ax.set_title(title, fontsize=10)
        sub = force[(force["size"] == size) & (force["seed"] == seed)] if len(force) else force
        if sub is None or not len(sub):
            _not_run(ax, f"{size} blocks, seed {seed}")
            panels.append({"title": title, "status": NOT_RUN, "size": size, "seed": seed, "lines": []})
            continue
        for case in config["cases"]:
            c = sub[sub["case"] == case].sort_values("displacement")
            if not len(c):
                continue
            st = case_style(config, case)
            every = max(1, len(c) // 25)
            ax.plot(c["displacement"], c[force_col(c)], color=st["color"], marker=st["marker"],
                    markevery=every, ms=4, lw=0.8, mfc="none", label=st["label"])
        ax.set_xlim(0, dmax)
        ax.set_xlabel("displacement [m]")
        ax.set_ylabel("shear force [N/m]" if force_col(sub) == "shear_force_per_m" else "shear force [N per model thickness]")
        ax.legend(fontsize=7, loc="best")
        panels.append(_describe_axes(ax, "ok", size=size, seed=seed))
    per_m = len(force) and force_col(force) == "shear_force_per_m"
    fig.suptitle("Shear force vs displacement, " + ("per metre of out-of-plane thickness [N/m]" if per_m
                 else "per out-of-plane thickness of the model"), fontsize=10)
    _save(fig, prefix, panels, {"force_unit": "N/m" if per_m else "N"})


def force_col(force: pd.DataFrame) -> str:
    """The shear-force column to draw: per metre when the per-run tables have it."""
    return "shear_force_per_m" if "shear_force_per_m" in force.columns else "shear_force"


# ----------------------------------------------------------------------------- Fig 5
PAPER_CLOUDS = ((-4.0, 2.0), (-2.0, 1.0))   # the paper's cloud centres {v = 1e-4, F = 1e2}, {1e-2, 1e1} (m/s, N/m)


def fig5_panel(rows: pd.DataFrame, measure: str, judgement: dict | None, sigma: float | None) -> dict:
    """What one Fig. 5 panel shows, from one run's per-metre histogram rows (block-block ``pp``, finite
    bins): the energy grid, the smoothed density (sigma decades) and the judgement of finding 3
    drawn on it. Pure: no drawing."""
    ve, fe, z = grid_2d(rows, measure)
    out = {"ve": ve, "fe": fe, "z": z, "judgement": judgement, "smooth": None}
    if sigma:
        m = energy_map(rows, measure)
        out["smooth"] = (m.logv_centres, m.logf_centres, smoothed_density(m, sigma).T)
    return out


def _fig5_markers(ax, j: dict | None, smooth) -> None:
    for k, (lv, lf) in enumerate(PAPER_CLOUDS):
        ax.plot([lv], [lf], ls="none", marker="+", ms=12, mew=2, color="red",
                label="paper's cloud centres" if k == 0 else "_nolegend_")
    if not j:
        return
    peaks = j.get("peaks") or []
    if peaks:
        ax.plot([p["logv"] for p in peaks], [p["logf"] for p in peaks], ls="none", marker="o", ms=6, mfc="none",
                mec="tab:blue", label="smoothed-map peaks")
    lobe = j.get("lobe")
    if lobe:
        ax.plot([lobe["logv"], j["partner"]["logv"]], [lobe["logf"], j["partner"]["logf"]], ls="none", marker="o",
                ms=7, color="tab:orange", label="the two clouds tested")
        ax.plot([lobe["saddle_logv"]], [lobe["saddle_logf"]], ls="none", marker="x", ms=9, mew=2, color="magenta",
                label=f"saddle ({j['saddle_ratio']:.2f} of the lobe)")
        if smooth is not None:
            cv, cf, dens = smooth
            if np.nanmax(dens) > lobe["saddle"] > 0:
                ax.contour(cv, cf, dens, levels=[lobe["saddle"]], colors="magenta", linewidths=0.8, linestyles=":")


def fig5_maps(panels: list[dict], prefix: str | Path, title: str, cbar_label: str, extra: dict) -> None:
    """Draw Fig. 5 panels (dicts with 'title', 'status', and for 'ok' panels the output of
    :func:`fig5_panel` plus 'meta' for the sidecar): log-scale energy per bin over log v and log F."""
    ncol = 2
    nrow = max(1, int(np.ceil(len(panels) / ncol)))
    fig, axes = plt.subplots(nrow, ncol, figsize=(10, 4.4 * nrow), squeeze=False, layout="constrained")
    vals = np.concatenate([p["z"][p["z"] > 0] for p in panels if p["status"] == "ok"] or [np.zeros(0)])
    vmax = float(vals.max()) if vals.size else 1.0
    vmin = max(float(vals.min()) if vals.size else 1e-12, vmax * 1e-6)
    norm = mcolors.LogNorm(vmin=vmin, vmax=max(vmax, vmin * 10))
    described, mappable = [], None
    for ax, p in zip(axes.flat, panels):
        ax.set_title(p["title"], fontsize=9)
        if p["status"] != "ok":
            _not_run(ax, p.get("what", p["title"]))
            described.append({"title": p["title"], "status": p["status"], **p.get("meta", {})})
            continue
        z = np.ma.masked_less_equal(p["z"], 0.0)      # white = no events
        mappable = ax.pcolormesh(p["ve"], p["fe"], z, cmap="Greys", norm=norm, shading="flat")
        _fig5_markers(ax, p.get("judgement"), p.get("smooth"))
        ax.set_xlim(-9, 0)
        ax.set_xlabel("log10 slip rate v [m/s]")
        ax.set_ylabel("log10 tangential force F [N/m]")
        ax.legend(fontsize=6, loc="upper left")
        described.append(_describe_axes(ax, "ok", nonempty_bins=int((~z.mask).sum()) if np.ma.isMaskedArray(z)
                                        else int(z.size), total_energy=float(p["z"].sum()), **p.get("meta", {})))
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    if mappable is not None:
        fig.colorbar(mappable, ax=axes.ravel().tolist(), label=cbar_label)
    fig.suptitle(title, fontsize=10)
    _save(fig, prefix, described, extra)


def grid_2d(df: pd.DataFrame, measure: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Regular (logv, logf) grid of the histogram rows (finite bins only), summing duplicates.

    Returns (v_edges, f_edges, z) with z[if, iv]; bins absent from the file are 0.
    """
    def axis(name):
        lo, hi = df[f"{name}_lo"].to_numpy(float), df[f"{name}_hi"].to_numpy(float)
        w = np.min(hi - lo)
        start = lo.min()
        n = int(round((hi.max() - start) / w))
        idx = np.clip(np.round((lo - start) / w).astype(int), 0, n - 1)
        return start + w * np.arange(n + 1), idx, n

    ve, iv, nv = axis("logv")
    fe, jf, nf = axis("logf")
    z = np.zeros((nf, nv))
    np.add.at(z, (jf, iv), df[measure].to_numpy(float))
    return ve, fe, z


# ----------------------------------------------------------------------------- Fig 5 panels (pure)
WINDOW_TITLES = {"steady": "steady window", "whole": "whole run"}


def fig5_panels_for(hist: pd.DataFrame, config: dict, measure: str, window: str = "judged",
                    judge: bool = True) -> list[dict]:
    """One panel per case of the campaign for the Fig. 5 size and seed: the histogram finding 3 is
    judged on (block pairs if present, else sphere contacts; ``window`` 'judged' = the steady window
    if present, or 'whole'), with the judgement of finding 3 when ``judge``."""
    sp = findings_spec(config)
    an = config["analysis"]
    size, seed = an["fig5_size"], int(an["fig5_seed"])
    panels = []
    for case in config["cases"]:
        lab = case_style(config, case)["label"]
        rows = hist[(hist["size"] == size) & (hist["seed"] == seed) & (hist["case"] == case)] if len(hist) else hist
        if not len(rows) or measure not in rows.columns:
            what = lab if not len(rows) else f"{lab}: no {measure} column"
            panels.append({"title": f"{lab} ({size} blocks, seed {seed})", "what": what,
                           "status": NOT_RUN if not len(rows) else "no data", "meta": {"case": case}})
            continue
        avail = set(map(tuple, rows[["source", "window"]].drop_duplicates().to_numpy()))
        src, win = judged_selection(avail)
        win = win if window == "judged" else window
        sel = rows[(rows["source"] == src) & (rows["window"] == win) & (rows["contact"] == "pp") & (~rows["overflow"])]
        j = judge_finding3(energy_map(sel, measure), sp["two_clouds"], sp["rebin"], sp["low_speed"]) if judge else None
        p = fig5_panel(sel, measure, j, sp["two_clouds"]["sigma"] if judge else None)
        title = f"{lab}: {SOURCE_LABELS[src]}, {WINDOW_TITLES[win]}" + (f" — two clouds: {j['verdict']}" if j else "")
        p.update({"title": title, "status": "ok",
                  "meta": {"case": case, "source": src, "window": win, "measure": measure,
                           **({"judged": {k: j[k] for k in ("verdict", "lobe_ratio", "saddle_ratio", "separation",
                                                             "lobe", "partner", "share_below_low_speed")}} if j else {})}})
        panels.append(p)
    return panels
