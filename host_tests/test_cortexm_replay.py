"""Generated controllers on Cortex-M: replay of the host closed loop on QEMU
mps2-an386 (Cortex-M4F) and mps2-an385 (Cortex-M3), compared with the host build;
the NUCLEO-F446RE board image with a controller; instruction, stack budgets.

Every example's scenario runs on the host (host build of the generated controller +
double reference plant); every k-th (x_k, r_k), about 300 rows, is replayed in order
through the same generated controller on the target (host_tests/harness/replay.py,
host_tests/cortexm_fw/replay.c). Runs are shared between the tests of one session.

- fixed point: the target's decisions equal the host build's bit for bit (u, J, V,
  index, status), on both machines, and the firmware links without libm;
- float and double: the target's decision, scored by the double reference at the same
  (x, r, u_prev), has regret <= 1e-4 relative and is feasible in double whenever the
  target says feasible (harness.equivalence, as the foundation's equivalence tests);
  for float, a row above 1e-4 passes only if the regret is below what float can resolve
  at that state (replay.cost_resolution: closed loops reach steady states where J -> 0);
- budgets: deterministic instruction counts (-icount shift=0) and stack, asserted with
  the Cortex-M budgets of docs/design.md, Budgets and targets.

Missing tools fail (harness.cortexm.require_tools), they never skip.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from harness import cortexm as cm
from harness import replay
from harness.budgets import CORTEXM_BUDGETS, CORTEXM_STACK_CASES, FAST_MATH as FAST_MATH_ITEMS, STACK_BUDGET
from harness.paths import HOST_TESTS, TARGETS

EXAMPLES = ["vanderpol", "ecp220", "heater"]
# fixed point also for the examples of division by signals, which are there for it
FIXED_EXAMPLES = EXAMPLES + ["cartpole", "maglev"]
QEMU = ["cortex-m4f", "cortex-m3"]
FLOAT_CASES = [(ex, sc, tg) for tg in QEMU for sc in replay.TARGET_SCALARS[tg] if sc != "fixed"
               for ex in EXAMPLES]
FAST_MATH = dict(FAST_MATH_ITEMS)
FLASH_BYTES, RAM_BYTES = 512 * 1024, 128 * 1024


def result(example, scalar, target, overrides=None) -> replay.ReplayResult:
    return replay.replay_result(example, scalar, target, overrides)


def _ids(cases):
    return ["-".join(c) for c in cases]


# --------------------------------------------------------------------------- boot, equivalence

@pytest.mark.parametrize("target", QEMU)
@pytest.mark.parametrize("example", FIXED_EXAMPLES)
def test_replay_firmware_boots_and_exits_zero(example, target):
    res = result(example, "fixed", target)    # run_replay raises unless the exit status is 0
    lines = res.output.splitlines()
    assert lines[0].startswith(f"replay {example} rows {len(res.rec.steps)} ")
    assert lines[-1] == f"done {len(res.rec.steps)}"
    assert 250 <= len(res.rec.steps) <= 400
    # the rows cover the whole scenario, every reference segment
    assert res.rec.steps[-1] >= 0.95 * round(res.rec.spec.simulation.duration / res.rec.spec.sample_time)
    assert len({tuple(r) for r in res.rec.R}) == len(res.rec.spec.simulation.reference)


@pytest.mark.parametrize("target", QEMU)
@pytest.mark.parametrize("example", FIXED_EXAMPLES)
def test_fixed_replay_equals_the_host_build_bit_for_bit(example, target):
    res = result(example, "fixed", target)
    want = replay.host_replay(res.rec)
    got = res.decisions
    key = lambda d: (d.status, d.index, d.raw_u, d.cost, d.violation)  # noqa: E731
    diff = [k for k in range(len(want)) if key(got[k]) != key(want[k])]
    assert not diff, f"{len(diff)} rows differ, first {diff[0]}: {got[diff[0]]} vs {want[diff[0]]}"
    # u_prev evolved inside the controller: the replay is not a constant decision
    assert len({d.raw_u for d in got}) > 10
    # the same controller gives the same bits on the other machine too
    other = result(example, "fixed", QEMU[1 - QEMU.index(target)])
    assert [key(d) for d in other.decisions] == [key(d) for d in got]


@pytest.mark.parametrize("target", QEMU)
@pytest.mark.parametrize("example", FIXED_EXAMPLES)
def test_fixed_firmware_has_no_floating_point_and_no_libm(example, target):
    res = result(example, "fixed", target)
    # linked without -lm (build_replay: libm=False), and the controller object needs
    # nothing from outside: no libm, no soft-float helper
    obj = replay.controller_object(res)
    undefined = [s for s, (_, _, t) in cm.symbols(obj).items() if t == "U"]
    assert undefined == [], undefined
    if target == "cortex-m4f":
        code = cm.disassemble(res.firmware, f"{example}_step")
        assert "smull" in code or "smlal" in code   # the step's code is really there
        fp = re.findall(r"^\s+[0-9a-f]+:\s+(v[a-z]+\.\S+)", code, re.M)
        assert fp == [], f"FPU instructions in the fixed-point step: {sorted(set(fp))[:5]}"


@pytest.mark.parametrize("example", ["vanderpol", "ecp220", "maglev"])
def test_m3_firmware_links_without_libm_and_equals_the_host_bit_for_bit(example):
    # independent random rows near the constraints (each from a fresh controller with its
    # own u_prev), beyond what the closed loop visits
    rec = replay.record_random(example, "fixed", 120, seed=9)
    res = replay.run_replay(rec, "cortex-m3")
    want = replay.host_replay(rec)
    key = lambda d: (d.status, d.index, d.raw_u, d.cost, d.violation)  # noqa: E731
    assert [key(d) for d in res.decisions] == [key(d) for d in want]
    assert {d.status for d in want} == {0, 1}   # feasible and infeasible rows both occur


@pytest.mark.parametrize("example,scalar,target", FLOAT_CASES, ids=_ids(FLOAT_CASES))
def test_float_and_double_replay_regret_against_the_double_reference(example, scalar, target):
    res = result(example, scalar, target)
    eq = replay.regret(res)
    same_host = sum(a.raw_u == b.raw_u and a.index == b.index
                    for a, b in zip(res.decisions, replay.host_replay(res.rec)))
    # Rows above 1e-4 relative regret: only where the two candidates' costs differ by less
    # than the scalar can resolve at that state (replay.cost_resolution; near a steady
    # state J -> 0 and relative regret is ill-conditioned). The host build of the same
    # code makes the same choice there; the target is not what limits it.
    ref = replay.reference_for(res.rec.path)
    up = replay.u_prev_before_each_row(res.rec, res.decisions)
    best = ref.decide(res.rec.X, res.rec.R, up)
    tau = replay.cost_resolution(res, best["u"])
    scored = ref.evaluate_batch(res.rec.X, res.rec.R, np.array([d.u for d in res.decisions]))
    excess = [k for k in range(eq.n) if eq.regret[k] > 1e-4]
    ties = [k for k in excess if best["status"][k] == 0 and scored["cost"][k] - best["cost"][k] <= tau[k]]
    print(f"\n{example}/{scalar}/{target}: {eq.summary()}; bit-identical to the host build "
          f"in {same_host}/{eq.n} rows; above 1e-4: rows {excess}, of which float ties "
          + ", ".join(f"{k} (dJ {scored['cost'][k] - best['cost'][k]:.2g} <= {tau[k]:.2g}, J {best['cost'][k]:.2g})"
                      for k in ties))
    assert eq.claimed_feasible_but_not == 0, eq.summary()
    assert eq.class_mismatch == 0, eq.summary()
    assert excess == ties, f"regret above 1e-4 beyond the scalar's resolution: {sorted(set(excess) - set(ties))}"
    if scalar == "double":
        assert excess == [], eq.summary()
    assert len({d.raw_u for d in res.decisions}) > 10


# --------------------------------------------------------------------------- measurement

@pytest.mark.parametrize("example,scalar,target", [("vanderpol", "float", "cortex-m4f"),
                                                   ("ecp220", "fixed", "cortex-m3")])
def test_instruction_count_method_recovers_a_known_step(example, scalar, target):
    res = result(example, scalar, target)
    hand, measured = res.known
    assert hand == replay.KNOWN_STEP_INSNS
    reps = max(1, 400000 // hand)
    assert abs(measured - hand) <= 40 / reps + 40 / replay.LOOP_REPS + 0.01, (measured, hand)
    # the loop around the step: restore the controller, indirect call, counter
    assert 8 <= res.loop <= 40, res.loop
    # counts are per row and differ between rows only by the few data-dependent branches
    ins = res.instructions
    assert ins.min() > 0.4 * ins.max()
    print(f"\n{example}/{scalar}/{target}: known step {measured:.2f} (hand {hand}), loop {res.loop:.3f}, "
          f"step median {np.median(ins):.1f} max {ins.max():.1f}, resolution {res.resolution:.2f}")


@pytest.mark.parametrize("example,scalar,target", [("vanderpol", "float", "cortex-m4f"),
                                                   ("ecp220", "fixed", "cortex-m3"),
                                                   ("heater", "fixed", "cortex-m4f")])
def test_painted_stack_is_within_the_static_worst_case(example, scalar, target):
    res = result(example, scalar, target)
    worst = cm.worst_stack(res.firmware, f"{example}_step")
    assert worst.unknown == frozenset()
    assert 0 < res.stack.max() <= worst.bytes, (res.stack.max(), worst)


def test_board_workload_decides_like_the_replay_firmware():
    # The workload object the board image links, run on the M4F under QEMU by a stand-in
    # of the board's main(): same decisions as the replay firmware.
    res = result("vanderpol", "float", "cortex-m4f")
    src = replay.write_sources(res.rec)
    fw = cm.build_firmware("cortex-m4f", [HOST_TESTS / "cortexm_fw" / "workload_runner.c",
                                          replay.COMMON / "cm_replay_workload.c",
                                          replay.controller_source(src, res.rec)],
                           "workload-vanderpol", include_dirs=[src],
                           defines=replay.plant_defines(res.rec),
                           cflags=replay.USER_CFLAGS["cortex-m4f"])
    status, out = cm.run_qemu(fw, timeout=120)
    assert status == 0, out
    steps = [ln.split() for ln in out.splitlines() if ln.startswith("step ")]
    assert len(steps) == len(res.decisions)
    for k, (f, d) in enumerate(zip(steps, res.decisions)):
        assert int(f[1]) == k and int(f[2]) == d.status
        assert (int(f[4]), int(f[5], 16), int(f[6], 16), int(f[7], 16)) == \
            (d.index, d.raw_u, d.raw_cost, d.raw_violation), k
        # one span (+-40) around the workload's step(): the counter's overhead, the
        # wrapper's call through cm_workload (about 12 instructions) and the controller's step
        assert -40 < int(f[3]) - replay.cm_counter_overhead() - res.instructions[k] < 40 + 16, k


# --------------------------------------------------------------------------- stm32f4 board

@pytest.mark.parametrize("example", ["vanderpol", "ecp220"])
def test_board_image_links_the_controller_and_fits_the_part(example):
    rec = result(example, "float", "cortex-m4f").rec
    fw = replay.build_board_image(rec)
    sz = cm.size(fw)
    print(f"\nstm32f4 {example}/float: text {sz.text} data {sz.data} bss {sz.bss} -> "
          f"flash {sz.flash} / {FLASH_BYTES}, RAM {sz.ram} / {RAM_BYTES}")
    assert 0 < sz.flash <= FLASH_BYTES and 0 < sz.ram <= RAM_BYTES
    syms = cm.symbols(fw)
    for needed in (f"{example}_step", "cm_workload", "board_init", "dwt_init", "main"):
        assert needed in syms, needed
    assert syms["cm_vector_table"][0] == 0x08000000
    code = cm.disassemble(fw)
    assert not re.search(r"\tbkpt\t0x00ab", code), "semihosting call in the board image"
    assert not [s for s in syms if s.startswith("__aeabi_f") or s.startswith("__aeabi_d")], \
        "soft float in an M4F float image"
    assert "vmul.f32" in cm.disassemble(fw, f"{example}_step")


@pytest.mark.parametrize("example", ["vanderpol", "ecp220"])
def test_board_makefile_builds_the_same_controller_image(example):
    # `make -C targets/stm32f4 APP_SRCS=... flash` programs what the harness built.
    assert shutil.which("make"), "make is not installed (Debian package make)"
    rec = result(example, "float", "cortex-m4f").rec
    fw = replay.build_board_image(rec)
    build = cm.CORTEXM_BUILD / "stm32f4" / f"make-{example}"
    if build.exists():
        shutil.rmtree(build)
    proc = subprocess.run(["make", "-C", str(TARGETS / "stm32f4"), "--no-print-directory", f"PYTHON={sys.executable}",
                           *replay.board_make_args(rec, build, example)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "warning:" not in (proc.stdout + proc.stderr).lower()
    harness_bin = fw.out_dir / f"{fw.name}.bin"
    subprocess.run(["arm-none-eabi-objcopy", "-O", "binary", str(fw.elf), str(harness_bin)], check=True)
    assert harness_bin.read_bytes() == (build / f"{example}.bin").read_bytes()


# --------------------------------------------------------------------------- budgets

def _check_budget_configuration(res, count, n_p):
    spec = res.rec.spec
    assert (spec.candidates.count, spec.candidates.grid, spec.n_p, spec.codegen.scalar) == \
        (count, "adaptive", n_p, "float")


def test_budget_vanderpol_11_candidates_float_m4f_at_most_9000_instructions():
    res = result("vanderpol", "float", "cortex-m4f")
    _check_budget_configuration(res, 11, 50)
    ins = res.instructions
    print(f"\nvanderpol float M4F: median {np.median(ins):.0f}, max {ins.max():.0f} instructions per step")
    budget = CORTEXM_BUDGETS[("cortex-m4f", "float", "vanderpol")]
    assert budget == 9000
    assert float(ins.max()) <= budget, f"max {ins.max():.0f} (median {np.median(ins):.0f}) instructions per step"


def test_budget_ecp220_15_candidates_float_fast_math_m4f_at_most_5000_instructions():
    # needs codegen.fast_math: with libm's tanhf the step takes some 15,000 instructions
    res = result("ecp220", "float", "cortex-m4f", FAST_MATH)
    _check_budget_configuration(res, 15, 10)
    ins = res.instructions
    print(f"\necp220 float+fast_math M4F: median {np.median(ins):.0f}, max {ins.max():.0f}")
    budget = CORTEXM_BUDGETS[("cortex-m4f", "float", "ecp220", FAST_MATH_ITEMS)]
    assert budget == 5000
    assert float(ins.max()) <= budget, f"max {ins.max():.0f} (median {np.median(ins):.0f}) instructions per step"
    # fast_math replaces libm: nothing left to call
    assert "tanhf" not in cm.symbols(res.firmware)
    # and the faster controller still decides like the double reference
    eq = replay.regret(res)
    assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0, eq.summary()
    assert eq.max_regret <= 1e-4, eq.summary()


def test_budget_ecp220_with_the_disturbance_estimator_float_fast_math_m4f():
    # the same plant file as examples/ecp220.yaml but for the disturbance block: the
    # difference of the counts is what the estimator costs a step (the replay keeps the
    # whole controller, d_hat and x_pred with it, from row to row)
    import yaml
    est_path = replay.example_path("ecp220_estimator")
    a, b = (yaml.safe_load(p.read_text()) for p in (replay.example_path("ecp220"), est_path))
    assert b.pop("disturbance") and {**b, "name": a["name"], "description": a["description"]} == a
    res = result("ecp220_estimator", "float", "cortex-m4f", FAST_MATH)
    base = result("ecp220", "float", "cortex-m4f", FAST_MATH)
    ins, ins0 = res.instructions, base.instructions
    print(f"\necp220 float+fast_math M4F with the estimator: median {np.median(ins):.0f}, max {ins.max():.0f}; "
          f"without: median {np.median(ins0):.0f}, max {ins0.max():.0f}; the estimator adds "
          f"{np.median(ins) - np.median(ins0):.0f} (median), {ins.max() - ins0.max():.0f} (max)")
    assert float(ins.max()) <= CORTEXM_BUDGETS[("cortex-m4f", "float", "ecp220_estimator", FAST_MATH_ITEMS)]
    # a step stays a step: the estimator adds a prediction, not a horizon
    assert np.median(ins) - np.median(ins0) <= 0.03 * np.median(ins0)
    assert res.stack.max() <= STACK_BUDGET


def test_budget_quadtank_two_inputs_float_m4f():
    res = result("quadtank", "float", "cortex-m4f")
    spec = res.rec.spec
    assert (len(spec.inputs), spec.candidates.set, spec.candidates.refine) == (2, "star", 2)
    ins = res.instructions
    print(f"\nquadtank float M4F: median {np.median(ins):.0f}, max {ins.max():.0f} instructions per step")
    assert float(ins.max()) <= CORTEXM_BUDGETS[("cortex-m4f", "float", "quadtank")]
    eq = replay.regret(res)
    assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0 and eq.max_regret <= 1e-4, eq.summary()


# The Cortex-M3 fixed-point counts are reported against an aim of 2x the float M4F count
# (each with fast_math where the example has a tanh); being deterministic, they have
# budgets of their own (harness/budgets.py).
FIXED_M3_BUDGETS = {(ex, tuple(over[0]) if over else ()): b for (tg, sc, ex, *over), b in CORTEXM_BUDGETS.items()
                    if (tg, sc) == ("cortex-m3", "fixed")}


@pytest.mark.parametrize("case", sorted(FIXED_M3_BUDGETS), ids=lambda c: "-".join([c[0]] + [k for k, _ in c[1]]))
def test_budget_fixed_point_on_cortex_m3(case):
    example, over = case
    res = result(example, "fixed", "cortex-m3", dict(over) or None)
    ins = res.instructions
    print(f"\n{example} fixed M3 {dict(over)}: median {np.median(ins):.0f}, max {ins.max():.0f} instructions per step")
    assert float(ins.max()) <= FIXED_M3_BUDGETS[case], f"max {ins.max():.0f} instructions per step"
    assert float(ins.max()) > FIXED_M3_BUDGETS[case] / 1.10, "budget more than 10 % above the measurement"


@pytest.mark.parametrize("case", CORTEXM_STACK_CASES, ids=["vanderpol-float", "ecp220-float-fast_math"])
def test_budget_step_stack_at_most_512_bytes(case):
    target, scalar, example, *extra = case
    res = result(example, scalar, target, dict(*extra))
    worst = cm.worst_stack(res.firmware, f"{example}_step")
    print(f"\n{example} step stack: static {worst.bytes} {worst.path}, painted {res.stack.max()}")
    assert worst.unknown == frozenset(), f"callees without stack data: {sorted(worst.unknown)}"
    assert worst.bytes <= STACK_BUDGET, worst
    assert res.stack.max() <= STACK_BUDGET


# Fixed work per step: every candidate and every refinement round is evaluated whatever the
# state, and the best is taken by selects, so a step's instructions hardly depend on the
# state. Over 1,000 random states (fresh controllers, random u_prev) the spread max - min
# stays within 1 % of the median (the rounds' scan for the nearest evaluated values is
# selects, which the compilers predicate: written with '&&' and 'if' it spread 1.13 %). The ECP in float calls libm's tanhf, whose work depends on
# its argument (73 % spread; 1.4 % with codegen.fast_math): not part of this claim.
FIXED_WORK = [("vanderpol", "float", {"candidates.count": 9, "candidates.refine": 1}),
              ("vanderpol", "fixed", {"candidates.count": 9, "candidates.refine": 1}),
              ("vanderpol", "float", {"candidates.count": 5, "candidates.refine": 3}),
              ("ecp220", "fixed", {"candidates.count": 13, "candidates.refine": 1})]


@pytest.mark.parametrize("example,scalar,over", FIXED_WORK,
                         ids=[f"{e}-{s}-{o['candidates.count']}+{o['candidates.refine']}" for e, s, o in FIXED_WORK])
def test_a_refined_step_is_fixed_work_on_the_m4f(example, scalar, over):
    rec = replay.record_random(example, scalar, 1000, seed=5, overrides=over)
    res = replay.run_replay(rec, "cortex-m4f")
    ins = res.instructions
    statuses = {d.status for d in res.decisions}
    spread = float(ins.max() - ins.min()) / float(np.median(ins))
    print(f"\n{example} {scalar} {over}: median {np.median(ins):.0f}, min {ins.min():.0f}, max {ins.max():.0f} "
          f"instructions per step, spread {100 * spread:.2f} % over statuses {sorted(statuses)}")
    assert statuses >= {0, 1}, "the states should include infeasible ones"
    assert spread <= 0.01
