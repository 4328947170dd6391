"""The `iceshear_engine` Python module (our wrapper over libliggghts.so): run a tiny deck in-process and
read back computes and fixes. It is not called `liggghts`, the name of LIGGGHTS' own Python module."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import pytest

from liggghts_run import REPO

pytestmark = pytest.mark.engine

# Each case runs in a fresh interpreter: LIGGGHTS' error handler calls exit(), and Open MPI
# may be initialised only once per process.
SCRIPT = textwrap.dedent("""
    import math, sys
    from iceshear_engine import lammps, run_until_below, STYLE_GLOBAL, TYPE_SCALAR, TYPE_VECTOR
    lmp = lammps(cmdargs=["-log", "none", "-screen", "none"])
    for line in '''
    units si
    atom_style granular
    atom_modify map array
    boundary f f f
    newton off
    communicate single vel yes
    region box block -0.05 0.05 -0.05 0.05 -0.05 0.05 units box
    create_box 1 box
    neighbor 0.001 bin
    neigh_modify delay 0
    timestep 2e-7
    fix m1 all property/global normalStiffness peratomtypepair 1 4.0e8
    fix m2 all property/global tangentialStiffness peratomtypepair 1 1.5e8
    fix m3 all property/global plasticLimit peratomtypepair 1 2.0e8
    fix m4 all property/global dampingRatio peratomtypepair 1 0.5
    fix m5 all property/global outOfPlaneThickness scalar 0.01
    fix m6 all property/global coeffFrictionSlow peratomtypepair 1 0.7
    fix m7 all property/global coeffFrictionFast peratomtypepair 1 0.1
    fix m8 all property/global frictionSpeedLow scalar 1e-6
    fix m9 all property/global frictionSpeedHigh scalar 1e-2
    pair_style gran model evp tangential rate_dependent
    pair_coeff * *
    fix wall all wall/gran model evp tangential rate_dependent primitive type 1 yplane 0.0
    create_atoms 1 single 0.0 0.006 0.0 units box
    set atom 1 diameter 0.01 density 917
    velocity all set 0.0 -0.5 0.0
    fix grav all gravity 9.81 vector 0 -1 0
    fix ce all contact/energy
    fix integr all nve/sphere
    compute ke all ke
    variable emech equal c_ke+mass[1]*9.81*(y[1]-0.005)
    thermo_style custom step c_ke f_ce[5]
    run 0
    '''.strip().splitlines():
        lmp.command(line.strip())
    m = 917 * 4 / 3 * math.pi * 0.005 ** 3
    ke0 = lmp.extract_compute("ke", STYLE_GLOBAL, TYPE_SCALAR)
    assert abs(ke0 - 0.5 * m * 0.25) < 1e-12 * ke0, ke0
    assert lmp.get_natoms() == 1
    assert lmp.extract_global("dt", 1) == 2e-7
    # kinetic + potential energy above rest: a bouncing sphere has ke = 0 at each apex
    steps = run_until_below(lmp, lambda: lmp.extract_variable("emech", None, 0),
                            threshold=1e-4 * ke0, chunk=1000, max_steps=1000000, label="e_mech")
    ke1 = lmp.extract_compute("ke", STYLE_GLOBAL, TYPE_SCALAR)
    viscous = lmp.extract_fix("ce", STYLE_GLOBAL, TYPE_VECTOR, 4)
    x = lmp.gather_atoms("x", 1, 3)
    print("RESULT", steps, ke0, ke1, viscous, x[1])
    lmp.close()
""")


def test_run_tiny_deck_in_process_and_read_back(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO / "engine" / "python"))
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         errors="replace", cwd=tmp_path, timeout=300, env=env)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT")][-1]
    steps, ke0, ke1, viscous, y = map(float, line.split()[1:])
    assert steps > 0 and ke1 < 1e-4 * ke0
    # a damped sphere bouncing to rest on the wall: kinetic energy plus the work of gravity
    # went into the dashpot (spring energy at rest m^2 g^2 / 2 kn ~ 3e-12 J is negligible);
    # 2e-3: a contact that starts between two steps costs ~(omega dt)^2 = 3e-4 per impact
    m = 917 * 4 / 3 * math.pi * 0.005 ** 3
    assert viscous == pytest.approx(ke0 + m * 9.81 * (0.006 - y) - ke1, rel=2e-3)
    assert 0.0049 < y < 0.00501
    # progress lines came from the driver
    assert "[consolidate]" in out.stdout
    # fix contact/energy wrote its histogram at the end of each run, into the working directory
    assert (tmp_path / "contact_energy_histogram.csv").exists()


def test_missing_library_is_a_clear_error(tmp_path):
    code = "from iceshear_engine import lammps\ntry:\n  lammps()\nexcept FileNotFoundError as e:\n  print('ERR', e)\n"
    env = {"ICESHEAR_LIBLIGGGHTS": str(tmp_path / "nope.so"), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO,
                         env={**env, "PYTHONPATH": str(REPO / "engine" / "python")})
    assert "ERR" in out.stdout and "make engine" in out.stdout


def test_the_package_installs_no_module_named_liggghts():
    """`import liggghts` is LIGGGHTS' own module (or nothing), never our wrapper; the wrapper and the
    console script come from the installed package."""
    code = ("import importlib.util as u, iceshear_engine, analysis.cli\n"
            "s = u.find_spec('liggghts')\n"
            "print(s.origin if s else None, iceshear_engine.__file__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/", check=True).stdout.split()
    assert out[0] == "None" or not out[0].startswith(str(REPO)), out
    assert out[1] == str(REPO / "engine/python/iceshear_engine/__init__.py")
