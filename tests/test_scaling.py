"""Scale rules of the scaling study (analysis/studies/scaling.py, docs/scaling.md) against analytic answers, the
configurations they give each scale of config/studies/scaling.yaml, dt: auto, and the study's DAG (a dry run:
every scale, the report; box4 through the SLURM profile)."""
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from analysis.studies import scaling as SC
from analysis.setup.config import ConfigError, merge_configs, resolve_auto_dt, size_dt, stable_dt
from analysis.setup.checks import check_config
from analysis.setup.jobs import pack_vars, shear_vars
from analysis.studies.variants import scaling_variants, variant_config

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
STUDY = "config/studies/scaling.yaml"


def study() -> dict:
    """config.yaml with the study's file merged over it, as given (before schema defaults)."""
    return merge_configs(yaml.safe_load((ROOT / "config.yaml").read_text()), yaml.safe_load((ROOT / STUDY).read_text()))


VARIANTS = sorted(study()["scales"])


def base() -> dict:
    """The study's configuration without its study keys: what the scale rules scale."""
    return variant_config(study(), {}, "results/scaling")


def variant(name: str) -> dict:
    """A scale's configuration as the workflow makes it (workflow/rules/scaling.smk)."""
    return scaling_variants(study())[name]


# ----------------------------------------------------------------------------- the rules, analytically
@pytest.mark.parametrize("s", [0.5, 5.0, 25.0])
def test_dt_c_grows_with_the_block_factor(s):
    # docs/pipeline.md: m*/k = rho w h / (2 n_sph E) does not depend on t, so dt_c ~ sqrt(w h) ~ s; the
    # same numbers from analysis.setup.config.stable_dt on the scaled config (rounding only: 1e-12)
    b = base()
    scaled = merge_configs(b, SC.scaled_config(b, block=s))
    ratio = stable_dt(scaled, "large")["dt_c"] / stable_dt(b, "large")["dt_c"]
    assert ratio == pytest.approx(s, rel=1e-12)


def test_dt_auto_is_the_fraction_of_dt_c_and_gives_the_campaign_step():
    b = base()
    auto = merge_configs(b, {"block_sizes": {"large": {"dt": "auto"}}})
    st = stable_dt(auto, "large")
    # docs/pipeline.md's table: large blocks dt_c = 2.759e-5 s; 0.29 x dt_c = 8.0e-6 s, the campaign's former
    # hand-written large-block step, to the 4 digits the table gives
    assert st["dt_c"] == pytest.approx(2.759e-5, rel=2e-4)
    assert size_dt(auto, "large") == pytest.approx(0.29 * st["dt_c"], rel=1e-15)
    assert size_dt(auto, "large") == pytest.approx(8.0e-6, rel=1e-3)
    resolved = resolve_auto_dt(auto)
    assert resolved["block_sizes"]["large"]["dt"] == size_dt(auto, "large")
    assert auto["block_sizes"]["large"]["dt"] == "auto"          # the input is not changed
    assert size_dt(b, "large") == float(b["block_sizes"]["large"]["dt"])   # a number stays the number


def test_dt_auto_fraction_above_the_safety_bound_is_refused():
    cfg = merge_configs(base(), {"block_sizes": {"large": {"dt": "auto"}}, "numerics": {"dt_auto_fraction": 0.6}})
    with pytest.raises(ConfigError, match=r"numerics.dt_auto_fraction = 0.6 is not allowed; allowed: <= numerics.dt_safety"):
        check_config(cfg)


@pytest.mark.parametrize("block,box,speed,steps", [(5, 1, 1, 1.0), (25, 1, 1, 1.0), (5, 1, 5, 1 / 5),
                                                   (25, 1, 25, 1 / 25), (1, 2, 1, 2.0), (1, 4, 1, 4.0)])
