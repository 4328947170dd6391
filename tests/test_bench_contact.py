"""tools/bench_contact.py's arithmetic and stamp (issue 28): pure functions, unit tier (no engine).

The ratios compare time per step (runs of different lengths: the ratedep deck runs 135 000 steps where
the others run 125 000), the stamp is written by the tool from git, the engine's cache path, /proc and
uname, and the profile parses callgrind_annotate's and perf report's text.
"""
from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("bench_contact", ROOT / "tools" / "bench_contact.py")
bc = importlib.util.module_from_spec(_spec)
sys.modules["bench_contact"] = bc
_spec.loader.exec_module(bc)


# ------------------------------------------------------------------------------------------------
# ratios per step
# ------------------------------------------------------------------------------------------------
def test_ratio_is_per_step_not_per_run():
    """docs/measured/bench_contact.txt at 395b58a: ratedep 60.205 s and 59.037 s for 135 000 steps,
    stock 53.496 s and 58.434 s for 125 000: per run 1.065, per step 0.986."""
    ratedep = [(60.205, 135000), (59.037, 135000)]
    stock = [(53.496, 125000), (58.434, 125000)]
    r = bc.per_step_ratio(ratedep, stock)
    per_run = ((60.205 + 59.037) / 2) / ((53.496 + 58.434) / 2)
    assert per_run == pytest.approx(1.065, abs=5e-4)
    assert r == pytest.approx(per_run * 125000 / 135000, rel=1e-12)
    assert r == pytest.approx(0.986, abs=5e-4)


def test_ratio_of_equal_length_runs_is_the_loop_time_ratio():
    a, b = [(2.0, 1000), (4.0, 1000)], [(1.0, 1000), (3.0, 1000)]
    assert bc.per_step_ratio(a, b) == pytest.approx(3.0 / 2.0)


def test_mean_per_step_weights_runs_equally():
    # the mean of per-step times, not total time / total steps
    assert bc.mean_per_step([(1.0, 100), (1.0, 200)]) == pytest.approx((0.01 + 0.005) / 2)


def test_per_repeat_ratios_pair_repeats_in_order():
    a = [(27.0, 135000), (13.5, 135000)]
    b = [(25.0, 125000), (10.0, 125000)]
    got = bc.per_repeat_ratios(a, b)
    assert got == pytest.approx([(27 / 135000) / (25 / 125000), (13.5 / 135000) / (10 / 125000)])


def test_per_step_without_steps_is_nan():
    assert math.isnan(bc.per_step_s(1.0, 0))
    assert math.isnan(bc.mean_per_step([]))


# ------------------------------------------------------------------------------------------------
# stamp
# ------------------------------------------------------------------------------------------------
STAMP = {"command": ".venv/bin/python tools/bench_contact.py --out x", "date_utc": "2026-12-18T09:00:00Z",
         "commit": "a" * 40, "dirty": False, "branch": "issue28-speed", "engine_key": "0123456789abcdef",
         "tree_engine_key": "0123456789abcdef", "engine_resolved": "/c/engine/0123456789abcdef/bin/liggghts",
         "uname": "Linux 6.1 x86_64", "cpu": "AMD EPYC", "nproc": 2, "cpu_count": 2,
         "load_start": "1.50 1.20 0.90 2/130 999"}


def test_stamp_names_commit_key_machine_and_load():
    text = "\n".join(bc.stamp_lines(STAMP))
    assert f"# commit: {'a' * 40} on issue28-speed" in text
    assert "dirty" not in text
    assert "engine key: 0123456789abcdef = this tree's sources" in text
    assert "machine: Linux 6.1 x86_64, AMD EPYC, nproc 2" in text
    assert "load (/proc/loadavg) at start: 1.50 1.20 0.90" in text
    assert all(line.startswith("# ") for line in bc.stamp_lines(STAMP))


def test_stamp_flags_a_dirty_tree_a_stale_engine_and_the_end_load():
    st = dict(STAMP, dirty=True, tree_engine_key="fedcba9876543210", load_end="2.00 1.00 1.00 1/1 1")
    text = "\n".join(bc.stamp_lines(st))
    assert "(dirty: tracked files differ from the commit)" in text
    assert "!= this tree's sources (fedcba9876543210): a stale engine" in text
    assert "at end:   2.00 1.00 1.00" in text


def test_engine_key_from_the_cache_path(tmp_path):
    exe = tmp_path / "engine" / "0123456789abcdef" / "bin" / "liggghts"
    exe.parent.mkdir(parents=True)
    exe.write_text("")
    link = tmp_path / "liggghts"
    link.symlink_to(exe)
    assert bc.engine_key_of(link) == "0123456789abcdef"
    (exe.parent / "ENGINE_KEY").write_text("feedfacefeedface\n")   # the file build.sh writes wins
    assert bc.engine_key_of(link) == "feedfacefeedface"
    other = tmp_path / "elsewhere" / "liggghts"
    other.parent.mkdir()
    other.write_text("")
    assert bc.engine_key_of(other) is None


def test_git_state_of_this_checkout():
    st = bc.git_state(ROOT)
    assert st["commit"] is None or len(st["commit"]) == 40
    assert st["dirty"] in (None, True, False)


