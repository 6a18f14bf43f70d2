"""Generated controllers on the Cortex-M0+ and RISC-V targets: the host closed loop
replayed on QEMU (microbit for ARMv6-M, virt for RV32IMAC and RV32IMAFC) through the
controller generated for the target (codegen.target), compared with the host build of
the same C; instruction, code-size and stack budgets.

As in test_cortexm_replay.py (harness/replay.py): every example's scenario is recorded
on the host and about 300 rows are fed in order to one controller on the target; the
several-input examples (quadtank, tclab2) too, every input's value compared. tclab2 has
no fixed-point controller: the generator refuses it, and a test holds it to that.

- fixed point: bit for bit the host build's decisions (u, J, V, index, status), and the
  portable controller's too (the target's products, mptsc_q_mul on the M0+, are exact);
  nothing undefined in the controller object: no libm, no soft float, no libgcc multiply;
- float and double: regret against the double reference, as on the Cortex-M4F;
- budgets: deterministic instruction counts (QEMU -icount; minstret on RISC-V) and the
  controller object's flash, each the measured value + 5 %; the step's stack at most 512
  bytes, or its own measured value + 5 % (harness/budgets.py).

Missing tools fail (harness.cortexm.require_tools says to run `make setup`), never skip.
"""
from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from harness import cortexm as cm
from harness import replay
from harness.budgets import FAST_MATH, PROFILE_TARGET_BUDGETS as BUDGETS, STACK_BUDGET, STACK_BUDGETS, stack_budget

EXAMPLES = ["vanderpol", "ecp220", "heater", "quadtank", "tclab2"]
# The generator refuses tclab2 in fixed point: T**4 in kelvin needs more than 32 bits.
REFUSED = {("fixed", "tclab2")}
TARGETS = list(replay.PROFILE_TARGET_SCALARS)
CASES = [(tg, sc, ex) for tg in TARGETS for sc in replay.PROFILE_TARGET_SCALARS[tg] for ex in EXAMPLES
         if (sc, ex) not in REFUSED]
# the examples of division by signals in fixed point, their scalar: the M0+ takes the
# reciprocal's table seed, the others the hardware divide
CASES += [(tg, "fixed", ex) for tg in TARGETS if "fixed" in replay.PROFILE_TARGET_SCALARS[tg]
          for ex in ("cartpole", "maglev")]
FIXED = [c for c in CASES if c[1] == "fixed"]
IEEE = [c for c in CASES if c[1] != "fixed"] + [("rv32imafc", "float", "ecp220", FAST_MATH)]

RISCV_FP = re.compile(r"^\s+[0-9a-f]+:\s+(?:[0-9a-f]{4,8}\s+)?(f[a-z]+\.[a-z.]+|flw|fsw)\s", re.M)


def _ids(cases):
    return ["-".join(str(p) if not isinstance(p, tuple) else "fast_math" for p in c) for c in cases]


def result(target, scalar, example, extra=()) -> replay.ReplayResult:
    return replay.replay_result(example, scalar, target, {**replay.target_overrides(target), **dict(extra)})


def _key(d):
    return (d.status, d.index, d.raw_u, d.cost, d.violation)


def test_every_profile_target_is_budgeted():
    assert {k[:3] for k in BUDGETS} == set(CASES)
    assert set(BUDGETS) == set(CASES) | {("rv32imafc", "float", "ecp220", FAST_MATH)}


@pytest.mark.parametrize("target", TARGETS)
def test_the_generator_refuses_tclab2_in_fixed_point_for_every_target(target):
    from mptsc_gen import generate
    from mptsc_gen.errors import MptscError
    from mptsc_gen.spec import load_spec
    with pytest.raises(MptscError, match=r"T1\*\*4.*more than 32 bits"):
        generate(load_spec(replay.example_path("tclab2"), {"codegen.scalar": "fixed", "codegen.target": target}))


# --------------------------------------------------------------------------- fixed point

@pytest.mark.parametrize("target,scalar,example", FIXED, ids=_ids(FIXED))
def test_fixed_replay_equals_the_host_build_bit_for_bit(target, scalar, example):
    res = result(target, scalar, example)
    assert res.rec.spec.codegen.target == target
    lines = res.output.splitlines()
    assert lines[0].startswith(f"replay {example} rows {len(res.rec.steps)} ") and lines[-1] == f"done {len(res.rec.steps)}"
    want = replay.host_replay(res.rec)
    got = res.decisions
    diff = [k for k in range(len(want)) if _key(got[k]) != _key(want[k])]
    assert not diff, f"{len(diff)} rows differ, first {diff[0]}: {got[diff[0]]} vs {want[diff[0]]}"
    assert len({d.raw_u for d in got}) > 10          # u_prev evolved: not a constant decision
    # and the portable controller (other layouts, a widening multiply) decides the same
    portable = replay.host_replay(dataclasses.replace(res.rec, overrides=()))
    assert [(d.status, d.index, d.raw_u) for d in portable] == [(d.status, d.index, d.raw_u) for d in got]


@pytest.mark.parametrize("target,scalar,example", FIXED, ids=_ids(FIXED))
def test_fixed_controller_needs_no_library(target, scalar, example):
    res = result(target, scalar, example)
    obj = replay.controller_object(res)
    # no libm, no soft float and, on the M0+, no libgcc multiply (__aeabi_lmul)
    undefined = [s for s, (_, _, t) in cm.symbols(obj).items() if t == "U"]
    assert undefined == [], undefined
    code = cm.disassemble(res.firmware, f"{example}_step")
    if target == "cortex-m0plus":
        assert code.count("muls") >= 8, "the step's products are not there"
    else:
        assert "mulh" in code and RISCV_FP.findall(code) == []


