"""Roughness of the block models (analysis/measures/roughness.py, inputs/roughness/drag.in, docs/shape.md).

Unit tests: the metrics on synthetic signals with analytic answers, and the Rayleigh test of the
drop phases. Engine tests: the drag deck on a flat floor (bed none) gives the analytic answer of a
flat face, Ft/Fn = mu, no modulation, dissipation mu Fn per unit slip; the flat-faced superquadric
blocks (bin/liggghts-superquadric) give the same on a fixed bed of superquadrics; a superquadric run on
an engine without them, or a template of the other model, is one ERROR line; and today's clumps on a
fixed bed of block faces keep the values measured when this test was written (docs/shape.md), within
the tolerances stated at the test.
"""
from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.measures import roughness as R
from liggghts_run import REPO

DECK = REPO / "inputs" / "roughness" / "drag.in"


# ----------------------------------------------------------------------------- unit: spectrum and fit
def sine(x, amp, period, phase=0.3):
    return amp * np.sin(2 * np.pi * x / period + phase)


@pytest.mark.parametrize("period", [0.0111, 0.0056, 0.02])
def test_period_and_amplitude_of_a_sinusoid(period):
    # 1 kHz rows at 0.02 m/s = 2e-5 m apart over a 50 mm window (2.5 .. 9 periods), with a mean and a
    # trend the fit must ignore. Period to 0.5 % (zero-padded periodogram + parabolic refinement: its
    # bias for >= 2.5 periods under a Hann window is below 0.3 %), amplitude to 0.5 % (least squares
    # at a period 0.5 % off loses < 1 % of a sinusoid's amplitude over 9 periods; measured < 0.3 %).
    x = np.arange(0.0, 0.06, 2e-5)
    y = 0.4 + 0.1 * x + sine(x, 0.2, period)
    p = R.modulation_period(x, y, 0.005, 0.055)
    assert p == pytest.approx(period, rel=5e-3)
    amp, _ = R.sinusoid_fit(x, y, p, 0.005, 0.055)
    assert amp == pytest.approx(0.2, rel=5e-3)


def test_highest_peak_wins_and_long_periods_are_left_out():
    # a component of period 0.06 m (the bed's block length, < 1.5 periods in a 50 mm window) is
    # larger but not a modulation period; of the two short ones the larger wins
    x = np.arange(0.0, 0.06, 2e-5)
    y = sine(x, 0.5, 0.06) + sine(x, 0.15, 0.0111) + sine(x, 0.05, 0.0056)
    assert R.modulation_period(x, y, 0.005, 0.055) == pytest.approx(0.0111, rel=1e-2)


def test_flat_signal_has_no_modulation():
    x = np.arange(0.0, 0.06, 2e-5)
    assert math.isnan(R.modulation_period(x, 0.4 + 0 * x, 0.005, 0.055))


def test_friction_ratio_sign_and_zero_normal_force():
    r = R.friction_ratio([-2.0, 1.0, -1.0], [10.0, 10.0, 0.0])
    assert r[0] == pytest.approx(0.2) and r[1] == pytest.approx(-0.1) and math.isnan(r[2])


def test_dissipation_of_constant_powers_and_a_kinetic_energy_change():
    t = np.arange(0.0, 1.0001, 1e-3)
    ke = 0.5 * t                      # KE rises by 0.5 J/s
    d = R.dissipation(t, 2.0 + 0 * t, -0.5 + 0 * t, ke, 0.2, 0.8)
    assert d == pytest.approx((2.0 - 0.5) * 0.6 - 0.5 * 0.6, rel=1e-9)


def synthetic_drag(mu, amp, period, v=0.02, fn=9.216, d_end=0.06, dt=1e-3):
    """drag.csv of an ideal drag: Ft/Fn = mu + amp sin, the block following the anchor exactly, the
    drive's power Ft v, the load's power 0 (no lift), KE constant."""
    t = np.arange(dt, d_end / v + 0.5 * dt, dt)
    d = v * t
    ratio = mu + sine(d, amp, period)
    return pd.DataFrame({"time": t, "drive_displacement": d, "slip": d, "lift": 1e-4 * np.sin(2 * np.pi * d / period),
                         "fx_contact": -ratio * fn, "fy_contact": fn + 0 * t, "f_drive": ratio * fn,
                         "p_drive": ratio * fn * v, "p_load": 0 * t, "ke": 1e-5 + 0 * t})


