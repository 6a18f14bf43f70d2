"""Cortex-M platform layer: boot, exit status, FPU, faults and the instruction counter.

Runs the test firmwares of host_tests/cortexm_fw/ on QEMU mps2-an386 (Cortex-M4F) and
mps2-an385 (Cortex-M3). A missing toolchain or QEMU makes these tests fail (via
cortexm.require_tools), never skip: CI must notice.
"""
from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from harness import cortexm as cm
from harness.paths import HOST_TESTS, TARGETS

FW = HOST_TESTS / "cortexm_fw"
QEMU_TARGETS = ["cortex-m4f", "cortex-m3"]
TICK = 40  # instructions per SysTick tick: 25 MHz SYSCLK, 1 instruction = 1 ns


def test_toolchain_and_qemu_are_installed():
    tools = cm.require_tools()
    assert set(tools) == set(cm.TOOLS)


# --------------------------------------------------------------------------- boot, exit

def _hello(tgt: str, code: int | None = None) -> cm.Firmware:
    defines = {"FW_TARGET": f'"{tgt}"'}
    name = "hello"
    if code is not None:
        defines["EXIT_CODE"] = code
        name = f"hello_exit{code}"
    return cm.build_firmware(tgt, [FW / "hello.c"], name, defines=defines)


@pytest.mark.parametrize("tgt", QEMU_TARGETS)
def test_hello_boots_and_exits_zero(tgt):
    fw = _hello(tgt)
    status, output = cm.run_qemu(fw, timeout=30)
    assert status == 0, output
    # Exact text: proves .rodata/.data are in place and the formatting helpers are right
    # at the extremes (a wrong .data copy or a broken divider shows up here).
    assert output == (
        f"hello from {tgt}\n"
        "u32 4294967295 i32 -2147483648 u64 18446744073709551615 "
        "i64 -9223372036854775808 hex32 deadbeef hex64 0123456789abcdef zero 0\n")


@pytest.mark.parametrize("tgt", QEMU_TARGETS)
@pytest.mark.parametrize("code", [1, 42, 255])
def test_nonzero_exit_status_propagates(tgt, code):
    status, output = cm.run_qemu(_hello(tgt, code), timeout=30)
    assert status == code
    assert output.startswith(f"hello from {tgt}\n")


@pytest.mark.parametrize("tgt", QEMU_TARGETS)
def test_vector_table_and_memory_map(tgt):
    fw = _hello(tgt)
    syms = cm.symbols(fw)
    # The core boots from address 0 on both mps2 machines; data and stack live in SSRAM2/3.
    assert syms["cm_vector_table"][0] == 0x00000000
    assert 0x20000000 <= syms["__stack_top"][0] <= 0x20400000
    assert syms["__data_load__"][0] < 0x00400000
    assert cm.size(fw).flash < fw.target.flash_bytes
    # 16 system entries + 32 external interrupts, 4 bytes each.
    assert cm.section_sizes(fw)[".isr_vector"] == (16 + 32) * 4


# --------------------------------------------------------------------------- floating point

def _expected_fpu_bits() -> dict[str, str]:
    """fpu.c's computation in IEEE binary32, each operation rounded as the C code does."""
    f = np.float32
    a, b, n = f(2.0), f(0.1), 1000
    x = a
    for _ in range(6):
        x = f(f(0.5) * f(x + f(a / x)))
    s = f(0.0)
    for i in range(1, n + 1):
        s = f(s + f(b / f(i)))
    p = f(f(x * s) - b)
    q = int(f(p * f(1000.0)))  # C float -> int32 truncates toward zero
    hexbits = lambda v: format(int(np.array(v, dtype=np.float32).view(np.uint32)), "08x")
    return {"sqrt": hexbits(x), "sum": hexbits(s), "prod": hexbits(p), "trunc": str(q)}


def _parse_kv(output: str) -> dict[str, str]:
    return dict(line.split(" ", 1) for line in output.strip().splitlines())


def _readelf_attributes(elf) -> str:
    return subprocess.run(["arm-none-eabi-readelf", "-A", str(elf)], check=True,
                          capture_output=True, text=True).stdout


