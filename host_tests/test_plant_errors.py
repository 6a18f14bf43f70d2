"""Bad plant files: each gives its own clear error (file:line, field, found/allowed),
exit status 2, no traceback; expressions are never executed."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mptsc_gen import cli

BAD = Path(__file__).parent / "bad_plants"
FILES = sorted(BAD.glob("*.yaml"))
MARK = "# <-- error"


def expectation(path: Path):
    """The fragments of the '# expect: ' lines at the top and the lines marked as errors
    (a file with several problems expects each, all reported in one run)."""
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# expect: "), f"{path.name}: first line must be '# expect: <fragment>'"
    fragments = [l[len("# expect: "):] for l in lines if l.startswith("# expect: ")]
    marked = [i + 1 for i, l in enumerate(lines) if MARK in l]
    assert len(marked) >= 1, f"{path.name}: at least one line must carry '{MARK}'"
    return fragments, marked


def test_there_are_enough_bad_plants():
    assert len(FILES) >= 25


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_bad_plant_is_reported_clearly(path, capsys, tmp_path, monkeypatch):
    fragments, lines = expectation(path)
    monkeypatch.chdir(tmp_path)
    status = cli.main([str(path), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err
    for line in lines:
        assert f"{path}:{line}:" in err, f"expected an error at line {line}:\n{err}"
    for fragment in fragments:
        assert fragment in err, f"expected '{fragment}' in:\n{err}"
    assert "allowed" in err or "did you mean" in err or "missing" in err, err
    assert not (tmp_path / "out").exists(), "nothing may be written for a bad plant"


def test_errors_are_all_reported_not_just_the_first(tmp_path, capsys):
    text = (BAD / "min_gt_max.yaml").read_text().replace("count: 11", "count: 1").replace("horizon: 0.5", "horizon: 0.505")
    p = tmp_path / "many.yaml"
    p.write_text(text)
    assert cli.main([str(p), "--check"]) == 2
    err = capsys.readouterr().err
    # structure errors come first (the count); semantics are checked once structure is sound
    assert "count" in err
    p.write_text(text.replace("count: 1", "count: 11"))
    assert cli.main([str(p), "--check"]) == 2
    err = capsys.readouterr().err
    assert "min 0.3 > max -0.3" in err and "whole multiple" in err, err


@pytest.mark.parametrize("name", ["injection", "unknown_top_key", "yaml_syntax", "q_not_psd", "set_too_large"])
def test_real_process_exit_status_and_no_traceback(name, tmp_path):
    path = BAD / f"{name}.yaml"
    fragments, lines = expectation(path)
    proc = subprocess.run([sys.executable, "-m", "mptsc_gen", str(path), "-o", str(tmp_path / "out")],
                          cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert all(f"{path}:{line}:" in proc.stderr for line in lines)
    assert all(fragment in proc.stderr for fragment in fragments)


def test_injection_attempt_leaves_no_file(tmp_path):
    marker = tmp_path / "INJECTED"
    text = (BAD / "injection.yaml").read_text().replace("touch INJECTED", f"touch {marker}")
    plant = tmp_path / "evil.yaml"
    plant.write_text(text)
    proc = subprocess.run([sys.executable, "-m", "mptsc_gen", str(plant), "-o", str(tmp_path / "out")],
                          cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 2
    assert not marker.exists()
    assert not (tmp_path / "INJECTED").exists()
    assert list(tmp_path.iterdir()) == [plant]


def test_missing_file_is_a_clear_error(tmp_path, capsys):
    assert cli.main([str(tmp_path / "nope.yaml")]) == 2
    err = capsys.readouterr().err
    assert "nope.yaml" in err and "file not found" in err
