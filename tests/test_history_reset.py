"""A pair that parts starts its next contact from zero history (issue 27, section 2).

tests/decks/recontact.in: a sphere loaded against a partner (a sphere, a primitive wall, a mesh wall)
slides for 400 steps, is lifted clear in one step, held off for 100 steps, and put back -- all in one
run with no re-neighbouring (asserted from the log), so nothing but the contact models can clear the
pair's history. LIGGGHTS zeroes a sphere pair's history only in surfacesClose, which its pair loop
calls only inside the contact-distance band (contact_distance_factor > 1); our sub-models ask for the
band (contact_tally.h, request_surfaces_close). Before that, re-contact continued the old spring
(1.2e-7 J), the old rate-and-state state and the old plastic dent.

Tolerances: a new contact that sticks for k steps at v2 holds the spring kt k v2 dt exactly (the
history increment), so its energy is kt (k v2 dt)^2 / 2 to round-off for rate_dependent / history;
rate_state's series slider lets a little slip (w/v2 ~ 1e-4 here), so 1 % is asked of all -- the stale
spring is 1e7 times larger. The plastic cap and the state of a new contact are imposed values: 1e-9.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from liggghts_run import DECKS, run_deck, thermo_blocks

pytestmark = pytest.mark.engine

DECK = DECKS / "recontact.in"
STOCK = Path("/usr/bin/liggghts")
KN, KT = 4.0e8 * 0.01, 1.5e8 * 0.01   # N/m: evp stiffness [Pa] x thickness 0.01 m
R, DELTA0, DT = 0.005, 1e-6, 1e-6
NLOAD, NLIFT = 400, 100
S2 = NLOAD + NLIFT
# history slots per model (the order LIGGGHTS adds them: normal, then tangential)
N_NORMAL = {"evp": 3, "hooke/stiffness": 0}
N_TANGENTIAL = {"history": 3, "rate_dependent": 7, "rate_state": 8}


def plane_stl(path: Path) -> Path:
    """The plane y = 0 as two triangles, 10 cm square."""
    tri = [((-0.05, 0, -0.05), (0.05, 0, -0.05), (0.05, 0, 0.05)),
           ((-0.05, 0, -0.05), (0.05, 0, 0.05), (-0.05, 0, 0.05))]
    lines = ["solid plane"]
    for t in tri:
        lines += ["  facet normal 0 1 0", "    outer loop"]
        lines += [f"      vertex {x:g} {y:g} {z:g}" for x, y, z in t]
        lines += ["    endloop", "  endfacet"]
    path.write_text("\n".join(lines + ["endsolid plane", ""]))
    return path


def recontact(tmp_path: Path, local: bool = False, binary=None, **v) -> tuple[dict, str, np.ndarray | None]:
    """Run the deck; return its thermo (one row per step), the log, and (local) the pair's
    history per step as rows [step, slot 0, slot 1, ...] (steps with no listed pair omitted)."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    deck = DECK
    if v.get("partner") == 2:
        v["stl"] = plane_stl(tmp_path / "plane.stl")
    if local:
        ncols = 3 + N_NORMAL[v.get("normal", "evp")] + N_TANGENTIAL[v.get("tangential", "rate_dependent")]
        cols = " ".join(f"c_pl[{k}]" for k in range(1, ncols + 1))
        text = DECK.read_text().replace(
            "\nrun $(v_s2+v_nafter)",
            f"\ncompute pl all pair/gran/local id history\n"
            f"dump dl all local 1 recontact_local.dump {cols}\nrun $(v_s2+v_nafter)")
        deck = tmp_path / "recontact_local.in"
        deck.write_text(text)
    log = run_deck(deck, tmp_path, v, binary=binary)
    (th,) = thermo_blocks(log)
    builds = re.search(r"Neighbor list builds = (\d+)", log)
    assert builds and int(builds.group(1)) == 0, "the deck re-neighboured: it no longer tests the reset"
    hist = None
    if local:
        rows, step, lines = [], None, (tmp_path / "recontact_local.dump").read_text().splitlines()
        for k, line in enumerate(lines):
            if line.startswith("ITEM: TIMESTEP"):
                step = int(lines[k + 1])
            elif line.startswith("ITEM: ENTRIES"):
                for entry in lines[k + 1:]:
                    if entry.startswith("ITEM:"):
                        break
                    rows.append([step] + [float(x) for x in entry.split()[3:]])
        hist = np.array(rows)
    return th, log, hist


def row(th: dict, step: int) -> dict:
    (i,) = np.nonzero(th["Step"] == step)[0]
    return {k: a[i] for k, a in th.items()}


