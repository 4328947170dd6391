"""Analytic tests of the rate-and-state tangential sub-model `rate_state`
(docs/commands/tangential_model_rate_state.md) on tests/decks/rate_state_drag.in: a sphere held at
a fixed overlap (Fn = kn delta0 = 4 N) and dragged along a static wall at prescribed speeds, so the
contact's slip speed is exactly the speed set.

Closed forms come from analysis/measures/rate_state.py (written from the equations). Tolerances:
  * 1e-6 relative where the engine's value is the law evaluated at a known (v, theta): the spring is
    at the Coulomb limit, theta at constant v is integrated exactly per step, so only round-off of
    ~1e5 steps remains (~1e-12; 1e-6 leaves room and still catches any wrong term, which is >= 1e-3);
  * fitted relaxation times 1e-4 relative (the fit is over exact values: round-off only);
  * the log (unregularised) forms within the regularisation's own bound a exp(-2 mu/a);
  * the ln(hold time) slope to 1 % (reasons at the test).
"""

from __future__ import annotations

import math
import re
import shutil

import numpy as np
import pytest

from analysis.measures.rate_state import RateState
from liggghts_run import DECKS, REPO, run_cpp_unit, run_deck, thermo_blocks

FN = 4.0          # kn delta0 = 4e6 N/m x 1e-6 m
# tangential stiffness x thickness [N/m]: the friction is implicit in the slip speed, so the
# contact's slip follows the prescribed speed within a travel of mu Fn / KT (3e-13 m here, < 1
# step); the closed forms are for a rigid contact, so the deck's contact is stiffened 1e7x
ET = 1.5e15       # [Pa]
KT = ET * 0.01
DECK = DECKS / "rate_state_drag.in"


def law(**kw) -> RateState:
    p = dict(mu0=0.872, a=0.310, b=0.382, v0=1e-3, dc=1e-6, tc=0.0, mu_max=100.0, v_init=1e-9)
    p.update(kw)
    return RateState(**p)


def deck_vars(rs: RateState, segs, nthermo=100, **extra):
    """segs: three (speed, steps, dt) tuples."""
    v = {"mu0": rs.mu0, "A": rs.a, "B": rs.b, "V0": rs.v0, "Dc": rs.dc, "tc": rs.tc,
         "law": 1 if rs.tc > 0 else 0, "mu_max": rs.mu_max, "v_init": rs.v_init, "nthermo": nthermo,
         "Et": ET}
    for k, (speed, n, dt) in enumerate(segs, 1):
        v.update({f"v{k}": speed, f"n{k}": n, f"dt{k}": dt})
    v.update(extra)
    return v


def drag(tmp_path, rs, segs, nthermo=100, **extra):
    log = run_deck(DECK, tmp_path, deck_vars(rs, segs, nthermo, **extra))
    blocks = thermo_blocks(log)
    for b in blocks:
        b["mu"] = np.abs(b["hold[1]"]) / b["hold[2]"]
    return blocks


# ---------------------------------------------------------------------------------------
# steady state mu_ss(v) = mu0 + (A - B) ln(v/V0), both evolution laws
# ---------------------------------------------------------------------------------------
@pytest.mark.engine
@pytest.mark.parametrize("v,tc", [(1e-5, 0.0), (1e-4, 0.0), (1e-3, 0.0), (1e-2, 0.0), (1e-1, 0.0),
                                  (1e-4, 0.01), (1e-2, 0.01)])
def test_steady_state_friction(liggghts, tmp_path, v, tc):
    rs = law(tc=tc)
    dt = 1e-9 / v   # 1e-9 m per step: the spring (<= 1.6 Fn / KT = 4.3e-9 m) loads in < 5 steps
    # 20000 steps: the few loading steps age theta by ~0.5 %, which decays over Dc/v = 1000 steps
    b = drag(tmp_path, rs, [(v, 20000, dt), (v, 2000, dt), (v, 1, dt)])
    # the first line of a run is LIGGGHTS' set-up force (no history update): the spring is at the
    # limit but not above it, so the sticking branch adds the dashpot force; skip it
    mu = b[1]["mu"][1:]
    assert b[1]["hold[2]"][-1] == pytest.approx(FN, rel=1e-9)
    # a new contact starts at steady state for its first slip speed and stays there
    assert mu == pytest.approx(np.full_like(mu, rs.mu_ss(v)), rel=1e-6)
    # the closed form of the issue, within the regularisation bound a exp(-2 mu/a)
    bound = rs.a * math.exp(-2 * rs.mu_ss_log(v) / rs.a)
    assert 0 <= mu[-1] - rs.mu_ss_log(v) <= bound * (1 + 1e-6) + 1e-12


