#!/usr/bin/env python3
"""Write config/scaling/*.yaml from the scale rules of analysis/studies/scaling.py (docs/scaling.md).

    .venv/bin/python tools/make_scaling_configs.py            # (re)write the files
    .venv/bin/python tools/make_scaling_configs.py --check    # exit 1 if a file differs from the rules

tests/test_scaling.py runs the check, so a hand edit of a file or of a rule that is not carried over fails.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from analysis.setup.config import merge_configs  # noqa: E402
from analysis.studies.scaling import scaled_config  # noqa: E402

# name: (series, block factor, box factor, speed factor, seeds or None = the base's, extra keys, comment)
VARIANTS = {
    "s1": ("reference", 1, 1, 1, None, {}, "the paper's geometry and loading (the scale-1 point of every series)"),
    "block5": ("block", 5, 1, 1, None, {}, "blocks 20 x 30 cm in a 3 x 2 m box, 0.02 m/s"),
    "block25": ("block", 25, 1, 1, None, {}, "blocks 1 x 1.5 m (metre scale) in a 15 x 10 m box, 0.02 m/s"),
    "block5v": ("block_speed", 5, 1, 5, None, {}, "blocks x5 sheared at 0.1 m/s (speed scaled with size)"),
    "block25v": ("block_speed", 25, 1, 25, None, {}, "blocks x25 sheared at 0.5 m/s (speed scaled with size)"),
    "box2": ("box", 1, 2, 1, [1, 2], {}, "the paper's blocks in a 1.2 x 0.8 m box (about 4x the blocks)"),
    "box4": ("box", 1, 4, 1, [1, 2], {"resources": {"shear": {"runtime": 720, "mem_mb": 4000},
                                                     "pack": {"runtime": 120, "mem_mb": 4000}}},
             "the paper's blocks in a 2.4 x 1.6 m box (about 16x the blocks): through SLURM, docs/scaling.md"),
}
# the block series scale sigma_n with rho g H (docs/scaling.md); the box series keep the paper's sigma_n
# (issue 16: "the same blocks in boxes of 2x and 4x the paper's L and H ... at the same sigma_n")
LOAD = {"reference": "lithostatic", "block": "lithostatic", "block_speed": "lithostatic", "box": "constant"}


def variant(base: dict, name: str) -> dict:
    series, sb, sl, sv, seeds, extra, _ = VARIANTS[name]
    out = scaled_config(base, block=sb, box=sl, speed=sv, load=LOAD[series])
    out["scaling"]["series"] = series
    out["results"] = f"results/scaling/{name}"
    if seeds is not None:
        out["seeds"] = seeds
    return merge_configs(out, extra)


def render(base: dict, name: str) -> str:
    comment = VARIANTS[name][-1]
    head = (f"# Scaling variant {name}: {comment}.\n"
            f"# Written by tools/make_scaling_configs.py from analysis/studies/scaling.py's rules (do not edit by hand):\n"
            f"#   .venv/bin/snakemake --cores 2 --configfile config/scaling.yaml config/scaling/{name}.yaml\n")
    return head + yaml.safe_dump(variant(base, name), sort_keys=False, default_flow_style=None, width=100)


def base_config() -> dict:
    with open(REPO / "config.yaml") as fh:
        cfg = yaml.safe_load(fh)
    with open(REPO / "config" / "scaling.yaml") as fh:
        return merge_configs(cfg, yaml.safe_load(fh))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 on a difference")
    args = ap.parse_args(argv)
    base = base_config()
    bad = []
    for name in VARIANTS:
        path = REPO / "config" / "scaling" / f"{name}.yaml"
        text = render(base, name)
        if args.check:
            if not path.exists() or path.read_text() != text:
                bad.append(str(path.relative_to(REPO)))
        else:
            path.write_text(text)
    if bad:
        print("differ from the scale rules (rerun tools/make_scaling_configs.py): " + ", ".join(bad), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
