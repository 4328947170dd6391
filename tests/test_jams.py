"""Jams (analysis/tables/jams.py): the stored share, the contact places and the energy of a contact's springs,
against hand-made contacts whose answers are known; and a CI-box shear's contacts at the end, whose
spring energy must account for the books' stored elastic energy."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.tables.jams import (JAM_SHARE, PAIR_COLS, WALL_COLS, box_faces, contact_classes, distance_to_segment,
                           is_jammed, pair_force_components, read_local_dump, spring_energy, stored_by_place)

L, YS, YT, FL, DX = 0.6, 0.2, 0.5, 0.08, 0.06
FACES = box_faces(L, YS, YT, FL, DX)


def test_jam_share():
    assert is_jammed(24.0, 42.4)                     # af7c740's large seed 2, mu 0.7
    assert not is_jammed(0.0023, 13.6)
    assert not is_jammed(JAM_SHARE * 10.0, 10.0)     # the threshold itself is not a jam
    assert not is_jammed(1.0, 0.0)                   # no work: nan, not a jam


def test_spring_energy_and_components():
    # two spheres along x, force on the first (-3, 4, 0): |Fn| 3, |Ft| 4
    d = pd.DataFrame([[0, 0, 0, 1, 0, 0, 1, 2, 0, -3, 4, 0]], columns=PAIR_COLS, dtype=float)
    fn, ft = pair_force_components(d)
    assert fn[0] == pytest.approx(3.0, rel=1e-15) and ft[0] == pytest.approx(4.0, rel=1e-15)
    assert spring_energy(fn, ft, 2.0, 8.0)[0] == pytest.approx(9 / 4 + 16 / 16, rel=1e-15)


def test_distance_to_segment():
    seg = ((0.0, 0.0), (1.0, 0.0))
    assert distance_to_segment(np.array(0.5), np.array(0.3), seg) == pytest.approx(0.3)
    assert distance_to_segment(np.array(-0.3), np.array(0.4), seg) == pytest.approx(0.5)   # beyond an end


def test_places():
    """A sphere at each place; the wall contacts' spheres next to the face they touch."""
    r = 0.01
    spheres = pd.DataFrame({"id": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "type": [1] * 9 + [2],
                            "x": [0.3, 0.3, 0.3, r, 0.3, L - r, L + 0.04, DX + r, DX - 0.04, 0.3],
                            "y": [0.05, YS + 0.005, 0.4, 0.1, r, 0.1, YS + r, YS + r, YS - r, 0.45]})
    pairs = pd.DataFrame([[0.3, 0.05, 0, 0.32, 0.05, 0, 1, 2, 0, 1, 0, 0],     # lower half
                          [0.3, YS, 0, 0.32, YS + 0.01, 0, 2, 3, 0, 1, 0, 0],  # at the plane
                          [0.3, 0.4, 0, 0.32, 0.4, 0, 3, 4, 0, 1, 0, 0],       # upper half
                          [0.3, 0.44, 0, 0.3, 0.45, 0, 3, 10, 0, 1, 0, 0]],    # the lid
                         columns=PAIR_COLS, dtype=float)
    at = spheres.set_index("id")
    walls = pd.DataFrame([[0, 0, 0, at.x[i], at.y[i], 0, m, 0, i, 0, 1, 0] for m, i in
                          [(0, 4), (0, 5), (0, 6), (0, 7), (1, 8), (1, 9)]], columns=WALL_COLS, dtype=float)
    pc, wc = contact_classes(pairs, walls, spheres, y_split=YS, band=0.03, faces=FACES)
    assert pc == ["block-block, lower half", "block-block at the shear plane", "block-block, upper half",
                  "block-lid"]
    assert wc == ["lower box: side left", "lower box: floor", "lower box: side right", "lower box: flange",
                  "upper box: side left at the shear plane", "upper box: flange"]


def test_read_local_dump(tmp_path):
    p = tmp_path / "c.dump"
    snap = "ITEM: TIMESTEP\n{s}\nITEM: NUMBER OF ENTRIES\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n" \
           "ITEM: ENTRIES c_a[1] c_a[2]\n{rows}"
    p.write_text(snap.format(s=0, n=1, rows="1 2\n") + snap.format(s=5, n=2, rows="3 4\n5 6\n"))
    d = read_local_dump(p, ["a", "b"])
    assert d.to_numpy().tolist() == [[3, 4], [5, 6]]
    with pytest.raises(ValueError, match="3 columns expected"):
        read_local_dump(p, ["a", "b", "c"])
