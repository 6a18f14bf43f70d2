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
# from creeping back. Van der Pol 17,501 (29,606 before the products narrowed by their high
# word, the cost terms accumulated by SMLAL, the limit flag in APSR.Q and the constraint
# bound kept in a register: 1.99x the float count on the M4F), ECP 11,260 (14,329) and
# 9,323 with fast_math's tanh (1.99x float + fast_math), the cart-pole 27,170 and the
# magnetic suspension 42,082 (a reciprocal per step; it keeps the finest formats).
CORTEXM_BUDGETS = {
    ("cortex-m4f", "float", "vanderpol"): 9_000,
    ("cortex-m4f", "float", "ecp220", FAST_MATH): 5_000,
    ("cortex-m3", "fixed", "vanderpol"): 18_400,
    ("cortex-m3", "fixed", "ecp220"): 11_900,
    ("cortex-m3", "fixed", "ecp220", FAST_MATH): 9_790,
    ("cortex-m3", "fixed", "cartpole"): 28_600,
    ("cortex-m3", "fixed", "maglev"): 44_200,
    # two inputs, a star of 11 + 2 refinement rounds (29 rollouts of 30 steps): measured
    # 57,374 (float) and 1,994,432 (fixed: its four square roots per step dominate) + 5 %
    ("cortex-m4f", "float", "quadtank"): 60_300,
    ("cortex-m3", "fixed", "quadtank"): 2_094_200,
    # ecp220 with a disturbance estimator (host_tests/plants/ecp220_estimator.yaml): the
    # update, the copies of d_hat, one prediction with its tanh and its finite test per
    # step; measured 4,813 (4,717 without the estimator) + 5 %, rounded up to 10
    ("cortex-m4f", "float", "ecp220_estimator", FAST_MATH): 5_060,
    # and in fixed point on the M3: measured 11,425 (11,260 without) + 5 %
    ("cortex-m3", "fixed", "ecp220_estimator"): 12_000,
}
# the M4F float controllers whose step stack test_cortexm_replay.py holds to STACK_BUDGET
CORTEXM_STACK_CASES = (("cortex-m4f", "float", "vanderpol"), ("cortex-m4f", "float", "ecp220", FAST_MATH))

# (target, scalar, example[, overrides]) -> (max instructions per step, controller object
# flash in bytes): measured with arm-none-eabi-gcc 12.2 / riscv64-unknown-elf-gcc 12.2
# -O2 (Debian 12) plus 5 %, rounded up (instructions to 10 below 10,000, else to 100).
# Deterministic: instruction counts under QEMU -icount and object sizes do not depend on
# the machine; a budget that fails means the generated code or the compiler changed.
PROFILE_TARGET_BUDGETS = {
    ("cortex-m0plus", "fixed", "vanderpol"): (141_700, 2_012),
    ("cortex-m0plus", "fixed", "ecp220"): (59_100, 3_911),
    ("cortex-m0plus", "fixed", "heater"): (10_600, 3_327),
    ("cortex-m0plus", "fixed", "quadtank"): (4_508_100, 5_087),
    # the examples of division by signals: the M0+ seeds the reciprocal from a table
    ("cortex-m0plus", "fixed", "cartpole"): (133_000, 4_738),
    ("cortex-m0plus", "fixed", "maglev"): (187_500, 2_970),
    ("rv32imac", "fixed", "cartpole"): (32_200, 2_863),
    ("rv32imac", "fixed", "maglev"): (62_200, 2_027),
    ("rv32imafc", "fixed", "cartpole"): (32_200, 2_863),
    ("rv32imafc", "fixed", "maglev"): (62_200, 2_027),
    ("cortex-m0plus", "float", "vanderpol"): (927_500, 9_497),
    ("cortex-m0plus", "float", "ecp220"): (832_600, 2_680),
    ("cortex-m0plus", "float", "heater"): (77_900, 1_655),
    ("cortex-m0plus", "float", "quadtank"): (3_961_300, 17_363),
    ("cortex-m0plus", "float", "tclab2"): (10_125_900, 18_287),
    ("rv32imac", "fixed", "vanderpol"): (35_400, 1_554),
    ("rv32imac", "fixed", "ecp220"): (16_400, 3_369),
    ("rv32imac", "fixed", "heater"): (4_170, 2_166),
    ("rv32imac", "fixed", "quadtank"): (2_886_100, 4_539),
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
    ("rv32imafc", "fixed", "vanderpol"): (35_400, 1_554),
    ("rv32imafc", "fixed", "ecp220"): (16_400, 3_369),
    ("rv32imafc", "fixed", "heater"): (4_170, 2_166),
    ("rv32imafc", "fixed", "quadtank"): (2_886_100, 4_539),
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
