"""Metrics on synthetic signals with known answers (runs in well under a second)."""

import numpy as np
import pandas as pd
import pytest


from analysis.measures import metrics as M  # noqa: E402
from analysis.readers.io import drop_rewound, read_histogram, read_timeseries  # noqa: E402
from analysis.tables.energy_books import budget_terms, run_budget  # noqa: E402
from analysis.tables.findings import findings, force_ratios  # noqa: E402


# ----------------------------------------------------------------------------- finding 1
def test_mean_shear_force_constant_and_linear():
    d = np.linspace(0, 0.06, 3001)
    assert M.mean_shear_force(d, np.full_like(d, 42.0)) == pytest.approx(42.0)
    # F = 1000 d: mean over [0.01, 0.06] is 1000 * 0.035
    assert M.mean_shear_force(d, 1000 * d, 0.01, 0.06) == pytest.approx(35.0, rel=1e-9)


def test_mean_shear_force_independent_of_sampling():
    d1 = np.linspace(0, 0.06, 601)
    d2 = np.sort(np.concatenate([np.linspace(0, 0.03, 2000), np.linspace(0.03, 0.06, 50)]))
    f = lambda d: 100 + 50 * np.sin(2 * np.pi * d / 0.05)  # noqa: E731
    assert M.mean_shear_force(d1, f(d1)) == pytest.approx(M.mean_shear_force(d2, f(d2)), rel=1e-3)


def test_mean_shear_force_empty_window_raises():
    with pytest.raises(ValueError, match="window"):
        M.mean_shear_force([0, 0.001, 0.002], [1, 2, 3], 0.01, 0.06)


def test_force_ratios():
    cmp = dict(numerator="ratedep", denominators=("mu0.1", "mu0.4", "mu0.7"))
    r = force_ratios({"ratedep": 10.0, "mu0.1": 10.0, "mu0.4": 20.0, "mu0.7": 40.0}, **cmp)
    assert r == {"ratedep/mu0.1": 1.0, "ratedep/mu0.4": 0.5, "ratedep/mu0.7": 0.25}
    assert np.isnan(force_ratios({"ratedep": 1.0}, **cmp)["ratedep/mu0.4"])


# ----------------------------------------------------------------------------- finding 2
def sawtooth_signal(amplitude=20.0, period=0.005, base=100.0, n=6001):
    """Rise linearly by `amplitude` over `period` of displacement, then drop instantly; the drops
    sit at 0.0025 + k * period, away from the window ends."""
    d = np.linspace(0, 0.06, n)
    return d, base + amplitude * (((d - 0.0025) / period) % 1.0)


def test_sawtooth_known_drops():
    d, f = sawtooth_signal()
    s = M.sawtooth_index(d, f, 0.01, 0.06, drop_threshold=0.05, smooth_window=0.002)
    # drops at 0.0125, 0.0175, ..., 0.0575: 10 in the 5 cm window
    assert s.n_drops == 10
    assert s.drops_per_cm == pytest.approx(s.n_drops / 5.0, rel=1e-9)
    mean = 110.0
    assert s.mean_force == pytest.approx(mean, rel=0.01)
    assert s.mean_drop_rel == pytest.approx(20.0 / mean, rel=0.02)
    assert s.sawtooth_index == pytest.approx(s.n_drops * 20.0 / mean / 5.0, rel=0.02)
    assert s.hf_fluctuation > 0.03


def test_sawtooth_smooth_ramp_is_zero():
    d = np.linspace(0, 0.06, 6001)
    f = 50 + 800 * d
    s = M.sawtooth_index(d, f, 0.01, 0.06)
    assert s.n_drops == 0
    assert s.sawtooth_index == 0.0
    assert s.hf_fluctuation == pytest.approx(0.0, abs=1e-9)


def test_sawtooth_small_noise_below_threshold_ignored():
    rng = np.random.default_rng(0)
    d = np.linspace(0, 0.06, 6001)
    f = 100 + rng.uniform(-1, 1, d.size)       # +-1 % noise, threshold 5 % of mean
    assert M.sawtooth_index(d, f).n_drops == 0


def test_sawtooth_orders_curves():
    d, rough = sawtooth_signal(amplitude=40.0)
    _, mild = sawtooth_signal(amplitude=10.0)
    assert M.sawtooth_index(d, rough).sawtooth_index > M.sawtooth_index(d, mild).sawtooth_index


def test_force_drops_single_drop():
    d = np.linspace(0, 1, 11)
    f = np.array([0, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5], dtype=float)
    drops = M.force_drops(d, f, threshold=1.5)
    assert len(drops) == 1
    assert drops[0] == pytest.approx((0.5, 0.6, 4.0))


# ----------------------------------------------------------------------------- finding 3
LOGV = np.linspace(-7.9, -0.1, 40)


