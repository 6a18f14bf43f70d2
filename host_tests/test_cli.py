"""The command line: output, --check, --set, --scalar, --model-hpp."""
import pytest

from conftest import EXAMPLES
from mptsc_gen import cli


def test_writes_files_and_check_detects_staleness(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main([str(EXAMPLES["vanderpol"]), "-o", str(out), "-q"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["mptsc_runtime.h", "vanderpol_mptsc.c", "vanderpol_mptsc.h"]
    assert cli.main([str(EXAMPLES["vanderpol"]), "-o", str(out), "--check"]) == 0
    (out / "vanderpol_mptsc.c").write_text("/* edited */\n")
    assert cli.main([str(EXAMPLES["vanderpol"]), "-o", str(out), "--check"]) == 1
    assert "out of date" in capsys.readouterr().out
    assert (out / "vanderpol_mptsc.c").read_text() == "/* edited */\n"   # --check writes nothing


def test_check_without_output_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli.main([str(EXAMPLES["ecp220"]), "--check"]) == 0
    assert list(tmp_path.iterdir()) == []
    assert "valid" in capsys.readouterr().out


def test_set_and_scalar_override(tmp_path):
    out = tmp_path / "o"
    assert cli.main([str(EXAMPLES["ecp220"]), "-o", str(out), "-q", "--scalar", "double",
                     "--set", "candidates.count=25", "--set", "candidates.grid=linear", "--model-hpp"]) == 0
    h = (out / "ecp220_mptsc.h").read_text()
    assert "typedef double ecp220_real_t;" in h and "#define ECP220_NCAND 25" in h
    assert "linear grid" in h
    assert (out / "ecp220_model.hpp").exists()


def test_set_is_validated_like_the_file(tmp_path, capsys):
    assert cli.main([str(EXAMPLES["ecp220"]), "--check", "--set", "candidates.count=1"]) == 2
    assert "candidates.count: found the number 1; allowed: an integer >= 2" in capsys.readouterr().err
    assert cli.main([str(EXAMPLES["ecp220"]), "--check", "--set", "oops"]) == 2
    assert "FIELD=VALUE" in capsys.readouterr().err


def test_scalar_fixed_from_the_command_line(tmp_path):
    assert cli.main([str(EXAMPLES["ecp220"]), "-o", str(tmp_path), "-q", "--scalar", "fixed"]) == 0
    assert "typedef int32_t ecp220_real_t;" in (tmp_path / "ecp220_mptsc.h").read_text()
    assert (tmp_path / "mptsc_fixed.h").exists() and (tmp_path / "mptsc_fixed_tables.h").exists()


def test_a_setting_without_effect_gets_a_located_note(tmp_path, capsys):
    # fast_math does nothing for double: generation goes on, and says so
    plant = tmp_path / "ecp.yaml"
    text = EXAMPLES["ecp220"].read_text()
    assert "codegen: {scalar: float}" in text
    plant.write_text(text.replace("codegen: {scalar: float}", "codegen: {scalar: double, fast_math: true}"))
    line = 1 + text[:text.index("codegen: {scalar: float}")].count("\n")
    assert cli.main([str(plant), "-o", str(tmp_path / "o"), "-q"]) == 0
    err = capsys.readouterr().err
    assert f"{plant}:{line}:" in err and "note: codegen.fast_math: has no effect with codegen.scalar double" in err
    assert (tmp_path / "o" / "ecp220_mptsc.c").exists()
    for scalar in ("float", "fixed"):         # it does something: the cheaper tanh
        assert cli.main([str(EXAMPLES["ecp220"]), "-o", str(tmp_path / scalar), "-q", "--scalar", scalar,
                         "--set", "codegen.fast_math=true"]) == 0
        assert "note:" not in capsys.readouterr().err
        assert "tanh" in (tmp_path / scalar / "ecp220_mptsc.c").read_text()
    assert "mptsc_q_tanh_fast(" in (tmp_path / "fixed" / "ecp220_mptsc.c").read_text()


def test_version(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert "mptsc-gen" in capsys.readouterr().out
