"""The firmware budgets, in one place: asserted by test_cortexm_replay.py (Cortex-M4F and M3,
the portable C) and test_firmware_replay.py (Cortex-M0+, RV32IMAC, RV32IMAFC, the C
generated for each profile), reported against the measured numbers by bench/footprint.py."""
from __future__ import annotations

FAST_MATH = (("codegen.fast_math", True),)
# every step's stack, painted and static (-fstack-usage), on every target (the exceptions
# are in STACK_BUDGETS)
STACK_BUDGET = 512

# (target, scalar, example[, overrides]) -> max instructions per step of the portable C on
# the QEMU Cortex-M4F and M3 (docs/design.md, Budgets and targets): the two float targets
# the project set itself, and fixed point on the M3 as measured plus 5 %, to keep the counts
# from creeping back: Van der Pol 29,633 (33,537 before proven narrowings floored instead
# of rounding, -13 %, and a limited x1 marked the candidate not feasible, +2 instructions
# a step), ECP 14,520 (15,831; the stage cost's formats also cover the boxes now, which
# proves its narrowings), the cart-pole 29,485 and the magnetic suspension 48,394 (a
# reciprocal per step).
CORTEXM_BUDGETS = {
    ("cortex-m4f", "float", "vanderpol"): 9_000,
    ("cortex-m4f", "float", "ecp220", FAST_MATH): 5_000,
    ("cortex-m3", "fixed", "vanderpol"): 31_200,
    ("cortex-m3", "fixed", "ecp220"): 15_300,
    ("cortex-m3", "fixed", "cartpole"): 31_000,
    ("cortex-m3", "fixed", "maglev"): 50_900,
    # two inputs, a star of 11 + 2 refinement rounds (29 rollouts of 30 steps): measured
    # 57,374 (float) and 2,022,989 (fixed: its four square roots per step dominate) + 5 %
    ("cortex-m4f", "float", "quadtank"): 60_300,
    ("cortex-m3", "fixed", "quadtank"): 2_124_200,
    # ecp220 with a disturbance estimator (host_tests/plants/ecp220_estimator.yaml): the
    # update, the copies of d_hat, one prediction with its tanh and its finite test per
    # step; measured 4,813 (4,717 without the estimator) + 5 %, rounded up to 10
    ("cortex-m4f", "float", "ecp220_estimator", FAST_MATH): 5_060,
    # and in fixed point on the M3: measured 15,971 (15,829 without) + 5 %
    ("cortex-m3", "fixed", "ecp220_estimator"): 16_800,
}
# the M4F float controllers whose step stack test_cortexm_replay.py holds to STACK_BUDGET
CORTEXM_STACK_CASES = (("cortex-m4f", "float", "vanderpol"), ("cortex-m4f", "float", "ecp220", FAST_MATH))

# (target, scalar, example[, overrides]) -> (max instructions per step, controller object
# flash in bytes): measured with arm-none-eabi-gcc 12.2 / riscv64-unknown-elf-gcc 12.2
# -O2 (Debian 12) plus 5 %, rounded up (instructions to 10 below 10,000, else to 100).
# Deterministic: instruction counts under QEMU -icount and object sizes do not depend on
# the machine; a budget that fails means the generated code or the compiler changed.
PROFILE_TARGET_BUDGETS = {
    ("cortex-m0plus", "fixed", "vanderpol"): (155_100, 1_991),
    ("cortex-m0plus", "fixed", "ecp220"): (62_400, 3_902),
    ("cortex-m0plus", "fixed", "heater"): (11_100, 3_394),
    ("cortex-m0plus", "fixed", "quadtank"): (4_597_100, 4_969),
    # the examples of division by signals: the M0+ seeds the reciprocal from a table
    ("cortex-m0plus", "fixed", "cartpole"): (133_200, 4_776),
    ("cortex-m0plus", "fixed", "maglev"): (186_000, 2_940),
    ("rv32imac", "fixed", "cartpole"): (36_000, 2_985),
    ("rv32imac", "fixed", "maglev"): (64_500, 1_995),
    ("rv32imafc", "fixed", "cartpole"): (36_000, 2_985),
    ("rv32imafc", "fixed", "maglev"): (64_500, 1_995),
    ("cortex-m0plus", "float", "vanderpol"): (927_500, 9_497),
    ("cortex-m0plus", "float", "ecp220"): (832_600, 2_680),
    ("cortex-m0plus", "float", "heater"): (77_900, 1_655),
    ("cortex-m0plus", "float", "quadtank"): (3_961_300, 17_363),
    ("cortex-m0plus", "float", "tclab2"): (10_125_900, 18_287),
    ("rv32imac", "fixed", "vanderpol"): (45_800, 1_548),
    ("rv32imac", "fixed", "ecp220"): (19_200, 3_367),
    ("rv32imac", "fixed", "heater"): (4_630, 2_453),
    ("rv32imac", "fixed", "quadtank"): (2_889_900, 4_513),
    ("rv32imac", "float", "vanderpol"): (900_100, 14_073),
    ("rv32imac", "float", "ecp220"): (742_700, 3_852),
    ("rv32imac", "float", "heater"): (76_000, 2_432),
    ("rv32imac", "float", "quadtank"): (3_805_500, 25_257),
    ("rv32imac", "float", "tclab2"): (9_549_300, 26_820),
    ("rv32imafc", "float", "vanderpol"): (9_890, 4_322),
    ("rv32imafc", "float", "ecp220"): (23_400, 1_886),
    ("rv32imafc", "float", "heater"): (1_120, 1_210),
    ("rv32imafc", "float", "ecp220", FAST_MATH): (4_700, 2_275),
    ("rv32imafc", "float", "quadtank"): (49_200, 8_970),
    ("rv32imafc", "float", "tclab2"): (69_500, 7_453),
    ("rv32imafc", "fixed", "vanderpol"): (45_800, 1_548),
    ("rv32imafc", "fixed", "ecp220"): (19_200, 3_367),
    ("rv32imafc", "fixed", "heater"): (4_630, 2_453),
    ("rv32imafc", "fixed", "quadtank"): (2_889_900, 4_513),
    ("rv32imafc", "double", "vanderpol"): (1_617_400, 21_998),
    ("rv32imafc", "double", "ecp220"): (1_322_900, 5_771),
    ("rv32imafc", "double", "heater"): (129_200, 3_482),
    ("rv32imafc", "double", "quadtank"): (7_478_600, 37_964),
    ("rv32imafc", "double", "tclab2"): (17_934_400, 41_788),
}

# Steps that need more stack than STACK_BUDGET, with a budget of their own (measured + 5 %,
# rounded up to 8 bytes). None today: the several-input examples needed more while the
# refinement rounds kept the inputs of every candidate evaluated (NROLLOUTS x NU reals) on
# the stack (budgets of 560-1,424 bytes then); they are in the controller struct now and
# these steps measure 80-492 bytes.
STACK_BUDGETS: dict = {}


def stack_budget(case) -> int:
    """The step stack budget of a (target, scalar, example[, overrides]) case."""
    return STACK_BUDGETS.get(case, STACK_BUDGET)
