"""Flat-faced superquadric blocks (docs/superquadric.md): the second engine build, fix
planar/constraint, and our contact models on superquadrics, each against an analytic answer.

The superquadric build is bin/liggghts-superquadric (`bash engine/build.sh superquadric`,
`make engine-superquadric`); ICESHEAR_LIGGGHTS_SQ overrides it.

Tolerances: the Coulomb limit and the constraint are imposed exactly, so round-off (1e-6 relative,
or exact zeros) is asked for there; where time integration or the single-point contact of a
superquadric enters, the tolerance is derived at each test.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import subprocess
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

from liggghts_run import DECKS, REPO, incline_slide_ode, paper_eq1, run_deck, thermo_blocks

pytestmark = pytest.mark.engine

SQ_FLAGS = "-DSUPERQUADRIC_ACTIVE_FLAG -DNONSPHERICAL_ACTIVE_FLAG -DHAVE_TR1_CMATH"


@pytest.fixture(scope="session")
def liggghts_sq() -> Path:
    exe = Path(os.environ.get("ICESHEAR_LIGGGHTS_SQ", REPO / "bin" / "liggghts-superquadric"))
    if not exe.exists():
        pytest.fail(f"{exe} missing: run `make engine-superquadric`")
    return exe


def read_dump(path: Path) -> Dict[str, np.ndarray]:
    """Last frame of a LAMMPS custom dump as {column: values}, sorted by id."""
    lines = path.read_text().splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")]
    cols = lines[starts[-1]].split()[2:]
    rows = [list(map(float, line.split())) for line in lines[starts[-1] + 1:] if line.strip()]
    arr = np.array(rows)
    arr = arr[np.argsort(arr[:, 0])]
    return {c: arr[:, k] for k, c in enumerate(cols)}


def dump_frames(path: Path) -> list:
    """Every frame of a one-atom custom dump: [(step, {column: value})]."""
    lines = path.read_text().splitlines()
    frames = []
    for i, line in enumerate(lines):
        if line.startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
        if line.startswith("ITEM: ATOMS"):
            cols = line.split()[2:]
            frames.append((step, dict(zip(cols, map(float, lines[i + 1].split())))))
    return frames


# ---------------------------------------------------------------------------------------
# the build variant
# ---------------------------------------------------------------------------------------
def plain_key_by_the_original_formula() -> str:
    """engine/build.sh's key as it was before the variant existed: the source hash, then
    `sha256sum` of engine/patches, build.sh, user.whitelist and src_contact_model/."""
    prefix = (REPO / "engine" / "src.current").resolve().parent
    src_hash = (prefix / "SOURCE_SHA256").read_text().strip()
    files = []
    for top in ("engine/patches", "engine/build.sh", "engine/user.whitelist", "src_contact_model"):
        p = REPO / top
        for f in ([p] if p.is_file() else p.rglob("*")):
            if f.is_file() and f.suffix in (".patch", ".sh", ".whitelist", ".h", ".cpp"):
                files.append(f.relative_to(REPO).as_posix())
    text = src_hash + "\n" + "".join(
        f"{hashlib.sha256((REPO / f).read_bytes()).hexdigest()}  {f}\n"
        for f in sorted(files, key=lambda s: s.encode()))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def help_text(exe: Path) -> str:
    return subprocess.run([str(exe), "-h"], capture_output=True, text=True, errors="replace").stdout


def test_plain_build_key_and_styles_unchanged(liggghts):
    # nothing of the variant enters the plain key or the plain binary
    assert (REPO / "engine" / ".current-key").read_text().strip() == plain_key_by_the_original_formula()
    assert (liggghts.resolve().parent / "ENGINE_KEY").read_text().strip() == plain_key_by_the_original_formula()
    out = help_text(liggghts)
    # (stock LIGGGHTS lists the surface model name in every build; the atom style and the
    # integrator exist only with the flags)
    assert "superquadric" not in out.split("* Atom styles:")[1].split("* Integrate styles:")[0]
    assert "nve/superquadric" not in out
    assert "planar/constraint" not in out
    assert not (REPO / "engine" / "src.current" / "fix_planar_constraint.h").exists()


def test_superquadric_build_lists_its_styles(liggghts, liggghts_sq):
    out = help_text(liggghts_sq)
    atom_styles = out.split("* Atom styles:")[1].split("* Integrate styles:")[0]
    fixes = out.split("* Fix styles")[1].split("* Compute styles:")[0]
    computes = out.split("* Compute styles:")[1].split("* Pair styles:")[0]
    surfaces = out.split("* Surface models for pair gran:")[1].split("* Normal models")[0]
    assert re.search(r"\bsuperquadric\b", atom_styles)
    for f in ("nve/superquadric", "particletemplate/superquadric", "planar/constraint", "contact/energy"):
        assert re.search(rf"(^|\s){re.escape(f)}(\s|$)", fixes), f
    assert "erotate/superquadric" in computes
    assert re.search(r"\bsuperquadric\b", surfaces)
    assert re.search(r"\bevp\b", out.split("* Normal models for pair gran:")[1])
    # its own key, recorded next to its binary, different from the plain one
    key = (REPO / "engine" / ".current-key-superquadric").read_text().strip()
    assert (liggghts_sq.resolve().parent / "ENGINE_KEY").read_text().strip() == key
    assert key != (REPO / "engine" / ".current-key").read_text().strip()


def test_superquadric_combinations_are_whitelisted(liggghts_sq):
    style = (REPO / "engine" / "src.superquadric" / "style_contact_model.h").read_text()
    lines = [ln.strip() for ln in (REPO / "engine" / "superquadric.whitelist").read_text().splitlines() if ln.strip()]
    assert lines and all("SURFACE_SUPERQUADRIC" in ln for ln in lines)
    for line in lines + [ln.strip() for ln in (REPO / "engine" / "user.whitelist").read_text().splitlines() if ln.strip()]:
        assert line in style


def test_superquadric_rebuild_is_a_cache_hit(liggghts_sq):
    out = subprocess.run(["bash", str(REPO / "engine" / "build.sh"), "superquadric"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "up to date" in out.stderr and "compile" not in out.stderr
    # and the plain links were not touched
    assert "bin/liggghts-superquadric" not in os.readlink(REPO / "bin" / "liggghts")


def test_unknown_variant_is_a_clear_error():
    out = subprocess.run(["bash", str(REPO / "engine" / "build.sh"), "ellipsoid"], capture_output=True, text=True)
    assert out.returncode != 0
    assert "unknown variant 'ellipsoid'" in out.stderr and "plain, superquadric" in out.stderr


def test_spheres_bitwise_identical_in_both_builds(liggghts, liggghts_sq, tmp_path):
    # the non-spherical branches are taken only for superquadrics: a sphere packing gives the
    # same trajectory, digit for digit, in both builds
    dumps = {}
    for name, exe in (("plain", liggghts), ("sq", liggghts_sq)):
        out = tmp_path / f"{name}.dump"
        run_deck(DECKS / "packed_box.in", tmp_path / name,
                 {"normal": "evp", "tangential": "rate_dependent", "out": out}, binary=exe)
        dumps[name] = out.read_text()
    assert dumps["plain"] == dumps["sq"]


# ---------------------------------------------------------------------------------------
# fix planar/constraint
# ---------------------------------------------------------------------------------------
def test_planar_pile_stays_exactly_planar(liggghts_sq, tmp_path):
    # 12 blocks with z offsets up to 0.1 mm, random spin about x, y, z, dropped on a floor
    run_deck(DECKS / "sq_planar.in", tmp_path, {"planar": 1}, binary=liggghts_sq)
    start, end = read_dump(tmp_path / "planar_start.txt"), read_dump(tmp_path / "planar_end.txt")
    assert len(end["id"]) == 12                                   # nothing lost
    assert np.abs(start["z"]).max() > 1e-5                        # the offsets are there
    np.testing.assert_array_equal(end["z"], start["z"])           # each keeps its own z, exactly
    for c in ("quat2", "quat3", "omegax", "omegay", "angmomx", "angmomy"):
        assert np.all(end[c] == 0.0), c                           # rotation about z only
    # unit quaternions (w, 0, 0, z): to round-off
    np.testing.assert_allclose(end["quat1"] ** 2 + end["quat4"] ** 2, 1.0, rtol=0, atol=1e-14)


def test_planar_pile_control_leaves_the_plane(liggghts_sq, tmp_path):
    # the same pile without the constraint: blocks tip out of the plane (so the test above can fail)
    run_deck(DECKS / "sq_planar.in", tmp_path, {"planar": 0, "t_end": 0.1}, binary=liggghts_sq)
    start, end = read_dump(tmp_path / "planar_start.txt"), read_dump(tmp_path / "planar_end.txt")
    n = min(len(start["z"]), len(end["z"]))
    assert np.abs(end["z"][:n] - start["z"][:n]).max() > 1e-4 or np.abs(end["quat2"]).max() > 0.01


@pytest.mark.parametrize("wz", [50.0, -120.0])
def test_spinning_block_keeps_lz(liggghts_sq, tmp_path, wz):
    dt, nout = 5e-6, 1000
    run_deck(DECKS / "sq_spin.in", tmp_path, {"wz": wz, "wxy": 20.0, "dt": dt, "nout": nout}, binary=liggghts_sq)
    frames = dump_frames(tmp_path / "spin.txt")
    assert len(frames) == 21
    lz0 = frames[0][1]["angmomz"]
    phi_prev = None
    for step, f in frames:
        assert f["omegax"] == 0.0 and f["omegay"] == 0.0 and f["quat2"] == 0.0 and f["quat3"] == 0.0
        # no torque: L_z and omega_z stay what `set omegaz` gave, but for round-off: nve/superquadric
        # turns L into the body frame and back every half step (a few roundings of 1.1e-16 each,
        # systematic in sign): measured 1.4e-11 after 40000 half steps; bound 1e-10
        assert f["angmomz"] == pytest.approx(lz0, rel=1e-10)
        assert f["omegaz"] == pytest.approx(wz, rel=1e-10)
        # the angle about z grows as wz t from the initial 10 deg (unwrapped)
        phi = 2.0 * math.atan2(f["quat4"], f["quat1"])
        if phi_prev is not None:
            phi += 2 * math.pi * round((phi_prev - phi) / (2 * math.pi))
        phi_prev = phi
        expected = math.radians(10.0) + wz * step * dt
        # the implicit quaternion update is exact for a fixed axis up to round-off: 1e-9 rad
        assert phi == pytest.approx(expected, abs=1e-9)
        # compute planar/angle (the decks' lid angle): the same angle wrapped to (-pi, pi]
        wrapped = math.remainder(expected, 2 * math.pi)
        assert -math.pi < f["c_ang"] <= math.pi
        assert f["c_ang"] == pytest.approx(wrapped, abs=1e-9)


def test_planar_constraint_must_be_the_last_force_fix(liggghts_sq, tmp_path):
    deck = tmp_path / "late.in"
    text = (DECKS / "sq_spin.in").read_text().replace(
        "compute rke", "fix late all addforce 0.0 0.0 1.0\ncompute rke")
    deck.write_text(text)
    with pytest.raises(RuntimeError) as err:
        run_deck(deck, tmp_path / "run", {"nsteps": 10}, binary=liggghts_sq)
    assert "define fix planar/constraint after every force fix" in str(err.value)


# ---------------------------------------------------------------------------------------
# our contact models on superquadrics: mu(v) on a slide
# ---------------------------------------------------------------------------------------
SPEEDS = [1e-7, 1e-6, 3e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1]


@pytest.mark.parametrize("v", SPEEDS)
def test_superquadric_ft_over_fn_is_mu_of_v(liggghts_sq, tmp_path, v):
    log = run_deck(DECKS / "sq_slide_wall.in", tmp_path, {"v": v}, binary=liggghts_sq)
    last = thermo_blocks(log)[-1]
    ft, fn, fz = last["hold[1]"][-1], last["hold[2]"][-1], last["hold[3]"][-1]
    # kn delta0 = 4e8 Pa x 0.01 m x 1e-6 m = 4 N: the flat face's overlap is found to 1e-9
    assert fn == pytest.approx(4.0, rel=1e-6)
    assert abs(fz) < 1e-9 * fn
    # sliding: |Ft| = mu(v) Fn is imposed, only round-off remains
    # (the wall moves in +x and drags the held block along: Ft > 0)
    assert ft / fn == pytest.approx(paper_eq1(v), rel=1e-6)


@pytest.mark.parametrize("v", [1e-6, 1e-4, 1e-2])
def test_superquadric_block_on_block_ft_over_fn_is_mu_of_v(liggghts_sq, tmp_path, v):
    # a pair contact (block on a moving block) instead of the wall: the same exact Coulomb limit
    last = thermo_blocks(run_deck(DECKS / "sq_slide_pair.in", tmp_path, {"v": v}, binary=liggghts_sq))[-1]
    ft, fn = last["hold[1]"][-1], last["hold[2]"][-1]
    assert fn == pytest.approx(4.0, rel=1e-6)
    assert ft / fn == pytest.approx(paper_eq1(v), rel=1e-6)
    assert last["ce[10]"][-1] == 1                                   # one contact: flat on flat


def test_superquadric_constant_mu_is_flat(liggghts_sq, tmp_path):
    for v in (1e-7, 1e-4, 1e-1):
        log = run_deck(DECKS / "sq_slide_wall.in", tmp_path / f"v{v}",
                       {"v": v, "mu_slow": 0.3, "mu_fast": 0.3}, binary=liggghts_sq)
        last = thermo_blocks(log)[-1]
        assert last["hold[1]"][-1] / last["hold[2]"][-1] == pytest.approx(0.3, rel=1e-6)


# ---------------------------------------------------------------------------------------
# the incline: a free block that may tip (the torque arm of the contact point)
# ---------------------------------------------------------------------------------------
def sq_incline(binary: Path, tmp_path: Path, theta: float, **extra) -> dict:
    run = tmp_path / f"theta{theta}"
    log = run_deck(DECKS / "sq_incline.in", run, {"theta": theta, **extra}, binary=binary)
    th = thermo_blocks(log)[-1]
    frames = dump_frames(run / "incline_quat.txt")
    th["phi_deg"] = np.array([math.degrees(2 * math.atan2(f["quat4"], f["quat1"])) for _, f in frames])
    return th


@pytest.mark.parametrize("theta", [20.0, 30.0])
def test_superquadric_block_sticks_below_atan_mu_slow(liggghts_sq, tmp_path, theta):
    # tilted slowly (0.1 s), so mu = mu_slow = 0.7 > tan(theta) (see test_contact_law.py)
    th = sq_incline(liggghts_sq, tmp_path, theta, t_ramp=0.1, t_end=0.2)
    # the Coulomb limit is never reached: no slip work at all
    assert th["ce[2]"][-1] == 0.0
    # the block tips by ~0.005 deg to put the contact point under the resultant, and its centre
    # moves by b phi with it (clockwise phi < 0 for x > 0); the contact point itself only creeps by
    # the spring: one tangential spring carries m g sin(theta) <= m g / kt = 1.2e-8 m
    b = 0.005
    phi = math.radians(th["phi_deg"][-1])
    assert abs(th["x"][-1] + b * phi) < 2e-8
    assert np.abs(th["phi_deg"]).max() < 0.1


def test_superquadric_block_slides_above_atan_mu_constant(liggghts_sq, tmp_path):
    theta, mu = 40.0, 0.7
    th = sq_incline(liggghts_sq, tmp_path, theta, mu_fast=mu)
    t = th["Time"][-1]
    a = 9.81 * (math.sin(math.radians(theta)) - mu * math.cos(math.radians(theta)))
    # with -r (n x F) instead of the contact point's arm the block spun to -42 deg in 0.5 s and
    # Ft/Fn reached -0.3 (docs/superquadric.md); with the arm it tips by < 0.05 deg (measured)
    assert np.abs(th["phi_deg"]).max() < 1.0
    # it rocks about that tilt (the single contact point moves along the rounded face), which
    # modulates Fn and so the friction: 1 % on x and v (measured 3e-3 and 1e-3)
    assert th["x"][-1] == pytest.approx(0.5 * a * t * t, rel=1e-2)
    assert th["vx"][-1] == pytest.approx(a * t, rel=1e-2)


def test_superquadric_block_slides_rate_dependent_as_ode(liggghts_sq, tmp_path):
    theta = 36.0
    th = sq_incline(liggghts_sq, tmp_path, theta, t_end=0.3)
    x, v = incline_slide_ode(theta, th["Time"][-1])
    # 2 %: the clump's 1 % (half-step velocity, kinks of mu(v)) plus the rocking's 1 % above
    assert th["vx"][-1] == pytest.approx(v, rel=2e-2)
    assert th["x"][-1] == pytest.approx(x, rel=2e-2)


@pytest.mark.parametrize("theta,mu_fast", [(40.0, 0.1), (40.0, 0.7), (36.0, 0.1)])
def test_superquadric_incline_energy_budget_closes(liggghts_sq, tmp_path, theta, mu_fast):
    th = sq_incline(liggghts_sq, tmp_path, theta, mu_fast=mu_fast)
    stored = th["ke"][-1] + th["ce[7]"][-1] + th["ce[8]"][-1]      # ke includes the rotation
    dissipated = th["ce[2]"][-1] + th["ce[5]"][-1] + th["ce[6]"][-1]
    assert dissipated > 0
    # as test_contact_law.py: trapezoidal work, closure but for O(F^2 dt^2 / m): 1e-4
    assert stored + dissipated == pytest.approx(th["wg"][-1], rel=1e-4)
    assert th["ce[2]"][-1] == pytest.approx(th["ce[4]"][-1], rel=1e-3)


# ---------------------------------------------------------------------------------------
# lid pressure through superquadric contacts
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("F_lid", [0.5, 2.0])
def test_superquadric_lid_load_reaches_the_held_row(liggghts_sq, tmp_path, F_lid):
    th = thermo_blocks(run_deck(DECKS / "sq_lid.in", tmp_path, {"F_lid": F_lid}, binary=liggghts_sq))[-1]
    assert th["KinEng"][-1] + th["rke"][-1] < 1e-20                     # at rest
    # statics: the held row carries every weight and the lid force; at rest only the
    # residual of the contact springs' equilibrium is left (1e-9 relative)
    np.testing.assert_allclose(th["load"][-5:], th["expected"][-1], rtol=1e-9)
    assert th["expected"][-1] > F_lid


# ---------------------------------------------------------------------------------------
# rocking, and the face contact's moment (rolling_friction face)
# ---------------------------------------------------------------------------------------
def sq_rock(binary: Path, tmp_path: Path, rolling: str, **extra) -> tuple:
    run = tmp_path / rolling
    log = run_deck(DECKS / "sq_rock.in", run, {"rolling": rolling, **extra}, binary=binary)
    th = thermo_blocks(log)[-1]
    frames = dump_frames(run / "rock.txt")
    t = np.array([s for s, _ in frames], dtype=float) * float(extra.get("dt", 5e-6))
    wz = np.array([f["omegaz"] for _, f in frames])
    return th, t, wz


def rock_closure(th: dict) -> float:
    """(stored + dissipated + potential gained - energy at start) / energy at start, at the end."""
    e0 = th["ke"][0] + th["ce[7]"][0] + th["ce[8]"][0]
    now = (th["ke"][-1] + th["ce[7]"][-1] + th["ce[8]"][-1] + th["ce[2]"][-1] + th["ce[5]"][-1]
           + th["ce[6]"][-1] - th["wgr"][-1])
    return (now - e0) / e0


def test_single_point_contact_keeps_rocking(liggghts_sq, tmp_path):
    # the problem: a kicked block on a floor settles into a rocking limit cycle on its rounded
    # face that nothing dissipates (measured: |wz| ~6e-4 rad/s, period 0.15 s, for seconds)
    th, t, wz = sq_rock(liggghts_sq, tmp_path, "off")
    late = t > 0.5
    assert np.abs(wz[late]).max() > 1e-4


def test_face_moment_stops_rocking_and_closes(liggghts_sq, tmp_path):
    # dt 1e-6: the kick's first corner impact (edge speed 0.07 m/s) needs it for the energy
    # account (closure -2.5 % at the deck's 5e-6 s, -0.5 % at 1e-6 s, with or without the model)
    th, t, wz = sq_rock(liggghts_sq, tmp_path, "face", dt=1e-6, t_end=0.2, nout=1000)
    # the kick (2 rad/s) dies within a few rocking impacts (measured: |wz| < 1e-6 rad/s after
    # 19 ms at dt 5e-6 s); afterwards the block is at rest
    late = t > 0.1
    assert np.abs(wz[late]).max() < 1e-6
    assert th["ke"][-1] < 1e-15
    # and flat: no residual tilt held by the face spring (it is a state, not a history)
    frames = dump_frames(tmp_path / "face" / "rock.txt")
    phi = abs(math.degrees(2 * math.atan2(frames[-1][1]["quat4"], frames[-1][1]["quat1"])))
    assert min(phi, abs(phi - 180.0)) < 0.01
    assert th["ce[5]"][-1] > 0
    assert abs(rock_closure(th)) < 1e-2


def test_face_moment_keeps_incline_physics(liggghts_sq, tmp_path):
    # sliding at 40 deg with mu 0.7: the face moment holds the tilt (measured 2e-5 deg, M/k_r,
    # instead of the single point's rocking of up to 0.05 deg at |wz| 0.23 rad/s), so x = a t^2/2
    # holds more closely than without it (measured 9e-4 vs 3e-3: what is left is the start, where
    # the sudden tilt rings the normal spring and so mu Fn); 2e-3
    theta, mu = 40.0, 0.7
    th = sq_incline(liggghts_sq, tmp_path, theta, mu_fast=mu, rolling="face")
    t = th["Time"][-1]
    a = 9.81 * (math.sin(math.radians(theta)) - mu * math.cos(math.radians(theta)))
    assert th["x"][-1] == pytest.approx(0.5 * a * t * t, rel=2e-3)
    assert th["vx"][-1] == pytest.approx(a * t, rel=2e-3)
    assert np.abs(th["phi_deg"]).max() < 0.01
    stored = th["ke"][-1] + th["ce[7]"][-1] + th["ce[8]"][-1]
    dissipated = th["ce[2]"][-1] + th["ce[5]"][-1] + th["ce[6]"][-1]
    assert stored + dissipated == pytest.approx(th["wg"][-1], rel=1e-4)


def rock_pair_books(binary: Path, run: Path, relist: int) -> tuple:
    """tests/decks/sq_rock_pair.in: (closure, kick energy, the storage order of every segment's start)."""
    log = run_deck(DECKS / "sq_rock_pair.in", run, {"relist": relist, "seg": 50, "t_end": 0.05}, binary=binary)
    blocks = thermo_blocks(log)
    cols = ["KinEng", "rke", "pe", "ce[1]", "ce[2]", "ce[5]", "ce[6]", "ce[7]", "ce[8]"]
    total0 = sum(blocks[0][c][0] for c in cols)
    total1 = sum(blocks[-1][c][-1] for c in cols)
    kick = blocks[0]["KinEng"][0] + blocks[0]["rke"][0]
    lines = (run / "order.txt").read_text().splitlines()
    orders = [(int(lines[k + 1]), int(lines[k + 2])) for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")]
    return (total1 - total0) / kick, kick, orders


def test_face_moment_history_survives_relisting(liggghts_sq, tmp_path):
    """The face moment of the previous step (history `face_moment`, the trapezoid's first term) is the
    moment on j; when the pair is listed the other way round (a sort of the atoms), it must change sign,
    as the tangential spring does (newton flag 1). A rocking pair re-listed every 50 steps (100 times
    while it rocks and settles) must keep the books of the pair listed one way. Measured: closure
    -2.2114 % both ways, equal to 2e-13 of the kick, with flag 1; with flag 0 -2.21 % against -3.84 %.
    Tolerance 1e-8 of the kick: re-listing reorders the force sums and the pair's arguments (round-off,
    2e-13 measured), 1e6 times below the error of flag 0. (The -2.2 % itself is not the pair's contact:
    in one `run` the whole closure, -1.69 %, appears in the first step, whose set-up force acts for half
    a step while the trapezoids' previous-step slots are still zero; the 200 set-ups of 50-step segments
    repeat it with stale slots, alike in both runs.)"""
    c0, kick, o0 = rock_pair_books(liggghts_sq, tmp_path / "once", 0)
    c1, kick1, o1 = rock_pair_books(liggghts_sq, tmp_path / "relisted", 1)
    assert kick1 == kick
    # the deck does what it says: one order throughout, or the two orders alternating
    assert set(o0) == {(1, 2)}
    assert set(o1) == {(1, 2), (2, 1)} and min(o1.count((1, 2)), o1.count((2, 1))) > len(o1) // 3
    assert abs(c1 - c0) < 1e-8, (c0, c1)


@pytest.mark.parametrize("rolling", ["off", "face"])
def test_pile_energy_closes_and_settles_with_face(liggghts_sq, tmp_path, rolling):
    # 12 blocks dropped in a box (pair and wall contacts), 1 s: the energy account closes either
    # way; only with the face moment does the pile come to rest
    log = run_deck(DECKS / "sq_planar.in", tmp_path, {"rolling": rolling, "t_end": 1.0}, binary=liggghts_sq)
    th = thermo_blocks(log)[1]
    cols = ["KinEng", "rke", "pe", "ce[1]", "ce[2]", "ce[5]", "ce[6]", "ce[7]", "ce[8]"]
    total = sum(th[c] for c in cols)
    put_in = th["pe"][0] - th["pe"][-1] + th["KinEng"][0] + th["rke"][0]
    # 1 % (the target): landing impacts at ~1 m/s at dt 5e-6 s (measured -0.49 % off,
    # -0.75 % face; the kicked block above shows the deficit is dt-convergent)
    assert abs(total[-1] - total[0]) < 1e-2 * put_in
    ke_end = th["KinEng"][-1] + th["rke"][-1]
    if rolling == "face":
        assert ke_end < 1e-20                # measured 3e-27 J
    else:
        assert ke_end > 1e-9                 # measured 6.4e-7 J: still jiggling


MISSED = pytest.mark.xfail(strict=True, reason="LIGGGHTS' contact-point search misses end faces offset along the "
                           "face at 1e-5 rad until the overlap reaches the offset (docs/superquadric.md, 'Missed "
                           "contacts of offset faces'); strict: passes once the search is fixed")


@pytest.mark.parametrize("ang_deg,yoff", [(0.0, 0.0), (3.44e-4, 0.0), (5.7e-3, 0.0), (5.7e-4, 1e-3), (5.7e-3, 3e-4),
                                         pytest.param(5.7e-4, 3e-4, marks=MISSED),
                                         pytest.param(-5.7e-4, 3e-4, marks=MISSED),
                                         pytest.param(5.7e-4, 1e-4, marks=MISSED)])
def test_end_faces_meet_at_any_small_angle(liggghts_sq, tmp_path, ang_deg, yoff):
    """Two flat end faces, one turned by theta about z, driven together at v from a gap: after contact
    the held block feels Fn = kn t delta (linear evp, no dashpot, plastic limit far), delta the depth
    of the single contact point: between the overlap at the face centres, v t - gap, and that plus the
    tilted face's reach h theta at its corner (h = 20 mm, the half-height). At 3.44e-4 deg (6e-6 rad)
    LIGGGHTS 3.8.0 found no contact at any depth; with src_superquadric/patches/0001 it does. With the
    moving block offset by yoff = 0.1 / 0.3 mm along the faces at 1e-5 rad (5.7e-4 deg) the pair still
    meets with zero force until the overlap reaches yoff, then 1.1 / 3.2 kN at once: the missed contacts,
    found late and deep, of the shape study's shears (xfail, strict, until the search is fixed; at 1 mm
    offset, or 1e-4 rad with 0.3 mm, it is found).
    Relative slack 1e-6: a linear spring on a flat-face overlap (measured 6e-10 at theta = 0)."""
    dt, v, gap, kn, t, h = 8e-6, 0.01, 5e-4, 4.0e8, 0.0266, 0.02
    theta = math.radians(ang_deg)
    log = run_deck(DECKS / "sq_end_faces.in", tmp_path, {"ang": ang_deg, "yoff": yoff, "v": v, "gap": gap, "dt": dt},
                   binary=liggghts_sq)
    th = thermo_blocks(log)[-1]
    for k in range(len(th["Step"])):
        time = th["t"][k]
        overlap = v * time - gap
        fx = -th["hold[1]"][k]
        reach = (h + abs(yoff)) * abs(theta)     # the turned face's corner, beyond the faces' centres
        if overlap + reach <= 0:
            assert fx == 0.0
        else:
            assert kn * t * overlap * (1 - 1e-6) <= fx <= kn * t * (overlap + reach) * (1 + 1e-6), (time, fx)
    assert th["t"][-1] * v - gap > 5e-4      # the run ends 0.9 mm deep
