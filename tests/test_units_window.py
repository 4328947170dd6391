"""Per-metre conversion (analysis/readers/units.py) and window histograms from snapshots (analysis/readers/window.py),
on synthetic histogram tables whose answers are known."""
import json

import numpy as np
import pandas as pd
import pytest

from analysis.measures.two_clouds import energy_map
from analysis.readers.io import read_histogram
from analysis.readers.units import (force_per_metre, histogram_per_metre, histogram_thickness, thickness_from_info,
                                    thickness_from_pack_info)
from analysis.readers.window import (histogram_difference, nearest_snapshot, snapshot_files, step_displacement,
                                     window_histogram)

COLS = ["contact", "iv", "if", "logv_lo", "logv_hi", "logf_lo", "logf_hi", "e_paper", "e_friction",
        "e_paper_slip", "e_paper_stick"]


def hist_table(energy: np.ndarray) -> pd.DataFrame:
    """pp bins on a 3 x 2 grid (log v -3..0, log F 0..2) with under/overflow in v, energies from
    ``energy`` (shape 5 x 2: rows iv 0..4)."""
    rows = []
    for iv in range(5):
        lo = -np.inf if iv == 0 else (np.inf if iv == 4 else -3 + (iv - 1))
        hi = -3 if iv == 0 else (np.inf if iv == 4 else lo + 1)
        if iv == 4:
            lo = 0
        for jf in range(2):
            e = float(energy[iv, jf])
            rows.append(("pp", iv, jf + 1, lo, hi, float(jf), float(jf + 1), e, 0.5 * e, 0.25 * e, 0.75 * e))
    return pd.DataFrame(rows, columns=COLS)


def test_force_per_metre():
    np.testing.assert_allclose(force_per_metre([1.0, 2.0], 0.02), [50.0, 100.0])
    with pytest.raises(ValueError):
        force_per_metre([1.0], 0.0)


def test_histogram_per_metre_shifts_force_and_divides_energy():
    h = hist_table(np.arange(10.0).reshape(5, 2))
    pm = histogram_per_metre(h, 0.01, None)
    np.testing.assert_allclose(pm["logf_lo"], h["logf_lo"] + 2.0)           # N per 10 mm -> N/m: +2 decades
    np.testing.assert_allclose(pm["e_paper"], h["e_paper"] * 100.0)          # J -> J/m
    assert np.isinf(pm["logv_lo"]).sum() == np.isinf(h["logv_lo"]).sum()
    m0, m1 = energy_map(h, force_scale=1 / 0.01), energy_map(pm)             # the same axis as fig5's force_scale
    np.testing.assert_allclose(m0.logf_edges, m1.logf_edges)
    # a file already per metre (engine keyword thickness T = t) is not converted again
    assert histogram_per_metre(pm, 0.01, 0.01).equals(pm)
    with pytest.raises(ValueError, match="thickness"):
        histogram_per_metre(pm, 0.01, 0.02)


def test_thickness_sources(tmp_path):
    assert thickness_from_info({"blk_t": 0.0266}) == 0.0266 and thickness_from_info({}) is None
    (tmp_path / "pack_info.csv").write_text("size,blk_d,blk_t\nlarge,0.0267,0.0267\n")
    assert thickness_from_pack_info(tmp_path / "pack_info.csv") == 0.0267
    run = tmp_path / "run"
    run.mkdir()
    (run / "histogram.csv").write_text(",".join(COLS) + "\n")
    assert histogram_thickness(run) is None                                  # the engine wrote J and N
    (run / "histogram.csv").write_text("# thickness 0.0133\n" + ",".join(COLS) + "\n")
    assert histogram_thickness(run) == pytest.approx(0.0133)
    (run / "run_state.json").write_text(json.dumps({"variables": {"hist_thickness": "0.0267"}}))
    assert histogram_thickness(run) == pytest.approx(0.0267)                 # the deck variable wins


def test_histogram_difference_and_its_guard():
    a = hist_table(np.ones((5, 2)))
    b = hist_table(3 * np.ones((5, 2)))
    d = histogram_difference(b, a)
    np.testing.assert_allclose(d["e_paper"], 2.0)
    np.testing.assert_allclose(d["e_paper_stick"], 1.5)
    assert list(d.columns) == list(b.columns)
    with pytest.raises(ValueError, match="decreases"):
        histogram_difference(a, b)


def test_window_histogram_leaves_the_start_up_out():
    """Start-up energy only in the fast bin, dissipated before the snapshot: the window has none of it."""
    startup = np.zeros((5, 2)); startup[3, 1] = 10.0
    steady = np.zeros((5, 2)); steady[1, 1] = 1.0; steady[2, 0] = 2.0
    snap, final = hist_table(startup), hist_table(startup + steady)
    h, w = window_histogram(final, 0.06, {40000: snap}, {40000: 0.004}, 0.004, None, tolerance=1e-4)
    assert w.kind == "steady" and w.start == pytest.approx(0.004) and w.end == pytest.approx(0.06)
    np.testing.assert_allclose(energy_map(h).energy, energy_map(hist_table(steady)).energy)
    # no snapshot near the start: the whole run, said so
    h, w = window_histogram(final, 0.06, {40000: snap}, {40000: 0.010}, 0.004, None, tolerance=1e-4)
    assert w.kind == "whole" and "no histogram snapshot" in w.note and h is final
    # a window ending before the run's end needs a second snapshot
    h, w = window_histogram(final, 0.06, {1: snap, 2: final}, {1: 0.004, 2: 0.03}, 0.004, 0.03, tolerance=1e-4)
    assert w.kind == "steady" and w.end == pytest.approx(0.03)


def test_snapshot_files_and_step_displacement(tmp_path):
    (tmp_path / "hist").mkdir()
    for name in ("histogram.40000.csv", "histogram_pairs.40000.csv", "histogram.csv.tmp", "histogram.x.csv"):
        (tmp_path / "hist" / name).write_text("")
    assert list(snapshot_files(tmp_path)) == [40000]
    assert list(snapshot_files(tmp_path, "histogram_pairs")) == [40000]
    np.testing.assert_allclose(step_displacement([40000, 50000], [0, 100000], [0.0, 0.01]), [0.004, 0.005])
    assert nearest_snapshot({1: 0.0039, 2: 0.0050}, 0.004, 2e-4) == 1
    assert nearest_snapshot({1: 0.0039}, 0.004, 5e-5) is None


def test_read_histogram_with_the_new_columns(tmp_path):
    p = tmp_path / "histogram_pairs.csv"
    hist_table(np.ones((5, 2))).assign(n_interactions=3, n_contacts=4.5).to_csv(p, index=False)
    h = read_histogram(p)
    assert h["e_paper_stick"].dtype == float and h["n_contacts"].iloc[0] == 4.5