def gauss(mu, sigma, amp=1.0):
    return amp * np.exp(-0.5 * ((LOGV - mu) / sigma) ** 2)


def test_bimodal_histogram():
    e = gauss(-4, 0.4, 1.0) + gauss(-2, 0.3, 0.6)
    b = M.bimodality(LOGV, e)
    assert b.bimodal
    assert b.peak_logv == pytest.approx(-4, abs=0.2)
    assert b.second_peak_logv == pytest.approx(-2, abs=0.2)
    assert -3.6 < b.gap_logv < -2.4
    assert b.dip_depth > 0.8
    # energy below the gap ~ share of the first Gaussian (0.4 * 1.0 vs 0.3 * 0.6)
    expect = 0.4 / (0.4 + 0.18)
    assert b.fraction_below_gap == pytest.approx(expect, abs=0.03)
    assert b.fraction_below_gap + b.fraction_above_gap + b.fraction_in_gap == pytest.approx(1.0)


def test_unimodal_histogram():
    b = M.bimodality(LOGV, gauss(-3, 0.8))
    assert not b.bimodal
    assert b.peak_logv == pytest.approx(-3, abs=0.2)
    assert np.isnan(b.fraction_below_gap)


def test_shoulder_is_not_bimodal():
    # a second bump with no real gap (dip > max_gap_ratio of the smaller peak)
    e = gauss(-4, 0.6, 1.0) + gauss(-3, 0.6, 0.7)
    assert not M.bimodality(LOGV, e).bimodal


def test_tiny_second_peak_is_not_bimodal():
    e = gauss(-4, 0.4, 1.0) + gauss(-1.5, 0.3, 0.02)
    assert not M.bimodality(LOGV, e).bimodal
    assert M.bimodality(LOGV, e, min_prominence=0.01).bimodal


def test_empty_histogram():
    b = M.bimodality(LOGV, np.zeros_like(LOGV))
    assert not b.bimodal and b.total_energy == 0


# ----------------------------------------------------------------------------- energy budget
def synthetic_budget(leak=0.0, n=2001):
    """Work goes into KE, springs and friction; `leak` J/s of energy is lost unaccounted."""
    t = np.linspace(0, 2, n)
    wall = 10 * t + 0.5 * np.sin(3 * t)
    ke = 0.2 * (1 - np.exp(-t))
    el = 0.1 * np.sin(3 * t) ** 2 + 0.05 * t
    visc = 1.0 * t
    plast = 0.01 * t
    fric = wall - ke - el - visc - plast - leak * t + (ke[0] + el[0])
    return t, wall, ke, el, fric, visc, plast


def test_budget_closes_exactly():
    t, wall, ke, el, fric, visc, plast = synthetic_budget()
    b = M.energy_budget(t, {"wall_work": wall}, {"ke": ke, "elastic": el},
                        {"friction": fric, "viscous": visc, "plastic": plast}, n_windows=5)
    assert b.closure_fraction == pytest.approx(0.0, abs=1e-12)
    assert len(b.windows) == 5
    assert all(abs(w["closure_fraction"]) < 1e-10 for w in b.windows)
    assert b.work_in == pytest.approx(wall[-1] - wall[0])


def test_budget_detects_leak():
    t, wall, ke, el, fric, visc, plast = synthetic_budget(leak=0.2)
    b = M.energy_budget(t, {"wall_work": wall}, {"ke": ke, "elastic": el},
                        {"friction": fric, "viscous": visc, "plastic": plast})
    # leaked 0.4 J of the work in -> closure error = +0.4 J
    assert b.closure_error == pytest.approx(0.4, rel=1e-9)
    assert b.closure_fraction == pytest.approx(0.4 / b.work_in)
    assert sum(w["closure_error"] for w in b.windows) == pytest.approx(0.4, rel=1e-9)


def test_budget_from_timeseries_columns_with_gravity():
    t, wall, ke, el, fric, visc, plast = synthetic_budget()
    pe = 5.0 - 0.3 * t                       # blocks sink: gravity puts 0.3 J/s in
    ts = pd.DataFrame({"time": t, "wall_work": wall, "ke": ke, "elastic_n": el / 2, "elastic_t": el / 2,
                       "friction_pp": (fric + 0.3 * t) * 0.8, "friction_pw": (fric + 0.3 * t) * 0.2,
                       "viscous": visc, "plastic": plast, "pe": pe})
    work, stored, diss, notes = budget_terms(ts)
    assert set(work) == {"wall_work", "gravity"} and set(stored) == {"ke", "elastic"}
    b, _ = run_budget(ts, 4)
    assert b.closure_fraction == pytest.approx(0.0, abs=1e-12)
    assert b.terms["work_in.gravity"] == pytest.approx(0.6)