@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_roughness_of_an_ideal_drag(mu):
    # over a whole number of periods (5 x 10 mm) the mean of the sinusoid is 0: the mean excess and the
    # dissipation excess vanish to the trapezoid rule's and the sampling's error (< 1e-4); amplitude
    # and period as above; the lift range is the lift's 2e-4 m to the sampling (1e-6 m)
    df = synthetic_drag(mu, 0.15, 0.010)
    r = R.roughness_of_table(df, mu, 0.005, 0.055)
    assert r.mean_excess == pytest.approx(0.0, abs=1e-4)
    assert r.dissipation_excess == pytest.approx(0.0, abs=1e-4)
    assert r.dissipation_per_slip == pytest.approx(mu, abs=1e-4)
    assert r.amplitude == pytest.approx(0.15, rel=5e-3) and r.period == pytest.approx(0.010, rel=5e-3)
    assert r.lift_range == pytest.approx(2e-4, abs=1e-6) and r.slip == pytest.approx(0.05, rel=1e-9)
    flat = R.roughness_of_table(synthetic_drag(mu, 0.0, 0.010), mu, 0.005, 0.055)
    assert flat.amplitude == 0.0 and math.isnan(flat.period) and flat.std_ratio == pytest.approx(0.0, abs=1e-12)


# ----------------------------------------------------------------------------- unit: drops vs period
def test_rayleigh_limits():
    assert R.phase_alignment(0.0111 * np.arange(20), 0.0111).R == pytest.approx(1.0)
    assert R.phase_alignment(0.0111 * np.arange(20), 0.0111).p < 1e-8
    even = R.phase_alignment(0.0111 * np.arange(12) / 12, 0.0111)      # phases evenly around the circle
    assert even.R == pytest.approx(0.0, abs=1e-12) and even.p == pytest.approx(1.0)


def test_rayleigh_p_is_calibrated_for_random_phases():
    # uniform phases: P(p < 0.05) = 0.05. 4000 trials of n = 20 (fixed seed): the binomial standard
    # error is 0.0034, so 0.05 +- 0.012 (3.5 sigma); Zar's approximation is good to ~1e-3 at n = 20
    rng = np.random.default_rng(12)
    ps = np.array([R.phase_alignment(rng.uniform(0, 1, 20), 1.0).p for _ in range(4000)])
    assert np.mean(ps < 0.05) == pytest.approx(0.05, abs=0.012)


def test_drops_at_the_bump_period_stand_out():
    rng = np.random.default_rng(3)
    s = 0.0111
    k = np.sort(rng.choice(np.arange(1, 60), 25, replace=False))
    aligned = [(s * kk + rng.normal(0, 0.05 * s), 0.0, 1.0) for kk in k]
    a = R.drop_alignment(aligned, s)
    assert a["at_period"]["p"] < 1e-6 and a["rank_fraction"] <= 0.05
    random = [(x, 0.0, 1.0) for x in rng.uniform(0.01, 0.06, 25)]
    b = R.drop_alignment(random, s)
    assert b["at_period"]["p"] > 0.01 and b["rank_fraction"] > 0.05


