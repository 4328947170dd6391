"""tools/compare_runs.py: the jam criterion and the per-case table (pure functions, no engine)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pandas as pd
import pytest

spec = importlib.util.spec_from_file_location("compare_runs", Path(__file__).resolve().parents[1] / "tools" / "compare_runs.py")
cr = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cr)


def test_jam_is_a_share_of_the_work():
    assert cr.is_jammed(24.0, 42.4)            # af7c740's large seed 2, mu = 0.7
    assert not cr.is_jammed(0.02, 3.4)
    assert not cr.is_jammed(0.0, 0.0)          # no work: nan share, not jammed
    assert math.isnan(cr.stored_share(1.0, 0.0))


def test_case_table_means_and_scatter():
    rows = [{"size": "large", "case": "mu0.7", "seed": s, "tree": t, "f": v}
            for t, vals in (("before", [10.0, 12.0, 14.0]), ("after", [20.0, 21.0, 22.0]))
            for s, v in enumerate(vals, 1)]
    t = cr.case_table(pd.DataFrame(rows), "f")
    (r,) = t.itertuples()
    assert (r.before_mean, r.after_mean) == (12.0, 21.0)
    assert r.before_sd == pytest.approx(2.0) and r.after_sd == pytest.approx(1.0)
    assert r.change_rel == pytest.approx(0.75)
    # se = sqrt(4/3 + 1/3) = 1.29; a change of 9 is beyond 2 se
    assert r.beyond_2se is True
    rows2 = [dict(r, f=r["f"] - (8.5 if r["tree"] == "after" else 0.0)) for r in rows]
    (r2,) = cr.case_table(pd.DataFrame(rows2), "f").itertuples()
    assert r2.beyond_2se is False            # 0.5 < 2.58


def test_cpu_seconds_sums_the_benchmark_files(tmp_path):
    for kind, rel, cpu in (("pack", "large/seed1.tsv", 20.0), ("shear", "large/seed1/mu0.1.tsv", 80.0),
                           ("shear", "small/seed1/mu0.1.tsv", 300.0)):
        f = tmp_path / "benchmarks" / kind / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("s\th:m:s\tmax_rss\tcpu_time\n104.4\t0:01:44\t204.8\t%g\n" % cpu)
    got = cr.cpu_seconds(tmp_path)
    assert got == {"pack": 20.0, "shear": 380.0, "shear large": 80.0, "shear small": 300.0}


def test_paired_seeds_use_their_own_differences():
    """The same packings in both trees: the scatter of the per-seed differences decides, not the two
    trees' scatter. Here the seeds scatter widely (sd 10) but every seed moves by +1 +- 0.1:
    paired, the change is far beyond 2 s.e.; unpaired it is not."""
    before = [10.0, 30.0, 50.0, 20.0]
    after = [b + 1.0 + 0.1 * k for k, b in enumerate(before)]
    rows = [{"size": "small", "case": "ratestate", "seed": s, "tree": t, "f": v, "same_packing": True}
            for t, vals in (("before", before), ("after", after)) for s, v in enumerate(vals, 1)]
    (r,) = cr.case_table(pd.DataFrame(rows), "f").itertuples()
    assert r.paired is True and r.beyond_2se is True
    assert (r.before_median, r.after_median) == (25.0, pytest.approx(26.2))
    unpaired = [dict(x, same_packing=False) for x in rows]
    (u,) = cr.case_table(pd.DataFrame(unpaired), "f").itertuples()
    assert u.paired is False and u.beyond_2se is False


def test_same_packing_compares_bytes(tmp_path):
    for tree, dump in (("a", "x"), ("b", "x"), ("c", "y")):
        d = tmp_path / tree / "pack" / "small" / "seed1"
        (d / "dump").mkdir(parents=True)
        (d / "pack_info.csv").write_text("size,seed\nsmall,1\n")
        (d / "dump" / "pack_final.dump").write_text(dump)
    assert cr.same_packing(tmp_path / "a", tmp_path / "b", "small", 1)
    assert not cr.same_packing(tmp_path / "a", tmp_path / "c", "small", 1)
    assert not cr.same_packing(tmp_path / "a", tmp_path / "b", "small", 2)     # no such packing


def test_paired_factor_is_the_geometric_mean_of_the_seeds_ratios():
    before, after = [1.0, 2.0, 4.0], [2.0, 2.0, 2.0]        # ratios 2, 1, 1/2: geometric mean 1
    rows = [{"size": "small", "case": "c", "seed": s, "tree": t, "f": v, "same_packing": True}
            for t, vals in (("before", before), ("after", after)) for s, v in enumerate(vals, 1)]
    (r,) = cr.case_table(pd.DataFrame(rows), "f").itertuples()
    assert r.ratio_gmean == pytest.approx(1.0, rel=1e-12)
    assert r.ratio_log_se == pytest.approx(math.log(2.0) / math.sqrt(3.0), rel=1e-12)   # sd of (ln2, 0, -ln2) = ln2
    assert cr.factor(r.ratio_gmean, r.ratio_log_se) == "1 ×/÷ 1.49"
