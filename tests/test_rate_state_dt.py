"""Time-step convergence of the tangential sub-models in free (not prescribed) motion, at the
campaign's time steps (5e-6 s small blocks, 8e-6 s large blocks).

A law that feeds back on the slip speed can be unstable in it; a test that prescribes the slip
speed (tests/test_rate_state.py drags a held sphere) cannot see that. Here the slip speed is free:
  * tests/decks/spring_slider.in: one sphere pulled along a wall by a spring whose anchor moves at V
    (Fn = 1 N, m = 7.3 g, as docs/measured/rate-state-dt/): an explicit mu(v) is unstable below
    dt ~ 2 m V/(Fn A), 4.7e-6 s at 1e-4 and 4.7e-7 s at 1e-5 m/s (measured there: Ft/Fn 0.03
    instead of 1.20 at 1e-5 m/s, dt 5e-6 s);
  * tests/decks/rate_state_belt.in: a 6-sphere rigid clump on a belt at V, held by a stiff tether,
    starting at the belt's speed (every contact's slip speed starts at 0).

Tolerances: 1 % (the issue's bar) between dt = 8e-6 s and dt/2, and against the law's steady state
where the run reaches it (the belt: the state relaxes over tc + Dc/V <= 0.11 s, the window starts
after 1.2 s, so the state is within e^-10 of steady). The implicit scheme measures 1e-5 relative
between 8e-6 and 2e-7 s (slow tier below); the explicit one missed by 40-97 %.
"""

from __future__ import annotations

import math
import re

import pytest

from analysis.measures.rate_state import RateState
from liggghts_run import DECKS, run_deck

SLIDER = DECKS / "spring_slider.in"
BELT = DECKS / "rate_state_belt.in"
DT = 8e-6     # the campaign's large-block step, the larger of the two


def law(**kw) -> RateState:
    # the ratestate case's law (config.yaml), the slider's and the belt's Dc
    p = dict(mu0=0.872, a=0.310, b=0.382, v0=1e-3, dc=1e-5, tc=0.0, mu_max=5.0, v_init=1e-6)
    p.update(kw)
    return RateState(**p)


def slider(tmp_path, tmodel, V, dt, law_=0, T1=0.1, T2=0.3):
    log = run_deck(SLIDER, tmp_path / f"{tmodel}_{law_}_{V}_{dt}",
                   {"V": V, "DT": dt, "T1": T1, "T2": T2, "TMODEL": tmodel, "LAW": law_})
    m = re.search(r"^SLIDER slip (\S+) slip_sd (\S+) mu (\S+) mu_sd (\S+)", log, re.M)
    neg = float(re.search(r"^NEG (\S+)", log, re.M).group(1))
    return dict(slip=float(m.group(1)), slip_sd=float(m.group(2)), mu=float(m.group(3)),
                mu_sd=float(m.group(4)), neg=neg)


def belt(tmp_path, V, dt, law_=0, tc=0.01):
    log = run_deck(BELT, tmp_path / f"belt_{law_}_{V}_{dt}", {"V": V, "dt": dt, "law": law_, "tc": tc})
    m = re.search(r"^BELT slip (\S+) mu (\S+) slip_sd (\S+)", log, re.M)
    return dict(slip=float(m.group(1)), mu=float(m.group(2)), slip_sd=float(m.group(3)))


def close(a, b, tol=0.01):
    return abs(a - b) <= tol * abs(b)


@pytest.mark.engine
@pytest.mark.parametrize("V", [1e-4, 1e-5])
@pytest.mark.parametrize("law_", [0, 1])
def test_rate_state_slider_converged_at_campaign_dt(liggghts, tmp_path, V, law_):
    a = slider(tmp_path, "rate_state", V, DT, law_)
    b = slider(tmp_path, "rate_state", V, DT / 2, law_)
    assert a["neg"] == 0.0, f"the slider ran backwards in {a['neg']:.0%} of the steps at dt {DT}"
    assert close(a["slip"], b["slip"]), f"mean slip speed {a['slip']:.6g} at dt {DT} vs {b['slip']:.6g} at dt/2"
    assert close(a["mu"], b["mu"]), f"Ft/Fn {a['mu']:.6g} at dt {DT} vs {b['mu']:.6g} at dt/2"
    # stable sliding (K = 1e5 N/m > the critical Fn (b - a)/Dc = 7.2e3 N/m): near V, near mu_ss(V)
    assert close(a["slip"], V, 0.1), f"mean slip speed {a['slip']:.4g}, driven at {V}"
    assert close(a["mu"], law().mu_ss(V), 0.02), f"Ft/Fn {a['mu']:.5g} vs the law's mu_ss({V}) = {law().mu_ss(V):.5g}"


@pytest.mark.engine
@pytest.mark.parametrize("law_", [0, 1])
def test_rate_state_free_clump_on_belt(liggghts, tmp_path, law_):
    V = 1e-4
    rs = law(tc=0.01 if law_ else 0.0)
    a = belt(tmp_path, V, DT, law_)
    b = belt(tmp_path, V, DT / 2, law_)
    for r, dt in ((a, DT), (b, DT / 2)):
        assert close(r["slip"], V), f"mean slip speed {r['slip']:.6g} at dt {dt}, belt at {V}"
        assert close(r["mu"], rs.mu_ss(V)), f"Ft/Fn {r['mu']:.6g} at dt {dt} vs mu_ss = {rs.mu_ss(V):.6g}"
        # steady: the slip speed does not swing (the explicit scheme: sd 4x the mean)
        assert r["slip_sd"] < 0.01 * V, f"slip speed sd {r['slip_sd']:.3g} at dt {dt}"
    assert close(a["mu"], b["mu"]), f"Ft/Fn {a['mu']:.6g} at dt {DT} vs {b['mu']:.6g} at dt/2"


