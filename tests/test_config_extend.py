"""A new block size and a new friction case by config alone (issue 9): an extra --configfile over
config/ci.yaml defines block size ``tiny`` (1 x 1.5 cm, its own time step) and the constant case
``mu0.25``, runs the CI DAG with them only (sizes: [tiny]) on the real engine in a copy of the work
tree, and checks that the size and the case reach the templates, the runs, the metrics, the figures
and the report. Nothing outside the config file is edited. Marked ``campaign`` (a few minutes)."""
import json
import subprocess

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.setup.checks import check_config
from analysis.setup.config import merge_configs, stable_dt
from test_pipeline import ROOT, SNAKEMAKE, _decks_present, copy_tree, needs_engine, needs_snakemake

EXTRA = {
    "block_sizes": {"tiny": {"width": 0.01, "height": 0.015, "resolution": 2, "ratio": 2, "dt": 2.5e-6}},
    "friction_cases": {"mu0.25": {"law": "constant", "mu": 0.25,
                                  "style": {"color": "orange", "marker": "v", "label": "μ = 0.25"}}},
    "sizes": ["tiny"],
    "cases": ["mu0.1", "mu0.25", "ratedep"],
    "analysis": {"fig5_size": "tiny", "finding1": {"well_below": ["mu0.25"]}},
}


def extended_config() -> dict:
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    cfg = merge_configs(cfg, yaml.safe_load((ROOT / "config" / "ci.yaml").read_text()))
    return merge_configs(cfg, EXTRA)


def test_extension_is_valid_and_stable():
    """Fast part: the extended config passes every check, tiny's dt is inside its stability limit."""
    cfg = extended_config()
    check_config(cfg)
    st = stable_dt(cfg, "tiny")
    assert st["dt_c"] == pytest.approx(6.8986e-6, rel=1e-4)
    assert cfg["block_sizes"]["tiny"]["dt"] <= st["dt_max"]


@pytest.mark.campaign
@needs_engine
@needs_snakemake
@pytest.mark.skipif(not _decks_present(), reason="decks inputs/pack.in, inputs/shear.in not present")
def test_new_size_and_case_by_config_alone(tmp_path):
    work = copy_tree(tmp_path / "repo")
    extra = work / "config" / "extend.yaml"
    extra.write_text(yaml.safe_dump(EXTRA, allow_unicode=True))
    p = subprocess.run([str(SNAKEMAKE), "--cores", "2", "--configfile", "config/ci.yaml", str(extra)], cwd=work,
                       capture_output=True, text=True, timeout=3600)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    cfg = extended_config()
    res = work / "results"

    # templates of the new size, from config (1 x 1.5 cm, density of material)
    info = {ln.split()[1]: float(ln.split()[3]) for ln in (res / "templates" / "tiny" / "info.in").read_text().splitlines()
            if ln.startswith("variable")}
    assert (info["blk_a"], info["blk_b"]) == (0.01, 0.015)
    assert info["blk_mass"] == pytest.approx(cfg["material"]["density"] * 0.01 * 0.015 * info["blk_t"], rel=1e-9)
    assert not (res / "templates" / "small").exists()
    # the runs used tiny's own time step
    state = json.loads((res / "shear" / "tiny" / "seed1" / "mu0.25" / "run_state.json").read_text())
    assert float(state["variables"]["dt"]) == 2.5e-6 and state["variables"]["size"] == "tiny"

    # metrics: one row per (tiny, case), finding 1 compared against the new case as config says
    runs = pd.read_csv(res / "tables" / "runs.csv")
    assert sorted(zip(runs["size"], runs["case"])) == [("tiny", c) for c in sorted(cfg["cases"])]
    assert np.all(np.isfinite(runs["mean_shear_force"]))
    m = json.loads((res / "metrics" / "findings.json").read_text())
    (g,) = m["groups"]
    assert g["size"] == "tiny"
    assert set(g["ratios"]) == {"ratedep/mu0.1", "ratedep/mu0.25"}
    assert all(np.isfinite(v) for v in g["ratios"].values())
    # every case sheared a loaded specimen: a positive mean shear force (an empty or collapsed box gives 0)
    assert all(v > 0 for v in g["mean_shear_force"].values()), g["mean_shear_force"]
    # finding 1's verdict is the configured criterion applied to these ratios, with mu0.25 (config
    # alone) as the "well below" case: True iff ratedep/mu0.1 is within 1 +- tolerance and
    # ratedep/mu0.25 <= well_below_ratio (config.yaml's thresholds, merged under EXTRA)
    f1 = cfg["analysis"]["finding1"]
    comp, tol, wb = f1["comparable_to"], float(f1["comparable_tolerance"]), float(f1["well_below_ratio"])
    assert (comp, f1["well_below"]) == ("mu0.1", ["mu0.25"])
    expect = abs(g["ratios"][f"ratedep/{comp}"] - 1) <= tol and g["ratios"]["ratedep/mu0.25"] <= wb
    assert g["finding1"] is expect, (g["finding1"], g["ratios"], tol, wb)
    assert "ratedep/mu0.25" in m["criteria"]["finding1"] and f"<= {wb:g}" in m["criteria"]["finding1"]

    # figures
    fig = lambda name: json.loads((res / "figures" / f"{name}.json").read_text())  # noqa: E731
    assert "μ = 0.25" in [ln["label"] for ln in fig("fig1_friction_law")["panels"][0]["lines"]]
    f2 = fig("fig2_specimens")["panels"]
    assert {(p["size"], p["status"]) for p in f2} == {("tiny", "ok")}
    f4 = {(p["size"], p["seed"]): p for p in fig("fig4_force_displacement")["panels"]}
    assert f4[("tiny", 1)]["status"] == "ok"
    got = {ln["label"]: (ln["color"], ln["marker"]) for ln in f4[("tiny", 1)]["lines"]}
    assert got["μ = 0.25"] == ("#ffa500", "v") and len(got) == 3
    assert all(f4[k]["status"] == "not run" for k in f4 if k != ("tiny", 1))
    for measure in ("paper", "friction"):
        f5 = fig(f"fig5_energy_{measure}")
        assert f5["size"] == "tiny"
        assert [p["case"] for p in f5["panels"]] == cfg["cases"]
        assert all(p["status"] == "ok" and p["total_energy"] > 0 for p in f5["panels"])

    # report
    md = (res / "report" / "report.md").read_text()
    assert "μ = 0.25" in md and "ratedep/mu0.25" in md
    assert "| tiny | 1 |" in md
    assert len([ln for ln in md.splitlines() if ln.startswith("- tiny seed 1 ")]) == len(cfg["cases"])