def test_cpu_model():
    assert bc.cpu_model("processor\t: 0\nvendor_id\t: X\nmodel name\t: AMD EPYC 7B13\n") == "AMD EPYC 7B13"
    assert bc.cpu_model("processor : 0\n") == "?"


def test_tee_keeps_what_was_printed():
    class Sink:
        def __init__(self):
            self.s = ""

        def write(self, t):
            self.s += t
            return len(t)

        def flush(self):
            pass

    sink = Sink()
    t = bc.Tee(sink)
    t.write("a\n")
    t.write("b")
    assert t.text() == "a\nb" == sink.s


# ------------------------------------------------------------------------------------------------
# profile parsing
# ------------------------------------------------------------------------------------------------
ANNOTATE = """\
--------------------------------------------------------------------------------
Ir
--------------------------------------------------------------------------------
773,441,198 (100.0%)  PROGRAM TOTALS

--------------------------------------------------------------------------------
Ir                    file:function
--------------------------------------------------------------------------------
231,219,191 (29.89%)  ???:LIGGGHTS::PairStyles::Granular<LIGGGHTS::ContactModels::ContactModel<LIGGGHTS::ContactModels::GranStyle<20, 20, 0, 0, 0> > >::compute_force(LAMMPS_NS::PairGran*, int, int, int) [/x/bin/liggghts]
101,736,580 (13.15%)  ./string/../sysdeps/x86_64/multiarch/memset-vec-unaligned-erms.S:__memset_avx2_unaligned_erms [/usr/lib/x86_64-linux-gnu/libc.so.6]
 75,879,600 ( 9.81%)  ???:LAMMPS_NS::FixContactHistoryMesh::markAllContacts() [/x/bin/liggghts]
 53,464,500 ( 6.91%)  ???:void LAMMPS_NS::FixMultispherePlanar::set_planar<true>() [/x/bin/liggghts]
 16,000,000 ( 2.07%)  ???:(anonymous namespace)::PlanarPair::compute(double __vector(2), double __vector(2)) [/x/bin/liggghts]
  8,376,000 ( 1.08%)  ???:MathExtra::q_to_exyz(double*, double*, double*, double*) [/x/bin/liggghts]
  5,000,000 ( 0.65%)  ???:LAMMPS_NS::SomethingElse::run() [/x/bin/liggghts]
"""


def test_parse_callgrind_annotate():
    total, counts = bc.parse_callgrind_annotate(ANNOTATE)
    assert total == 773441198
    assert counts["LAMMPS_NS::FixContactHistoryMesh::markAllContacts()"] == 75879600
    assert counts["__memset_avx2_unaligned_erms"] == 101736580
    assert counts["void LAMMPS_NS::FixMultispherePlanar::set_planar<true>()"] == 53464500
    assert len(counts) == 7


def test_group_shares_partition_the_step():
    total, counts = bc.parse_callgrind_annotate(ANNOTATE)
    g = dict(bc.group_shares(counts, total))
    assert g["rigid bodies: fix multisphere(/planar)"] == pytest.approx((53464500 + 16000000 + 8376000) / total)
    assert g["mesh walls: contact history"] == pytest.approx(75879600 / total)
    assert g["pair loop: contact models"] == pytest.approx(231219191 / total)
    assert g["memset/memcpy"] == pytest.approx(101736580 / total)
    assert g["other"] == pytest.approx(5000000 / total)
    assert sum(g.values()) == pytest.approx(sum(counts.values()) / total)


def test_short_name_drops_the_argument_list_only():
    assert bc.short_name("MathExtra::q_to_exyz(double*, double*, double*, double*)") == "MathExtra::q_to_exyz()"
    n = "LIGGGHTS::PairStyles::Granular<A<B> >::compute_force(LAMMPS_NS::PairGran*, int)"
    assert bc.short_name(n) == "LIGGGHTS::PairStyles::Granular<A<B> >::compute_force()"
    assert len(bc.short_name("x" * 200, width=50)) == 50


def test_parse_perf_report_with_children():
    text = """\
# Children      Self  Command   Shared Object  Symbol
    40.00%    29.10%  liggghts  liggghts       [.] LIGGGHTS::PairStyles::Granular<X>::compute_force
     2.30%     2.30%  liggghts  libc.so.6      [.] __memset_avx2_unaligned_erms
"""
    got = bc.parse_perf_report(text)
    assert got["__memset_avx2_unaligned_erms"] == pytest.approx((0.023, 0.023))
    assert got["LIGGGHTS::PairStyles::Granular<X>::compute_force"] == pytest.approx((0.291, 0.40))


def test_parse_perf_report_self_only_with_ipc_columns():
    text = ("    30.86%  [.] LIGGGHTS::PairStyles::Granular<X>::compute_force          -      -  \n"
            "            |--3.75%--0\n"
            "     8.85%  [.] LAMMPS_NS::FixMultispherePlanar::initial_integrate\n")
    got = bc.parse_perf_report(text)
    assert got == {"LIGGGHTS::PairStyles::Granular<X>::compute_force": (pytest.approx(0.3086), None),
                   "LAMMPS_NS::FixMultispherePlanar::initial_integrate": (pytest.approx(0.0885), None)}