def test_the_m0plus_controller_builds_products_from_halves_the_portable_one_calls_libgcc():
    res = result("cortex-m0plus", "fixed", "vanderpol")
    c = (replay.write_sources(res.rec) / "vanderpol_mptsc.c").read_text()
    assert "mptsc_q_mul(" in c and "(int64_t)1374389535 *" not in c
    slow = replay.replay_result("vanderpol", "fixed", "cortex-m0plus")      # portable C
    assert "mptsc_q_mul(" not in (replay.write_sources(slow.rec) / "vanderpol_mptsc.c").read_text()
    assert "__aeabi_lmul" in cm.symbols(slow.firmware)
    # the same decisions, faster
    assert [_key(d) for d in slow.decisions] == [_key(d) for d in res.decisions]
    assert res.instructions.max() < 0.7 * slow.instructions.max()


# --------------------------------------------------------------------------- float, double

@pytest.mark.parametrize("case", IEEE, ids=_ids(IEEE))
def test_float_and_double_replay_regret_against_the_double_reference(case):
    target, scalar, example, *extra = case
    res = result(target, scalar, example, *extra)
    eq = replay.regret(res)
    # Rows above 1e-4 relative regret only where the costs differ by less than the scalar
    # resolves at that state (replay.cost_resolution), as on the Cortex-M4F.
    ref = replay.reference_for(res.rec.path, dict(res.rec.overrides))
    up = replay.u_prev_before_each_row(res.rec, res.decisions)
    best = ref.decide(res.rec.X, res.rec.R, up)
    tau = replay.cost_resolution(res, best["u"])
    scored = ref.evaluate_batch(res.rec.X, res.rec.R, np.array([d.u for d in res.decisions]))
    excess = [k for k in range(eq.n) if eq.regret[k] > 1e-4]
    ties = [k for k in excess if best["status"][k] == 0 and scored["cost"][k] - best["cost"][k] <= tau[k]]
    print(f"\n{example}/{scalar}/{target}: {eq.summary()}; above 1e-4: {excess}")
    assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0, eq.summary()
    assert excess == ties, sorted(set(excess) - set(ties))
    if scalar == "double":
        assert excess == [], eq.summary()
    assert len({d.raw_u for d in res.decisions}) > 10


@pytest.mark.parametrize("example", EXAMPLES)
def test_rv32imafc_float_runs_on_the_fpu_with_fused_multiply_adds(example):
    res = result("rv32imafc", "float", example)
    code = cm.disassemble(res.firmware, f"{example}_step")
    assert "fmadd.s" in code or "fmsub.s" in code or "fnmsub.s" in code, "no fused multiply-add"
    syms = cm.symbols(res.firmware)
    assert not [s for s in syms if re.fullmatch(r"__(add|sub|mul|div)sf3", s)], "soft float in an F build"


# --------------------------------------------------------------------------- measurement

@pytest.mark.parametrize("target", TARGETS)
def test_instruction_count_method_recovers_a_known_step(target):
    res = result(target, "fixed", "ecp220")
    hand, measured = res.known
    assert hand == replay.KNOWN_STEP_INSNS
    reps = max(1, 400000 // hand)
    assert abs(measured - hand) <= res.tick / reps + res.tick / replay.LOOP_REPS + 0.01, (measured, hand)
    if target != "cortex-m0plus":
        assert measured == hand and res.resolution == 0      # minstret: exact
    ins = res.instructions
    assert ins.min() > 0.4 * ins.max()
    print(f"\n{target}: known step {measured:.2f} (hand {hand}), loop {res.loop:.3f}, "
          f"resolution {res.resolution:.2f}")


@pytest.mark.parametrize("target,scalar,example", FIXED, ids=_ids(FIXED))
def test_painted_stack_is_within_the_static_worst_case(target, scalar, example):
    res = result(target, scalar, example)
    worst = cm.worst_stack(res.firmware, f"{example}_step")
    assert worst.unknown == frozenset()
    assert 0 < res.stack.max() <= worst.bytes, (res.stack.max(), worst)


# --------------------------------------------------------------------------- budgets

@pytest.mark.parametrize("case", sorted(BUDGETS, key=str), ids=_ids(sorted(BUDGETS, key=str)))
def test_budget(case):
    target, scalar, example, *extra = case
    res = result(target, scalar, example, *extra)
    insns, flash = BUDGETS[case]
    fp = replay.footprint(res)
    obj = fp.object_size.text + fp.object_size.data
    ins = res.instructions
    print(f"\n{'/'.join(map(str, case))}: instructions median {np.median(ins):,.0f} max {ins.max():,.0f} "
          f"(budget {insns:,}), object {obj:,} B (budget {flash:,}), stack {fp.stack_static} static, "
          f"{fp.stack_measured} painted")
    assert float(ins.max()) <= insns, f"max {ins.max():,.0f} instructions per step"
    assert obj <= flash, f"controller object {obj} bytes"
    assert max(fp.stack_measured, fp.stack_static) <= stack_budget(case)
    # a budget that is far above the count no longer guards anything
    assert ins.max() > insns / 1.10 and obj > flash / 1.10, "budget more than 10 % above the measurement"
    if case in STACK_BUDGETS:
        assert max(fp.stack_measured, fp.stack_static) > STACK_BUDGETS[case] / 1.10


def test_stack_budgets_of_their_own_are_above_the_common_one():
    assert set(STACK_BUDGETS) <= set(BUDGETS)
    assert all(b > STACK_BUDGET for b in STACK_BUDGETS.values())
