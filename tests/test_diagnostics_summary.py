"""The diagnostics variants side by side (analysis/studies/diagnostics_summary.py, the diagnostics study's
report command): synthetic runs tables; seed means, scatter and intervals; the stamped report."""
import json
import math

import pandas as pd
import pytest

from analysis.cli import main
from analysis.studies.diagnostics_summary import (COLUMNS, answer_lines, intervals, read_variants, seed_scatter,
                                                  spread, summary_markdown, summary_table)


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


def test_command_writes_the_stamped_report(tmp_path):
    paths = []
    for name, df in VARIANTS.items():
        (tmp_path / name / "tables").mkdir(parents=True)
        df.to_csv(tmp_path / name / "tables" / "runs.csv", index=False)
        paths.append(str(tmp_path / name / "tables" / "runs.csv"))
    bench = tmp_path / "b" / "benchmarks" / "shear" / "x.tsv"
    bench.parent.mkdir(parents=True)
    bench.write_text("s\th:m:s\tmax_rss\tcpu_time\n12.5\t0:00:12\t100\t11.0\n")
    stamp = {"commit": "abc123", "config_hash": "feedbeef", "command": "snakemake --cores 2"}
    out = {k: tmp_path / f"report.{k}" for k in ("md", "html", "json")}
    assert main(["diagnostics-summary", "--variants", *VARIANTS, "--runs", *paths, "--bench", str(bench),
                 "--config", json.dumps({"baseline": "v0.02", "bootstrap": {"n_resamples": 200, "level": 0.95, "rng_seed": 1}}),
                 "--stamp", json.dumps(stamp), *[a for k, p in out.items() for a in (f"--{k}", str(p))]]) == 0
    md = out["md"].read_text()
    for s in ("abc123", "feedbeef", "snakemake --cores 2", "## Cost", "## Over seeds", "v0.04: 30.0 %"):
        assert s in md, s
    assert md.count("\n| zeta0.7 | ") >= 2 and "<html" in out["html"].read_text().lower()
    assert json.loads(out["json"].read_text())["stamp"] == stamp
    with pytest.raises(ValueError, match="2 variants for 1 runs tables"):
        read_variants(["a", "b"], [paths[0]])


def test_answer_lines_use_the_seed_means_and_intervals_cover_them():
    three = {v: pd.concat([runs(f + d, 0.1).assign(seed=k) for k, d in enumerate((-0.01, 0.0, 0.01), 1)])
             for v, f in (("v0.01", 0.1), ("v0.02", 0.2), ("v0.04", 0.3))}
    t = summary_table(three)
    assert len(t) == 3 * 2 * 3
    assert "v0.01: 10.0 %, v0.02: 20.0 %, v0.04: 30.0 %" in answer_lines(t, "ratedep")[1]
    iv = intervals(t, "f3_share_fast", {"n_resamples": 500, "level": 0.95, "rng_seed": 3}).set_index(["variant", "case"])
    r = iv.loc[("v0.02", "ratedep")]
    assert r["n"] == 3 and r["mean"] == pytest.approx(0.2) and r["sd"] == pytest.approx(0.01)
    assert 0.19 - 1e-12 <= r["lo"] <= 0.2 <= r["hi"] <= 0.21 + 1e-12


def test_seed_scatter_is_the_sample_sd_and_is_quoted():
    many = pd.concat([runs(f, 0.1, cases=("ratedep",)).assign(seed=k) for k, f in enumerate((0.1, 0.2, 0.3), 1)])
    sc = seed_scatter(many)
    assert sc.loc["ratedep", "n"] == 3 and sc.loc["ratedep", "mean"] == pytest.approx(0.2)
    assert sc.loc["ratedep", "sd"] == pytest.approx(0.1)           # sample sd of 0.1, 0.2, 0.3
    md = summary_markdown(summary_table(VARIANTS), scatter=sc)
    assert "over 3 seeds of the same configuration the window fast share is 20.0 % ± 10.0 % (sd)" in md
    assert md.count("seed scatter") == 1                            # mu0.1 has no scatter row