# ----------------------------------------------------------------------------- engine
def run_drag(tmp_path, exe=REPO / "bin" / "liggghts", **v) -> tuple[pd.DataFrame, dict]:
    tmp_path.mkdir(parents=True, exist_ok=True)
    out = tmp_path / "drag"
    cmd = [str(exe), "-in", str(DECK), "-var", "root", str(REPO), "-var", "out_dir", str(out), "-log", "none"]
    for k, val in v.items():
        cmd += ["-var", k, str(val)]
    p = subprocess.run(["nice", "-n", "10", *cmd], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0 and (out / "DONE").exists(), p.stdout[-3000:] + p.stderr[-2000:]
    info = pd.read_csv(out / "info.csv").iloc[0].to_dict()
    return pd.read_csv(out / "drag.csv"), info


@pytest.fixture
def engine():
    if not (REPO / "bin" / "liggghts").exists() or shutil.which("nice") is None:
        pytest.skip("no engine: bash tools/setup.sh")


@pytest.mark.engine
@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_flat_floor_gives_exactly_mu(engine, tmp_path, mu):
    """A clump on the flat floor (bed none: its bottom row of spheres on a plane) is a flat face on a
    flat face: Ft/Fn = mu, no modulation, dissipation mu Fn per unit slip. Tolerances: the mean to
    1e-3 (the drive's spring stretch changes by < 1e-7 m in the window, so the block's acceleration
    force is < 1e-5 Fn; the incremental spring at the Coulomb limit is exact); the std of Ft/Fn < 1e-3;
    the dissipation to 1e-3 of Fn x slip (the interval-mean powers are exact; the elastic energy in the
    springs is constant in steady sliding)."""
    df, info = run_drag(tmp_path, bed="none", mu=mu, d_drag=0.02)
    r = R.roughness_of_table(df, mu, 0.005, 0.02)
    assert info["F_n"] == pytest.approx(5760 * 0.06 * info["blk_t"], rel=1e-9)
    assert r.fn == pytest.approx(info["F_n"], rel=1e-4)
    assert r.mean_excess == pytest.approx(0.0, abs=1e-3)
    assert r.std_ratio < 1e-3
    assert r.dissipation_excess == pytest.approx(0.0, abs=1e-3)
    assert r.lift_range < 1e-7


@pytest.mark.engine
@pytest.mark.parametrize("var,value,msg", [
    ("bed", "sideways", "bed = sideways is not allowed (allowed: fixed free none)"),
    ("mu", "-0.1", "mu = -0.1 is out of range (allowed: a number >= 0)"),
    ("block_model", "cube", "block_model = cube is not a block model (allowed: clump"),
    ("tdir", "/nonexistent", "tdir = /nonexistent has no block template"),
    ("rotate", "2", "rotate = 2 is not allowed"),
    ("tangential_model", "rate_state", "is not allowed in the drag test"),
    ("block_model", "superquadric", "but tdir = " + str(REPO / "inputs" / "templates" / "large_n2_r2") + " holds no superquadric templates"),
])
def test_bad_values_stop_the_deck_before_anything_is_written(engine, tmp_path, var, value, msg):
    out = tmp_path / "a" / "b"
    cmd = ["nice", "-n", "10", str(REPO / "bin" / "liggghts"), "-in", str(DECK), "-var", "root", str(REPO),
           "-var", "out_dir", str(out), "-var", var, value, "-log", str(tmp_path / "log")]
    p = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert p.returncode == 1
    last = [ln for ln in p.stdout.splitlines() if ln.strip()][-1]
    assert last.startswith("ERROR: ") and msg in last, p.stdout[-2000:]
    assert not (tmp_path / "a").exists()


# ----------------------------------------------------------------------------- engine: superquadric
SQ_EXE = REPO / "bin" / "liggghts-superquadric"


@pytest.fixture(scope="module")
def sq_template(tmp_path_factory) -> Path:
    """The large superquadric template of tools/make_templates.py (blockiness 8): large_sq8/."""
    out = tmp_path_factory.mktemp("sq_templates")
    subprocess.run([sys.executable, str(REPO / "tools" / "make_templates.py"), "--size", "large", "--block-model",
                    "superquadric", "--blockiness", "8", "--out", str(out)], check=True, capture_output=True)
    return out / "large_sq8"


@pytest.fixture
def engine_sq(engine):
    if not SQ_EXE.exists():
        pytest.skip(f"{SQ_EXE} missing: bash engine/build.sh superquadric (make test builds it)")


def superellipse_dip(hx: float, hy: float, n: float) -> float:
    """Depth [m] of the dip a superquadric face of half-axes hx (along it), hy and blockiness n makes
    sliding over the joint of two blocks of its own shape: its face is not flat but sags by
    hy (1 - (1 - |x/hx|^n)^(1/n)) at x from its centre; centred over the joint it touches each bed
    block halfway (x = hx/2 on both faces), so it sinks by twice the sag there."""
    return 2 * hy * (1 - (1 - 0.5 ** n) ** (1 / n))


@pytest.mark.engine
def test_superquadric_on_the_flat_floor_gives_exactly_mu(engine_sq, tmp_path, sq_template):
    """A superquadric block (flat faces, blockiness 8) on the flat floor (bed none): a wall contact of
    a flat face, Ft/Fn = mu, no modulation, dissipation mu Fn per unit slip, no lift. Tolerances 1e-6
    (measured ~1e-15: one contact point that stays on the face's flat middle)."""
    mu = 0.4
    df, info = run_drag(tmp_path, exe=SQ_EXE, block_model="superquadric", tdir=sq_template, bed="none", mu=mu,
                        d_drag=0.02)
    assert info["block_model"] == "superquadric" and int(info["blk_nsph"]) == 1
    r = R.roughness_of_table(df, mu, 0.005, 0.02)
    assert r.fn == pytest.approx(info["F_n"], rel=1e-6)
    assert r.mean_excess == pytest.approx(0.0, abs=1e-6)
    assert r.std_ratio < 1e-6 and r.amplitude < 1e-6
    assert r.dissipation_excess == pytest.approx(0.0, abs=1e-6)
    assert r.lift_range < 1e-9


@pytest.mark.engine
def test_superquadric_on_a_fixed_bed_has_no_bumps(engine_sq, tmp_path, sq_template):
    """The superquadric block dragged one bed period over a fixed bed of superquadrics (the deck's
    defaults, mu 0.4). The only feature is the joint: a blockiness-8 face sags by hy (1 - (1 - 2^-n)^(1/n))
    = 9.8 um halfway to its end, so with its centre over a joint the block sinks by twice that
    (superellipse_dip: 19.6 um), one smooth dip about 20 mm wide per bed period (no bump scale).
    Checked against the analytic answer of a flat face on a flat face:
    * Ft/Fn = mu to 1e-5 while the block lies on one bed block (drive 5 .. 8 mm; measured 1e-7);
    * the mean over the bed period = mu to 1e-5 and the dissipation excess 1e-5 (the dip's descent is
      paid back on its ascent; measured 1e-6);
    * no modulation at the bump scale: the Ft/Fn amplitude at the clumps' bump periods (12.6 and 11.1 mm
      today's clumps, 5.0 mm the smooth ones, amplitudes 0.08-0.11: docs/shape.md) < 2e-3 (measured
      3e-4 .. 7e-4: the dip's own spectrum) and |Ft/Fn - mu| < 0.01 everywhere (the dip's slopes:
      measured 0.006);
    * the lift range = the dip to 0.5 um (the contact overlap under the load, 0.86 um, halves when the
      load is shared by two contacts over the joint)."""
    mu = 0.4
    df, info = run_drag(tmp_path, exe=SQ_EXE, block_model="superquadric", tdir=sq_template, bed="fixed", mu=mu)
    r = R.roughness_of_table(df, mu, 0.005, mean_period=float(info["bed_period"]))
    d = df["drive_displacement"].to_numpy()
    ratio = R.friction_ratio(df["fx_contact"], df["fy_contact"])
    flat = (d >= 0.005) & (d <= 0.008)
    assert np.abs(ratio[flat] - mu).max() < 1e-5
    assert r.mean_excess == pytest.approx(0.0, abs=1e-5)
    assert r.dissipation_excess == pytest.approx(0.0, abs=1e-5)
    for period in (0.0126, 0.0111, 0.0050):
        assert R.sinusoid_fit(d, ratio, period, 0.005, float(d[-1]))[0] < 2e-3
    assert np.abs(ratio[d >= 0.005] - mu).max() < 0.01
    assert r.lift_range == pytest.approx(superellipse_dip(0.5 * info["blk_b"], 0.5 * info["blk_a"], 8), abs=5e-7)


@pytest.mark.engine
def test_superquadric_on_an_engine_without_it_is_a_clear_error(engine, tmp_path, sq_template):
    """block_model superquadric on the plain build (no atom style superquadric) stops in the checks with
    one ERROR line naming the engine and the build to use; a superquadric template run as a clump too."""
    for var, value, exe, msg in [
            ("block_model", "superquadric", REPO / "bin" / "liggghts",
             "block_model = superquadric needs the superquadric engine build (bin/liggghts-superquadric"),
            ("block_model", "clump", REPO / "bin" / "liggghts", "holds superquadric templates (its info.in sets blk_n")]:
        out = tmp_path / var / value / "a" / "b"
        cmd = ["nice", "-n", "10", str(exe), "-in", str(DECK), "-var", "root", str(REPO), "-var", "out_dir", str(out),
               "-var", var, value, "-var", "tdir", str(sq_template), "-log", str(tmp_path / "log")]
        p = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=60)
        assert p.returncode == 1
        last = [ln for ln in p.stdout.splitlines() if ln.strip()][-1]
        assert last.startswith("ERROR: ") and msg in last, p.stdout[-2000:]
        if "engine" in msg:
            assert f"this engine ({exe.resolve()}) has no superquadric atom style" in last
        assert not (tmp_path / var / value / "a").exists()


