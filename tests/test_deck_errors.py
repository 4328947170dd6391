"""Issue 10: every mistake made by hand in a deck ends with one visible, specific ERROR line.

Engine (patches 0004/0005): an engine ERROR reaches the captured stdout and is the last line of the
log without `stdbuf`; `-screen none` runs the packing deck. Decks (inputs/lib/checks.in): bad
values, a missing packing, a packing or a checkpoint made with other variables stop the deck with
exit code 1 and one ERROR line (last line of stdout and of the log) before anything runs, and the
files of earlier runs are byte-identical afterwards. CI box (0.2 x 0.13 m, small blocks): one
packing (~10 s, made with `-screen none`) and one 0.25 s shear (one checkpoint) for the whole module.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

import yaml

from analysis.setup.config import stable_dt
from liggghts_run import REPO

pytestmark = pytest.mark.engine

CI = {"L": "0.2", "H": "0.13", "size": "small", "seed": "1"}


def run_deck(exe: Path, deck: str, cwd: Path, variables: dict, *extra: str, log: str = "log.deck"):
    """Run a deck as a user would (no stdbuf); return (returncode, stdout, log text)."""
    cmd = [str(exe), "-in", str(REPO / "inputs" / deck), "-log", str(cwd / log), "-var", "root", str(REPO)]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    cmd += list(extra)
    cwd.mkdir(parents=True, exist_ok=True)
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600)
    logf = cwd / log
    return p.returncode, p.stdout.decode(errors="replace"), logf.read_text(errors="replace") if logf.exists() else ""


def last_line(text: str) -> str:
    lines = [l for l in text.splitlines() if l.strip()]
    return lines[-1] if lines else ""


def snapshot(d: Path) -> dict:
    """Every file below d (relative path -> bytes); {} if d does not exist."""
    if not d.exists():
        return {}
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def assert_refused(rc, out, log, *expected):
    """Exit code 1, one ERROR line that is the last line of stdout and of the log, no run started."""
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    assert rc == 1 and len(err) == 1, (rc, out[-2000:])
    assert last_line(out) == err[0] and last_line(log) == err[0], (last_line(out), last_line(log))
    for e in expected:
        assert e in err[0], (e, err[0])
    assert "Step" not in log and "Setting up run" not in log, "a run started"


@pytest.fixture(scope="module")
def work(tmp_path_factory, liggghts):
    base = tmp_path_factory.mktemp("deck_errors")
    pack = base / "pack"
    # the packing is made with -screen none (issue: segfaulted in the template reader)
    pack_run = run_deck(liggghts, "pack.in", base, {**CI, "pack_dir": pack}, "-screen", "none", log="log.pack")
    shear = base / "shear"
    rc2, out2, log2 = run_deck(liggghts, "shear.in", base, {**CI, "pack_dir": pack, "run_dir": shear, "mu": "0.4",
                                                           "d_shear": "0.005"}, log="log.shear")
    assert rc2 == 0 and "SHEAR done" in out2, out2[-3000:]
    return dict(base=base, pack=pack, shear=shear, pack_run=pack_run, exe=liggghts)


# ---------------------------------------------------------------------------------- engine
@pytest.mark.parametrize("line, text", [
    ("bogus_command 1", "ERROR: Unknown command: bogus_command 1"),                   # Error::all
    ("include /nonexistent/friction_0.55.in", "Cannot open input script /nonexistent/friction_0.55.in"),  # Error::one
])
def test_engine_error_is_last_line_of_stdout_and_log(liggghts, tmp_path, line, text):
    deck = tmp_path / "bad.in"
    deck.write_text(f"units si\nprint 'before the error'\n{line}\nprint 'not reached'\n")
    p = subprocess.run([str(liggghts), "-in", str(deck), "-log", str(tmp_path / "log")], cwd=tmp_path,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
    out = p.stdout.decode(errors="replace")
    log = (tmp_path / "log").read_text(errors="replace")
    assert p.returncode != 0
    assert text in last_line(out), out[-1500:]
    assert text in last_line(log) and log.endswith("\n"), log[-1500:]
    assert "not reached" not in out


def test_screen_none_packing(work):
    rc, out, log = work["pack_run"]
    assert rc == 0, log[-3000:]
    assert out.strip() == "", "-screen none printed to stdout"
    assert "PACK done" in log
    assert (work["pack"] / "pack.restart").stat().st_size > 0
    assert (work["pack"] / "pack_vars.in").exists()


# ------------------------------------------------------------------------------ bad values
VALUE_CASES = [
    ("shear.in", {"mu": "0.55"}, ["mu = 0.55 is not a friction case", "allowed: 0.1 0.4 0.7 custom ratedep"]),
    ("shear.in", {"size": "medium"}, ["size = medium is not a block size (allowed: large small;"]),
    ("pack.in", {"size": "medium"}, ["size = medium is not a block size (allowed: large small;"]),
    ("pack.in", {"nres": "5"}, ["no block templates in tdir", "small_n5_r2", "available: small_n2_r2 small_n3_r2"]),
    ("pack.in", {"normal_model": "hooke", "tangential_model": "history"},
     ["normal_model/tangential_model = hooke + history is not a combination we build",
      "evp+rate_dependent", "hooke/stiffness+history"]),
    ("shear.in", {"tangential_model": "rolling"}, ["evp + rolling is not a combination we build"]),
    ("pack.in", {"seed": "0"}, ["seed = 0 is out of range (allowed: an integer 1..500"]),
    ("shear.in", {"seed": "501"}, ["seed = 501 is out of range (allowed: an integer 1..500"]),
    ("pack.in", {"seed": "1.5"}, ["seed = 1.5 is out of range"]),
    ("pack.in", {"dt": "-5e-6"}, ["dt = -5e-6 is out of range (allowed: a number > 0)"]),
    ("shear.in", {"L": "abc"}, ["L = 'abc' is not a number (allowed: a number > 0)"]),
    ("pack.in", {"sigma_n": "0"}, ["sigma_n = 0 is out of range (allowed: a number > 0)"]),
    ("pack.in", {"y_split": "0.2"}, ["y_split = 0.2 is out of range (allowed: 0 < y_split < H = 0.13)"]),
    ("shear.in", {"v_shear": "-0.02"}, ["v_shear = -0.02 is out of range"]),
    ("shear.in", {"d_shear": "0.1"}, ["flange = 0.08 is out of range (allowed: flange > d_shear = 0.1"]),
    ("shear.in", {"mu": "custom", "mu_slow": "-0.1"}, ["mu_slow = -0.1 is out of range"]),
    ("shear.in", {"energy": "2"}, ["energy = 2 is not allowed"]),
    ("shear.in", {"tdamp": "no"}, ["tdamp = no is not allowed (allowed: on = tangential dashpot"]),
    # issue 21: the time step against the pipeline's stability estimate (7x it lost every block)
    ("pack.in", {"dt": "1e-4"}, ["dt = 1e-4 is out of range (allowed: dt <= 6.898e-06 s = dt_safety (0.5) x dt_c",
                                 "give -var dt 6.898e-06 or less"]),
    ("shear.in", {"dt": "1e-4"}, ["dt = 1e-4 is out of range (allowed: dt <= 6.898e-06 s", "the packing's"]),
    ("pack.in", {"dt_safety": "2"}, ["dt_safety = 2 is out of range (allowed: 0 < dt_safety <= 1"]),
    # issue 21: a -var the deck does not define (it was silently ignored)
    ("pack.in", {"szie": "small"}, ["-var szie is not a variable of inputs/pack.in", "did you mean size?"]),
    ("shear.in", {"mu": "custom", "mu_slwo": "0.3"}, ["-var mu_slwo is not a variable of inputs/shear.in",
                                                      "did you mean mu_slow?"]),
]


@pytest.mark.parametrize("deck, bad, expected", VALUE_CASES, ids=[f"{d}-{'-'.join(b)}" for d, b, _ in VALUE_CASES])
def test_bad_value_is_refused_before_anything_runs(work, tmp_path, deck, bad, expected):
    # output folders of earlier runs: the refused run must leave them byte-identical
    pack, shear = tmp_path / "pack", tmp_path / "shear"
    shutil.copytree(work["pack"], pack)
    shutil.copytree(work["shear"], shear)
    before = snapshot(tmp_path)
    rc, out, log = run_deck(work["exe"], deck, tmp_path / "logs", {**CI, "pack_dir": pack, "run_dir": shear, **bad})
    assert_refused(rc, out, log, *expected)
    after = {k: v for k, v in snapshot(tmp_path).items() if not k.startswith("logs/")}
    assert after == before


def test_refused_run_leaves_no_new_folder(work, tmp_path):
    run_dir = tmp_path / "results" / "shear" / "small" / "seed1" / "0.55"
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path / "logs",
                            {**CI, "mu": "0.55", "pack_dir": work["pack"], "run_dir": run_dir})
    assert_refused(rc, out, log, "mu = 0.55")
    assert not (tmp_path / "results").exists()


# --------------------------------------------------------------------------- missing packing
def test_missing_pack_dir(work, tmp_path):
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": tmp_path / "nowhere",
                                                                "run_dir": tmp_path / "run"})
    assert_refused(rc, out, log, f"pack_dir = {tmp_path / 'nowhere'} does not exist", "inputs/pack.in")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("keep, expected", [
    ([], "has no readable pack.restart"),                                   # e.g. a packing that did not finish
    (["pack.restart", "pack_info.csv"], "has no readable pack_vars.in"),    # e.g. made before the record existed
])
def test_incomplete_pack_dir(work, tmp_path, keep, expected):
    pack = tmp_path / "pack"
    pack.mkdir()
    for f in keep:
        shutil.copy(work["pack"] / f, pack / f)
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": pack, "run_dir": tmp_path / "run"})
    assert_refused(rc, out, log, f"pack_dir = {pack} {expected}")
    assert not (tmp_path / "run").exists()


# ---------------------------------------------------------------------- foreign packing
@pytest.mark.parametrize("change, expected", [
    ({"size": "large"}, "was made with size=small, this shear has size=large"),
    ({"L": "0.25"}, "was made with L=0.2, this shear has L=0.25"),
    ({"seed": "2"}, "was made with seed=1, this shear has seed=2"),
    ({"nres": "3"}, "was made with nres=2, this shear has nres=3"),
    ({"normal_model": "hooke/stiffness", "tangential_model": "history"},
     "was made with normal_model=evp, this shear has normal_model=hooke/stiffness"),
])
def test_shear_refuses_a_packing_it_does_not_belong_to(work, tmp_path, change, expected):
    shear = tmp_path / "shear"
    shutil.copytree(work["shear"], shear)            # an earlier run in the same folder: untouched
    before = snapshot(shear), snapshot(work["pack"])
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, **change, "pack_dir": work["pack"],
                                                                "run_dir": shear})
    assert_refused(rc, out, log, f"packing {work['pack']} {expected}")
    assert (snapshot(shear), snapshot(work["pack"])) == before


def test_shear_refuses_a_packing_of_another_engine(work, tmp_path):
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    rec = pack / "pack_vars.in"
    rec.write_text("\n".join("variable pack_engine_key string 0123456789abcdef" if l.startswith(
        "variable pack_engine_key ") else l for l in rec.read_text().splitlines()) + "\n")
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": pack, "run_dir": tmp_path / "run"})
    key = (work["exe"].resolve().parent / "ENGINE_KEY").read_text().strip()
    assert_refused(rc, out, log, f"was made with engine_key=0123456789abcdef, this shear has engine_key={key}")
    assert not (tmp_path / "run").exists()


def test_packing_records_what_it_was_made_with(work):
    rec = {l.split()[1]: l.split()[3] for l in (work["pack"] / "pack_vars.in").read_text().splitlines()
           if l.startswith("variable")}
    key = (work["exe"].resolve().parent / "ENGINE_KEY").read_text().strip()
    assert rec["pack_size"] == "small" and rec["pack_seed"] == "1" and rec["pack_L"] == "0.2"
    assert rec["pack_H"] == "0.13" and rec["pack_nres"] == "2" and rec["pack_ratio"] == "2"
    assert rec["pack_normal_model"] == "evp" and rec["pack_tangential_model"] == "rate_dependent"
    assert float(rec["pack_blk_t"]) == pytest.approx(0.02 / 1.5) and rec["pack_engine_key"] == key
    assert rec["pack_tdir"].endswith("inputs/templates/small_n2_r2")


# ------------------------------------------------------------------------- resumed shear
def test_resume_refuses_a_checkpoint_of_other_variables(work, tmp_path):
    shear = tmp_path / "shear"
    shutil.copytree(work["shear"], shear)
    before = snapshot(shear)
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": work["pack"], "run_dir": shear,
                                                                "mu": "0.7", "d_shear": "0.01"})
    assert_refused(rc, out, log, f"checkpoint {shear}/restart was written with mu=0.4, this run has mu=0.7",
                   f"delete {shear} to start over")
    assert snapshot(shear) == before


def test_resume_refuses_a_checkpoint_without_record(work, tmp_path):
    shear = tmp_path / "shear"
    shutil.copytree(work["shear"], shear)
    (shear / "restart" / "run_vars.in").unlink()     # as a checkpoint written before the record existed
    before = snapshot(shear)
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": work["pack"], "run_dir": shear,
                                                                "mu": "0.4", "d_shear": "0.01"})
    assert_refused(rc, out, log, "has a checkpoint without a record of its variables", f"delete {shear}")
    assert snapshot(shear) == before


def test_bad_pack_value_leaves_an_earlier_packing_untouched(work, tmp_path):
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    before = snapshot(pack)
    rc, out, log = run_deck(work["exe"], "pack.in", tmp_path, {**CI, "pack_dir": pack, "mu_pack": "-1"})
    assert_refused(rc, out, log, "mu_pack = -1 is out of range (allowed: a number >= 0)")
    assert snapshot(pack) == before



def test_failed_repack_leaves_the_finished_packing_whole(work, tmp_path):
    """A re-pack into the folder of a finished packing that fails while running (atoms lost) leaves that
    packing byte-identical (its partial output is in .partial/); a good re-pack then replaces it whole."""
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    before = snapshot(pack)
    assert "pack_vars.in" in before and "pack.restart" in before and not any(k.startswith(".") for k in before)
    rc, out, log = run_deck(work["exe"], "pack.in", tmp_path, {**CI, **SOFT, "pack_dir": pack})
    assert_lost(rc, out, log, "settling")
    assert "an earlier packing in pack_dir is kept as it was" in last_line(out)
    after = snapshot(pack)
    assert {k: v for k, v in after.items() if not k.startswith(".partial/")} == before
    assert ".partial/dump/pack_initial.dump" in after           # the failed run wrote only into its stage
    # a good re-pack (another seed) replaces every file of the packing and leaves no stage behind
    rc, out, log = run_deck(work["exe"], "pack.in", tmp_path, {**CI, "seed": "2", "pack_dir": pack})
    assert rc == 0 and "PACK done" in out, out[-2000:]
    new = snapshot(pack)
    assert not any(k.startswith(".") for k in new), sorted(new)
    assert set(new) == set(before)
    for f in ("pack.restart", "pack_info.csv", "pack_vars.in", "dump/pack_initial.dump", "dump/pack_final.dump"):
        assert new[f] != before[f], f
    assert "variable pack_seed string 2" in new["pack_vars.in"].decode()


# ------------------------------------------------------------- issue 21: time step, lost atoms
def refused_bound(out: str) -> float:
    """The bound [s] of a refused dt (the number after 'allowed: dt <=')."""
    err = [l for l in out.splitlines() if l.startswith("ERROR: dt = ")]
    assert len(err) == 1, out[-2000:]
    return float(err[0].split("allowed: dt <= ")[1].split()[0])


def test_deck_dt_bound_is_the_pipelines(work, tmp_path):
    """pack.in's bound is analysis.setup.config.stable_dt's dt_max (rounded down to 4 digits) for both sizes."""
    cfg = yaml.safe_load((REPO / "config.yaml").read_text())
    for size in ("small", "large"):
        rc, out, log = run_deck(work["exe"], "pack.in", tmp_path, {**CI, "size": size, "dt": "1e-3",
                                                                   "pack_dir": tmp_path / "p"})
        assert rc == 1 and not (tmp_path / "p").exists()
        dt_max = stable_dt(cfg, size)["dt_max"]
        assert dt_max * (1 - 1e-3) < refused_bound(out) <= dt_max, (size, out[-1000:])


def test_shear_dt_bound_uses_the_packings_record(work, tmp_path):
    """shear.in takes the sphere mass from the packing's pack_vars.in: 4x the mass is 2x the bound."""
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    rec = pack / "pack_vars.in"
    lines = rec.read_text().splitlines()
    (m,) = [float(l.split()[3]) for l in lines if l.startswith("variable pack_blk_mass ")]
    rec.write_text("\n".join(f"variable pack_blk_mass string {4 * m!r}" if l.startswith("variable pack_blk_mass ")
                             else l for l in lines) + "\n")
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, "pack_dir": pack, "run_dir": tmp_path / "r",
                                                                "dt": "1e-3"})
    assert_refused(rc, out, log, f"the packing's {rec}")
    assert refused_bound(out) == pytest.approx(2 * 6.898e-06, rel=2e-3)
    assert not (tmp_path / "r").exists()