# ----------------------------------------------------------------------------- readers
def test_read_timeseries_header_variants_and_resume(tmp_path):
    p = tmp_path / "timeseries.csv"
    p.write_text("# time, displacement, shear_force\n0.0,0.0,1\n0.1,0.002,2\n0.2,0.004,3\n0.3,0.006,4\n"
                 "0.2,0.004,30\n0.3,0.006,40\n0.4,0.008,50\n")
    ts = read_timeseries(p)
    assert list(ts["time"]) == [0.0, 0.1, 0.2, 0.3, 0.4]
    assert list(ts["shear_force"]) == [1, 2, 30, 40, 50]


def test_drop_rewound_monotone_untouched():
    df = pd.DataFrame({"time": [0, 1, 2, 3]})
    assert drop_rewound(df).equals(df)


def test_read_histogram_overflow(tmp_path):
    p = tmp_path / "histogram.csv"
    p.write_text("contact,iv,if,logv_lo,logv_hi,logf_lo,logf_hi,e_paper,e_friction\n"
                 "pp,0,0,-inf,-8,-3,-2.8,1e-9,1e-9\npp,1,0,-8,-7.8,-3,-2.8,2e-6,1e-6\n"
                 "pw,1,1,-8,-7.8,-2.8,-2.6,3e-6,2e-6\n")
    h = read_histogram(p)
    assert h["overflow"].tolist() == [True, False, False]
    assert h.loc[1, "logv"] == pytest.approx(-7.9)


# ----------------------------------------------------------------------------- findings table
def test_findings_verdicts():
    rows = []
    spec = {"mu0.1": (10, 0.0, False), "mu0.4": (25, 0.2, False), "mu0.7": (40, 0.3, True),
            "ratedep": (11, 0.9, True)}
    for case, (f, saw, bim) in spec.items():
        rows.append({"case": case, "size": "large", "seed": 1, "mean_shear_force": f, "sawtooth_index": saw,
                     "hf_fluctuation": saw / 10, "drops_per_cm": saw * 2, "e_paper_pp_bimodal": False,
                     "f3_verdict": "holds" if bim else "absent"})
    out = findings(pd.DataFrame(rows), {})
    g = out["groups"][0]
    assert g["finding1"] is True and g["finding2"] is True and g["finding2_clearest"] is True
    assert g["finding3"] is True
    assert g["ratios"]["ratedep/mu0.1"] == pytest.approx(1.1)
    # missing ratedep -> cannot be tested
    assert g["bimodal_1d"]["ratedep"] is False          # the old 1D test is reported, not used
    out = findings(pd.DataFrame([r for r in rows if r["case"] != "ratedep"]), {})
    assert out["groups"][0]["finding1"] is None and out["groups"][0]["finding3"] is None
    rows[-1]["f3_verdict"] = "undetermined"
    g = findings(pd.DataFrame(rows), {})["groups"][0]
    assert g["finding3"] is None and g["finding3_status"].startswith("undetermined")
    rows[0]["f3_verdict"] = "holds"; rows[-1]["f3_verdict"] = "holds"     # baseline has two clouds too
    assert findings(pd.DataFrame(rows), {})["groups"][0]["finding3"] is False


def test_findings_follow_config():
    """The compared cases and finding-1 thresholds are read from config.analysis, not built in."""
    rows = [{"case": c, "size": "tiny", "seed": 1, "mean_shear_force": f, "sawtooth_index": s, "hf_fluctuation": 0.1,
             "drops_per_cm": 1.0, "f3_verdict": "holds" if b else "absent"}
            for c, f, s, b in (("mu0.25", 20, 0.1, False), ("mu0.7", 40, 0.2, True), ("rd", 21, 0.5, True))]
    cfg = {"friction_cases": {c: {"law": "constant", "mu": 0.5} for c in ("mu0.25", "mu0.7", "rd")},
           "analysis": {"reference_case": "rd", "finding1": {"comparable_to": "mu0.25", "well_below": ["mu0.7"],
                                                             "comparable_tolerance": 0.1, "well_below_ratio": 0.6},
                        "finding2": {"baseline": "mu0.25"}, "finding3": {"baseline": "mu0.25", "similar": "mu0.7"}}}
    g = findings(pd.DataFrame(rows), cfg)["groups"][0]
    assert set(g["ratios"]) == {"rd/mu0.25", "rd/mu0.7"}
    assert g["finding1"] is True and g["finding2"] is True and g["finding3"] is True
    cfg["analysis"]["finding1"]["well_below_ratio"] = 0.5      # 21/40 = 0.525 is no longer "well below"
    assert findings(pd.DataFrame(rows), cfg)["groups"][0]["finding1"] is False
    cfg["analysis"]["finding1"]["comparable_tolerance"] = 0.01  # 21/20 = 1.05 is no longer "comparable"
    cfg["analysis"]["finding1"]["well_below_ratio"] = 0.6
    assert findings(pd.DataFrame(rows), cfg)["groups"][0]["finding1"] is False


