"""The campaign report's stamp and cost section (analysis/report/campaign.py: with_stamp_and_cost), from
small hand-made benchmark files: exact sums, the stamp under the title, nothing added when not given."""
import pandas as pd

from analysis.report.campaign import COST_KINDS, with_stamp_and_cost
from analysis.report.stamp import benchmark_cost


def bench(tmp_path, rel, s, cpu):
    p = tmp_path / rel
    p.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"s": [s], "h:m:s": ["0:00:00"], "max_rss": [100.0], "cpu_time": [cpu]}).to_csv(p, sep="\t", index=False)
    return str(p)


def test_stamp_under_the_title_and_cost_at_the_end(tmp_path):
    files = [bench(tmp_path, "benchmarks/pack/small/seed1.tsv", 10.0, 9.0),
             bench(tmp_path, "benchmarks/shear/small/seed1/mu0.1.tsv", 100.0, 98.0),
             bench(tmp_path, "benchmarks/shear/small/seed1/mu0.4.tsv", 120.0, 118.0),
             bench(tmp_path, "benchmarks/shear/large/seed1/mu0.1.tsv", 30.0, 29.5)]
    md = "# title\n\nbody\n"
    out = with_stamp_and_cost(md, {"commit": "abc", "config_hash": "h", "command": "snakemake"}, benchmark_cost(files))
    lines = out.splitlines()
    assert lines[:5] == ["# title", "", "- commit: `abc`", "- config hash: `h`", "- command: `snakemake`"]
    assert "body" in out and out.index("body") < out.index("## Cost")
    cost = out[out.index("## Cost"):]
    # per kind: n, and the total CPU seconds (the sum of the files; `number` prints 3 significant digits)
    assert "| packing | 1 |" in cost and "| shear, small blocks | 2 |" in cost and "| shear, large blocks | 1 |" in cost
    assert "| all | 4 |" in cost and "| 254 |" in cost          # 9 + 98 + 118 + 29.5 = 254.5 CPU s
    assert [k for k, _ in COST_KINDS] == ["packing", "shear, small blocks", "shear, large blocks"]


def test_nothing_added_without_stamp_or_benchmarks():
    md = "# title\n\nbody\n"
    assert with_stamp_and_cost(md, None, None) == md