def test_m4f_float_runs_on_the_fpu_with_hard_float_abi():
    fw = cm.build_firmware("cortex-m4f", [FW / "fpu.c"], "fpu")
    status, output = cm.run_qemu(fw, timeout=30)
    assert status == 0, output
    assert _parse_kv(output) == _expected_fpu_bits()
    soft_helpers = sorted(s for s in cm.symbols(fw) if s.startswith("__aeabi_f"))
    assert soft_helpers == [], f"soft-float helpers linked on the M4F: {soft_helpers}"
    main = cm.disassemble(fw, "main")
    for insn in ("vdiv.f32", "vadd.f32", "vmul.f32", "vcvt.f32.u32"):
        assert insn in main, f"{insn} not in main's code: float math is not on the FPU"
    attrs = _readelf_attributes(fw.elf)
    assert "Tag_ABI_VFP_args: VFP registers" in attrs  # hard-float calling convention
    assert "Tag_FP_arch: VFPv4-D16" in attrs


def test_m3_soft_float_gives_the_same_bits():
    fw = cm.build_firmware("cortex-m3", [FW / "fpu.c"], "fpu")
    status, output = cm.run_qemu(fw, timeout=30)
    assert status == 0, output
    assert _parse_kv(output) == _expected_fpu_bits()
    syms = cm.symbols(fw)
    for helper in ("__aeabi_fadd", "__aeabi_fmul", "__aeabi_fdiv", "__aeabi_ui2f"):
        assert helper in syms, f"{helper} missing: the M3 build is not soft float"
    fp_insns = re.findall(r"^\s+[0-9a-f]+:\s+(v[a-z]+\.\S+)", cm.disassemble(fw), re.M)
    assert fp_insns == [], f"FP instructions in an M3 image: {sorted(set(fp_insns))[:5]}"
    assert "Tag_ABI_VFP_args" not in _readelf_attributes(fw.elf)


# --------------------------------------------------------------------------- faults

CFSR_UNDEFINSTR = 1 << 16
CFSR_DIVBYZERO = 1 << 25
CFSR_PRECISERR = 1 << 9
CFSR_BFARVALID = 1 << 15
CFSR_STKERR = 1 << 12
HFSR_FORCED = 1 << 30

# kind -> (exit status, headline, CFSR bits that must be set, stacked pc readable)
FAULTS = {
    1: (131, "HardFault (exception 3)", CFSR_UNDEFINSTR, True),
    2: (131, "HardFault (exception 3)", CFSR_DIVBYZERO, True),
    3: (131, "HardFault (exception 3)", CFSR_PRECISERR | CFSR_BFARVALID, True),
    4: (131, "HardFault (exception 3)", CFSR_STKERR, False),
    5: (128 + 16 + 5, "IRQ5 (exception 21)", 0, True),
}


@pytest.mark.parametrize("tgt", QEMU_TARGETS)
@pytest.mark.parametrize("kind", sorted(FAULTS))
def test_fault_is_reported_and_exits_nonzero(tgt, kind):
    status_want, headline, cfsr_bits, frame_ok = FAULTS[kind]
    fw = cm.build_firmware(tgt, [FW / "fault.c"], f"fault{kind}",
                           defines={"FAULT_KIND": kind})
    status, output = cm.run_qemu(fw, timeout=30)  # a hang would raise QemuTimeout
    assert status == status_want, output
    assert output.startswith("before fault\n")
    assert "not reached" not in output
    assert f"*** FAULT: {headline}" in output
    fields = {k: int(v, 16) for k, v in re.findall(r"(\w+)=0x([0-9a-f]{8})", output)}
    assert fields["cfsr"] & cfsr_bits == cfsr_bits, output
    if kind <= 4:
        assert fields["hfsr"] & HFSR_FORCED, output  # escalated from a disabled handler
    if kind == 3:
        assert fields["bfar"] == 0x30000000
    if frame_ok:
        addr, length, _ = cm.symbols(fw)["fault_here"]
        assert addr <= fields["pc"] < addr + length, "stacked pc is not in fault_here"
    else:
        assert "exception frame not readable" in output


