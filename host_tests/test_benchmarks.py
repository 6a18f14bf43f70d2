"""`make bench` plumbing: BENCHMARKS.md sections are rewritten one at a time, everything
else is kept; the timing table puts our ratios next to the paper's; rows run in their own
processes."""
import dataclasses
import os
import subprocess
import sys

import pytest

from bench.document import HEADER, replace_section, sections
from harness.paths import HOST_TESTS, ROOT
from harness.scenario import Controller
from harness.timing import Row, Stats, measure_rows
from harness.timing_table import markdown, table_rows


def test_a_new_file_gets_the_header_and_the_section():
    text = replace_section("", "timing", "## T\nnumbers")
    assert text.startswith(HEADER)
    assert "<!-- bench:timing:begin -->\n## T\nnumbers\n<!-- bench:timing:end -->" in text
    assert sections(text) == ["timing"]


def test_rewriting_one_section_keeps_the_others_and_the_prose():
    text = replace_section("", "timing", "old timing")
    text = replace_section(text, "cortexm", "cycles")
    text = text.replace("# Benchmarks", "# Benchmarks\n\nhand-written note")
    new = replace_section(text, "timing", "new timing")
    assert "new timing" in new and "old timing" not in new
    assert "cycles" in new and "hand-written note" in new
    assert sections(new) == ["timing", "cortexm"]
    assert replace_section(new, "timing", "new timing") == new      # idempotent


@pytest.mark.parametrize("bad", ["<!-- bench:t:begin -->\nx\n", "x\n<!-- bench:t:end -->\n",
                                 "<!-- bench:t:begin -->a<!-- bench:t:end --><!-- bench:t:begin -->b<!-- bench:t:end -->"])
def test_broken_markers_are_refused(bad):
    with pytest.raises(ValueError):
        replace_section(bad, "t", "body")


def test_section_names_are_checked():
    with pytest.raises(ValueError, match="section name"):
        replace_section("", "Timing Table", "x")


def _row(plant, controller, closed_median, closed_mean):
    return Row(plant, dataclasses.asdict(controller), controller.label(), Stats(10, 2 * closed_mean, 1.0, 2 * closed_median),
               Stats(100, closed_mean, 1.0, closed_median), {0: 100})


def test_timing_table_ratios_are_ours_and_the_papers():
    rows = [_row("examples/vanderpol.yaml", Controller("ipopt-1it"), 1000.0, 1200.0),
            _row("examples/vanderpol.yaml", Controller("sqp-1it"), 100.0, 150.0),
            _row("examples/vanderpol.yaml", Controller("mptsc-c", count=11, grid="adaptive", scalar="float"), 2.0, 3.0),
            _row("examples/vanderpol.yaml", Controller("mptsc-c", count=25, grid="adaptive", scalar="float"), 5.0, 6.0)]
    md = markdown("vanderpol", rows)
    assert "| MPC, IPOPT 1 iteration / MPTSC 11 cand. | 500 | 400 | 142 |" in md
    assert "| MPC, SQP 1 iteration / MPTSC 25 cand. | 20 | 25 | 15 |" in md
    # our measurement and the paper's side by side in the main table
    assert "| MPC, SQP 1 iteration | 300 ± 1.00 (200) | 1324 ± 107 | 150 ± 1.00 (100) | 167 ± 43 | OK 100 |" in md
    assert "Table I" in md


def test_table_rows_are_the_issues():
    kinds = [(c.kind, c.count) for c in table_rows()]
    assert kinds == [("ipopt", None), ("ipopt-1it", None), ("sqp-1it", None), ("mptsc-c", 11), ("mptsc-c", 15),
                     ("mptsc-c", 21), ("mptsc-c", 25)]


def test_rows_are_measured_in_their_own_processes(examples):
    rows = measure_rows([(examples["ecp220"], Controller("mptsc-c", count=11, grid="adaptive", scalar="float")),
                         (examples["vanderpol"], Controller("mptsc-ref"))], first=3, runs=1)
    assert [r.first.n for r in rows] == [3, 3]
    assert rows[0].closed.n == 1200 and rows[1].closed.n == 2400
    assert rows[0].status_counts == {0: 1200}
    for r in rows:
        # a units check (µs, not ns or s), not a speed claim: those live in BENCHMARKS.md
        assert 0 < r.closed.median_us < 1000 and r.closed.std_us >= 0


def test_bench_cli_refuses_unknown_sections(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(HOST_TESTS), os.environ.get("PYTHONPATH")])))
    proc = subprocess.run([sys.executable, "-m", "bench", "nosuch", "--output", str(tmp_path / "B.md")],
                          cwd=ROOT, capture_output=True, text=True, env=env)
    assert proc.returncode == 2 and "unknown section" in proc.stderr
    assert not (tmp_path / "B.md").exists()
