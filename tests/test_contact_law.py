"""Analytic tests of our contact sub-models (normal `evp`, tangential `rate_dependent`) and of
the energy tally of `fix contact/energy`, each on a tiny deck in tests/decks/.

Tolerances: where the model imposes a value exactly (Coulomb limit while sliding, plastic cap),
we ask for 1e-6 relative — the only error is floating-point round-off of a few operations.
Where time integration enters, the tolerance is derived from the step (stated at each test).
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from liggghts_run import DECKS, incline_slide_ode, paper_eq1, run_cpp_unit, run_deck, thermo_blocks

pytestmark = pytest.mark.engine


# ---------------------------------------------------------------------------------------
# mu(v): a held sphere on a wall sliding at v
# ---------------------------------------------------------------------------------------
SPEEDS = [1e-7, 5e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]


@pytest.mark.parametrize("v", SPEEDS)
def test_ft_over_fn_is_mu_of_v(liggghts, tmp_path, v):
    # wall travel 1e-9 m per step: 2000 steps reach the Coulomb limit (mu Fn / kt <= 1.9e-6 m)
    log = run_deck(DECKS / "slide_wall.in", tmp_path, {"v": v})
    last = thermo_blocks(log)[-1]
    ft, fn = last["hold[1]"][-1], last["hold[2]"][-1]
    assert fn == pytest.approx(4.0, rel=1e-9)  # kn * delta0 = 4e8 Pa * 0.01 m * 1e-6 m
    # sliding: |Ft| = mu(v) Fn is imposed by rescaling, so only round-off remains (1e-6);
    # the issue asks for 1 %
    assert ft / fn == pytest.approx(paper_eq1(v), rel=1e-6)


def test_constant_mu_is_flat(liggghts, tmp_path):
    for v in (1e-7, 1e-4, 1e-1):
        log = run_deck(DECKS / "slide_wall.in", tmp_path / f"v{v}",
                       {"v": v, "mu_slow": 0.4, "mu_fast": 0.4})
        last = thermo_blocks(log)[-1]
        assert last["hold[1]"][-1] / last["hold[2]"][-1] == pytest.approx(0.4, rel=1e-6)


@pytest.mark.parametrize("bad,needle", [
    ({"v_low": 1e-2, "v_high": 1e-6}, "frictionSpeedHigh must be > frictionSpeedLow"),
    ({"mu_slow": -0.1}, "coeffFrictionSlow requires values between"),
])
def test_bad_friction_parameters_are_rejected(liggghts, tmp_path, bad, needle):
    with pytest.raises(RuntimeError) as err:
        run_deck(DECKS / "slide_wall.in", tmp_path, {"v": 1e-4, "nstick": 10, "nslide": 10, **bad})
    assert needle in str(err.value)


# ---------------------------------------------------------------------------------------
# energy histograms on the sliding sphere
# ---------------------------------------------------------------------------------------
def test_histogram_totals_on_steady_sliding(liggghts, tmp_path):
    v, n_stick, n_settle, n_slide = 2e-4, 500, 3000, 2000
    dt = 1e-9 / v
    # deck runs nstick then nslide; use three runs: stick-only, settle, sliding window
    deck = tmp_path / "slide3.in"
    text = (DECKS / "slide_wall.in").read_text()
    text = text.replace("run ${nstick}\nrun ${nslide}",
                        f"run {n_stick}\nrun {n_settle}\nrun {n_slide}")
    deck.write_text(text)
    log = run_deck(deck, tmp_path, {"v": v})
    stick, settle, slide = thermo_blocks(log)

    # stick phase: kt v t stays below mu Fn for 500 steps (0.5e-6 m < 1.6e-6 m)
    assert stick["ce[2]"][-1] == 0.0, "true friction must stay zero while the contact sticks"
    # paper measure in stick: sum_k (kt v k dt + gamma_t v) v dt
    kt, zeta, m = 1.5e6, 0.3, 917 * 4 / 3 * math.pi * 0.005**3
    gt = 2 * zeta * math.sqrt(m * kt)
    n = n_stick
    expected = kt * v * v * dt * dt * n * (n + 1) / 2 + gt * v * v * dt * n
    assert stick["ce[4]"][-1] == pytest.approx(expected, rel=1e-6)

    # steady sliding window: both totals grow by Ft v t_slide; the friction measure exceeds
    # it by the last step's elastic increment, kt v dt / (2 Ft) ~ 5e-4 relative (< 0.5 %)
    ft = slide["hold[1]"][-1]
    work = ft * v * n_slide * dt
    assert slide["ce[2]"][-1] - slide["ce[2]"][0] == pytest.approx(work, rel=5e-3)
    assert slide["ce[4]"][-1] - slide["ce[4]"][0] == pytest.approx(work, rel=5e-3)

    hist = pd.read_csv(tmp_path / "slide_hist.csv")
    pw = hist[hist.contact == "pw"]
    assert hist[hist.contact == "pp"][["e_paper", "e_friction"]].to_numpy().sum() == 0.0
    # the histogram holds everything the totals hold (nothing dropped)
    assert pw.e_friction.sum() == pytest.approx(slide["ce[2]"][-1], rel=1e-9)
    assert pw.e_paper.sum() == pytest.approx(slide["ce[4]"][-1], rel=1e-9)
    # all friction energy sits in the bin of (v, Ft)
    lv, lf = math.log10(v), math.log10(ft)
    in_bin = pw[(pw.logv_lo <= lv) & (lv < pw.logv_hi) & (pw.logf_lo <= lf) & (lf < pw.logf_hi)]
    assert len(in_bin) == 1
    assert in_bin.e_friction.iloc[0] == pytest.approx(pw.e_friction.sum(), rel=1e-12)
    assert in_bin.e_paper.iloc[0] >= slide["ce[4]"][-1] - slide["ce[4]"][0]


def test_histogram_counts_out_of_range_contacts(liggghts, tmp_path):
    # slip-rate bins 1e-3..1 m/s: a contact sliding at 2e-4 m/s lands in the underflow bin
    log = run_deck(DECKS / "slide_wall.in", tmp_path, {"v": 2e-4, "vmin": 1e-3, "vmax": 1, "nv": 30})
    last = thermo_blocks(log)[-1]
    hist = pd.read_csv(tmp_path / "slide_hist.csv")
    under = hist[np.isneginf(hist.logv_lo)]
    assert (under.iv == 0).all() and len(under) >= 1
    assert under.e_friction.sum() == pytest.approx(last["ce[2]"][-1], rel=1e-9)
    assert hist.e_paper.sum() == pytest.approx(last["ce[4]"][-1], rel=1e-9)
    # every bin is written, empty ones as 0: (NV+2) x (NF+2) rows per contact kind
    assert len(hist) == 2 * (30 + 2) * (70 + 2)


# ---------------------------------------------------------------------------------------
# incline: stick below atan(mu_slow), slide above; energy closes
# ---------------------------------------------------------------------------------------
def incline(tmp_path: Path, theta: float, **extra) -> dict:
    log = run_deck(DECKS / "incline.in", tmp_path / f"theta{theta}", {"theta": theta, **extra})
    return thermo_blocks(log)[-1]


@pytest.mark.parametrize("theta", [20.0, 30.0, 34.0])
def test_block_sticks_below_atan_mu_slow(liggghts, tmp_path, theta):
    # Tilted slowly (0.1 s): the springs load at ~3e-8 m/s, far below v_low, so mu = mu_slow.
    # A sudden tilt makes the springs ring at g sin(theta)/omega ~ 1e-4 m/s, where
    # mu(1e-4) = 0.4 < tan(30 deg): the block then slips and runs away (velocity weakening);
    # test_sudden_tilt_destabilises_rate_dependent_block pins that down.
    th = incline(tmp_path, theta, t_ramp=0.1, t_end=0.2)
    # creep bound: the two tangential springs carry m g sin(theta): m g / (2 kt) < 3.1e-9 m
    assert abs(th["x"][-1]) < 1e-8
    assert abs(th["vx"][-1]) < 1e-6


@pytest.mark.parametrize("theta", [30.0, 34.0])
def test_block_sticks_constant_mu_even_when_tilted_suddenly(liggghts, tmp_path, theta):
    th = incline(tmp_path, theta, mu_fast=0.7)
    assert abs(th["x"][-1]) < 1e-8


def test_sudden_tilt_destabilises_rate_dependent_block(liggghts, tmp_path):
    th = incline(tmp_path, 30.0)
    a = 9.81 * (math.sin(math.radians(30)) - 0.1 * math.cos(math.radians(30)))
    # after the slip starts, mu = mu_fast: the block accelerates at g (sin - 0.1 cos)
    assert th["x"][-1] > 0.01
    assert np.diff(th["vx"])[-1] / np.diff(th["Time"])[-1] == pytest.approx(a, rel=1e-3)


def test_block_slides_above_atan_mu_constant(liggghts, tmp_path):
    theta, mu = 40.0, 0.7
    th = incline(tmp_path, theta, mu_fast=mu)
    t = th["Time"][-1]
    a = 9.81 * (math.sin(math.radians(theta)) - mu * math.cos(math.radians(theta)))
    # onset takes the springs' elastic range (~1e-9 m): negligible against 0.02 m
    assert th["x"][-1] == pytest.approx(0.5 * a * t * t, rel=1e-3)
    assert th["vx"][-1] == pytest.approx(a * t, rel=1e-3)


def test_block_slides_rate_dependent_as_ode(liggghts, tmp_path):
    theta = 36.0  # just above atan(0.7) = 34.99 deg: slow start, then mu(v) drops
    th = incline(tmp_path, theta, t_end=0.3)
    # the engine starts at v = 0 with mu(0) = 0.7 < tan(36 deg), so sliding starts at once
    x, v = incline_slide_ode(theta, th["Time"][-1])
    # 1 %: the engine's mu uses the half-step velocity; the ODE is smooth except at the kinks
    assert th["vx"][-1] == pytest.approx(v, rel=1e-2)
    assert th["x"][-1] == pytest.approx(x, rel=1e-2)


@pytest.mark.parametrize("theta,mu_fast", [(40.0, 0.1), (40.0, 0.7), (36.0, 0.1)])
def test_incline_energy_budget_closes(liggghts, tmp_path, theta, mu_fast):
    th = incline(tmp_path, theta, mu_fast=mu_fast)
    work_gravity = th["wg"][-1]
    stored = th["ke"][-1] + th["ce[7]"][-1] + th["ce[8]"][-1]
    dissipated = th["ce[2]"][-1] + th["ce[5]"][-1]
    # velocity Verlet with trapezoidal work: closure is exact but for a boundary term of
    # order F^2 dt^2 / m; 1e-4 of the work in is far above that and far below any real leak
    assert dissipated > 0
    assert stored + dissipated == pytest.approx(work_gravity, rel=1e-4)
    # friction work = mu(v) N x summed: the paper measure and true friction agree while sliding
    assert th["ce[2]"][-1] == pytest.approx(th["ce[4]"][-1], rel=1e-3)


# ---------------------------------------------------------------------------------------
# constant mu: rate_dependent == stock history
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("normal", ["hooke/stiffness", "evp"])
def test_constant_mu_matches_stock_history(liggghts, tmp_path, normal):
    dumps = {}
    for tangential in ("history", "rate_dependent"):
        out = tmp_path / f"{tangential}.dump"
        log = run_deck(DECKS / "packed_box.in", tmp_path / tangential,
                       {"normal": normal, "tangential": tangential, "mu": 0.4, "out": out})
        dumps[tangential] = np.loadtxt(out, skiprows=9)
        ke = thermo_blocks(log)[-1]["ke"]
    # 20000 steps (> 1000), 60 spheres poured onto the floor: they collided and lost energy
    assert ke[-1] < 0.5 * ke.max()
    a, b = dumps["history"], dumps["rate_dependent"]
    assert a.shape == b.shape == (60, 13)
    # same operations in the same order: identical to the last bit (round-off bound 1e-12)
    assert np.max(np.abs(a - b)) <= 1e-12


# ---------------------------------------------------------------------------------------
# normal evp: elastic rebound, restitution, plastic cap
# ---------------------------------------------------------------------------------------
def collide(tmp_path: Path, zeta: float) -> dict:
    log = run_deck(DECKS / "normal_pair.in", tmp_path / f"z{zeta}",
                   {"mode": "collide", "damping": zeta, "v0": 0.1, "dt": 1e-7})
    return thermo_blocks(log)[-1]


def test_elastic_rebound_without_dashpot(liggghts, tmp_path):
    th = collide(tmp_path, 0.0)
    assert th["vx2"][-1] == pytest.approx(0.1, rel=1e-4)  # e = 1; O(dt omega)^2 ~ 1e-4
    # contact duration pi sqrt(m / kn): sphere 1 is frozen, which LIGGGHTS treats as
    # infinitely heavy (meff = m of the moving sphere)
    m = 917 * 4 / 3 * math.pi * 0.005**3
    t_c = math.pi * math.sqrt(m / 4.0e6)
    touching = th["Time"][th["overlap"] > 0]
    assert touching.max() - touching.min() == pytest.approx(t_c, abs=2e-7)  # 2 steps
    assert th["ce[5]"][-1] == 0.0


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.6])
def test_restitution_of_dashpot(liggghts, tmp_path, zeta):
    th = collide(tmp_path, zeta)
    # linear spring-dashpot, compressive only: contact ends when kn d + gamma d' = 0, at
    # omega_d t* = pi - atan(2 z sqrt(1-z^2) / (1-2 z^2)) (z < 1/sqrt 2); e = -d'(t*)/v0
    w = math.sqrt(4.0e6 / (917 * 4 / 3 * math.pi * 0.005**3))  # meff = m (frozen partner)
    wd = w * math.sqrt(1 - zeta**2)
    t = (math.pi - math.atan2(2 * zeta * math.sqrt(1 - zeta**2), 1 - 2 * zeta**2)) / wd
    e = math.exp(-zeta * w * t) * -(math.cos(wd * t) - zeta * w / wd * math.sin(wd * t))
    # dt = 1e-7 s resolves the 2.4e-5 s contact with ~240 steps: 0.5 %
    assert th["vx2"][-1] / 0.1 == pytest.approx(e, rel=5e-3)
    # the kinetic energy lost is the viscous dissipation counted by the tally (trapezoidal
    # dashpot work, consistent with velocity Verlet: round-off plus O((omega dt)^2) ~ 1e-5)
    m2 = 917 * 4 / 3 * math.pi * 0.005**3
    lost = 0.5 * m2 * (0.1**2 - th["vx2"][-1] ** 2)
    assert th["ce[5]"][-1] == pytest.approx(lost, rel=1e-4)


def test_plastic_limit_caps_force(liggghts, tmp_path):
    sigma_p, t, r, kn = 1e7, 0.01, 0.005, 4.0e6
    log = run_deck(DECKS / "normal_pair.in", tmp_path,
                   {"mode": "press", "plastic": sigma_p, "v0": 1e-3, "dt": 1e-6, "depth": 1e-4})
    load, unload = thermo_blocks(log)
    d, f = load["overlap"], -load["fx1"]
    chord = 2 * np.sqrt(np.clip(r * r - ((2 * r - d) / 2) ** 2, 0, None))
    cap = sigma_p * t * chord
    elastic = d < 1e-5  # crossover kn d = cap at d = 1.25e-5 m
    assert np.allclose(f[elastic & (d > 0)], kn * d[elastic & (d > 0)], rtol=1e-6)
    assert np.allclose(f[d > 1.5e-5], cap[d > 1.5e-5], rtol=1e-6)
    assert load["ce[13]"][-1] == 1  # one contact at the limit now
    # unloading: slope kn from the cap, force zero at the permanent overlap, never tensile
    du, fu = unload["overlap"], -unload["fx1"]
    assert fu.min() >= 0.0
    dp = d[-1] - f[-1] / kn
    loaded = fu > 0
    assert np.allclose(fu[loaded], kn * (du[loaded] - dp), rtol=1e-6)
    # energy: the work of the load-unload loop is the plastic dissipation
    dd = np.concatenate([d, du])
    ff = np.concatenate([f, fu])
    loop_work = np.trapezoid(ff, dd)
    # thermo every 2000 steps of 1e-9 m: trapezoid error of the loop integral ~0.5 %
    assert unload["ce[6]"][-1] == pytest.approx(loop_work, rel=1e-2)
    assert unload["ce[7]"][-1] == 0.0


# ---------------------------------------------------------------------------------------
# C++ unit test of mu(v) alone
# ---------------------------------------------------------------------------------------
def test_friction_law_cpp_unit(tmp_path):
    run_cpp_unit("test_friction_law.cpp", tmp_path)


# ---------------------------------------------------------------------------------------
# tangential dashpot switch (pair_style ... tangential_damping on|off; deck variable tdamp)
# ---------------------------------------------------------------------------------------
def ring_tangentially(tmp_path: Path, tdamp: str, zeta: float) -> dict:
    # overlap 1e-5 m: Fn = 40 N; v0 = 0.01 m/s gives a spring force v0 sqrt(kt m) = 0.27 N, far
    # below mu_fast Fn = 4 N, so the contact sticks and the sphere is a linear oscillator in y
    log = run_deck(DECKS / "normal_pair.in", tmp_path / f"{tdamp}{zeta}",
                   {"mode": "tshear", "damping": zeta, "v0": 0.01, "depth": 1e-5, "tdamp": tdamp, "dt": 2e-8})
    return thermo_blocks(log)[-1]


M_SPHERE = 917 * 4 / 3 * math.pi * 0.005**3
# kt = 1.5e8 Pa x 0.01 m; the normal force Fn = kn depth = 40 N turns with the contact normal, a
# geometric (negative) stiffness Fn / d along y (d = centre distance): w^2 = (kt - Fn/d) / m, 0.27 %
# below kt/m (measured period: 1e-6 of this); frozen partner: meff = m
W_RING = math.sqrt((1.5e6 - 4.0e6 * 1e-5 / (0.01 - 1e-5)) / M_SPHERE)


def ring_energy(th: dict) -> np.ndarray:
    """KE + normal and tangential spring energy, relative to the normal spring energy at the start."""
    return th["ke2"] + th["ce[7]"] - th["ce[7]"][0] + th["ce[8]"]


def test_tangential_damping_off_rings_without_loss(liggghts, tmp_path):
    th = ring_tangentially(tmp_path, "off", 0.3)
    e0 = 0.5 * M_SPHERE * 0.01**2
    # no tangential dashpot: the normal dashpot sees only the tiny normal velocity of the y swing
    # (v y / r ~ 4e-7 m/s): < 1e-6 e0
    assert th["ce[5]"][-1] < 1e-6 * e0
    # the energy stays e0 over ~4.5 periods; the spring sums are taken before the force
    # evaluation, half a step from the KE: an O(w dt / 2) = 6e-4 wobble
    assert ring_energy(th) == pytest.approx(np.full(len(th["ke2"]), e0), rel=1e-3)
    # the last period's peak speed is still v0 (sampled every 50 steps of a 5600-step period:
    # the sampled peak is within (pi 50 / 5600)^2 / 2 = 4e-4 of it); with the dashpot (zeta 0.1)
    # it would be 0.06 v0
    last = th["Time"] > th["Time"][-1] - 2 * math.pi / W_RING
    assert np.abs(th["vy2"][last]).max() == pytest.approx(0.01, rel=1e-3)
    assert th["ce[1]"][-1] == 0.0          # it never slipped


@pytest.mark.parametrize("zeta", [0.1, 0.3])
def test_tangential_dashpot_decays_as_damped_oscillator(liggghts, tmp_path, zeta):
    th = ring_tangentially(tmp_path, "on", zeta)
    # gamma_t = 2 zeta sqrt(m kt) (docs/commands/normal_model_evp.md): decay rate zeta sqrt(kt/m)
    rate = zeta * math.sqrt(1.5e6 / M_SPHERE)
    wd = math.sqrt(W_RING**2 - rate**2)
    t = th["Time"]
    v = 0.01 * np.exp(-rate * t) * (np.cos(wd * t) - rate / wd * np.sin(wd * t))
    # dt = 2e-8 s is w dt = 1.1e-3; the dashpot acts on the half-step velocity: an O(zeta w dt)
    # relative error of the decay, within 1e-3 v0 over the 4.5 periods
    assert np.abs(th["vy2"] - v).max() < 1e-3 * 0.01
    # what the oscillator lost is the dashpot work the tally counts (to the half-step stagger)
    e0 = 0.5 * M_SPHERE * 0.01**2
    assert ring_energy(th)[-1] + th["ce[5]"][-1] == pytest.approx(e0, rel=1e-3)
    assert th["ce[5]"][-1] > 0.9 * e0


# ---------------------------------------------------------------------------------------
# the books keep a spring whose contact ends, and count "stored now" once per step
# ---------------------------------------------------------------------------------------
SEPARATE = DECKS / "separate.in"


def separate_rows(tmp_path, **v):
    log = run_deck(SEPARATE, tmp_path, v)
    blocks = thermo_blocks(log)
    return blocks[0], blocks[1]


@pytest.mark.engine
@pytest.mark.parametrize("tangential", ["rate_dependent", "rate_state"])
@pytest.mark.parametrize("pair", [0, 1])
def test_spring_of_an_ended_contact_is_booked(liggghts, tmp_path, tangential, pair):
    """A loaded contact that ends within one step (pair 0: a sphere lifted off a wall, whose
    history LIGGGHTS clears; pair 1: a sphere lifted off a sphere, surfacesClose) held
    E_t = |Ft|^2/(2 kt); no force does work in that step, so the books move E_t from stored
    (f_ce[8]) to dissipated (viscous, f_ce[5]) -- to round-off (1e-9 of E_t). Before the fix the
    viscous total did not move and E_t vanished from the books."""
    load, after = separate_rows(tmp_path, tangential=tangential, pair=pair)
    e_t = load["ce[8]"][-1]
    assert e_t > 1e-8, "the spring was not loaded: the deck no longer tests this"
    assert after["ce[8]"][-1] == 0.0
    assert after["ce[5]"][-1] - load["ce[5]"][-1] == pytest.approx(e_t, rel=1e-9)


@pytest.mark.engine
@pytest.mark.parametrize("tangential", ["rate_dependent", "rate_state"])
@pytest.mark.parametrize("pair", [0, 1])
def test_books_across_a_restart_equal_a_straight_run(liggghts, tmp_path, tangential, pair):
    """The loaded contact of separate.in ends in the first step after a restart: the load, then
    write_restart, read_restart and the separation must book what the straight run books -- to
    1e-12 of the energy put in (the same arithmetic; the restart round-trips doubles). Before the
    fix the springs of the last step were not in the restart: the viscous total missed E_t."""
    v = {"tangential": tangential, "pair": pair}
    straight = thermo_blocks(run_deck(SEPARATE, tmp_path / "straight", v))
    run_deck(SEPARATE, tmp_path / "split", {**v, "stage": 1})
    resumed = thermo_blocks(run_deck(SEPARATE, tmp_path / "split", {**v, "stage": 2}))[-1]
    load, after = straight
    put_in = load["ce[5]"][-1] + load["ce[8]"][-1] + load["ce[7]"][-1] + load["ce[1]"][-1] + load["ce[2]"][-1]
    assert load["ce[8]"][-1] > 1e-8, "the spring was not loaded: the deck no longer tests this"
    for col in ("ce[1]", "ce[2]", "ce[5]", "ce[7]", "ce[8]"):
        assert abs(resumed[col][-1] - after[col][-1]) <= 1e-12 * put_in, col


# ---------------------------------------------------------------------------------------
# what a run does not ask for is not computed (fix contact/energy budget / histogram / pairs)
# ---------------------------------------------------------------------------------------
def _separate_with(tmp_path, fixline: str, thermo: str | None = None) -> Path:
    """separate.in with its fix contact/energy line (and optionally its thermo_style) replaced."""
    text = SEPARATE.read_text()
    old = "fix ce all contact/energy histogram no   # the tests read the books (f_ce) only"
    assert old in text, "separate.in's fix line changed: update this test"
    text = text.replace(old, fixline)
    if thermo is not None:
        text = text.replace("thermo_style custom step f_ce[1] f_ce[2] f_ce[5] f_ce[7] f_ce[8]", thermo)
    tmp_path.mkdir(parents=True, exist_ok=True)
    deck = tmp_path / "deck.in"
    deck.write_text(text)
    return deck


@pytest.mark.engine
def test_an_opted_out_histogram_is_not_written(liggghts, tmp_path):
    """`histogram no` keeps the contact histogram off (no bins queued, no file); the default keeps
    it, `pairs yes` alone writes only the pair file; the books are the same in all three."""
    books = {}
    for name, line in (("default", "fix ce all contact/energy"),
                       ("off", "fix ce all contact/energy histogram no"),
                       ("pairs", "fix ce all contact/energy histogram no pairs yes pairfile pairs.csv")):
        d = tmp_path / name
        books[name] = thermo_blocks(run_deck(_separate_with(d, line), d, {"nload": 50}))
        assert (d / "contact_energy_histogram.csv").exists() == (name == "default"), name
        assert (d / "pairs.csv").exists() == (name == "pairs"), name
    for name in ("off", "pairs"):
        for blk, ref in zip(books[name], books["default"]):
            for col in ref:
                assert np.array_equal(blk[col], ref[col]), (name, col)


@pytest.mark.engine
@pytest.mark.parametrize("fixline, thermo, message", [
    ("fix ce all contact/energy budget no", None,
     "fix contact/energy: f_ce[1] (friction_pp) is not computed: this fix was given 'budget no' (give 'budget yes' to book it)"),
    ("fix ce all contact/energy", "thermo_style custom step f_ce[19]",
     "fix contact/energy: f_ce[19] (ipaper_pp) is not computed: this fix was given 'pairs no' (give 'pairs yes' to book it)"),
    ("fix ce all contact/energy histogram no file h.csv", None,
     "fix contact/energy: 'file' names the contact histogram, which 'histogram no' turns off"),
    ("fix ce all contact/energy histogram no every 10", None,
     "fix contact/energy: 'every' writes the histograms, and 'histogram no' with 'pairs no' keeps none"),
    ("fix ce all contact/energy budget maybe", None, "fix contact/energy: 'budget' needs yes or no"),
])
def test_asking_for_an_opted_out_quantity_is_one_clear_error(liggghts, tmp_path, fixline, thermo, message):
    with pytest.raises(RuntimeError) as err:
        run_deck(_separate_with(tmp_path, fixline, thermo), tmp_path, {"nload": 10})
    assert message in str(err.value)


@pytest.mark.engine
def test_budget_no_runs_when_nothing_reads_the_books(liggghts, tmp_path):
    """`budget no` with a histogram: the run goes, and the histogram holds what it holds with the
    budget on (the bins do not depend on the scalar books)."""
    th = "thermo_style custom step"
    h = {}
    for name, line in (("on", "fix ce all contact/energy file h.csv"),
                       ("off", "fix ce all contact/energy budget no file h.csv")):
        d = tmp_path / name
        run_deck(_separate_with(d, line, th), d, {"nload": 50, "pair": 1})
        h[name] = (d / "h.csv").read_bytes()
    assert h["on"] == h["off"]
    assert pd.read_csv(io.BytesIO(h["on"]))["e_paper"].sum() > 0.0, "nothing binned: the deck no longer tests this"


# ---------------------------------------------------------------------------------------
# C++ unit test of the histogram binning: every double in the bin of 31ea499's log10 binning
# ---------------------------------------------------------------------------------------
def test_contact_bins_cpp_unit(tmp_path):
    run_cpp_unit("test_contact_bins.cpp", tmp_path)


@pytest.mark.engine
def test_a_second_contact_energy_fix_is_refused(liggghts, tmp_path):
    """The tally is one per run: a second fix would book every ended spring twice and wipe the
    first's totals. One line names the fix that keeps the books."""
    deck = tmp_path / "two.in"
    deck.write_text(SEPARATE.read_text().replace("fix ce all contact/energy",
                                                 "fix ce all contact/energy\nfix ce2 all contact/energy"))
    with pytest.raises(RuntimeError) as err:
        run_deck(deck, tmp_path, {"nload": 10})
    assert "fix contact/energy: fix ce already keeps the books of this run" in str(err.value)
    # the same ID again replaces it (LAMMPS' own rule): allowed
    deck.write_text(SEPARATE.read_text().replace("fix ce all contact/energy",
                                                 "fix ce all contact/energy\nfix ce all contact/energy"))
    run_deck(deck, tmp_path / "same", {"nload": 10})


@pytest.mark.engine
def test_stored_energy_counted_once_with_compute_pair_gran_local(liggghts, tmp_path):
    """compute pair/gran/local runs extra force passes (computeflag 0) on its output steps -- here
    every step: the "stored now" sums (elastic_n, elastic_t, contacts) must equal a run without it,
    bitwise (the same arithmetic in the same order). Before the fix they were doubled."""
    a, _ = separate_rows(tmp_path / "plain", pair=1)
    b, _ = separate_rows(tmp_path / "local", pair=1, local=1)
    for col in ("ce[7]", "ce[8]", "ce[5]"):
        assert np.array_equal(a[col], b[col]), col