def test_qemu_timeout_is_reported_not_hung(tmp_path):
    # A firmware that never exits must come back as QemuTimeout within the timeout.
    src = tmp_path / "spin.c"
    src.write_text("int main(void);\nint main(void)\n{\n    for (;;) {\n    }\n}\n")
    fw = cm.build_firmware("cortex-m3", [src], "spin")
    with pytest.raises(cm.QemuTimeout):
        cm.run_qemu(fw, timeout=2)


# --------------------------------------------------------------------------- counter

# Hand counts of calib_loops.S: (instructions per iteration, fixed instructions).
LOOPS = {"alu": (4, 1), "mem": (10, 4), "fpu": (5, 3)}


def _overhead_constant() -> int:
    text = (TARGETS / "cortex-m-common" / "cm_counter.h").read_text()
    return int(re.search(r"#define CM_COUNTER_OVERHEAD (\d+)u", text).group(1))


@pytest.fixture(scope="module", params=QEMU_TARGETS)
def calibration(request):
    tgt = request.param
    fw = cm.build_firmware(tgt, [FW / "calib.c", FW / "calib_loops.S"], "calib")
    status, output = cm.run_qemu(fw, timeout=120)
    assert status == 0, output
    loops, reps, masked, pairs = {}, {}, None, None
    for line in output.splitlines():
        f = line.split()
        if f[0] == "loop":
            loops.setdefault(f[1], []).append((int(f[2]), int(f[3])))
        elif f[0] == "rep":
            reps[f[1]] = (int(f[2]), int(f[3]), int(f[4]))
        elif f[0] == "masked":
            masked = (int(f[2]), int(f[3]))
        elif f[0] == "pairs":
            pairs = tuple(int(v) for v in f[1:])
    return tgt, loops, reps, masked, pairs


def test_counter_overhead_matches_documented_value(calibration):
    tgt, _, _, _, (count, total, zero, one) = calibration
    # Two back-to-back readings are less than one tick apart: each difference is 0 or 40.
    assert zero + one == count
    mean = total / count
    print(f"{tgt}: back-to-back readings {mean:.2f} instructions on average "
          f"over {count} pairs (documented {_overhead_constant()})")
    # 4000 pairs at pseudo-random phases: standard error about 0.25 instruction.
    assert abs(mean - _overhead_constant()) < 1.5


def test_counter_is_linear_with_40_instructions_per_tick(calibration):
    tgt, loops, _, _, _ = calibration
    expected_kinds = {"alu", "mem", "fpu"} if tgt == "cortex-m4f" else {"alu", "mem"}
    assert set(loops) == expected_kinds
    overhead = _overhead_constant()
    for kind, samples in loops.items():
        per_iter, fixed = LOOPS[kind]
        n = np.array([s[0] for s in samples], dtype=float)
        m = np.array([s[1] for s in samples], dtype=float)
        assert n.max() >= 1e7 and len(samples) >= 10
        slope, intercept = np.polyfit(n, m, 1)
        print(f"{tgt} {kind}: slope {slope:.7f} (hand count {per_iter}), "
              f"intercept {intercept:.1f}")
        # A wrong tick length (e.g. the 1 MHz reference clock: 1000 per tick) or a lost
        # wrap would be off by orders of magnitude; quantisation alone allows 80 / max(n).
        assert abs(slope - per_iter) < 80 / n.max() + 1e-9
        # Every single span is within one tick of hand count + counter overhead + the
        # argument set-up and call (1..3 instructions).
        residual = m - per_iter * n - fixed - overhead
        assert residual.min() > -40 and residual.max() < 40 + 3, (kind, residual)
        # Multiples of the tick, as they must be.
        assert all(int(v) % TICK == 0 for v in m)