@pytest.mark.parametrize("tangential", ["rate_dependent", "rate_state", "history"])
@pytest.mark.parametrize("partner", [0, 1, 2])
def test_recontact_starts_from_zero_spring(liggghts, tmp_path, tangential, partner):
    th, _, _ = recontact(tmp_path, tangential=tangential, partner=partner)
    loaded, parted, off = row(th, NLOAD), row(th, NLOAD + 1), row(th, S2)
    if tangential == "history":
        # stock history (with evp, which asks for the band) has no books: its force says it --
        # a new contact's is kt v2 dt + gamma_t v2 ~ 2e-3 N, the old spring's 0.6 N
        assert abs(row(th, S2 + 1)["fm[1]"]) < 1e-2 * abs(loaded["fm[1]"])
        return
    e_t = loaded["ce[8]"]
    assert e_t > 1e-8, "the spring was not loaded: the deck no longer tests this"
    assert parted["ce[8]"] == 0.0 and off["ce[8]"] == 0.0
    # the spring of the contact that ended is booked once, when the pair parts (no force does work then)
    assert parted["ce[5]"] - loaded["ce[5]"] == pytest.approx(e_t, rel=1e-9)
    for k in (1, 2, 3):
        after = row(th, S2 + k)
        new_spring = 0.5 * KT * (k * 1e-4 * DT) ** 2
        assert after["ce[8]"] == pytest.approx(new_spring, rel=1e-2), \
            f"step {k} after re-contact: stored {after['ce[8]']:.3e} J, a new contact holds {new_spring:.3e} J"
        # and no booked energy comes back out of the viscous total at re-contact
        assert after["ce[5]"] >= off["ce[5]"]


@pytest.mark.parametrize("tangential", ["rate_dependent", "rate_state"])
@pytest.mark.parametrize("partner", [0, 1, 2])
def test_recontact_starts_without_the_plastic_dent(liggghts, tmp_path, tangential, partner):
    """plasticLimit 1e6 Pa: the 1 um overlap yields (a permanent dent of ~0.65 um pair / 0.5 um
    wall); re-contact 0.5 um higher, at an overlap of 0.5 um, is a new contact: it yields again at
    F_p = plasticLimit t chord(0.5 um). With the old dent remembered the spring was not even loaded
    (F_n = 0)."""
    delta2 = 0.5e-6
    th, _, _ = recontact(tmp_path, tangential=tangential, partner=partner, plastic=1e6, up=DELTA0 - delta2)
    assert row(th, NLOAD)["ce[6]"] > 0.0, "the load did not yield: the deck no longer tests the dent"
    if partner == 0:
        # the centres are also 0.41 um apart along x (the mover's travel): d is the distance
        dx = 1e-3 * DT * NLOAD + 1e-4 * DT * (NLIFT + 1)
        d = math.hypot(2 * R - delta2, dx)
        chord = 2 * math.sqrt(R * R - d * d / 4)
    else:
        chord = 2 * math.sqrt(delta2 * (2 * R - delta2))
    fn_new = 1e6 * 0.01 * chord
    assert fn_new < KN * delta2          # it yields: the cap is what a new contact gets
    # fm[2] is F_n's y component (cos of the 4e-5 rad tilt: 1 - 1e-9) and F_n has the dashpot of
    # the normal speed v2 sin(tilt) ~ 4e-9 m/s (gamma_n ~ 20 N s/m: ~1e-7 N): 1e-6
    assert row(th, S2 + 1)["fm[2]"] == pytest.approx(fn_new, rel=1e-6)


def test_recontact_starts_from_a_new_state(liggghts, tmp_path):
    """rate_state: a new contact starts at the steady state of its first slip speed, theta =
    dc / v2 = 1e-5 / 1e-4 = 0.1 s, whatever the parted contact's state was (dc / v1 = 0.01 s plus
    its ageing). The pair's history slots are read from compute pair/gran/local."""
    _, _, hist = recontact(tmp_path, local=True, tangential="rate_state", partner=0)
    theta = 3 + 6          # evp 3, spring 3, dashpot 3, then rs_theta
    before = hist[hist[:, 0] == NLOAD][0]
    assert before[1 + theta] == pytest.approx(0.01, rel=0.1)
    first = hist[hist[:, 0] == S2 + 1][0]
    assert first[1 + theta] == pytest.approx(0.1, rel=1e-9)
    assert first[1 + 0] == 0.0                              # no plastic offset
    spring = math.sqrt(sum(first[1 + 3 + k] ** 2 for k in range(3)))
    assert spring == pytest.approx(1e-4 * DT, rel=1e-2)    # one step of a new spring


def test_stock_history_resets_with_the_band(liggghts, tmp_path):
    """Stock LIGGGHTS does the same with the band and nothing without it: Debian's binary and ours,
    hooke/stiffness + history (neither asks for the band), the same deck. Without
    contact_distance_factor the re-contact continues the old spring (|F_x| ~ 0.6 N); with 1.01 it
    starts from kt v2 dt = 1.5e-4 N (F_x also has the normal force's 1.6e-4 N tilt: the mover is
    0.41 um along x of its partner). Both binaries print the same forces (same source: 1e-9)."""
    if not STOCK.exists():
        pytest.fail(f"{STOCK} missing: tools/setup.sh installs Debian's liggghts package")
    fx = {}
    for name, exe in (("ours", None), ("stock", STOCK)):
        for cdf in (1.0, 1.01):
            th, _, _ = recontact(tmp_path / f"{name}{cdf}", binary=exe, normal="hooke/stiffness",
                                 tangential="history", energy=0, cdf=cdf)
            fx[name, cdf] = th["fm[1]"]
    for cdf in (1.0, 1.01):
        np.testing.assert_allclose(fx["ours", cdf], fx["stock", cdf], rtol=1e-9, atol=1e-12)
    loaded = abs(fx["ours", 1.0][NLOAD])
    assert abs(fx["ours", 1.0][S2 + 1]) > 0.99 * loaded      # the stale spring, continued
    assert abs(fx["ours", 1.01][S2 + 1]) < 1e-3 * loaded     # a new one