# today's clumps (inputs/templates/large_n2_r2) on a fixed bed of block faces, the deck's defaults
# (sigma_n 5760 Pa on the long side: Fn = 9.216 N; 0.02 m/s; evp + rate_dependent at constant mu),
# window 5 mm .. end (the mean over one bed period, 60.1 mm), as measured on 2026-12-14 (docs/shape.md)
PINNED = {0.0: dict(mean_excess=0.0006, amplitude=0.0913, period=0.01263, std_ratio=0.1122, dissipation_excess=0.0000),
          0.4: dict(mean_excess=0.0064, amplitude=0.1066, period=0.01264, std_ratio=0.1313, dissipation_excess=0.0070)}


@pytest.mark.engine
def test_today_s_clumps_on_a_fixed_bed(engine, tmp_path):
    """Pins today's roughness and checks it against geometry and the slope law.
    * lift range = the analytic bump height of a sphere sliding over the face's spheres (d - sqrt(d^2 -
      s^2/4) = 0.585 mm): the dragged block keeps its orientation, so all its spheres ride in phase;
      1 % (the contact overlap under 9.2 N is ~1e-6 m);
    * pinned values (the same binary repeats them bitwise; the tolerances leave room for a compiler or a
      contact-model change that does not change the physics): amplitude and std 3 %, period 2 %, the
      excesses 0.002 absolute (a tenth of the modulation's amplitude);
    * slope law: a face on a slope of angle theta has Ft/Fn = (mu + tan theta) / (1 - mu tan theta); to
      second order in theta the modulation grows as (1 + mu^2) and the mean excess is mu (1 + mu^2) <theta^2>,
      with <theta^2> = std(Ft/Fn)^2 at mu = 0: amplitude ratio to 5 %, excess to 0.003 absolute (the
      third-order terms at std 0.11: ~ mu theta^3 ~ 5e-4, and the excess's own pin tolerance)."""
    from analysis.setup.geometry import block_props, shape_metrics
    bp = block_props(0.04, 0.06, 2, 2.0)
    bump = shape_metrics(0.04, 0.06, bp["d"], bp["n"], bp["m"], bp["s_a"], bp["s_b"])["bump_long"]
    got = {}
    for mu in (0.0, 0.4):
        df, info = run_drag(tmp_path / f"mu{mu}", tdir=REPO / "inputs" / "templates" / "large_n2_r2", bed="fixed", mu=mu)
        r = R.roughness_of_table(df, mu, 0.005, mean_period=float(info["bed_period"]))
        got[mu] = r
        assert r.lift_range == pytest.approx(bump, rel=0.01)
        pin = PINNED[mu]
        assert r.amplitude == pytest.approx(pin["amplitude"], rel=0.03)
        assert r.std_ratio == pytest.approx(pin["std_ratio"], rel=0.03)
        assert r.period == pytest.approx(pin["period"], rel=0.02)
        assert r.mean_excess == pytest.approx(pin["mean_excess"], abs=0.002)
        assert r.dissipation_excess == pytest.approx(pin["dissipation_excess"], abs=0.002)
    mu = 0.4
    assert got[mu].amplitude / got[0.0].amplitude == pytest.approx(1 + mu * mu, rel=0.05)
    assert got[mu].mean_excess == pytest.approx(mu * (1 + mu * mu) * got[0.0].std_ratio ** 2, abs=0.003)