SOFT = {"kn_pa": "1e3", "kt_pa": "1e3"}   # contacts that cannot carry the blocks: they fall out of the box


def assert_lost(rc, out, log, stage):
    """Exit code 1, one ERROR line naming the stage, last of stdout and log, nothing reported done."""
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    assert rc == 1 and len(err) == 1, (rc, out[-2000:])
    assert last_line(out) == err[0] and last_line(log) == err[0]
    assert f"ERROR: atoms lost during {stage} at t = " in err[0], err[0]
    assert "PACK done" not in out and "SHEAR done" not in out


def test_lost_atoms_stop_the_packing(work, tmp_path):
    pack = tmp_path / "pack"
    rc, out, log = run_deck(work["exe"], "pack.in", tmp_path, {**CI, **SOFT, "pack_dir": pack})
    assert_lost(rc, out, log, "settling")
    assert "no pack_vars.in written" in last_line(out)
    assert not (pack / "pack_vars.in").exists() and not (pack / "pack.restart").exists()


def test_lost_atoms_stop_the_reconsolidation(work, tmp_path):
    before = snapshot(work["pack"])
    run = tmp_path / "run"
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, **SOFT, "pack_dir": work["pack"],
                                                                "run_dir": run, "mu": "0.4", "d_shear": "0.005"})
    assert_lost(rc, out, log, "re-consolidation")
    assert not (run / "DONE").exists() and not (run / "restart" / "ckpt.restart").exists()
    assert snapshot(work["pack"]) == before          # the packing it read is untouched


def test_lost_atoms_stop_the_shear_at_a_checkpoint(work, tmp_path):
    """Lost during the shear (no re-consolidation): the folder is left as its last checkpoint wrote it."""
    run = tmp_path / "run"
    rc, out, log = run_deck(work["exe"], "shear.in", tmp_path, {**CI, **SOFT, "pack_dir": work["pack"],
                                                                "run_dir": run, "mu": "0.4", "d_shear": "0.005",
                                                                "recon": "0", "ckpt_dt": "0.02"})
    assert_lost(rc, out, log, "shear")
    assert not (run / "DONE").exists()
    resume = {l.split()[1]: float(l.split()[3]) for l in (run / "restart" / "resume.in").read_text().splitlines()}
    ts = (run / "timeseries.csv").read_text().splitlines()
    assert ts[0].startswith("time,") and len(ts) > 1
    last_t = float(ts[-1].split(",")[0])
    assert last_t == pytest.approx(resume["resume_time"], abs=1e-9), (ts[-1], resume)   # cut to the checkpoint
    lost_step = int(last_line(out).split("(step ")[1].split(")")[0])
    assert int(ts[-1].split(",")[-1]) < lost_step                                          # lost after it
