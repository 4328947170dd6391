"""Every study is a target of the one workflow (issue 30, item 1): `rule all` takes the target the configuration's
study registered (no branch per study), a study's rules exist for its configuration only, no tool starts
Snakemake, and the benchmark's report is stamped. Unit tier: dry runs (`snakemake -n`), no engine."""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
needs_snakemake = pytest.mark.skipif(not SNAKEMAKE.exists(), reason=f"no snakemake next to {sys.executable}")

# study -> (its configuration file, the files rule all asks for)
STUDIES = {
    "campaign": (None, ["results/report/report.md", "results/report/report.html", "results/metrics/findings.json"]),
    "dt_convergence": ("config/studies/dt_convergence.yaml", ["results/dt_convergence/report.md"]),
    "diagnostics": ("config/studies/diagnostics.yaml", ["results/diagnostics/report.md"]),
    "scaling": ("config/studies/scaling.yaml", ["results/scaling/report.md"]),
    "shape": ("config/studies/shape.yaml", ["results/shape/report.md"]),
    "bench": ("config/studies/bench.yaml", ["results/bench/report.md"]),
}


def dry_run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SNAKEMAKE), "-n", "--cores", "2", "--forceall", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def rule_all_inputs(stdout: str) -> list[str]:
    m = re.search(r"^rule all:\n    input: (.*)$", stdout, re.M)
    assert m, "no rule all in the dry run"
    return m.group(1).split(", ")


@needs_snakemake
@pytest.mark.parametrize("study", list(STUDIES))
def test_rule_all_is_the_study_s_registered_target(study):
    cfg, want = STUDIES[study]
    p = dry_run(*(["--configfile", cfg] if cfg else []))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert set(want) <= set(rule_all_inputs(p.stdout))


def test_rule_all_does_not_branch_per_study_and_every_study_has_a_rule_file_and_a_config():
    snakefile = (ROOT / "Snakefile").read_text()
    assert "study" not in snakefile.split("rule all:")[1].split("\n\n")[0].replace("study_target", "")
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    studies = schema["properties"]["study"]["enum"]
    assert set(studies) == set(STUDIES)
    for s in studies:
        if s == "campaign":
            continue
        smk = ROOT / "workflow" / "rules" / f"{s}.smk"
        assert smk.exists() and f'include: "workflow/rules/{s}.smk"' in snakefile, s
        assert f'STUDY_TARGETS["{s}"]' in smk.read_text(), s
        assert yaml.safe_load((ROOT / "config" / "studies" / f"{s}.yaml").read_text())["study"] == s


def test_one_config_convention():
    """Study configurations live in config/studies/ (variants as data inside them); no config/<study>/ folders."""
    top = sorted(p.name for p in (ROOT / "config").iterdir())
    assert top == ["ci.yaml", "studies"], top


def test_no_tool_starts_snakemake():
    bad = [p.name for p in sorted((ROOT / "tools").rglob("*.py")) if re.search(r"snakemake", p.read_text())
           and re.search(r"subprocess|os\.system|Popen", p.read_text()) and "[\"snakemake\"" in p.read_text()]
    assert not bad, f"tools that start Snakemake (make them rules of the workflow): {bad}"
    for p in sorted((ROOT / "tools").rglob("*.py")):
        assert not re.search(r"with_name\(\"snakemake\"\)|\"snakemake\"\s*,", p.read_text()), p.name


@needs_snakemake
def test_bench_dry_run_is_the_tool_as_a_rule_then_the_report():
    p = dry_run("-p", "--configfile", "config/studies/bench.yaml")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    counts = {ln.split()[0]: int(ln.split()[1]) for ln in p.stdout.splitlines()
              if len(ln.split()) == 2 and ln.split()[1].isdigit()}
    assert counts["bench_contact"] == 1 and counts["bench_report"] == 1 and "shear" not in counts
    assert "tools/bench_contact.py --engine bin/liggghts --workdir results/bench/work --out results/bench/bench_contact.txt" in p.stdout


@needs_snakemake
def test_bench_args_reach_the_tool(tmp_path):
    over = tmp_path / "smoke.yaml"
    over.write_text(yaml.safe_dump({"bench": {"args": ["--L", "0.2", "--repeats", "1"]}}))
    p = dry_run("-p", "--configfile", "config/studies/bench.yaml", str(over))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "--out results/bench/bench_contact.txt --L 0.2 --repeats 1" in p.stdout


def test_bench_report_is_stamped_and_quotes_the_tool_s_output(tmp_path):
    from analysis.cli import main

    txt = tmp_path / "bench_contact.txt"
    txt.write_text("# commit: abc (tool stamp)\nours/stock per step: 1.10\n")
    tsv = tmp_path / "benchmarks" / "bench_contact.tsv"
    tsv.parent.mkdir()
    tsv.write_text("s\th:m:s\tmax_rss\tcpu_time\n1800.0\t0:30:00\t300\t1750.5\n")
    stamp = {"commit": "c0ffee", "config_hash": "feedbeef", "command": "snakemake --cores 2"}
    assert main(["bench-report", "--txt", str(txt), "--bench", str(tsv), "--stamp", json.dumps(stamp),
                 "--md", str(tmp_path / "r.md"), "--html", str(tmp_path / "r.html")]) == 0
    md = (tmp_path / "r.md").read_text()
    assert all(v in md for v in stamp.values()) and "ours/stock per step: 1.10" in md
    assert "## Cost" in md and "1.75e+03" in md         # the job's CPU s from its benchmark file


@needs_snakemake
def test_a_variant_s_configuration_is_validated_like_any_other(tmp_path):
    """A study's variant is checked by the schema (and check_config) before any job: a misspelt key stops the run."""
    over = tmp_path / "bad.yaml"
    over.write_text(yaml.safe_dump({"diagnostics": {"variants": {"bad": {"loading": {"shear_speed": 0.01}}}}}))
    p = dry_run("--configfile", "config/studies/diagnostics.yaml", str(over))
    assert p.returncode != 0 and "shear_speed" in p.stdout + p.stderr