def test_counter_extends_past_the_24_bit_systick(calibration):
    tgt, loops, _, (n_masked, m_masked), _ = calibration
    per_iter, fixed = LOOPS["alu"]
    wrap = TICK << 24
    n_long, m_long = max(loops["alu"])
    assert per_iter * n_long > 2 * wrap  # two wraps taken by the interrupt
    assert abs(m_long - per_iter * n_long - fixed - _overhead_constant()) < 40 + 3
    # One wrap while interrupts were masked: counted from the pending bit, not lost.
    assert wrap < per_iter * n_masked < 2 * wrap
    assert abs(m_masked - per_iter * n_masked - fixed - _overhead_constant()) < 40 + 3
    # ...and not counted twice once the interrupt is taken: the short loop measured right
    # after is still right (it would be 671 M too long otherwise).
    short = [m for n, m in loops["alu"] if n == 1000]
    assert len(short) == 2 and all(abs(m - 4001 - _overhead_constant()) < 43 for m in short)


def test_repetitions_resolve_below_one_tick(calibration):
    tgt, _, reps, _, _ = calibration
    overhead = _overhead_constant()
    for kind, (n, count, m) in reps.items():
        per_iter, fixed = LOOPS[kind]
        per_call = (m - overhead) / count
        body = per_iter * n + fixed
        print(f"{tgt} {kind}: {per_call:.3f} instructions per call of a {body}-instruction "
              f"function ({count} calls in one span)")
        # Call overhead in the loop (argument, bl, counter, compare, branch) is 3..6
        # instructions; the span's quantisation contributes at most 40 / count.
        assert body + 3 <= per_call <= body + 6 + 40 / count


# --------------------------------------------------------------------------- footprint helpers

CHAIN_C = """
#include <stdint.h>
__attribute__((noinline)) uint32_t leaf(uint32_t i);
__attribute__((noinline)) uint32_t mid(uint32_t i);
__attribute__((noinline)) uint32_t top(uint32_t i);
__attribute__((noinline)) uint32_t spin(uint32_t i);
uint32_t leaf(uint32_t i)
{
    volatile uint32_t buf[32];
    for (uint32_t k = 0u; k < 32u; k++) {
        buf[k] = k * i;
    }
    return buf[i & 31u];
}
uint32_t mid(uint32_t i)
{
    volatile uint32_t buf[8];
    for (uint32_t k = 0u; k < 8u; k++) {
        buf[k] = leaf(i + k);
    }
    return buf[i & 7u];
}
uint32_t top(uint32_t i)
{
    return mid(i) + leaf(i);
}
uint32_t spin(uint32_t i)
{
    return i == 0u ? 0u : spin(i - 1u) + 1u;
}
int main(void);
int main(void)
{
    return (int)((top(3u) + spin(2u)) & 127u);
}
"""


def test_stack_usage_and_worst_call_chain(tmp_path):
    src = tmp_path / "chain.c"
    src.write_text(CHAIN_C)
    # -fno-optimize-sibling-calls keeps spin() truly recursive at -O2.
    fw = cm.build_firmware("cortex-m3", [src], "chain", cflags=["-fno-optimize-sibling-calls"])
    su = {e.function: e for e in cm.parse_stack_usage(fw) if e.file.endswith("chain.c")}
    assert {"leaf", "mid", "top", "main"} <= set(su)
    assert su["leaf"].bytes >= 32 * 4 and su["mid"].bytes >= 8 * 4
    assert all(e.bounded and e.qualifier == "static" for e in su.values())
    worst = cm.worst_stack(fw, "top")
    assert worst.path == ("top", "mid", "leaf")
    assert worst.bytes == su["top"].bytes + su["mid"].bytes + su["leaf"].bytes
    assert worst.unknown == frozenset()
    with pytest.raises(ValueError, match="recursion"):
        cm.worst_stack(fw, "main")
    # Footprint of one object (what the footprint report does for a controller object).
    (obj,) = fw.user_objects
    assert cm.size(obj).text > 0 and cm.size(obj).data == 0
    # And it runs: the same arithmetic in Python.
    leaf = lambda i: (i & 31) * i
    mid = lambda i: [leaf(i + k) for k in range(8)][i & 7]
    status, _ = cm.run_qemu(fw, timeout=30)
    assert status == (mid(3) + leaf(3) + 2) & 127
