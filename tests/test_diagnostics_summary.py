"""The diagnostics variants side by side (analysis/studies/diagnostics_summary.py): synthetic runs tables."""
import math

import pandas as pd
import pytest

from analysis.cli import main
from analysis.studies.diagnostics_summary import (COLUMNS, answer_lines, read_variants, seed_scatter, spread,
                                                  summary_markdown, summary_table)


def runs(fast: float, viscous: float, cases=("mu0.1", "ratedep")) -> pd.DataFrame:
    rows = []
    for c in cases:
        r = {"case": c, "size": "large", "seed": 1, **{k: 0.5 for k in COLUMNS}}
        r |= {"f3_share_fast": fast, "f3_whole_share_fast": fast + 0.1, "diag_viscous_share_window": viscous,
              "diag_bump_spacing": 0.011, "diag_spectrum_peak": 66.7, "startup_lid_drop": 2e-4}
        rows.append(r)
    return pd.DataFrame(rows)


VARIANTS = {"v0.01": runs(0.10, 0.1), "v0.02": runs(0.20, 0.1), "v0.04": runs(0.30, 0.1),
            "zeta0.05": runs(0.25, 0.05), "zeta0.7": runs(0.05, 0.3)}


def test_table_has_one_row_per_variant_and_case():
    t = summary_table(VARIANTS)
    assert len(t) == 10 and set(t["variant"]) == set(VARIANTS)
    assert spread(t, "ratedep", ["v0.01", "v0.02", "v0.04"], "f3_share_fast") == (0.10, 0.30)
    assert all(math.isnan(x) for x in spread(t, "mu0.7", ["v0.02"], "f3_share_fast"))


def test_missing_column_is_nan_not_an_error():
    v = {"v0.02": runs(0.2, 0.1).drop(columns=["diag_bump_band_share"])}
    assert summary_table(v)["diag_bump_band_share"].isna().all()


def test_answer_lines_carry_the_numbers():
    lines = answer_lines(summary_table(VARIANTS), "ratedep")
    assert len(lines) == 4
    assert "30.0 % over the whole run, 20.0 % in the steady window" in lines[0] and "0.20 mm" in lines[0]
    assert "v0.01: 10.0 %, v0.02: 20.0 %, v0.04: 30.0 % (range 10.0 %–30.0 %)" in lines[1]
    assert "zeta0.7: 5.0 % fast, viscous 30.0 %" in lines[2]
    assert "66.7 1/m against the bump wavenumber 90.9 1/m" in lines[3]
    assert answer_lines(summary_table(VARIANTS), "mu0.7") == ["- mu0.7: the baseline variant v0.02 did not run."]


def test_command_reads_variant_roots_and_refuses_an_empty_root(tmp_path):
    for name, df in VARIANTS.items():
        (tmp_path / name / "tables").mkdir(parents=True)
        df.to_csv(tmp_path / name / "tables" / "runs.csv", index=False)
    assert list(read_variants(tmp_path)) == sorted(VARIANTS)
    assert main(["diagnostics-summary", "--root", str(tmp_path)]) == 0
    md = (tmp_path / "summary.md").read_text()
    assert md == summary_markdown(summary_table(VARIANTS)) and md.count("\n| zeta0.7 |") == 2
    with pytest.raises(SystemExit, match="no <variant>/tables/runs.csv"):
        main(["diagnostics-summary", "--root", str(tmp_path / "empty")])


def test_seed_scatter_is_the_sample_sd_and_is_quoted():
    many = pd.concat([runs(f, 0.1, cases=("ratedep",)).assign(seed=k) for k, f in enumerate((0.1, 0.2, 0.3), 1)])
    sc = seed_scatter(many)
    assert sc.loc["ratedep", "n"] == 3 and sc.loc["ratedep", "mean"] == pytest.approx(0.2)
    assert sc.loc["ratedep", "sd"] == pytest.approx(0.1)           # sample sd of 0.1, 0.2, 0.3
    md = summary_markdown(summary_table(VARIANTS), scatter=sc)
    assert "over 3 seeds of the same configuration the window fast share is 20.0 % ± 10.0 % (sd)" in md
    assert md.count("seed scatter") == 1                            # mu0.1 has no scatter row