def test_step_count_of_a_scaled_shear(block, box, speed, steps):
    # a block factor s needs x s time at the kept speed and allows x s dt: the step count stays the
    # paper's; the box factor s_L needs x s_L time at the same dt; the speed factor divides the time
    b = base()
    cfg = merge_configs(b, SC.scaled_config(b, block=block, box=box, speed=speed))
    ref = SC.run_cost(merge_configs(b, {"block_sizes": {"large": {"dt": "auto"}}}), "large")
    got = SC.run_cost(cfg, "large")
    assert got["steps"] / ref["steps"] == pytest.approx(steps, rel=1e-12)
    assert got["shear_time"] / ref["shear_time"] == pytest.approx(SC.time_factor(block, box, speed), rel=1e-12)


def test_block_count_of_the_box_series():
    # the deck's count floor(0.87 L H / (w h)): 87 blocks of 4 x 6 cm in 0.6 x 0.4 m; x2 box 348 = 4 x 87;
    # x4 box 1392 = 16 x 87; the block series keeps 87
    b = base()
    counts = {(sb, sl): SC.run_cost(merge_configs(b, SC.scaled_config(b, block=sb, box=sl)), "large")["blocks"]
              for sb, sl in ((1, 1), (5, 1), (25, 1), (1, 2), (1, 4))}
    assert counts == {(1, 1): 87, (5, 1): 87, (25, 1): 87, (1, 2): 348, (1, 4): 1392}


def test_lithostatic_load_keeps_the_lid_share_constant_load_does_not():
    # the lid's share of the vertical stress at the shear plane (mid-height): sigma_n / (sigma_n + rho g H/2)
    rho, g, H, sn = 917.0, 9.81, 0.4, 5760.0
    def lid_share(sigma_n, height):
        return sigma_n / (sigma_n + rho * g * height / 2.0)
    share = lid_share(sn, H)      # 0.762
    for s in (5.0, 25.0):
        assert lid_share(sn * SC.sigma_n_factor(s, 1, "lithostatic"), H * s) == pytest.approx(share, rel=1e-12)
        # constant sigma_n: the weight takes over, share -> sn / (sn + rho g H s / 2)
        assert lid_share(sn * SC.sigma_n_factor(s, 1, "constant"), H * s) == pytest.approx(
            5760.0 / (5760.0 + 917.0 * 9.81 * 0.2 * s), rel=1e-12)
    assert SC.sigma_n_factor(1, 2, "lithostatic") == 2.0 and SC.sigma_n_factor(5, 2, "lithostatic") == 10.0


def test_force_bins_move_by_whole_decades_with_the_contact_force():
    # contact force ~ stress x d x t: x s^3 with sigma_n ~ s (log10 125 = 2.10, log10 15625 = 4.19)
    assert SC.force_bin_shift(1, 1) == 0
    assert SC.force_bin_shift(5, 5) == 2
    assert SC.force_bin_shift(25, 25) == 4
    assert SC.force_bin_shift(1, 2) == 0          # the box series: same blocks, twice the stress
    b = base()
    lo, hi = SC.scaled_config(b, block=25)["numerics"]["histogram_force_range"]
    assert (lo, hi) == (pytest.approx(10.0), pytest.approx(1e8))


def test_rest_criterion_keeps_the_rest_speed():
    # ke = m v^2 / 2 with m ~ s^3: the same rms speed of a block at rest
    for s in (1.0, 5.0, 25.0):
        assert SC.ke_block(s) == pytest.approx(1e-8 * s ** 3, rel=1e-15)
    m0, m25 = 917 * 0.04 * 0.06 * (0.04 / 1.5), 917 * 1.0 * 1.5 * 1.0 / 1.5
    assert math.sqrt(2 * SC.ke_block(1) / m0) == pytest.approx(math.sqrt(2 * SC.ke_block(25) / m25), rel=1e-3)


