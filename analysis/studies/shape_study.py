"""The shape study's report command (the rule shape_report, workflow/rules/shape.smk; ``iceshear shape-report``):
every block model's campaign and drag tests (:func:`analysis.studies.shape_report.collect`), optionally a
campaign root's drops against the bump period, stamped, with the study's CPU time -> report.{md,html} and a
JSON summary."""
from __future__ import annotations

import json
from pathlib import Path

from ..readers.io import write_json, write_text
from ..report.markdown import markdown_to_html
from ..report.stamp import benchmark_cost, cost_lines, stamp_lines
from . import shape_report as SR


def campaign_alignment(config: dict, root: str) -> list[dict]:
    """The drops of a campaign root (the configuration ``config`` with ``results`` = ``root``) against the bump
    period, per block size."""
    base = {**config, "results": root}
    return [{"label": f"campaign {root}, {size} blocks", "period": SR.bump_period(base, size),
             "rows": SR.alignment_rows(Path(root), base, size, SR.bump_period(base, size))} for size in base["sizes"]]


def write_study_report(cfgs: dict[str, dict], size: str, roughness_root: Path, stamp: dict, bench: list[str],
                       md_path: Path, html_path: Path, json_path: Path, campaign: str | None = None) -> dict:
    """Collect every model (``cfgs``: model -> its configuration), word the report (stamp first, cost last) and
    write it; returns the JSON summary (per model: roughness rows, the findings' intervals)."""
    models = {m: SR.collect(cfg, m, size, Path(roughness_root)) for m, cfg in cfgs.items()}
    camp = campaign_alignment(next(iter(cfgs.values())), campaign) if campaign else []
    md = SR.build_markdown(models, size, camp).split("\n")
    kinds = [(f"{m}: {k}", f"/{m}/benchmarks/{k}/") for m in cfgs for k in ("pack", "shear")]
    kinds += [(f"{m}: drag tests", f"/benchmarks/drag/{size}/{m}/") for m in cfgs]
    md = md[:2] + stamp_lines(stamp) + md[2:] + [""] + cost_lines(benchmark_cost(bench) if bench else None, kinds)
    text = "\n".join(md) + "\n"
    write_text(text, md_path)
    write_text(markdown_to_html(text, "iceshear: shape study"), html_path)
    summary = {"stamp": stamp,
               "models": {m: {"roughness": v["roughness"], "findings_intervals": (v["findings"] or {}).get("intervals")}
                          for m, v in models.items()}}
    write_json(json.loads(json.dumps(summary, default=str)), json_path)
    return summary
