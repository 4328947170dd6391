"""Engine/deck test tier: small-box (CI) packing + shear with inputs/pack.in and inputs/shear.in.

Engine binary: $ICESHEAR_LIGGGHTS or <repo>/bin/liggghts.  Contact model: $ICESHEAR_NORMAL_MODEL /
$ICESHEAR_TANGENTIAL_MODEL / $ICESHEAR_ENERGY (defaults: the deck defaults, our evp + rate_dependent with
fix contact/energy).  Stock LIGGGHTS: ICESHEAR_LIGGGHTS=/usr/bin/liggghts ICESHEAR_NORMAL_MODEL=hooke/stiffness
ICESHEAR_TANGENTIAL_MODEL=history ICESHEAR_ENERGY=0 ICESHEAR_INTEGRATOR=multisphere (the deck default, planar, is
our fix multisphere/planar).

CI box: L = 0.2 m, H = 0.13 m, small blocks (2x4 spheres), ~34 blocks; pack ~5 s, shear (3 s simulated)
~20 s wall on one core.  The whole module takes ~1.5 min; the time-step test is marked slow.
"""
import csv
import os
import subprocess
import sys

import numpy as np
import pytest

from liggghts_run import (check_resumed_log, check_timeseries_rows, kill_between_checkpoints, read_resume_state,
                          shear_energy_books)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LMP = os.environ.get("ICESHEAR_LIGGGHTS", os.path.join(ROOT, "bin", "liggghts"))
CI = ["-var", "L", "0.2", "-var", "H", "0.13", "-var", "size", "small"]
MODEL = []
if os.environ.get("ICESHEAR_NORMAL_MODEL"):
    MODEL += ["-var", "normal_model", os.environ["ICESHEAR_NORMAL_MODEL"]]
if os.environ.get("ICESHEAR_TANGENTIAL_MODEL"):
    MODEL += ["-var", "tangential_model", os.environ["ICESHEAR_TANGENTIAL_MODEL"]]
if os.environ.get("ICESHEAR_ENERGY"):
    MODEL += ["-var", "energy", os.environ["ICESHEAR_ENERGY"]]
if os.environ.get("ICESHEAR_INTEGRATOR"):
    MODEL += ["-var", "integrator", os.environ["ICESHEAR_INTEGRATOR"]]
SIGMA_N = 5760.0
T_RAMP = 0.05          # deck default t_vramp [s]
pytestmark = pytest.mark.engine


def run(deck, outdir, *args, timeout=1200):
    os.makedirs(outdir, exist_ok=True)
    cmd = ["stdbuf", "-o0", LMP, "-in", os.path.join(ROOT, "inputs", deck), "-var", "root", ROOT,
           "-log", os.path.join(outdir, "log." + deck)] + CI + MODEL + list(args)
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    out = p.stdout.decode(errors="replace")
    with open(os.path.join(outdir, "stdout." + deck), "w") as f:
        f.write(out)
    assert p.returncode == 0 and "ERROR" not in out, out[-3000:]
    return out


