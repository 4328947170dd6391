"""analysis/setup/jobs.py: a run folder is resumed only by the same deck, variables and engine build.

The "engine" here is a stand-in shell script (the job runner treats the engine as an opaque command);
the real engine and decks are exercised by the engine and campaign tiers."""
import json
from pathlib import Path

from analysis.setup.jobs import engine_key, run_deck


def fake_engine(root: Path, key: str) -> Path:
    d = root / key / "bin"
    d.mkdir(parents=True)
    (d / "ENGINE_KEY").write_text(key + "\n")
    exe = d / "liggghts"
    # writes the expected output and records that it ran
    exe.write_text('#!/bin/sh\nwhile [ $# -gt 0 ]; do [ "$1" = run_dir ] && dir=$2; shift; done\n'
                   'echo ran >> "$dir/ran.txt"; touch "$dir/out.csv"\n')
    exe.chmod(0o755)
    return exe


def run(exe: Path, rundir: Path, marker: Path) -> int:
    return run_deck(str(exe), "inputs/shear.in", rundir, {"mu": "0.4"}, marker, expect=["out.csv"],
                    dir_var="run_dir")


def test_engine_key_read_next_to_binary(tmp_path):
    exe = fake_engine(tmp_path, "abc123")
    link = tmp_path / "liggghts"
    link.symlink_to(exe)
    assert engine_key(link) == "abc123"
    assert engine_key(tmp_path / "nowhere") == "unknown"


def test_checkpoint_kept_for_same_engine_cleared_for_another(tmp_path):
    rundir, marker = tmp_path / "run", tmp_path / "run" / "complete.json"
    a, b = fake_engine(tmp_path, "keyA"), fake_engine(tmp_path, "keyB")
    assert run(a, rundir, marker) == 0
    ckpt = rundir / "restart" / "ckpt.restart"
    ckpt.parent.mkdir()
    ckpt.write_text("state")
    assert run(a, rundir, marker) == 0                      # same engine: resumes, folder kept
    assert ckpt.exists() and (rundir / "ran.txt").read_text().count("ran") == 2
    assert json.loads(marker.read_text())["resumed_from"].endswith("ckpt.restart")
    assert run(b, rundir, marker) == 0                      # other build: starts over
    assert not ckpt.exists() and (rundir / "ran.txt").read_text().count("ran") == 1
    assert json.loads(marker.read_text())["resumed_from"] is None
