"""A user's names never change what the controller does.

States, inputs and parameters renamed to the shapes of the generator's own temporaries
(h0, t1, c0, fq0, acc0, ...), to its locals' shapes (x_x1, lim_x1, ...) and to random
identifiers: the generated C is the same apart from the names, and the double build picks
the same candidate on 10,000 random states. The renaming and the comparison share nothing
with the generator (harness/rename.py): a state once named h1 silently changed the
controller while every equivalence test passed."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT
from harness import rename
from harness.equivalence import random_rows
from mptsc_gen import generate, host
from mptsc_gen.spec import load_spec

PLANTS = {
    "vanderpol": ROOT / "examples" / "vanderpol.yaml",
    "ecp220": ROOT / "examples" / "ecp220.yaml",
    "heater": ROOT / "examples" / "heater.yaml",
    "every_function": ROOT / "host_tests" / "plants" / "every_function.yaml",
    "quadtank1": ROOT / "host_tests" / "plants" / "quadtank_johansson_v1.yaml",
    "cartpole": ROOT / "host_tests" / "plants" / "cartpole_acados.yaml",
    "bioreactor": ROOT / "host_tests" / "plants" / "bioreactor_bequette.yaml",
    # a run-time parameter (its local, its hoists kp0..), and a hard state beside a soft one
    "heater_runtime": ROOT / "host_tests" / "plants" / "heater_runtime.yaml",
    "vdp_mixed": ROOT / "host_tests" / "plants" / "vanderpol_mixed.yaml",
}
N = 10_000


def _renamings(path: Path):
    n = len(rename.names_of(yaml.safe_load(path.read_text())))
    like = rename.GENERATOR_LIKE
    return {"generator-like": like[:n], "generator-like-shifted": like[7:7 + n] if n <= len(like) - 7 else like[-n:],
            "random": rename.random_names(n, seed=n)}


def _write(tmp_path, path, names, tag):
    p = tmp_path / f"{path.stem}_{tag}.yaml"
    p.write_text(rename.rename_plant(path, names))
    return p


CASES = [(plant, kind) for plant in PLANTS for kind in ("generator-like", "generator-like-shifted", "random")]


@pytest.mark.parametrize("plant,kind", CASES, ids=[f"{p}-{k}" for p, k in CASES])
def test_renamed_plant_gives_the_same_c_apart_from_the_names(tmp_path, plant, kind):
    path = PLANTS[plant]
    renamed = _write(tmp_path, path, _renamings(path)[kind], kind)
    for scalar in ("float", "fixed") if plant != "bioreactor" else ("float", "double"):
        a = generate(load_spec(path, {"codegen.scalar": scalar}))
        b = generate(load_spec(renamed, {"codegen.scalar": scalar}))
        assert sorted(a) == sorted(b)
        for name in a:
            if name.endswith((".c", ".h")) and not name.startswith("mptsc_"):
                assert rename.alpha_tokens(a[name]) == rename.alpha_tokens(b[name]), (scalar, name)


@pytest.mark.parametrize("plant", ["vanderpol", "ecp220", "quadtank1", "every_function", "heater_runtime", "vdp_mixed"])
def test_renamed_plant_decides_identically_in_double(tmp_path, plant):
    path = PLANTS[plant]
    ref = host.load(path, scalar="double")
    X, R, UP = random_rows(ref.spec, N, seed=11)
    want = ref.decide(X, R, UP)["index"]
    for kind, names in _renamings(path).items():
        ctl = host.load(_write(tmp_path, path, names, kind), scalar="double")
        got = ctl.decide(X, R, UP)["index"]
        assert int(np.sum(got == want)) == N, kind


def test_the_comparison_can_see_a_changed_controller(tmp_path):
    """alpha_tokens is not blind: a different coefficient or a swapped state differs."""
    path = PLANTS["vanderpol"]
    a = generate(load_spec(path))["vanderpol_mptsc.c"]
    changed = tmp_path / "vdp.yaml"
    changed.write_text(path.read_text().replace("x2: -mu*(x1**2 - 1)*x2 - x1 + u", "x2: -mu*(x1**2 - 1)*x2 - x1 + 2*u"))
    b = generate(load_spec(changed))["vanderpol_mptsc.c"]
    assert rename.alpha_tokens(a) != rename.alpha_tokens(b)
    swapped = tmp_path / "vdp2.yaml"
    swapped.write_text(path.read_text().replace("x2: -mu*(x1**2 - 1)*x2 - x1 + u", "x2: -mu*(x1**2 - 1)*x1 - x2 + u"))
    assert rename.alpha_tokens(a) != rename.alpha_tokens(generate(load_spec(swapped))["vanderpol_mptsc.c"])


def test_names_that_differ_only_in_case_are_refused_with_the_reason(tmp_path, capsys):
    from mptsc_gen import cli
    p = tmp_path / "case.yaml"
    p.write_text(PLANTS["vanderpol"].read_text().replace("  x2: {min", "  X1: {min").replace("x2", "X1"))
    assert cli.main([str(p), "--check"]) == 2
    err = capsys.readouterr().err
    assert "differs from 'x1' only in letter case" in err and "index macros are upper case" in err


@pytest.mark.parametrize("name", ["a_frac", "speed_FROM_DOUBLE", "x_to_double"])
def test_names_ending_like_the_format_macros_are_refused_as_reserved(tmp_path, capsys, name):
    from mptsc_gen import cli
    p = tmp_path / "end.yaml"
    p.write_text(rename.rename_plant(PLANTS["vanderpol"], [name, "x2", "u", "mu"]))
    assert cli.main([str(p), "--check"]) == 2
    err = capsys.readouterr().err
    assert "ends like the format macros" in err and f"'{name}'" in err