def test_findings_use_forces_per_metre():
    """Finding 1 reads the per-metre column when runs.csv has it (the ratios do not change, the
    reported forces do)."""
    rows = [{"case": c, "size": "large", "seed": 1, "mean_shear_force": f, "mean_shear_force_per_m": f / 0.02,
             "sawtooth_index": 0.1, "hf_fluctuation": 0.1, "drops_per_cm": 1.0}
            for c, f in (("mu0.1", 10.0), ("mu0.4", 25.0), ("mu0.7", 40.0), ("ratedep", 11.0))]
    g = findings(pd.DataFrame(rows), {})["groups"][0]
    assert g["mean_shear_force"]["ratedep"] == pytest.approx(550.0) and g["force_unit"] == "N/m"
    assert g["ratios"]["ratedep/mu0.1"] == pytest.approx(1.1)


def test_low_speed_comparison_states_the_papers_reading():
    from analysis.tables.findings import low_speed_comparison

    # the notes' steady-window block-pair numbers: 2.7 %, 5.4 %, 10.2 %
    r = low_speed_comparison({"mu0.1": 0.027, "ratedep": 0.054, "mu0.7": 0.102}, "ratedep", "mu0.7", "mu0.1")
    assert r["above_baseline"] and r["nearer_similar"] and r["holds"]
    r = low_speed_comparison({"mu0.1": 0.027, "ratedep": 0.03, "mu0.7": 0.102}, "ratedep", "mu0.7", "mu0.1")
    assert r["above_baseline"] and not r["nearer_similar"] and r["holds"] is False
    r = low_speed_comparison({"mu0.1": 0.05, "ratedep": 0.04, "mu0.7": 0.05}, "ratedep", "mu0.7", "mu0.1")
    assert not r["above_baseline"] and r["holds"] is False
    assert low_speed_comparison({"mu0.1": 0.05, "ratedep": np.nan, "mu0.7": 0.1}, "ratedep", "mu0.7", "mu0.1")["holds"] is None


def _seed_rows(n_seeds, rng, ratio=1.05, saw_ratio=3.0, lobe=0.2, saddle=0.3):
    rows = []
    for k in range(1, n_seeds + 1):
        base = 100 * rng.lognormal(0, 0.05)
        for c, f, saw, lo, sa, sh in (("mu0.1", base, 0.1, np.nan, np.nan, 0.027), ("mu0.4", 2.5 * base, 0.2, np.nan, np.nan, 0.06),
                                      ("mu0.7", 3.5 * base, 0.25, 0.5, 0.9, 0.10),
                                      ("ratedep", ratio * base, saw_ratio * 0.1, lobe, saddle, 0.054)):
            e = rng.lognormal(0, 0.03)
            rows.append({"case": c, "size": "large", "seed": k, "mean_shear_force_per_m": f * e, "sawtooth_index": saw * e,
                         "hf_fluctuation": 0.1, "drops_per_cm": 1.0, "f3_verdict": "holds" if lo == lo else "absent",
                         "f3_lobe_ratio": lo * e if lo == lo else np.nan, "f3_saddle_ratio": sa, "f3_separation": 1.5 if lo == lo else np.nan,
                         "f3_share_below_low_speed": sh * e})
    return pd.DataFrame(rows)


def test_finding_intervals_verdicts_with_confidence():
    """8 seeds with small scatter: every finding holds at 95 %; with 2 seeds the intervals are there
    but no verdict; a reference whose sawtooth equals the baseline's is not shown."""
    rng = np.random.default_rng(5)
    out = findings(_seed_rows(8, rng), {})["intervals"][0]
    assert out["verdicts"] == {k: "holds at 95 %" for k in ("finding1", "finding2", "finding3", "finding3_shares")}
    iv = out["metrics"]["force_ratio ratedep/mu0.1"]
    assert iv["lo"] < 1.05 < iv["hi"] and iv["n_seeds"] == 8
    two = findings(_seed_rows(2, rng), {})["intervals"][0]
    assert all(v.startswith("too few seeds") for v in two["verdicts"].values())
    flat = findings(_seed_rows(8, rng, saw_ratio=1.0), {})["intervals"][0]
    assert flat["verdicts"]["finding2"] == "not shown at 95 %"
    strong = findings(_seed_rows(8, rng, ratio=1.5), {})["intervals"][0]      # not comparable to mu0.1
    assert strong["verdicts"]["finding1"] == "not shown at 95 %"
    shallow = findings(_seed_rows(8, rng, saddle=0.85), {})["intervals"][0]
    assert shallow["verdicts"]["finding3"] == "not shown at 95 %"
