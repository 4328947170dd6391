"""Analytic tests of the block-pair interaction histogram of `fix contact/energy` (`pairs yes`) and
of the stick/slip split of the paper measure, on tests/decks/block_pairs.in: one rigid clump (a row
of n spheres) held still in face contact with a wall sliding at v (mode wall), or with a second
clump moving at v (mode block). Every sphere contact has the overlap delta0 and the relative speed v.

Tolerances:
- Sums of the same per-contact terms grouped differently (file vs global vector, interactions vs
  contacts when all contacts of the interaction are identical and parallel): 1e-9 relative. The
  only errors are round-off and the file's 11 significant digits (%.10e).
- Values the model imposes exactly (Coulomb limit, relative speed): located with fine bins of
  width ~1e-4 relative; the fast log10 of the binning errs by < 1e-5 decades (2.3e-5 relative),
  so we ask for two bin widths.
- Block on block: the lower row moves 1e-5 m over the run, which tilts each contact by
  x/d <= 1e-3 rad (|v_t| = v cos 1e-3, 5e-7 relative) and changes the overlap by < 1e-3 relative,
  so there we compare the interaction with the engine's own contacts, not with kn delta0.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from liggghts_run import DECKS, paper_eq1, run_deck, thermo_blocks

pytestmark = pytest.mark.engine

KN_DELTA = 4.0e8 * 0.01 * 1e-5   # normalStiffness x thickness x delta0 = 40 N per contact
KT = 1.5e8 * 0.01                # tangential stiffness [N/m]
DX = 1e-9                        # travel per step [m]
NSTICK, NSETTLE, NSLIDE = 2000, 6000, 2000


def run(tmp: Path, **var) -> dict:
    log = run_deck(DECKS / "block_pairs.in", tmp, var)
    stick, settle, slide = thermo_blocks(log)[-3:]
    read = lambda name: pd.read_csv(tmp / name) if (tmp / name).exists() else None  # noqa: E731
    return {"stick": stick, "slide": slide, "dir": tmp,
            "c_stick": read("bp_stick.csv"), "p_stick": read("bp_stick_pairs.csv"),
            "c_slide": read("bp_slide.csv"), "p_slide": read("bp_slide_pairs.csv")}


def fine_bins(v: float, f_contact: float, n: int) -> dict:
    """One v bin of +-1e-4 around v; F bins of ~1e-4 relative from f_contact/1.01 to n f_contact*1.01."""
    lo, hi = f_contact / 1.01, n * f_contact * 1.01
    nf = int(math.ceil(math.log10(hi / lo) / 4.343e-5))  # 1e-4 relative = 4.343e-5 decades
    return {"vmin": v * (1 - 1e-4), "vmax": v * (1 + 1e-4), "nv": 1, "fmin": lo, "fmax": hi, "nf": nf}


def energetic(h: pd.DataFrame) -> pd.DataFrame:
    return h[(h.e_paper != 0) | (h.e_friction != 0)]


def mean_logf(h: pd.DataFrame) -> float:
    """Energy-weighted mean of the bin centres in log10 F (interior bins only)."""
    e = energetic(h)
    assert np.isfinite(e.logf_lo).all() and np.isfinite(e.logf_hi).all(), "energy in an F under/overflow bin"
    return float(np.average(0.5 * (e.logf_lo + e.logf_hi), weights=e.e_paper))


def last(block: dict, k: int) -> float:
    return block[f"ce[{k}]"][-1]


# ---------------------------------------------------------------------------------------
# block on a sliding wall: n contacts = one interaction with the summed force and speed v
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [2, 5])
def test_block_on_wall_is_one_interaction(liggghts, tmp_path, n):
    v = 2e-3  # log10 v = -2.70, mu = 0.2048: away from bin edges
    fk = paper_eq1(v) * KN_DELTA
    r = run(tmp_path, mode="wall", v=v, n=n, **fine_bins(v, fk, n))
    p, c = r["p_slide"], r["c_slide"]
    # exactly one interaction per step, made of the n sphere contacts
    assert p.n_interactions.sum() == NSLIDE
    assert p.n_contacts.sum() == n * NSLIDE
    assert energetic(p).contact.eq("pw").all() and energetic(c).contact.eq("pw").all()
    # its slip rate is the wall speed: all its energy in the one interior v bin (+-1e-4)
    assert (energetic(p).iv == 1).all() and (energetic(c).iv == 1).all()
    # its force is the vector sum n mu(v) Fn of the contacts' forces (+- 2 fine bins)
    width = 4.343e-5 * 1.0001
    assert mean_logf(p) == pytest.approx(math.log10(n * fk), abs=2 * width)
    assert mean_logf(c) == pytest.approx(math.log10(fk), abs=2 * width)
    # energies: the paper measure of the interaction equals its contacts' (they are parallel and
    # equally fast); the true slip dissipation is the contacts' sum; file = global vector
    sl = r["slide"]
    assert p.e_paper.sum() == pytest.approx(c.e_paper.sum(), rel=1e-9)
    assert p.e_paper.sum() == pytest.approx(last(sl, 20), rel=1e-9)      # ipaper_pw
    assert last(sl, 20) == pytest.approx(last(sl, 4), rel=1e-9)           # = paper_pw
    assert p.e_friction.sum() == pytest.approx(last(sl, 2), rel=1e-9)     # = friction_pw
    assert c.e_friction.sum() == pytest.approx(last(sl, 2), rel=1e-9)
    # steady sliding: |Ft| v dt per step with |Ft| = n mu Fn
    assert last(sl, 20) == pytest.approx(n * fk * v * (DX / v) * NSLIDE, rel=1e-6)
    assert last(sl, 23) == 1 and last(sl, 24) == NSLIDE


def test_block_on_block_is_one_interaction(liggghts, tmp_path):
    v, n = 2e-2, 4  # mu = mu_fast = 0.1 (flat), log10 v = -1.70
    fk = paper_eq1(v) * KN_DELTA
    r = run(tmp_path, mode="block", v=v, n=n, **fine_bins(v, fk, n))
    p, c, sl = r["p_slide"], r["c_slide"], r["slide"]
    assert p.n_interactions.sum() == NSLIDE
    assert p.n_contacts.sum() == n * NSLIDE
    assert energetic(p).contact.eq("pp").all() and energetic(c).contact.eq("pp").all()
    # slip rate: the lower block's speed (within cos 1e-3 rad), one +-1e-4 bin
    assert (energetic(p).iv == 1).all()
    # summed force: the interaction sits log10(n) above its contacts (+- 2 fine bins)
    width = 4.343e-5 * 1.0001
    assert mean_logf(p) - mean_logf(c) == pytest.approx(math.log10(n), abs=2 * width)
    # and within 1e-3 of n mu kn delta0 (overlap drift, see the module docstring)
    assert mean_logf(p) == pytest.approx(math.log10(n * fk), abs=4.343e-4)
    # energy totals equal the contacts' totals and the global vector
    assert p.e_paper.sum() == pytest.approx(c.e_paper.sum(), rel=1e-9)
    assert last(sl, 19) == pytest.approx(last(sl, 3), rel=1e-9)           # ipaper_pp = paper_pp
    assert p.e_friction.sum() == pytest.approx(last(sl, 1), rel=1e-9)
    assert last(sl, 1) > 0 and last(sl, 2) == 0


def test_twisted_block_forces_cancel(liggghts, tmp_path):
    # the block spins at w about the wall normal through its centre: contact k (at x_k = -1.5d,
    # -0.5d, 0.5d, 1.5d) slides at w |x_k| along -+z, the forces of a symmetric pair cancel and the
    # relative velocity at the |Fn|-weighted point (the centre, on the axis) is zero; so the
    # interaction has |sum Ft| = 0, v = 0 and no paper energy, while its contacts dissipate
    w, n = 0.1, 4
    r = run(tmp_path, mode="wall", v=1e-3, vwall=0.0, w=w, n=n)
    p, sl = r["p_slide"], r["slide"]
    assert last(sl, 4) > 0 and last(sl, 2) > 0
    assert last(sl, 12) == 2  # the outer contacts (1.5e-3 m/s) slide, the inner ones still stick
    # round-off: sums of +-Ft of 8 N cancel to ~1e-15 N
    assert last(sl, 20) <= 1e-12 * last(sl, 4)
    e = energetic(p)
    assert (e.iv == 0).all() and (e["if"] == 0).all()
    assert p.e_friction.sum() == pytest.approx(last(sl, 2), rel=1e-9)
    assert p.n_interactions.sum() == NSLIDE and p.n_contacts.sum() == n * NSLIDE


# ---------------------------------------------------------------------------------------
# stick / slip split of the paper measure
# ---------------------------------------------------------------------------------------
def test_stick_phase_is_stick_and_sliding_is_slip(liggghts, tmp_path):
    v, n = 2e-3, 4
    r = run(tmp_path, mode="wall", v=v, n=n)
    dt = DX / v
    # account 1: the springs load by dx per step (one step before it: insertion), so contact k of
    # the account carries kt (k+1) dx and the paper measure is n sum_k kt (k+1) dx v dt; the
    # Coulomb limit mu Fn = 8.2 N is not reached (kt (NSTICK+1) dx = 3.0 N); no dashpot (damping 0)
    ks = np.arange(2, NSTICK + 2)
    expected = n * np.sum(KT * ks * DX * v * dt)
    st = r["stick"]
    assert last(st, 4) == pytest.approx(expected, rel=1e-6)
    assert last(st, 18) == 0.0 and last(st, 22) == 0.0 and last(st, 2) == 0.0
    for h in (r["c_stick"], r["p_stick"]):
        assert h.e_paper_slip.sum() == 0.0
        assert h.e_paper_stick.sum() == pytest.approx(expected, rel=1e-9)
        # per bin: stick + slip = paper
        assert np.allclose(h.e_paper_stick + h.e_paper_slip, h.e_paper, rtol=1e-9, atol=0)
    # account 3: steady sliding, every contact-step at the Coulomb limit
    sl = r["slide"]
    assert last(sl, 18) == pytest.approx(last(sl, 4), rel=1e-12)
    assert last(sl, 22) == pytest.approx(last(sl, 20), rel=1e-12)
    for h in (r["c_slide"], r["p_slide"]):
        assert h.e_paper_stick.sum() == 0.0
        assert h.e_paper_slip.sum() == pytest.approx(last(sl, 4), rel=1e-9)
        assert np.allclose(h.e_paper_stick + h.e_paper_slip, h.e_paper, rtol=1e-9, atol=0)


# ---------------------------------------------------------------------------------------
# switches: off by default (no file, same physics), thickness
# ---------------------------------------------------------------------------------------
def test_pairs_off_changes_nothing_but_the_pair_file(liggghts, tmp_path):
    on = run(tmp_path / "on", mode="wall", v=2e-3, n=4)
    off = run(tmp_path / "off", mode="wall", v=2e-3, n=4, fixkw="pairs no", pcols=0)
    assert off["p_slide"] is None and off["p_stick"] is None
    assert not list((tmp_path / "off").glob("*_pairs.csv"))
    pd.testing.assert_frame_equal(on["c_slide"], off["c_slide"])
    pd.testing.assert_frame_equal(on["c_stick"], off["c_stick"])
    for k in (1, 2, 3, 4, 10, 11, 12, 17, 18):
        assert np.array_equal(on["slide"][f"ce[{k}]"], off["slide"][f"ce[{k}]"]), k
    # the interaction totals are not computed with pairs no: reading one is an error
    with pytest.raises(RuntimeError) as err:
        run(tmp_path / "ask", mode="wall", v=2e-3, n=4, fixkw="pairs no")
    assert "f_ce[19] (ipaper_pp) is not computed: this fix was given 'pairs no'" in str(err.value)


def test_thickness_gives_per_metre_histograms(liggghts, tmp_path):
    t, v, n = 0.01, 2e-3, 4
    fk = paper_eq1(v) * KN_DELTA
    r = run(tmp_path, mode="wall", v=v, n=n, fixkw=f"pairs yes thickness {t}", **fine_bins(v, fk / t, n))
    p, c, sl = r["p_slide"], r["c_slide"], r["slide"]
    width = 4.343e-5 * 1.0001
    # F axis in N/m: the interaction at n mu Fn / t, energies in J/m (global vector stays J)
    assert mean_logf(p) == pytest.approx(math.log10(n * fk / t), abs=2 * width)
    assert mean_logf(c) == pytest.approx(math.log10(fk / t), abs=2 * width)
    assert p.e_paper.sum() * t == pytest.approx(last(sl, 20), rel=1e-9)
    assert c.e_friction.sum() * t == pytest.approx(last(sl, 2), rel=1e-9)
