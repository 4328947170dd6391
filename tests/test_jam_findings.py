"""Jams in the pipeline (issue 29, 4): the median shear force over the mean's window, a run's jam block
(null with a reason without books or contacts) and runs.csv's jam columns.

Tolerances: the median is a bisection to 1e-12 of the force range, checked to 1e-9 relative."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.measures.metrics import mean_shear_force, median_shear_force
from analysis.tables.aggregate import flatten_run_metrics
from analysis.tables.per_run import run_jam



# ----------------------------------------------------------------------------- the median force
def test_median_force_same_window_as_the_mean():
    d = np.linspace(0.0, 0.07, 701)
    ramp = 10.0 * d / 0.07                      # F = 10 d / 0.07: over 0.01-0.06 m, median = mean = 5
    assert median_shear_force(d, ramp, 0.01, 0.06) == pytest.approx(5.0, rel=1e-9)
    assert median_shear_force(d, ramp, 0.01, 0.06) == pytest.approx(mean_shear_force(d, ramp, 0.01, 0.06), rel=1e-9)
    assert median_shear_force(d, np.full_like(d, 2.5), 0.01, 0.06) == 2.5


def test_median_force_is_not_moved_by_a_jam():
    d = np.linspace(0.0, 0.07, 7001)
    f = np.full_like(d, 3.0)
    f[(d > 0.05) & (d < 0.055)] = 300.0         # a jam over 10 % of the window at 100 x the force
    # the mean moves by ~10 x (to 1 %: the jump is linear over one sample at each end)
    assert mean_shear_force(d, f, 0.01, 0.06) == pytest.approx(3.0 + 0.1 * 297.0, rel=1e-2)
    assert median_shear_force(d, f, 0.01, 0.06) == pytest.approx(3.0, rel=1e-9)


def test_median_force_independent_of_sampling():
    rng = np.random.default_rng(3)
    d = np.linspace(0.0, 0.07, 401)
    f = 100.0 + 20.0 * rng.standard_normal(d.size)
    fine = np.linspace(0.0, 0.07, 4001)          # the same piecewise-linear curve, sampled 10 x finer
    assert median_shear_force(fine, np.interp(fine, d, f), 0.01, 0.06) == pytest.approx(
        median_shear_force(d, f, 0.01, 0.06), rel=1e-9)


# ----------------------------------------------------------------------------- a run's jam block
def test_run_jam_null_with_a_reason(tmp_path):
    off = pd.DataFrame({"displacement": [0.0, 0.01], "elastic": [0.0, 0.0], "wall_work": [0.0, 0.0]})
    j, why = run_jam(tmp_path, off)
    assert j is None and "energy off" in why
    on = off.assign(wall_work=[0.0, 1.0], elastic=[0.0, 0.01])
    j, why = run_jam(tmp_path, on)
    assert j is None and "contacts/pairs_final.dump" in why and "no contacts at the end" in why


def test_runs_csv_jam_columns():
    jam = {"jammed": True, "stored_share": 0.57, "stored_end": 24.0, "work": 42.0, "place": "upper box: side right",
           "place_share": 0.6, "proxy_over_books": 1.01, "places": []}
    row = flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2, "median_shear_force_per_m": 5.0, "jam": jam})
    assert row["jam_jammed"] is True and row["jam_stored_share"] == 0.57 and row["jam_reason"] == ""
    assert row["median_shear_force_per_m"] == 5.0
    row = flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2, "jam": None, "jam_reason": "energy off"})
    assert row["jam_jammed"] is None and np.isnan(row["jam_stored_share"]) and row["jam_reason"] == "energy off"
    assert "made before" in flatten_run_metrics({"case": "mu0.7", "size": "large", "seed": 2})["jam_reason"]