@pytest.mark.engine
def test_rate_dependent_slider_converged_in_dt(liggghts, tmp_path):
    """rate_dependent's mu(v) is velocity weakening, so the slider stick-slips (physically: the
    pulling spring is far below the critical stiffness of a law with no state). Its statistics over
    the window must not depend on dt: mean Ft/Fn and its spread within 2 % between 8e-6 s and dt/2
    (the window holds ~30 stick-slip cycles; the seed-free run is deterministic, so the 2 % covers
    the cycle count changing by one between the two dts)."""
    a = slider(tmp_path, "rate_dependent", 1e-5, DT, T1=0.05, T2=0.3)
    b = slider(tmp_path, "rate_dependent", 1e-5, DT / 2, T1=0.05, T2=0.3)
    assert a["mu_sd"] > 0.05, f"no stick-slip (Ft/Fn sd {a['mu_sd']:.3g}): the deck no longer tests it"
    assert close(a["mu"], b["mu"], 0.02), f"mean Ft/Fn {a['mu']:.5g} at dt {DT} vs {b['mu']:.5g} at dt/2"
    assert close(a["mu_sd"], b["mu_sd"], 0.05), f"Ft/Fn sd {a['mu_sd']:.4g} at dt {DT} vs {b['mu_sd']:.4g}"
    assert close(a["slip"], b["slip"], 0.02), f"mean slip {a['slip']:.5g} at dt {DT} vs {b['slip']:.5g}"


@pytest.mark.slow
@pytest.mark.parametrize("law_", [0, 1])
def test_rate_state_slider_dt_to_zero(liggghts, tmp_path, law_):
    """dt = 8e-6 s against dt = 5e-7 s (the explicit scheme's own limit at 1e-5 m/s is 4.7e-7 s):
    the campaign's step within 1 % of the dt -> 0 answer."""
    a = slider(tmp_path, "rate_state", 1e-5, DT, law_)
    z = slider(tmp_path, "rate_state", 1e-5, 5e-7, law_)
    assert close(a["slip"], z["slip"]), f"mean slip {a['slip']:.6g} vs {z['slip']:.6g} at dt 5e-7"
    assert close(a["mu"], z["mu"]), f"Ft/Fn {a['mu']:.6g} vs {z['mu']:.6g} at dt 5e-7"


# ---------------------------------------------------------------------------------------
# issue 27: a small direct effect, free slider at V0
# ---------------------------------------------------------------------------------------
SLIDER_LAW = DECKS / "spring_slider_law.in"


def slider_law(tmp_path, V, dt, **law_vars):
    log = run_deck(SLIDER_LAW, tmp_path / f"law_{V}_{dt}", {"V": V, "DT": dt, "T1": 0.1, "T2": 0.3, **law_vars})
    m = re.search(r"^SLIDER slip (\S+) slip_sd (\S+) mu (\S+) mu_sd (\S+)", log, re.M)
    neg = float(re.search(r"^NEG (\S+)", log, re.M).group(1))
    return dict(slip=float(m.group(1)), slip_sd=float(m.group(2)), mu=float(m.group(3)),
                mu_sd=float(m.group(4)), neg=neg)


@pytest.mark.engine
@pytest.mark.parametrize("a", [0.002, 1e-4])
def test_small_direct_effect_slider_slides_at_mu0(liggghts, tmp_path, a):
    """A = B (velocity-neutral: mu_ss = mu0 at every speed), driven at V0 = 1e-3 m/s, at the
    campaign's dt and dt/2. mu/A = 436 (A = 0.002) and 8720 (A = 1e-4): until issue 27 the solve's
    direct path overflowed above mu/A ~ 355 and the contact never slipped (Ft/Fn grew with the
    pulling spring, 218 at the end of the run, past the cap mu_max = 5). Tolerances: the law's steady
    state is mu0 to A exp(-2 mu0/A) (0 in double here), and the slider starts in steady sliding (the
    pulling spring pre-stretched to the phase-1 force); the window's means were measured within 4e-12
    of V0 and mu0 at both dt (the deck prints 12 digits), with a per-step spread of Ft/Fn of 7e-7:
    1e-6 for the means and for dt against dt/2 is above both and far below any lost slip."""
    # the regularisation's distance from the log form's mu0 at V0 (the Python mirror's exp(psi/a)
    # overflows here, so the bound is checked instead)
    assert a * math.exp(-2 * 0.872 / a) < 1e-12
    r = {}
    for dt in (DT, DT / 2):
        r[dt] = slider_law(tmp_path, 1e-3, dt, A=a, B=a)
        assert r[dt]["neg"] == 0.0
        assert r[dt]["slip"] == pytest.approx(1e-3, rel=1e-6), r[dt]
        assert r[dt]["mu"] == pytest.approx(0.872, rel=1e-6), r[dt]
    assert r[DT]["mu"] == pytest.approx(r[DT / 2]["mu"], rel=1e-6)
    assert r[DT]["slip"] == pytest.approx(r[DT / 2]["slip"], rel=1e-6)
