"""The shape study (docs/shape.md) in one command: for each block model of config/shape/ (or those
named), the campaign of config/shape.yaml + config/shape/<model>.yaml (Snakemake, one job at a time,
nice 10), the roughness drag tests of the model's template (inputs/roughness/drag.in, one at a time,
nice 10), then the report results/shape/report.md (analysis/studies/shape_report.py).

    .venv/bin/python tools/shape_study.py                    # everything (skips what is done)
    .venv/bin/python tools/shape_study.py --models clump smooth --report-only
    .venv/bin/python tools/shape_study.py --campaign /work/main/results   # + the campaign's drops test

A new block model is a file config/shape/<name>.yaml (its `results` root and block_sizes.<size>; a
non-clump model names its `block_model`, whose drag-test include is inputs/roughness/model_<model>.in).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.studies import shape_report as SR  # noqa: E402
from analysis.setup.checks import check_config  # noqa: E402
from analysis.setup.config import engine_binary  # noqa: E402

# the drag tests of every model: (bed, mu); free blocks need friction to stay in place (at mu = 0 the
# pressed bed blocks are squeezed out of the row)
DRAGS = [("fixed", 0.0), ("fixed", 0.1), ("fixed", 0.4), ("fixed", 0.7), ("free", 0.1), ("free", 0.4), ("free", 0.7),
         ("none", 0.4)]   # none: the flat floor, the control of the measurement


def load(path: Path) -> dict:
    return yaml.safe_load(path.read_text()) or {}


def model_config(name: str) -> dict:
    cfg = SR.variant_config(load(ROOT / "config.yaml"), load(ROOT / "config" / "shape.yaml"),
                            load(ROOT / "config" / "shape" / f"{name}.yaml"))
    check_config(cfg)
    return cfg


def run_campaign(name: str, cfg: dict, cores: int, seeds: list[int] | None = None) -> None:
    target = f"{cfg['results']}/metrics/findings.json"
    cmd = ["nice", "-n", "10", str(Path(sys.executable).with_name("snakemake")), "--cores", str(cores),
           "--configfile", "config/shape.yaml", f"config/shape/{name}.yaml"]
    if seeds:   # one more config file (Snakemake's --config would pass the seeds as strings)
        over = ROOT / "results" / "shape" / f"seeds_{'-'.join(map(str, seeds))}.yaml"
        over.parent.mkdir(parents=True, exist_ok=True)
        over.write_text(yaml.safe_dump({"seeds": list(seeds)}))
        cmd.append(str(over.relative_to(ROOT)))
    cmd += ["--", target]
    print("[shape]", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=ROOT, check=True)


def run_drags(name: str, cfg: dict, size: str, rough_root: Path, drags=DRAGS) -> None:
    tdir = Path(cfg["results"]) / "templates" / size
    if not (ROOT / tdir / "info.in").exists():
        subprocess.run([str(Path(sys.executable).with_name("snakemake")), "--cores", "1", "--configfile",
                        "config/shape.yaml", f"config/shape/{name}.yaml", "--", str(tdir / "templates.in")],
                       cwd=ROOT, check=True)
    model = SR.block_model_of(cfg, size)
    dt = cfg["block_sizes"][size]["dt"]
    for bed, mu in drags:
        out = rough_root / size / name / bed / f"mu{mu:g}"
        if (ROOT / out / "DONE").exists():
            continue
        cmd = ["nice", "-n", "10", str(ROOT / engine_binary(cfg, size)), "-in", "inputs/roughness/drag.in",
               "-var", "block_model", model, "-var", "tdir", str(tdir), "-var", "bed", bed, "-var", "mu", f"{mu:g}",
               "-var", "dt", f"{dt:g}", "-var", "out_dir", str(out), "-log", "none"]
        print("[shape]", " ".join(cmd), flush=True)
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--models", nargs="+", default=sorted(f.stem for f in (ROOT / "config" / "shape").glob("*.yaml")))
    p.add_argument("--size", default="large")
    p.add_argument("--cores", type=int, default=1, help="Snakemake cores (default 1: one engine job at a time)")
    p.add_argument("--roughness-root", default="results/roughness")
    p.add_argument("--campaign", default=None, help="a campaign root (e.g. results): its drops' bump-period test too")
    p.add_argument("--report-only", action="store_true", help="only (re)write the report from what has run")
    p.add_argument("--no-campaign", action="store_true", help="run the drag tests and the report, not the campaigns")
    p.add_argument("--seeds", type=int, nargs="+", default=None,
                   help="run the campaigns for these seeds only (default: config/shape.yaml's); the findings "
                        "then cover these")
    p.add_argument("--drags", nargs="+", default=None, metavar="BED:MU",
                   help="only these drag tests, e.g. fixed:0 free:0.4 (default: all of DRAGS)")
    p.add_argument("--results", nargs="+", default=[], metavar="MODEL=ROOT",
                   help="read MODEL's campaign from ROOT instead of its own root (e.g. clump=results: the "
                        "campaign's large-block runs are the clump model's, same config)")
    p.add_argument("--out", default="results/shape/report.md")
    a = p.parse_args(argv)
    rough = Path(a.roughness_root)
    cfgs = {m: model_config(m) for m in a.models}
    if not a.report_only:
        drags = [(b, float(x)) for b, x in (d.split(":") for d in a.drags)] if a.drags else DRAGS
        for m, cfg in cfgs.items():
            run_drags(m, cfg, a.size, rough, drags)
            if not a.no_campaign:
                run_campaign(m, cfg, a.cores, a.seeds)
    roots = {m: str(ROOT / cfg["results"]) for m, cfg in cfgs.items()}
    roots.update({k: str(ROOT / v) for k, v in (r.split("=", 1) for r in a.results)})
    models = {m: SR.collect(cfg | {"results": roots[m]}, m, a.size, ROOT / rough) for m, cfg in cfgs.items()}
    camp = []
    if a.campaign:
        base = load(ROOT / "config.yaml") | {"results": a.campaign}
        for size in base["sizes"]:
            period = SR.bump_period(base, size)
            camp.append({"label": f"campaign {a.campaign}, {size} blocks", "period": period,
                         "rows": SR.alignment_rows(Path(a.campaign), base, size, period)})
    md = SR.build_markdown(models, a.size, camp)
    SR.write_report(md, ROOT / a.out)
    summary = {m: {"roughness": v["roughness"], "findings_intervals": (v["findings"] or {}).get("intervals")}
               for m, v in models.items()}
    (ROOT / a.out).with_suffix(".json").write_text(json.dumps(summary, indent=1, default=str))
    print(f"[shape] wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
