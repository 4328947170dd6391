"""fix multisphere/planar (issue 13): the 2D rigid-body integrator against stock fix multisphere and
against the analytic free rigid body.

Engine tier, tiny boxes: a free spinning block (tests/decks/planar_spin.in, seconds) and the CI shear
box (L 0.2 m, H 0.13 m, 37 blocks: a packing with each integrator ~20 s, shears of 0.004 m ~15 s).

The planar integrator leaves out only the operations of the stock one whose operand is an exact zero
for a planar body (x/y angular momentum, z velocity, the zero quaternion pair, the x/y components of
the z axis), so it is expected to follow stock multisphere *bitwise* for the whole run, not only to
rounding over a few steps: the tests compare files byte for byte. A granular packing is chaotic (a
difference of one ulp grows to macroscopic within some 10^4 steps), so equality over the ~65 000
steps of a re-consolidation plus shear, and over the ~120 000 steps of a packing with insertion,
settling and load ramp, would not survive any arithmetic difference: no tolerance is needed after a
horizon.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from liggghts_run import (DECKS, check_resumed_log, check_timeseries_rows, engine_binary,
                          kill_between_checkpoints, loop_steps, read_resume_state, shear_energy_books)

ROOT = Path(__file__).resolve().parents[1]
CI = ["-var", "L", "0.2", "-var", "H", "0.13", "-var", "size", "small"]
DT = 5e-6          # deck default time step [s]
T_VRAMP = 0.05     # deck default speed ramp [s]
pytestmark = pytest.mark.engine


def run(deck: Path, outdir: Path, *args: str, cwd: Path = ROOT, check: bool = True) -> str:
    """Run a deck with our engine; return its screen output (stdout + stderr)."""
    outdir.mkdir(parents=True, exist_ok=True)
    cmd = [str(engine_binary()), "-in", str(deck), "-log", str(outdir / "log.liggghts")] + list(args)
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=1200)
    out = p.stdout.decode(errors="replace")
    if check:
        assert p.returncode == 0 and "ERROR" not in out, out[-3000:]
    return out


def run_repo_deck(name: str, outdir: Path, *args: str) -> str:
    return run(ROOT / "inputs" / name, outdir, "-var", "root", str(ROOT), *CI, *args)


def dump_frames(path: Path) -> list[tuple[int, list[str], np.ndarray]]:
    """Every frame of a LAMMPS text dump: (step, columns, values)."""
    frames = []
    for block in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        n = int(lines[2])
        cols = lines[7].split()[2:]
        a = np.array([[float(x) for x in r.split()] for r in lines[8:8 + n]])
        frames.append((int(lines[0]), cols, a))
    return frames


# ------------------------------------------------------------------------------------------------
# one free block: analytic rigid-body motion
# ------------------------------------------------------------------------------------------------
WZ, VX, VY = 40.0, 0.3, -0.2   # planar_spin.in defaults [rad/s, m/s]


@pytest.fixture(scope="module")
def spin(tmp_path_factory):
    base = tmp_path_factory.mktemp("spin")
    out = {}
    for integ in ("multisphere/planar", "multisphere"):
        d = base / integ.replace("/", "_")
        run(DECKS / "planar_spin.in", d, "-var", "integrator", integ,
            "-var", "tdir", str(ROOT / "inputs" / "templates" / "small_n2_r2"), cwd=d)
        out[integ] = d
    return out


def test_spin_same_as_stock(spin):
    """The free spinning block: every dumped position, velocity and angular velocity (%.17g, i.e.
    every bit of the double) equal with both integrators over 20 000 steps."""
    a = (spin["multisphere/planar"] / "dump.spin").read_bytes()
    b = (spin["multisphere"] / "dump.spin").read_bytes()
    assert len(a) > 1000 and a == b


def test_spin_keeps_angular_momentum_and_follows_the_rigid_motion(spin):
    """No force, no torque: L_z = I_zz w_z and the velocity of the centre stay constant, the centre
    moves on x0 + v t, the block turns at w_z. Tolerances:
    - w_z of every sphere and the rigid-body w_z from the sphere velocities ((r x (v - v_c))_z / r^2):
      relative 1e-13 (w_z = L_z ez_z^2 / I_zz is recomputed each step from a constant L_z; ez_z is
      1 to rounding, a few ulp);
    - centre: 1e-13 m after 18 000 steps of x += v dt (rounding of 0.3 m/s x 5e-6 s increments);
    - angle: Richardson's quaternion update (both integrators) turns further than the exact rotation
      by (w dt)^3 / 24 per step (its leading error term); the measured lead must equal that to 1 %
      plus 1e-12 rad, i.e. the integrator is the analytic rotation up to its known truncation error;
    - planarity: z of every sphere unchanged, vz = wx = wy = 0 exactly."""
    frames = dump_frames(spin["multisphere/planar"] / "dump.spin")
    assert len(frames) == 10
    s0, cols, a0 = frames[0]
    ix, iy, iz = cols.index("x"), cols.index("y"), cols.index("z")
    ivx, ivy, ivz = cols.index("vx"), cols.index("vy"), cols.index("vz")
    iwx, iwy, iwz = cols.index("omegax"), cols.index("omegay"), cols.index("omegaz")
    c0 = a0[:, [ix, iy]].mean(axis=0)             # symmetric template: centroid = centre of mass
    d0 = a0[-1, [ix, iy]] - a0[0, [ix, iy]]
    th0 = np.arctan2(d0[1], d0[0])
    v = np.array([VX, VY])
    for s, _, a in frames:
        n = s - s0
        t = n * DT
        c = a[:, [ix, iy]].mean(axis=0)
        assert np.abs(c - (c0 + v * t)).max() <= 1e-13, (s, c - c0 - v * t)
        r = a[:, [ix, iy]] - c
        vr = a[:, [ivx, ivy]] - v
        w_from_v = (r[:, 0] * vr[:, 1] - r[:, 1] * vr[:, 0]) / (r ** 2).sum(axis=1)
        assert np.abs(w_from_v / WZ - 1).max() <= 1e-13, s
        assert np.abs(a[:, iwz] / WZ - 1).max() <= 1e-13, s
        d = a[-1, [ix, iy]] - a[0, [ix, iy]]
        lead = np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - th0 - WZ * t)))
        expect = n * (WZ * DT) ** 3 / 24
        assert abs(lead - expect) <= 0.01 * expect + 1e-12, (s, lead, expect)
        assert np.array_equal(a[:, iz], a0[:, iz])
        assert not np.any(a[:, [ivz, iwx, iwy]])


def test_nonplanar_template_is_refused(tmp_path):
    """A template that may rotate about x/y (tflag on on on) is not a planar body: one clear ERROR
    line naming the body and what is allowed, before the run."""
    out = run(DECKS / "planar_spin.in", tmp_path, "-var", "tflag", "on on on", "-var", "steps", "10",
              "-var", "tdir", str(ROOT / "inputs" / "templates" / "small_n2_r2"), cwd=tmp_path, check=False)
    err = [line for line in out.splitlines() if line.startswith("ERROR")]
    assert err and "body 1 is not planar" in err[-1] and "tflag off off on" in err[-1], out[-2000:]


def test_bad_integrator_is_a_clear_error(tmp_path):
    """-var integrator must be planar or multisphere: one ERROR line before anything runs."""
    out = run(ROOT / "inputs" / "pack.in", tmp_path / "p", "-var", "root", str(ROOT), *CI,
              "-var", "integrator", "rigid", "-var", "pack_dir", str(tmp_path / "p"), check=False)
    err = [line for line in out.splitlines() if line.startswith("ERROR")]
    assert err and "integrator = rigid is not allowed (allowed: planar" in err[-1], out[-2000:]
    assert not (tmp_path / "p" / "pack.restart").exists()


# ------------------------------------------------------------------------------------------------
# the CI shear box: pack and shear with both integrators
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def box(tmp_path_factory):
    base = tmp_path_factory.mktemp("planar_box")
    d = {k: base / k for k in ("pack_ms", "pack_pl", "shear_ms", "shear_pl")}
    run_repo_deck("pack.in", d["pack_ms"], "-var", "integrator", "multisphere", "-var", "pack_dir", str(d["pack_ms"]))
    run_repo_deck("pack.in", d["pack_pl"], "-var", "integrator", "planar", "-var", "pack_dir", str(d["pack_pl"]))
    for integ, key in (("multisphere", "shear_ms"), ("planar", "shear_pl")):
        # both from the stock-integrator packing; rate-dependent friction, re-consolidation on
        run_repo_deck("shear.in", d[key], "-var", "integrator", integ, "-var", "pack_dir", str(d["pack_ms"]),
                      "-var", "run_dir", str(d[key]), "-var", "mu", "ratedep", "-var", "d_shear", "0.004")
    return d


def test_pack_bitwise_same_as_stock(box):
    """Insertion, settling, lid, load ramp, consolidation: the same packing, byte for byte."""
    steps = sum(loop_steps((box["pack_pl"] / "log.liggghts").read_text()))
    assert steps >= 50000, steps
    for f in ("dump/pack_final.dump", "pack_info.csv"):
        assert (box["pack_pl"] / f).read_bytes() == (box["pack_ms"] / f).read_bytes(), f


def test_shear_bitwise_same_as_stock(box):
    """Re-consolidation + shear (ratedep): time series (forces, lid, energies, planarity monitors),
    both histograms and the final dump are the same bytes with either integrator."""
    steps = sum(loop_steps((box["shear_pl"] / "log.liggghts").read_text()))
    assert steps >= 40000, steps
    for f in ("timeseries.csv", "histogram.csv", "histogram_pairs.csv", "dump/shear_final.dump"):
        a, b = (box["shear_pl"] / f).read_bytes(), (box["shear_ms"] / f).read_bytes()
        assert len(a) > 100 and a == b, f
    log = (box["shear_pl"] / "log.liggghts").read_text()
    assert "fix             ms all multisphere/planar" in log


def test_shear_planarity_exact(box):
    """Planar by construction: wx = wy = 0 and vz = 0 exactly for every sphere at every sample; |z|
    stays at its insertion value (the insertion slab is +-1e-14 m)."""
    ts = np.genfromtxt(box["shear_pl"] / "timeseries.csv", delimiter=",", names=True)
    assert np.all(ts["max_abs_wx"] == 0) and np.all(ts["max_abs_wy"] == 0)
    assert ts["max_abs_z"].max() <= 1e-14
    _, cols, a = dump_frames(box["shear_pl"] / "dump" / "shear_final.dump")[0]
    assert not np.any(a[:, [cols.index("vz"), cols.index("omegax"), cols.index("omegay")]])


def test_energy_books_close(box):
    """The energy budget of the planar shear closes to 1 % of the work put in (as test_decks'
    test_energy_budget_closes: wall work + lid work - d PE = d(KE + spring) + dissipation)."""
    ts = np.genfromtxt(box["shear_pl"] / "timeseries.csv", delimiter=",", names=True)
    info = dict(zip(*[r.split(",") for r in (box["pack_ms"] / "pack_info.csv").read_text().splitlines()[:2]]))
    F_lid = float(info["F_lid"])
    w, closure = shear_energy_books(ts, F_lid)
    assert w[-1] > 0
    assert abs(closure[-1]) <= 0.01 * w[-1], (closure[-1], w[-1])


def test_resume_across_integrators(box, tmp_path):
    """Restart data of the two fixes is one format: a planar shear killed between checkpoints and
    resumed with the stock integrator reads its checkpoint, runs only the remaining steps, writes
    every time-series row once; up to the checkpoint it equals the uninterrupted planar run exactly,
    after it it stays close (restart in LIGGGHTS is not bit-exact: neighbour order; lid within 1 mm,
    as tests/test_decks.py's resume test)."""
    r = tmp_path / "resume"
    r.mkdir()
    args = ["-var", "pack_dir", str(box["pack_ms"]), "-var", "run_dir", str(r), "-var", "mu", "ratedep",
            "-var", "d_shear", "0.01"]        # 0.5 s + ramp: checkpoints at 0.25 s and 0.5 s
    cmd = [str(engine_binary()), "-in", str(ROOT / "inputs" / "shear.in"), "-var", "root", str(ROOT),
           "-log", str(r / "log.first"), *CI, "-var", "integrator", "planar", *args]
    ckpt = kill_between_checkpoints(cmd, r, DT, cwd=ROOT)
    step0 = int(read_resume_state(r)["step0"])
    end = step0 + int(round((0.5 + T_VRAMP / 2) / DT))
    assert step0 < ckpt < end
    out = run_repo_deck("shear.in", r, "-var", "integrator", "multisphere", *args)
    assert "Resetting global state of Fix ms Style multisphere" in out
    check_resumed_log((r / "log.liggghts").read_text(), r, ckpt, end)
    d = np.genfromtxt(r / "timeseries.csv", delimiter=",", names=True)
    check_timeseries_rows(d, step0, 200, end)
    ref = np.genfromtxt(box["shear_pl"] / "timeseries.csv", delimiter=",", names=True)   # 0.004 m
    n = min(len(ref), int(np.sum(d["step"] <= ckpt)))
    for col in ("shear_force", "lid_y", "friction"):
        assert np.array_equal(d[col][:n], ref[col][:n]), col
    assert np.abs(np.diff(d["lid_y"])).max() < 1e-3
    assert (r / "DONE").exists()