# ---------------------------------------------------------------------------------------
# velocity steps: direct jump A ln(v2/v1), then exponential relaxation of theta
# ---------------------------------------------------------------------------------------
def fitted_relaxation(rs, t, mu, v2, theta1):
    """Invert the engine's mu to theta, fit ln|theta - theta_ss| = c - t/tau; return (tau, theta(0))."""
    th = rs.theta_from_mu(mu, v2)
    tss = rs.theta_ss(v2)
    y = np.log(np.abs(th - tss))
    slope, icpt = np.polyfit(t, y, 1)
    return -1.0 / slope, tss + math.copysign(math.exp(icpt), theta1 - tss)


STEPS = [  # (tc, Dc, v1, v2, dx): aging law over Dc/v2; slip-time law over tc + Dc/v2 (~tc: Dc tiny)
    # dx: slip per step [m]. After a step down mu first drops by A ln 10 and then rises by B ln 10
    # over tau: the contact slides only if its spring keeps up, KT v2 tau > B ln(10) Fn, i.e.
    # tau > 0.06 s at v2 = 1e-4 m/s; the slip-time cases use tc = 0.2 s at both speeds
    (0.0, 1e-4, 1e-3, 1e-2, 1e-8),
    (0.0, 1e-4, 1e-3, 1e-4, 1e-8),
    (0.2, 1e-7, 1e-3, 1e-2, 1e-7),
    (0.2, 1e-7, 1e-3, 1e-4, 1e-8),
]