def test_shear_intervals_follow_the_shear_and_windows_the_displacement():
    b = base()
    o = SC.scaled_config(b, block=5, speed=5)      # same duration (T = 1), lengths x5
    assert o["numerics"]["dump_interval"] == b["numerics"]["dump_interval"]
    assert o["loading"]["ramp_time"] == b["loading"]["ramp_time"]
    assert o["numerics"]["settle_time"] == 5 * b["numerics"]["settle_time"]     # packing: with the lengths
    assert o["analysis"]["force_window"] == [5 * x for x in b["analysis"]["force_window"]]
    assert o["analysis"]["fig5_window"] == [5 * b["analysis"]["fig5_window"][0], None]
    assert o["box"]["flange"] == pytest.approx(5 * 0.08) and o["loading"]["displacement"] == pytest.approx(0.3)
    assert o["box"]["wall_half_depth"] == pytest.approx(5 * 0.04)      # the deck's zwall, x the lengths
    o = SC.scaled_config(b, block=5)               # T = 5
    assert o["numerics"]["histogram_interval"] == pytest.approx(5 * b["numerics"]["histogram_interval"])


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), True])
def test_bad_factor_is_refused_by_name(bad):
    with pytest.raises(ValueError, match=r"scale factor block = .* is not allowed; allowed: a finite number > 0"):
        SC.time_factor(bad, 1, 1)


def test_bad_load_rule_is_refused():
    with pytest.raises(ValueError, match=r"load rule 'rho_g_h' is not allowed; allowed: one of \['constant', 'lithostatic'\]"):
        SC.sigma_n_factor(2, 1, "rho_g_h")


# ----------------------------------------------------------------------------- the configurations
def test_the_study_has_every_scale_and_box4_is_planned():
    scales = study()["scales"]
    assert set(scales) == {"s1", "block5", "block25", "block5v", "block25v", "box2", "box4"}
    assert [n for n, s in scales.items() if s.get("planned")] == ["box4"]
    for n, s in scales.items():
        o = SC.scale_overrides(base(), s)
        assert o["scaling"]["series"] == s["series"] and o["scaling"]["load_rule"] == SC.SERIES_LOAD[s["series"]]
        assert ("seeds" in o) == ("seeds" in s)


@pytest.mark.parametrize("name", VARIANTS)
def test_each_config_is_valid_with_its_own_root(name):
    cfg = variant(name)
    check_config(cfg)
    assert cfg["results"] == f"results/scaling/{name}"
    sc = cfg["scaling"]
    assert cfg["box"]["length"] == pytest.approx(0.6 * sc["block_factor"] * sc["box_factor"])
    assert cfg["loading"]["shear_velocity"] == pytest.approx(0.02 * sc["speed_factor"])
    assert cfg["block_sizes"]["large"]["dt"] == "auto"
    # the block series scale sigma_n with rho g H, the box series keep the paper's (the wording)
    assert cfg["loading"]["sigma_n"] == pytest.approx(5760.0 * (sc["block_factor"] if sc["series"] != "box" else 1.0))
    assert sc["load_rule"] == ("constant" if sc["series"] == "box" else "lithostatic")


