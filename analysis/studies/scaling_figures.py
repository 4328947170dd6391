"""The scaling report's figures (issue 16, docs/scaling.md): each metric of the long table of
:func:`analysis.studies.scaling_report.scaling_table` against block size and against the number of
blocks, one line per series. Draw only: the numbers are the report's."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..setup.config import case_style
from ..setup.specs import findings_spec
from ..tables.findings import force_ratio_key, sawtooth_ratio_key

SERIES_LABELS = {"reference": "paper scale", "block": "bigger blocks, 0.02 m/s",
                 "block_speed": "bigger blocks, speed x size", "box": "more blocks (bigger box)"}


def _series_xy(table: pd.DataFrame, metric: str, axis: str) -> dict[str, pd.DataFrame]:
    """series -> rows of ``metric`` sorted by the x of ``axis`` (block_height or blocks); the paper-scale
    point joins every series."""
    t = table[table["metric"] == metric]
    ref = t[t["series"] == "reference"]
    keep = ("block", "block_speed") if axis == "block_height" else ("box",)
    return {s: pd.concat([ref, t[t["series"] == s]]).sort_values(axis) for s in keep if (t["series"] == s).any()}


SERIES_STYLE = {"block": "-", "block_speed": "--", "box": ":"}


def plot_metric(ax, table: pd.DataFrame, metrics: list[tuple[str, str, dict]], axis: str, ylabel: str,
                ref_lines: list[tuple[float, str]] = (), spread: str = "interval") -> None:
    """Each (metric, label, style) against ``axis``: point with its interval (lo-hi) or +-std."""
    for metric, label, st in metrics:
        for s, d in _series_xy(table, metric, axis).items():
            if d.empty:
                continue
            y = d["point"].to_numpy(float)
            if spread == "std":
                err = np.nan_to_num(d["std"].to_numpy(float))
                yerr = np.vstack([err, err])
            else:
                yerr = np.vstack([y - d["lo"].to_numpy(float), d["hi"].to_numpy(float) - y])
                yerr = np.nan_to_num(np.clip(yerr, 0, None))
            ax.errorbar(d[axis], y, yerr=yerr, ls=SERIES_STYLE.get(s, "-"), color=st.get("color"),
                        marker=st.get("marker", "o"), capsize=3,
                        label=f"{label} ({SERIES_LABELS[s]})")
    for y, lab in ref_lines:
        ax.axhline(y, color="grey", lw=0.8, ls="-.")
        ax.annotate(lab, (1.0, y), xycoords=("axes fraction", "data"), ha="right", va="bottom", fontsize=7, color="grey")
    ax.set_xscale("log")
    ax.set_xlabel("block long side [m]" if axis == "block_height" else "blocks in the box")
    ax.set_ylabel(ylabel)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6)


def figure(table: pd.DataFrame, metrics, ylabel: str, path: Path, title: str, ref_lines=(), spread="interval",
           logy: bool = False) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, axis in zip(axes, ("block_height", "blocks")):
        plot_metric(ax, table, metrics, axis, ylabel, ref_lines, spread)
        if logy:
            ax.set_yscale("log")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def draw_figures(table: pd.DataFrame, points: list[dict], any_cfg: dict, out: Path) -> dict[str, str]:
    """The report's figures into ``out`` (fig_*.png): {figure key: file name}; none if nothing ran."""
    sp = findings_spec(any_cfg)
    ref, b2, b3, sim3 = sp["reference"], sp["baseline2"], sp["baseline3"], sp["similar3"]
    st = lambda c, **kw: {**case_style(any_cfg, c), **kw}  # noqa: E731
    figs = {}
    if not table.empty:
        tol, wb = sp["comparable_tolerance"], sp["well_below_ratio"]
        specs = {
            "fig_force_ratio": ([(force_ratio_key(ref, c), f"{ref}/{c}", st(c)) for c in sp["compared"]],
                                "mean shear force ratio", "Finding 1: force ratios (95 % intervals over seeds)",
                                [(1 - tol, f"1 - {tol:g}"), (1 + tol, f"1 + {tol:g}"), (wb, f"well below: {wb:g}")], "interval", False),
            "fig_sawtooth": ([(sawtooth_ratio_key(ref, b2), f"{ref}/{b2}", st(ref))], "sawtooth index ratio",
                             "Finding 2: sawtooth index ratio", [(1.0, "1")], "interval", False),
            "fig_two_clouds": ([(f"lobe_ratio {c}", f"lobe {c}", st(c)) for c in (ref, b3, sim3)]
                               + [(f"saddle_ratio {c}", f"saddle {c}", st(c, marker="x")) for c in (ref, b3, sim3)],
                               "ratio", "Finding 3: lobe ratio (lobe >= 0.01) and saddle ratio (<= 0.8)",
                               [(0.01, "min lobe"), (0.8, "max saddle")], "interval", True),
            "fig_low_speed": ([(f"share_below_low_speed {c}", c, st(c)) for c in (ref, b3, sim3)],
                              f"energy share below {sp['low_speed']:g} m/s", "Low-speed energy share", [], "interval", True),
            "fig_tau": ([(f"tau_over_sigma_n {c}", c, st(c)) for c in any_cfg["cases"]], "τ/σn (lid)",
                        "Mean shear strength τ/σn (mean ± std over seeds)", [], "std", False),
        }
        for key, (metrics, ylabel, title, lines, spread, logy) in specs.items():
            figure(table, metrics, ylabel, out / f"{key}.png", title, lines, spread, logy)
            figs[key] = f"{key}.png"
        cost = pd.DataFrame([{"name": p["name"], "series": p["series"], "metric": "block_steps_per_s",
                              "point": p["cost"]["block_steps_per_s"], "lo": float("nan"), "hi": float("nan"),
                              "blocks": p["cost"]["blocks"], "block_height": p["block_height"]}
                             for p in points if p.get("cost")])
        if not cost.empty:
            figure(cost, [("block_steps_per_s", "block-steps per wall s", {"color": "black"})], "block-steps / s",
                   out / "fig_cost.png", "Cost: measured block-steps per wall second (median over runs)")
            figs["fig_cost"] = "fig_cost.png"
    return figs