@pytest.mark.engine
@pytest.mark.parametrize("tc,dc,v1,v2,dx", STEPS)
def test_velocity_step(liggghts, tmp_path, tc, dc, v1, v2, dx):
    rs = law(tc=tc, dc=dc)
    tau2 = float(rs.tau(v2))
    n2 = int(round(5 * tau2 * v2 / dx))
    b = drag(tmp_path, rs, [(v1, 1000, 1e-8 / v1), (v2, n2, dx / v2), (v2, 1, dx / v2)],
             nthermo=max(1, n2 // 500))
    seg1, seg2 = b[0], b[1]
    theta1 = float(rs.theta_ss(v1))
    mu1 = seg1["mu"][-1]
    assert mu1 == pytest.approx(rs.mu_ss(v1), rel=1e-6)
    t = seg2["Time"] - seg2["Time"][0]
    # sliding outputs: after the spring has reloaded (step up) / from the first step (step down)
    want = rs.mu(v2, rs.theta_at(t, v2, theta1))
    sliding = np.abs(seg2["mu"] - want) <= 1e-6 * want
    if v2 < v1:
        # the first line of a run is the set-up force: the force the contact held (it does not
        # advance the contact); from the first step on it slides at the law's mu(v2, theta(t))
        assert seg2["mu"][0] == pytest.approx(mu1, rel=1e-9)
        assert sliding[1:].all()
        # the direct effect: the drop at the first output, less the state's own change by then
        # (log form), is A ln(v2/v1) within both states' regularisation bounds
        th_1 = float(rs.theta_at(t[1], v2, theta1))
        jump = seg2["mu"][1] - mu1 - (rs.mu_log(v2, th_1) - rs.mu_log(v2, theta1))
        bound = rs.a * (math.exp(-2 * rs.mu_log(v1, theta1) / rs.a) + math.exp(-2 * rs.mu_log(v2, th_1) / rs.a))
        assert jump == pytest.approx(rs.a * math.log(v2 / v1), abs=bound + 1e-6)
    else:
        # the spring needs (mu2 - mu1) Fn / KT ~ 2e-6 m to reach the higher limit: stick until then
        reload = (rs.mu(v2, theta1) - mu1) * FN / KT / v2
        assert sliding[t > 1.5 * reload].all() and not sliding[0]
        peak = seg2["mu"].max()
        # the peak is the direct effect minus the state decay during the reload
        assert peak == pytest.approx(rs.mu(v2, rs.theta_at(t[np.argmax(seg2["mu"])], v2, theta1)), rel=1e-6)
        assert mu1 + rs.a * math.log(v2 / v1) * 0.9 < peak <= mu1 + rs.a * math.log(v2 / v1)
    # the relaxation is the law's own exponential in theta, with the law's time constant
    fit_tau, fit_theta0 = fitted_relaxation(rs, t[sliding], seg2["mu"][sliding], v2, theta1)
    assert fit_tau == pytest.approx(tau2, rel=1e-4)
    assert fit_theta0 == pytest.approx(theta1, rel=1e-4)
    if tc > 0:
        # constant critical slip *time*: the same tau (within Dc/(v tc) <= 1e-3... 1e-1) at both speeds
        assert fit_tau == pytest.approx(tc, rel=dc / (v2 * tc) + 1e-4)
    else:
        # constant critical slip *distance*: v2 tau = Dc
        assert v2 * fit_tau == pytest.approx(dc, rel=1e-4)
    # after 5 tau the new steady state, to the state left: theta/theta_ss2 - 1 = (v2/v1 - 1) exp(-5)
    left = rs.b * abs(math.log(1 + (v2 / v1 - 1) * math.exp(-5)))
    assert seg2["mu"][-1] == pytest.approx(rs.mu_ss(v2), abs=1.01 * left)


# ---------------------------------------------------------------------------------------
# slide-hold-slide: static friction grows with ln(hold time) at rate B (aging law)
# ---------------------------------------------------------------------------------------
def slide_hold_slide(tmp_path, rs, v1, hold):
    b = drag(tmp_path / f"hold{hold}", rs,
             [(v1, 2000, 1e-8 / v1), (0.0, 1000, hold / 1000), (v1, 10000, 1e-9 / v1)], nthermo=1)
    return b


@pytest.mark.engine
def test_slide_hold_slide_aging(liggghts, tmp_path):
    # Dc = 1e-3 m: the reload to the peak (mu Fn / KT ~ 4.5e-6 m) relaxes the state by only
    # exp(-4.5e-3); theta1 = Dc / v1 = 1 s
    rs = law(dc=1e-3)
    v1 = 1e-3
    theta1 = float(rs.theta_ss(v1))
    peaks, lnth = [], []
    for hold in (1.0, 10.0, 100.0):
        slide, held, reslide = slide_hold_slide(tmp_path, rs, v1, hold)
        # hold at v = 0: theta grows by the hold time; the regularised law has mu(0) = 0, so a
        # kinematically held contact unloads (no force is left to carry)
        assert held["mu"][-1] == 0.0
        theta_h = theta1 + hold
        t = reslide["Time"] - reslide["Time"][0]
        mu = reslide["mu"]
        k = int(np.argmax(mu))
        # from the peak on the contact slides: mu = mu(v1, theta(t)), theta from theta1 + hold
        want = rs.mu(v1, rs.theta_at(t[k + 1:], v1, theta_h))
        assert mu[k + 1:] == pytest.approx(want, rel=1e-6)
        peaks.append(mu[k])
        lnth.append(math.log(theta_h))
        # energy: work put in by the drag = friction + viscous + stored tangential spring energy
        # (rectangle sum of the end-of-step power over every step: 1e-3 of the work in covers
        # the difference to the trapezoidal tally, F v dt / 2 per change of force)
        blocks = (slide, held, reslide)
        work = sum(float(np.sum(bk["pw"][1:] * np.diff(bk["Time"]))) for bk in blocks)
        out = reslide["ce[2]"][-1] + reslide["ce[5]"][-1] + reslide["ce[8]"][-1]
        assert out == pytest.approx(work, rel=1e-3)
    slope = np.polyfit(lnth, peaks, 1)[0]
    # peak ~ mu0 + A ln(v1/V0) + B ln(V0 theta_peak/Dc), theta_peak = theta_h exp(-reload/Dc):
    # d peak / d ln theta_h = B / (1 + B Fn/(KT Dc)) = B (1 - 1e-3); the asinh term is
    # exp(-2 x 1.7/0.31) ~ 2e-5: 1 % covers both with margin
    assert slope == pytest.approx(rs.b, rel=1e-2)
    # the same peaks against ln(hold time) itself, for holds >> theta1 (10 s, 100 s)
    assert (peaks[2] - peaks[1]) / math.log(10) == pytest.approx(rs.b, rel=0.05)


# ---------------------------------------------------------------------------------------
# the state survives a restart
# ---------------------------------------------------------------------------------------
@pytest.mark.engine
def test_state_survives_restart(liggghts, tmp_path):
    rs = law(dc=1e-4)
    v1, v2, dx = 1e-3, 1e-2, 1e-8
    segs = [(v1, 1000, dx / v1), (v2, 2000, dx / v2), (v2, 3000, dx / v2)]
    fresh = drag(tmp_path / "run", rs, segs, nthermo=50, out="rs")
    shutil.copy(tmp_path / "run" / "rs.restart", tmp_path / "rs.restart")
    resumed = drag(tmp_path, rs, segs, nthermo=50, out="rs", resume=1)
    a, b = fresh[-1], resumed[-1]
    assert np.array_equal(a["Step"], b["Step"])
    assert np.max(np.abs(a["mu"] - b["mu"])) <= 1e-12
    # and the state really carried memory: 2000 steps = 2e-5 m = 0.2 Dc into the relaxation,
    # mu is still far above the new steady state (a lost state would restart there)
    assert b["mu"][0] - rs.mu_ss(v2) > 0.05
    theta2 = rs.theta_at(2000 * dx / v2, v2, rs.theta_ss(v1))
    assert b["mu"][0] == pytest.approx(rs.mu(v2, theta2), rel=1e-6)


@pytest.mark.engine
def test_restart_of_another_history_layout_is_refused(liggghts, tmp_path):
    """A restart whose contact history has another layout is refused with one error that names both
    counts (engine patch 0007): a loaded sphere pair (tests/decks/separate.in, pair 1) written with
    tangential rate_dependent and read with rate_state, which keeps 20 values per contact with evp.
    A rate_state run's checkpoint from before the law's carry (11 values) is refused the same way
    (docs/commands/tangential_model_rate_state.md, History and restarts)."""
    deck = DECKS / "separate.in"
    run_deck(deck, tmp_path, {"tangential": "rate_dependent", "pair": 1, "stage": 1})
    with pytest.raises(RuntimeError) as err:
        run_deck(deck, tmp_path, {"tangential": "rate_state", "pair": 1, "stage": 2})
    m = re.search(r"saved simulation state used different contact history model \((\d+) history values per "
                  r"contact in the restart, (\d+) in this run's models\) - can not restart", str(err.value))
    assert m, str(err.value)
    assert int(m.group(2)) == 20 and int(m.group(1)) != 20


# ---------------------------------------------------------------------------------------
# parameter checks
# ---------------------------------------------------------------------------------------
@pytest.mark.engine
@pytest.mark.parametrize("bad,needle", [
    ({"A": 0.0}, "rsDirectEffect must be > 0"),
    ({"law": 1, "tc": 0.0}, "rsCriticalTime must be > 0 s for rsEvolutionLaw 1"),
    ({"law": 2}, "rsEvolutionLaw requires values between"),
    ({"Dc": 0.0}, "rsCriticalSlip requires values between"),
])
def test_bad_rate_state_parameters_are_rejected(liggghts, tmp_path, bad, needle):
    v = deck_vars(law(), [(1e-3, 10, 1e-6)] * 3)
    v.update(bad)
    with pytest.raises(RuntimeError) as err:
        run_deck(DECK, tmp_path, v)
    assert needle in str(err.value)


# ---------------------------------------------------------------------------------------
# C++ unit test of the law alone, and the Python mirror against it
# ---------------------------------------------------------------------------------------
def test_rate_state_law_cpp_unit(tmp_path):
    run_cpp_unit("test_rate_state_law.cpp", tmp_path)


def test_python_mirror_closed_forms():
    rs = law(dc=1e-5, tc=0.0)
    v = np.logspace(-6, 0, 13)
    # steady state of the regularised law: a asinh(exp(mu_ss_log / a) / 2)
    np.testing.assert_allclose(rs.mu_ss(v), rs.a * np.arcsinh(0.5 * np.exp(rs.mu_ss_log(v) / rs.a)), rtol=1e-12)
    # theta_from_mu inverts mu
    th = np.logspace(-4, 2, 7)
    np.testing.assert_allclose(rs.theta_from_mu(rs.mu(1e-3, th), 1e-3), th, rtol=1e-9)
    # the relaxation solves dtheta/dt = (dc - v theta)/(dc + v tc): check by finite difference
    for tc in (0.0, 5.0):
        r = law(dc=1e-5, tc=tc)
        t = np.linspace(0, 3 * float(r.tau(1e-3)), 7)
        h = 1e-6 * float(r.tau(1e-3))
        d = (r.theta_at(t + h, 1e-3, 0.5) - r.theta_at(t - h, 1e-3, 0.5)) / (2 * h)
        np.testing.assert_allclose(d, (r.dc - 1e-3 * r.theta_at(t, 1e-3, 0.5)) / (r.dc + 1e-3 * tc), rtol=1e-6)


# ---------------------------------------------------------------------------------------
# the campaign case: config checks and deck variables
# ---------------------------------------------------------------------------------------
def _config():
    import yaml

    return yaml.safe_load((REPO / "config.yaml").read_text())


def test_ratestate_case_config_and_deck_variables():
    from analysis.setup.config import ConfigError
    from analysis.setup.checks import check_config
    from analysis.setup.jobs import shear_vars

    cfg = _config()
    check_config(cfg)
    assert "ratestate" in cfg["cases"]
    v = shear_vars(cfg, "ratestate", "small", 1, "t", "p")
    c = cfg["friction_cases"]["ratestate"]
    assert v["tangential_shear"] == "rate_state" and v["tangential_model"] == cfg["engine"]["tangential_model"]
    assert float(v["rs_A"]) == c["A"] and float(v["rs_B"]) == c["B"] and float(v["rs_mu0"]) == c["mu0"]
    assert float(v["rs_tc"]) == c["t_c"] and v["rs_law"] == {"aging": 0, "slip_time": 1}[c["evolution"]]
    # the other cases shear with the packing's own model
    assert "tangential_shear" not in shear_vars(cfg, "ratedep", "small", 1, "t", "p")
    bad = _config()
    bad["friction_cases"]["ratestate"]["t_c"] = 0.0
    with pytest.raises(ConfigError, match="t_c = 0.0 is not allowed"):
        check_config(bad)
    bad = _config()
    del bad["friction_cases"]["ratestate"]["Dc"]
    with pytest.raises(ConfigError, match="Dc"):
        check_config(bad)


# ---------------------------------------------------------------------------------------
# issue 27: Fn = 0 for one step (evp: Fn = max(0, Fe + Fd)) is the model's Fn -> 0+ limit
# ---------------------------------------------------------------------------------------
LIFT = DECKS / "rate_state_lift.in"


@pytest.mark.engine
def test_normal_force_zero_for_one_step_keeps_state_and_spring_fraction(liggghts, tmp_path):
    """tests/decks/rate_state_lift.in: dragged at v1 = 1e-6 m/s with Dc = 1e-4 m (theta = Dc/v1 =
    100 s, an aged contact), then one step of dt2 = 1e-8 s moving off the wall at 0.3 m/s (the normal
    dashpot, -7.9 N, outweighs Fe = 4 N: Fn = 0 while the overlap shrinks by 3e-9 of 1e-6 m), then
    dragged at v3 = 1e-5 m/s. The model's Fn -> 0+ limit (slider free, mu = 0): backward Euler of
    spring + dashpot with zero force keeps gammat/(kt dt2 + gammat) of the spring and the force is 0;
    theta steps at w = Ftr/kdt (by ~1e-16 s here), so after the step the contact is still aged:
    mu(v3, theta(t)) from theta = 100 s. Until issue 27 the step zeroed the spring and theta (a new
    contact: mu_ss(v3), B ln 10 = 0.88 lower).
    Tolerances: the spring fraction 1e-9 (exact in the model; round-off of 1e5-fold force ratios);
    mu 1e-4 relative: the loading steps of phase 1 age theta by < 1e-3 s of 100 s (B 1e-5 in mu),
    and the stiff contact (kt = 1.5e13 N/m) slips at v3 within 3e-4 relative from the third step of
    phase 3 on (A 3e-4 = 1e-4 in mu at worst, in the first steps, skipped)."""
    rs = law(dc=1e-4)
    v1, v3 = 1e-6, 1e-5
    dt2 = 1e-8
    log = run_deck(LIFT, tmp_path, {"v1": v1, "n1": 2000, "dt1": 1e-9 / v1, "vlift": 0.3, "dt2": dt2,
                                    "v3": v3, "n3": 200, "dt3": 1e-9 / v3, "Dc": rs.dc, "mu_max": rs.mu_max,
                                    "v_init": rs.v_init, "Et": ET})
    b1, b2, b3 = thermo_blocks(log)
    # the contact before: sliding at steady state of v1, theta = Dc/v1
    assert abs(b1["hold[1]"][-1]) / b1["hold[2]"][-1] == pytest.approx(rs.mu_ss(v1), rel=1e-6)
    e0 = b1["ce[8]"][-1]
    assert e0 > 0
    # the lifted step: Fn = 0 and |Ft| = 0 (the slider carries nothing), still overlapping
    assert b2["hold[2]"][-1] == 0.0 and b2["hold[1]"][-1] == 0.0
    assert b2["y1"][-1] < 0.005
    m = 917 * 4.0 / 3.0 * math.pi * 0.005 ** 3
    kt = KT
    gt = 2 * 0.3 * math.sqrt(m * kt)   # evp: gammat = 2 zeta sqrt(meff kt)
    frac = gt / (kt * dt2 + gt)
    assert 0.2 < frac < 0.3
    assert math.sqrt(b2["ce[8]"][-1] / e0) == pytest.approx(frac, rel=1e-9)
    # afterwards: an aged contact at v3 (first line: the set-up force, zero)
    t = b3["Time"] - b3["Time"][0]
    mu = np.abs(b3["hold[1]"]) / b3["hold[2]"]
    want = rs.mu(v3, rs.theta_at(t, v3, rs.theta_ss(v1)))
    assert mu[3:] == pytest.approx(want[3:], rel=1e-4)
    assert mu[3] - rs.mu_ss(v3) > 0.8


# ---------------------------------------------------------------------------------------
# issue 27: k_t = 0
# ---------------------------------------------------------------------------------------
@pytest.mark.engine
def test_evp_refuses_zero_tangential_stiffness(liggghts, tmp_path):
    v = deck_vars(law(), [(1e-3, 10, 1e-6)] * 3)
    v["Et"] = 0.0
    with pytest.raises(RuntimeError) as err:
        run_deck(DECK, tmp_path, v)
    assert "model evp: tangentialStiffness must be > 0 Pa (got 0 for types 1 1)" in str(err.value)


@pytest.mark.engine
def test_zero_kt_of_a_stock_normal_model_books_no_spring_energy(liggghts, tmp_path):
    """hooke/stiffness accepts kt = 0 (and gammat = 0 in the deck): no tangential force, and the
    stored tangential energy is 0, not 0/0."""
    b = drag(tmp_path, law(), [(1e-3, 50, 1e-6)] * 3, nthermo=10, normal="hooke/stiffness", Et=0.0)
    for blk in b:
        assert np.all(blk["ce[8]"] == 0.0), blk["ce[8]"]
        assert np.all(blk["hold[1]"] == 0.0)