def test_campaign_deck_variables_are_unchanged_by_the_new_keys():
    # config.yaml sets neither ke_block nor histogram_force_range: the campaign's runs keep their variables
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
    v = shear_vars(cfg, "ratedep", "large", 1, "t", "p")
    assert not {"ke_block", "hist_fmin", "hist_fmax"} & set(v) and "ke_block" not in pack_vars(cfg, "large", 1, "t")
    s = shear_vars(variant("block25"), "ratedep", "large", 1, "t", "p")
    assert (float(s["hist_fmin"]), float(s["hist_fmax"])) == (10.0, 1e8)
    assert float(s["ke_block"]) == pytest.approx(1e-8 * 25 ** 3)
    assert float(s["dt"]) == pytest.approx(25 * 0.29 * 2.759e-5, rel=2e-4)
    assert float(pack_vars(variant("block25"), "large", 1, "t")["ke_block"]) == pytest.approx(1e-8 * 25 ** 3)
    assert float(pack_vars(variant("block25"), "large", 1, "t")["zwall"]) == pytest.approx(0.04 * 25)
    assert "zwall" not in pack_vars(cfg, "large", 1, "t")


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_dry_run_of_the_study_is_every_scale_and_the_report():
    """One command: every scale not planned (its packings and shears under its own root), then the report."""
    p = subprocess.run([str(SNAKEMAKE), "-n", "--cores", "2", "--forceall", "--configfile", STUDY],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    for name in VARIANTS:
        cfg, r = variant(name), f"scale_{name}"
        if study()["scales"][name].get("planned"):
            assert f"{r}_shear" not in counts, name
            continue
        assert counts[f"{r}_shear"] == len(cfg["cases"]) * len(cfg["seeds"]) and counts[f"{r}_pack"] == len(cfg["seeds"])
        assert f"results/scaling/{name}/tables/runs.csv" in p.stdout and f"{r}_report" not in counts
    assert counts["scaling_report"] == 1 and "results/scaling/report.md" in p.stdout and " results/shear/" not in p.stdout


def test_report_of_scales_that_have_not_run_is_stamped_and_lists_them(tmp_path):
    from analysis.studies.scaling_report import write_report

    cfgs = {n: {**variant(n), "results": str(tmp_path / n)} for n in VARIANTS}
    stamp = {"commit": "abc123", "config_hash": "feedbeef", "command": "snakemake --cores 2"}
    r = write_report(cfgs, stamp, [], tmp_path / "report", tmp_path / "report.md", tmp_path / "report.html")
    md = (tmp_path / "report.md").read_text()
    assert r == {"ran": 0, "scales": len(VARIANTS)} and all(s in md for s in stamp.values())
    assert md.count("| not run |") == len(VARIANTS) and (tmp_path / "report" / "scaling.csv").exists()


# ----------------------------------------------------------------------------- the report's pure parts
def test_log_steps_sums_every_run(tmp_path):
    from analysis.studies.scaling_report import log_steps

    log = tmp_path / "log.liggghts"
    log.write_text("Loop time of 3.76e-07 on 1 procs for 0 steps with 740 atoms, finish time x\n"
                   "Step Time\nLoop time of 0.984186 on 1 procs for 10000 steps with 740 atoms, finish time y\n"
                   "Loop time of 2.5 on 1 procs for 12496 steps with 740 atoms\n")
    steps, secs = log_steps(log)
    assert steps == 22496 and secs == pytest.approx(3.484186 + 3.76e-07, rel=1e-12)
    assert log_steps(tmp_path / "missing") == (0, 0.0)


def test_box_plan_is_blocks_times_steps_over_the_measured_rate():
    from analysis.studies.scaling_report import box_plan

    src = {"name": "box2", "steps_estimate": 7.5e5, "cost": {"block_steps_per_s": 1.0e6, "block_steps_per_cpu_s": 2.0e6,
                                                              "steps_mean": 9.0e5}}
    tgt = {"name": "box4", "steps_estimate": 1.5e6, "blocks_estimate": 1392, "seeds_planned": [1, 2],
           "cases": ["a", "b", "c", "d"]}
    p = box_plan([src, tgt])
    # steps x 1.2 (the source's re-consolidation overhead 9e5 / 7.5e5), 1392 blocks, 1e6 block-steps/s
    assert p["steps"] == pytest.approx(1.8e6) and p["run_s"] == pytest.approx(1392 * 1.8e6 / 1e6)
    assert p["run_cpu_s"] == pytest.approx(p["run_s"] / 2) and p["runs"] == 8 and p["rate_from"] == "box2"
    assert box_plan([tgt]) == {}


@pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")
def test_box4_plan_through_the_slurm_profile_asks_for_its_runtime():
    # box4 does not fit on 2 cores: it runs through profiles/slurm, each shear asking for the config's
    # resources.shear (720 min, docs/scaling.md's estimate with margin), each packing resources.pack
    cfg = variant("box4")
    p = subprocess.run([str(SNAKEMAKE), "-n", "--forceall", "--profile", "profiles/slurm", "--configfile", STUDY,
                        "--", "results/scaling/box4/tables/runs.csv"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    shear = cfg["resources"]["shear"]
    lines = [ln for ln in p.stdout.splitlines() if "resources:" in ln and f"runtime={shear['runtime']}" in ln]
    assert len(lines) == len(cfg["cases"]) * len(cfg["seeds"])
    assert all(f"mem_mb={shear['mem_mb']}" in ln and "cpus_per_task=1" in ln for ln in lines)