def read_csv(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    return d


def read_dump(path):
    """LAMMPS text dump -> (columns, array)."""
    with open(path) as f:
        lines = f.read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    n = int(lines[3])
    a = np.array([[float(x) for x in l.split()] for l in lines[i + 1:i + 1 + n]])
    return cols, a


def pack_info(d):
    with open(os.path.join(d, "pack_info.csv")) as f:
        return next(csv.DictReader(f))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    base = tmp_path_factory.mktemp("decks")
    p1, p1b, p2 = str(base / "pack1"), str(base / "pack1b"), str(base / "pack2")
    s1 = str(base / "shear1")
    run("pack.in", p1, "-var", "seed", "1", "-var", "pack_dir", p1)
    run("pack.in", p1b, "-var", "seed", "1", "-var", "pack_dir", p1b)
    run("pack.in", p2, "-var", "seed", "2", "-var", "pack_dir", p2)
    # 0.02 m of shear (1 s): a tenth of the 0.2 m box, as 0.06 m is of the paper's 0.6 m. Sheared
    # 0.06 m, the small box can jam (a block wedged at the split; force climbing to kN at ~1.3 s
    # for seed 1, mu 0.4); the full-size campaign does not (max |F| <= 535 N).
    run("shear.in", s1, "-var", "seed", "1", "-var", "pack_dir", p1, "-var", "run_dir", s1, "-var", "mu", "0.4",
        "-var", "d_shear", "0.02")
    return dict(base=str(base), p1=p1, p1b=p1b, p2=p2, s1=s1)


def test_templates_tool(tmp_path):
    subprocess.run([sys.executable, os.path.join(ROOT, "tools", "make_templates.py"), "--out", str(tmp_path),
                    "--n", "2", "3"], check=True, stdout=subprocess.PIPE)
    t = (tmp_path / "small_n2_r2" / "templates.in").read_text()
    assert t.count("particletemplate/multisphere") == 12
    assert "fflag on on off tflag off off on" in t and "use_density" in t
    # true rectangle mass: 917 x 0.02 x 0.03 x d
    info = (tmp_path / "small_n2_r2" / "info.in").read_text()
    vals = {l.split()[1]: float(l.split()[3]) for l in info.splitlines() if l.startswith("variable")}
    assert vals["blk_mass"] == pytest.approx(917 * 0.02 * 0.03 * vals["blk_t"], rel=1e-9)
    for k in range(12):
        a = np.loadtxt(tmp_path / "small_n2_r2" / f"rot{k:02d}.txt")
        assert np.all(a[:, 2] == 0.0)
        assert abs(a[:, 0].mean()) < 1e-12 and abs(a[:, 1].mean()) < 1e-12


def test_pack_basic(work):
    info = pack_info(work["p1"])
    nb = int(info["nblocks"])
    assert 25 <= nb <= 45, info
    H = float(info["H"])
    assert 0.10 < H < 0.16, info
    phi = float(info["phi"])
    assert 0.6 < phi < 0.95, info
    # bottom reaction carries block weight + lid load (minus side-wall friction, a few %)
    total = float(info["weight"]) + float(info["F_lid"])
    assert abs(-float(info["bottom_fy"]) - total) / total < 0.1, info
    cols, a = read_dump(os.path.join(work["p1"], "dump", "pack_final.dump"))
    assert np.abs(a[:, cols.index("z")]).max() < 1e-12
    ids = a[:, cols.index("id")]
    nlid = int(info["nlid"])
    assert len(ids) == int(info["nspheres"]) + nlid          # nothing lost


def test_pack_same_seed_same_result(work):
    c1, a1 = read_dump(os.path.join(work["p1"], "dump", "pack_final.dump"))
    c2, a2 = read_dump(os.path.join(work["p1b"], "dump", "pack_final.dump"))
    assert a1.shape == a2.shape
    np.testing.assert_array_equal(a1, a2)


def test_pack_different_seed_different_result(work):
    c1, a1 = read_dump(os.path.join(work["p1"], "dump", "pack_initial.dump"))
    c2, a2 = read_dump(os.path.join(work["p2"], "dump", "pack_initial.dump"))
    ix = c1.index("x")
    n = min(len(a1), len(a2))
    assert np.abs(a1[:n, ix] - a2[:n, ix]).max() > 1e-3


def test_shear_outputs_and_planarity(work):
    d = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    for c in ["time", "displacement", "shear_force", "normal_force", "lid_y", "lid_angle", "ke",
              "friction", "paper", "viscous", "plastic", "elastic", "wall_work"]:
        assert c in d.dtype.names
    # >= 1 kHz, to 1 s / 0.02 m
    assert np.median(np.diff(d["time"])) <= 1e-3 + 1e-12
    assert d["time"][-1] == pytest.approx(1.0 + T_RAMP / 2, abs=1e-6)     # the ramp adds t_vramp / 2
    assert d["displacement"][-1] == pytest.approx(0.02, abs=1e-6)
    # no jam or blow-up: the shear force stays within 10 lid loads (mean ~0.7 lid loads at mu 0.4)
    F_lid = float(pack_info(work["p1"])["F_lid"])
    assert np.abs(d["shear_force"]).max() < 10 * F_lid
    # planarity: sphere |z| and body wx, wy at round-off
    assert d["max_abs_z"].max() < 1e-12
    assert d["max_abs_wx"].max() < 1e-12 and d["max_abs_wy"].max() < 1e-12
    cols, a = read_dump(os.path.join(work["s1"], "dump", "shear_final.dump"))
    assert np.abs(a[:, cols.index("z")]).max() < 1e-12
    assert np.abs(a[:, cols.index("omegax")]).max() < 1e-12
    assert "mol" in cols
    # no lost atoms
    c0, a0 = read_dump(os.path.join(work["s1"], "dump", "shear_initial.dump"))
    assert len(a0) == len(a)
    assert os.path.exists(os.path.join(work["s1"], "restart", "ckpt.restart"))


def test_shear_speed_ramp(work):
    """The upper box speeds up linearly over t_vramp: displacement v t^2 / (2 t_vramp) during the ramp,
    v (t - t_vramp / 2) after it, so the run ends at d_shear (a mesh position, integrated step by step by
    the engine: the analytic column must match the wall work's rate, checked in the energy test)."""
    d = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    v = 0.02
    t = d["time"]
    want = np.where(t < T_RAMP, v * t ** 2 / (2 * T_RAMP), v * (t - T_RAMP / 2))
    np.testing.assert_allclose(d["displacement"], want, rtol=1e-9, atol=1e-12)
    assert d["displacement"][-1] == pytest.approx(0.02, abs=1e-9)


def test_reconsolidation_removes_start_up_collapse(work):
    """mu 0.1 on a packing made at mu_pack 0.4: without re-consolidation the specimen collapses when
    the shear starts (measured, CI box: KE peak 0.044 J, lid drop 15 mm, 0.25 J dissipated in 0.2 s);
    re-consolidated with mu 0.1 first, the collapse happens before the shear (recon.csv) and the
    shear's first 0.2 s stay quiet (measured 0.0012 J, 1.6 mm, 0.036 J). Bounds: a factor 10 on KE,
    3 on lid drop and dissipation, far from both measured values."""
    out = {}
    for recon in (0, 1):
        r = os.path.join(work["base"], f"recon{recon}")
        run("shear.in", r, "-var", "seed", "1", "-var", "pack_dir", work["p1"], "-var", "run_dir", r,
            "-var", "mu", "0.1", "-var", "d_shear", "0.004", "-var", "recon", str(recon))
        d = read_csv(os.path.join(r, "timeseries.csv"))
        out[recon] = (d["ke"].max(), d["lid_y"][0] - d["lid_y"].min(), d["friction"][-1] + d["viscous"][-1])
        assert os.path.exists(os.path.join(r, "recon.csv")) == (recon == 1)
    assert out[0][0] > 10 * out[1][0], out
    assert out[0][1] > 3 * out[1][1] and out[0][2] > 3 * out[1][2], out
    rc = read_csv(os.path.join(work["base"], "recon1", "recon.csv"))
    ke_tol = 1e-8 * int(pack_info(work["p1"])["nblocks"])
    assert rc["ke"][-1] < ke_tol and rc["t"][-1] >= 0.1 - 1e-9     # rest reached, after recon_min
    assert rc["lid_y"][0] - rc["lid_y"][-1] > 0.005                 # the collapse happened here


def test_lid_pressure(work):
    info = pack_info(work["p1"])
    L, t = float(info["L"]), float(info["blk_t"])
    d = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    p = d["normal_force"] / (L * t)
    # equilibrium (first 0.1 s: lid at rest on the consolidated pack) and during shear (whole run)
    eq = p[d["time"] <= 0.1].mean()
    sh = p[d["time"] > 0.1].mean()
    assert abs(eq / SIGMA_N - 1) < 0.02, eq
    assert abs(sh / SIGMA_N - 1) < 0.02, sh


def test_shear_force_equals_reactions(work):
    d = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    m = d["time"] > 0.1
    # quasi-static: force on the upper half (walls + lid through the walls) balances the lower-wall reaction
    diff = (d["shear_force"] - d["lower_fx"])[m].mean()
    assert abs(diff) < 0.05 * np.abs(d["shear_force"][m]).mean() + 0.05, diff
    assert d["shear_force"][m].mean() > 0


def test_shear_resume_after_kill_between_checkpoints(work):
    """A shear SIGKILLed in the middle of a checkpoint segment and started again with the same command
    resumes from its checkpoint: the second log reads restart/ckpt.restart and runs only the steps
    after it; the time series has every row once (no duplicate, no gap); the energy tallies and the
    histogram continue across the resume (they are in the restart file)."""
    r = os.path.join(work["base"], "resume")
    dt, every = 5e-6, 200                      # deck defaults: dt 5e-6 s, ts_dt 1e-3 s
    args = ["-var", "seed", "1", "-var", "pack_dir", work["p1"], "-var", "run_dir", r, "-var", "mu", "0.4",
            "-var", "d_shear", "0.01"]          # 0.5 s: checkpoints at 0.25 s and 0.5 s (ckpt_dt 0.25)
    os.makedirs(r)
    cmd = [LMP, "-in", os.path.join(ROOT, "inputs", "shear.in"), "-var", "root", ROOT,
           "-log", os.path.join(r, "log.first")] + CI + MODEL + args
    ckpt = kill_between_checkpoints(cmd, r, dt, cwd=ROOT)

    step0 = int(read_resume_state(r)["step0"])
    end = step0 + int(round((0.5 + T_RAMP / 2) / dt))
    # checkpoints every 0.25 s and at the histogram snapshot (0.225 s): the kill left one before the end
    assert step0 < ckpt < end, (ckpt, step0, end)
    assert not os.path.exists(os.path.join(r, "DONE"))
    run("shear.in", r, *args)                  # the same command again
    check_resumed_log(open(os.path.join(r, "log.shear.in")).read(), r, ckpt, end)
    d = read_csv(os.path.join(r, "timeseries.csv"))
    check_timeseries_rows(d, step0, every, end)
    ref = read_csv(os.path.join(work["s1"], "timeseries.csv"))   # the same shear, never killed
    n = len(d)
    np.testing.assert_allclose(d["time"], ref["time"][:n], atol=1e-9)
    # up to the checkpoint: the same deterministic run
    m = d["step"] <= ckpt
    for col in ("shear_force", "friction", "viscous"):
        np.testing.assert_allclose(d[col][m], ref[col][:n][m], rtol=1e-9, atol=1e-12)
    # after it: restart is not bit-exact in LIGGGHTS (neighbour order), so the continuation stays
    # close (lid within 1 mm, mean force within 10 %) and the tallies continue from their values at
    # the checkpoint instead of restarting from zero (friction 0.25 s in is ~half the 0.5 s total)
    after = d["step"] > ckpt
    assert np.abs(d["lid_y"] - ref["lid_y"][:n]).max() < 1e-3
    fa, fb = d["shear_force"][after].mean(), ref["shear_force"][:n][after].mean()
    assert abs(fa - fb) < 0.1 * abs(fb) + 0.2, (fa, fb)
    k = int(np.argmax(after))
    assert d["friction"][k] >= d["friction"][k - 1] > 0
    assert d["friction"][-1] == pytest.approx(ref["friction"][n - 1], rel=0.1)
    hist = np.genfromtxt(os.path.join(r, "histogram.csv"), delimiter=",", names=True, dtype=None, encoding=None)
    assert hist["e_friction"].sum() == pytest.approx(d["friction"][-1], rel=1e-3)
    assert os.path.exists(os.path.join(r, "DONE"))


@pytest.mark.slow
def test_timestep_halving(work):
    """Halving dt (5e-6 -> 2.5e-6 s) from the same packing changes the force curve by less than
    granular chaos does by itself.

    While the response is deterministic (first 5 ms, before contacts rearrange) the curves must agree
    point by point: rms difference < 3 % of the mean force (measured, CI box, evp + rate_dependent,
    mu 0.4, two packings: 0.09 % and 1.1 % over 5 ms; over 10 ms already 1.3 % and 3.9 %). Later
    single force peaks diverge whatever dt: a relative dt perturbation of 1e-4 (same packing) already
    moves the mean shear force by 5.4 % over 0.5 s and 3.6 % over 1 s, and halving dt moved it by
    6.2 % and 7.1 % (other packing: 6.7 %, 1.9 %). The means must therefore agree within 10 %: a bound
    set by that chaotic scatter, not by integration error. The lid load must agree within 1 %
    (measured 0.001 %)."""
    h = os.path.join(work["base"], "half")
    run("shear.in", h, "-var", "seed", "1", "-var", "pack_dir", work["p1"], "-var", "run_dir", h,
        "-var", "mu", "0.4", "-var", "dt", "2.5e-6", "-var", "d_shear", "0.02")
    a = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    b = read_csv(os.path.join(h, "timeseries.csv"))
    n = min(len(a), len(b))
    a, b = a[:n], b[:n]
    np.testing.assert_allclose(a["time"], b["time"], atol=1e-9)
    early = a["time"] <= 0.005 + 1e-9
    rms = np.sqrt(np.mean((a["shear_force"][early] - b["shear_force"][early]) ** 2))
    assert rms < 0.03 * np.mean(np.abs(a["shear_force"][early])), rms
    for T, tol in [(0.5, 0.10), (1.0, 0.10)]:
        m = a["time"] <= T + 1e-9
        fa, fb = a["shear_force"][m].mean(), b["shear_force"][m].mean()
        assert abs(fa - fb) / abs(fa) < tol, (T, fa, fb)
    assert abs(b["normal_force"].mean() / a["normal_force"].mean() - 1) < 0.01


def test_energy_budget_closes(work):
    """Issue 6 on the CI deck (mu 0.4, 1 s): work in = wall work (engine tally, sum F.v_wall dt) + lid
    work (-F_lid d lid_y: the lid is loaded by a constant F_lid = sigma_n L t including its own
    weight; a uniform force per lid sphere has no moment) - d PE of the blocks (pe column, bodies at
    their centroid). Stored = body KE + spring energy; dissipated = friction + viscous + plastic, all
    engine running totals. Closure |W - dS - D| <= 1 % of W over the run (target of the issue)."""
    ts = read_csv(os.path.join(work["s1"], "timeseries.csv"))
    F_lid = float(pack_info(work["p1"])["F_lid"])
    w, closure = shear_energy_books(ts, F_lid)
    assert w[-1] > 0 and ts["wall_work"][-1] > 0
    for col in ("friction", "viscous", "plastic", "paper", "elastic", "ke"):
        assert np.all(ts[col] >= 0), col
        if col in ("friction", "viscous", "plastic", "paper"):
            assert np.all(np.diff(ts[col]) >= -1e-12 * ts[col][-1]), f"{col} must not decrease"
    assert abs(closure[-1]) <= 0.01 * w[-1], (closure[-1], w[-1])
    # frictional dissipation of the totals == sum over the true-dissipation histogram (pp + pw), 0.1 %
    hist = np.genfromtxt(os.path.join(work["s1"], "histogram.csv"), delimiter=",", names=True,
                         dtype=None, encoding=None)
    assert hist["e_friction"].sum() == pytest.approx(ts["friction"][-1], rel=1e-3)
