"""The ECP 220 app, driver and plant emulator over real Linux SocketCAN: Debian's kernel in
QEMU with vcan0 (harness/ecp_rig.py). One boot runs every scenario; the tests read its log.

If the rig cannot boot, every test here fails with the rig's error: nothing is skipped."""
import json
import math
import re
import subprocess

import pytest
import yaml

from harness.ecp_build import OUT, build_binaries, e2e_params
from harness.ecp_rig import Rig, RigError
from harness.paths import EXAMPLES

PERIOD_S = 0.01
TICK_S = 0.001
RESUME_FRAMES = 20
WATCHDOG_S = 0.050
STALL_US = 10_000        # a tick that ran this late after its release: the VM was not running
COUNTS_PER_REV = 16384
ENC_RES = 2 * math.pi / COUNTS_PER_REV
POISON_COUNTS = 1_000_000_000   # ecp220_inject.c
MAX_DELTA, RESYNC_FRAMES = e2e_params()
# |x2| <= 5 rad/s holds for the controller's model; the plant's velocity may exceed it by what
# the controller cannot see: the DSP's 5 ms encoder difference quantises velocity to
# ENC_RES / 5 ms = 0.077 rad/s and lags it by ~2.5 ms (0.02 rad/s at the peak acceleration
# (4 k1 - tau_c) / J2 = 8.4 rad/s^2). The margin covers both with some room.
X2_MAX = 5.0
X2_MARGIN = 0.15
REPORT = OUT / "rig" / "report.json"


def example():
    spec = yaml.safe_load((EXAMPLES / "ecp220.yaml").read_text())
    sim = spec["simulation"]
    ref = ";".join(f"{t},{r[0]},{r[1]}" for t, r in sim["reference"])
    steps = int(round(sim["duration"] / spec["sample_time"]))
    assert abs(spec["sample_time"] - PERIOD_S) < 1e-12, "the app runs at 100 Hz"
    return ref, steps, sim["x0"]


REF, STEPS, X0 = example()
X0_ARG = f"{X0[0]},{X0[1]}"

# Model mismatch the emulator adds for the offset runs (its --inertia-scale, --extra-coulomb):
# 20 % more inertia and 0.02 N m more Coulomb friction, as host_tests/plants/ecp220_mismatch.yaml,
# whose reference steps they share. The segments are 12 s, not that file's 4 s: against static
# friction a Command that comes one period late just as the load breaks away can leave it a few
# counts past the reference, and the estimator walks it back through the friction band at about
# 1 mA per step. Replayed offline (ecp220_sim --skip, one skipped period at every second step),
# the load is within a count 2.6 to 2.9 s after each step without a skip and at worst 8.6 s
# after it with one; 4 s segments ended more than a count off for 10 of 1,200 positions.
MISMATCH = "--inertia-scale 1.2 --extra-coulomb 0.02"
OFFSET_SEGMENT_S = 12.0
OFFSET_ENDS = tuple(OFFSET_SEGMENT_S * (i + 1) for i in range(3))
OFFSET_REF = ";".join(f"{t - OFFSET_SEGMENT_S},{r},0.0" for t, r in zip(OFFSET_ENDS, (2.0, -1.0, 1.0)))
OFFSET_STEPS = int(round(OFFSET_ENDS[-1] / PERIOD_S))
OFFSET_WINDOW_S = 0.5

# Waits until a program has opened its socket (it prints START right after binding).
WAIT_START = 'i=0; while ! grep -q " START " {log} 2>/dev/null; do usleep 5000; ' \
             'i=$((i+1)); [ $i -gt 1000 ] && echo "{log}: no START" && exit 1; done'

SECTIONS = {
    # Lock-step: controller first (it must be bound before the first State goes out).
    "lockstep": f"""
ecp220_ctl --lockstep --steps {STEPS} --ref '{REF}' > ctl.log 2>&1 &
C=$!
{WAIT_START.format(log='ctl.log')}
ecp220_plant --lockstep --steps {STEPS} --x0 {X0_ARG} > plant.log 2>&1
echo "plant rc=$?"
wait $C
echo "ctl rc=$?"
""",
    # Real time, 100 Hz for 6 s of control against the 1 kHz emulator.
    "realtime": f"""
ecp220_plant --duration 7.5 --x0 {X0_ARG} > plant.log 2>&1 &
P=$!
{WAIT_START.format(log='plant.log')}
ecp220_ctl --duration 6.5 --ref '{REF}' --resume-frames {RESUME_FRAMES} > ctl.log 2>&1
echo "ctl rc=$?"
kill -TERM $P; wait $P
echo "plant rc=$?"
""",
    # Faults: the emulator goes silent (plant1 stops publishing at 1.0 s and exits at 1.6 s),
    # restarts (plant2), and while the loop runs again an injector sends frames that must all
    # be rejected.
    "faults": f"""
ecp220_ctl --duration 5.0 --ref '{REF}' --resume-frames {RESUME_FRAMES} > ctl.log 2>&1 &
C=$!
{WAIT_START.format(log='ctl.log')}
ecp220_plant --duration 1.6 --silent-at 1.0 > plant1.log 2>&1
echo "plant1 rc=$?"
sleep 0.3
ecp220_plant --duration 10 > plant2.log 2>&1 &
P=$!
sleep 1.0
ecp220_inject --count 5 > inject.log 2>&1
echo "inject rc=$?"
wait $C
echo "ctl rc=$?"
kill -TERM $P; wait $P
echo "plant2 rc=$?"
""",
    # Offset-free tracking in real time: the mismatched emulator under the controller
    # without and with the disturbance estimator (ecp220_ctl_est), 36 s each at 100 Hz.
    "offset": "".join(f"""
ecp220_plant --duration {OFFSET_ENDS[-1] + 1.5} --x0 0,0 {MISMATCH} > plant_{tag}.log 2>&1 &
P=$!
{WAIT_START.format(log=f'plant_{tag}.log')}
{ctl} --duration {OFFSET_ENDS[-1] + 0.2} --ref '{OFFSET_REF}' --resume-frames {RESUME_FRAMES} > ctl_{tag}.log 2>&1
echo "ctl_{tag} rc=$?"
kill -TERM $P; wait $P
echo "plant_{tag} rc=$?"
""" for tag, ctl in (("plain", "ecp220_ctl"), ("est", "ecp220_ctl_est"))),
    # The controller dies (SIGKILL) while it drives the plant.
    "crash": f"""
ecp220_plant --duration 3.0 > plant.log 2>&1 &
P=$!
{WAIT_START.format(log='plant.log')}
ecp220_ctl --duration 10 --ref '0,8,0' --resume-frames {RESUME_FRAMES} > ctl.log 2>&1 &
C=$!
sleep 1.5
kill -KILL $C
echo "killed ctl at $(cut -d' ' -f1 /proc/uptime)"
wait $P
echo "plant rc=$?"
""",
}


def kv(line: str) -> dict:
    return dict(tok.split("=", 1) for tok in line.split() if "=" in tok)


def ints(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        try:
            out[k] = int(v)
        except ValueError:
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
    return out


def one(lines, what):
    assert len(lines) == 1, f"expected one {what} line, got {len(lines)}: {lines[:3]}"
    return ints(kv(lines[0]))


def steps(section, fname, prefix):
    return [ints(kv(l)) for l in section.lines(fname, prefix + " STEP ")]


def save_report(key, value):
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    data = json.loads(REPORT.read_text()) if REPORT.exists() else {}
    data[key] = value
    REPORT.write_text(json.dumps(data, indent=2, sort_keys=True))
    print(f"\n[ecp220 rig] {key}: {json.dumps(value, sort_keys=True)}")


def keep_section(s, name):
    """Write a section's files under the rig's build tree: for a failure that one boot in
    many shows, its per-step logs are the only record of what the loop did."""
    out = OUT / "rig" / name
    out.mkdir(parents=True, exist_ok=True)
    for file, text in s.files.items():
        (out / file).write_text(text)
    return out


@pytest.fixture(scope="module")
def boot():
    try:
        rig = Rig()
        b = rig.run(SECTIONS, timeout=420.0)
    except RigError as e:
        pytest.fail(f"ECP 220 rig: {e}", pytrace=False)
    save_report("boot", {"accel": b.accel, "boot_to_ready_s": round(b.boot_s, 2),
                         "guest_uptime_at_ready_s": b.guest_uptime_s,
                         "total_vm_s": round(b.total_s, 2)})
    return b


def section(boot, name):
    s = boot.sections[name]
    assert s.rc == 0, f"section {name} failed (rc {s.rc}):\n{s.files.get('_shell.log', '')}"
    return s


@pytest.fixture(scope="module")
def offline():
    sim = build_binaries()["ecp220_sim"]
    proc = subprocess.run([str(sim), "--steps", str(STEPS), "--ref", REF, "--x0", X0_ARG],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    plant = [ints(kv(l)) for l in lines if l.startswith("PLANT STEP ")]
    ctl = [ints(kv(l)) for l in lines if l.startswith("CTL STEP ")]
    assert len(plant) == len(ctl) == STEPS
    return plant, ctl


def test_rig_boots_debian_kernel_with_vcan(boot):
    assert boot.boot_s > 0
    assert "RIG READY" in boot.data
    assert re.search(r"kernel=\d+\.\d+\.\d+-\d+-amd64", boot.data), "not a Debian kernel"


def test_lockstep_closed_loop_equals_offline_simulation(boot, offline):
    s = section(boot, "lockstep")
    assert "plant rc=0" in s.files["_shell.log"] and "ctl rc=0" in s.files["_shell.log"], \
        s.files["_shell.log"]
    plant = steps(s, "plant.log", "PLANT")
    ctl = steps(s, "ctl.log", "CTL")
    assert len(plant) == STEPS and len(ctl) == STEPS, (len(plant), len(ctl))
    sim_plant, sim_ctl = offline

    count_err = max(abs(a["counts"] - b["counts"]) for a, b in zip(plant, sim_plant))
    theta_err = max(abs(a["theta"] - b["theta"]) for a, b in zip(plant, sim_plant))
    current_err = max(abs(a["i_ma"] - b["i_ma"]) for a, b in zip(ctl, sim_ctl))
    x2_peak = max(abs(p["omega"]) for p in plant)
    # What the controller saw over CAN is what the plant published.
    assert [c["counts"] for c in ctl] == [p["counts"] for p in plant]
    assert [c["vel_raw"] for c in ctl] == [p["vel_raw"] for p in plant]
    statuses = {c["status"] for c in ctl}
    save_report("lockstep", {"steps": STEPS, "max_count_error_vs_offline": count_err,
                             "max_theta_error_vs_offline_rad": theta_err,
                             "max_current_error_vs_offline_mA": current_err,
                             "peak_abs_x2_rad_s": round(x2_peak, 4),
                             "statuses": sorted(statuses)})
    assert count_err <= 1, f"rig and offline trajectories differ by {count_err} counts"
    assert theta_err <= ENC_RES, f"rig and offline angles differ by {theta_err} rad"
    assert x2_peak <= X2_MAX + X2_MARGIN, f"|x2| peaked at {x2_peak} rad/s"
    # The loop tracks: after each reference step the load settles near the new set-point
    # (static friction leaves a small offset, the real model mismatch the rig is for).
    ref = [(t, r[0]) for t, r in yaml.safe_load((EXAMPLES / "ecp220.yaml").read_text())
           ["simulation"]["reference"]]
    for i, (t, r1) in enumerate(ref):
        t_end = ref[i + 1][0] if i + 1 < len(ref) else STEPS * PERIOD_S
        k = int(round(t_end / PERIOD_S)) - 1
        assert abs(plant[k]["theta"] - r1) < 0.1, (t, r1, plant[k]["theta"])


def test_realtime_100hz_latency_and_deadlines(boot):
    s = section(boot, "realtime")
    assert "ctl rc=0" in s.files["_shell.log"], s.files["_shell.log"]
    summ = one(s.lines("ctl.log", "CTL SUMMARY"), "CTL SUMMARY")
    rt = one(s.lines("ctl.log", "CTL RT"), "CTL RT")
    periods = summ["periods"] + summ["skipped_periods"]
    save_report("realtime", {k: summ[k] for k in (
        "periods", "deadline_misses", "skipped_periods", "lat_p50_us", "lat_p99_us",
        "lat_max_us", "wake_p50_us", "wake_p99_us", "wake_max_us", "safe_entries")}
        | {"sched_fifo": rt["sched_fifo"], "mlockall": rt["mlockall"], "accel": boot.accel})
    assert periods >= 5.0 / PERIOD_S, f"only {periods} periods ran"
    # Loose sanity bounds only: the figures are reported, they depend on the host.
    assert summ["lat_p50_us"] < PERIOD_S * 1e6 / 2
    assert summ["deadline_misses"] < 0.2 * periods
    assert summ["status_ok"] + summ["status_infeasible"] > 0.8 * periods
    # The controller really drove the plant: it moved towards the first reference.
    plant = steps(s, "plant.log", "PLANT")
    assert max(p["theta"] for p in plant) > 4.0


def fault_events(s):
    """The safe-state entry the silence caused, the resume after the restart, and any other
    entries. Those others are tolerated only where a plant really stopped publishing for a
    period or more (a stalled VM): the safe state is then the right answer, not a bug."""
    silent = one(s.lines("plant1.log", "PLANT SILENT"), "PLANT SILENT")
    start2 = one(s.lines("plant2.log", "PLANT START"), "plant2 START")
    enters = [ints(kv(l)) for l in s.lines("ctl.log", "CTL SAFE_ENTER")]
    resumes = [ints(kv(l)) for l in s.lines("ctl.log", "CTL RESUME")]
    caused = [e for e in enters if silent["t_us"] - 3 * PERIOD_S * 1e6 < e["release_us"]
              and e["t_us"] < start2["t_us"]]
    other = [e for e in enters if e not in caused]
    if other:
        gaps = [one(s.lines(f, "PLANT RTSUMMARY"), f)["max_state_gap_us"]
                for f in ("plant1.log", "plant2.log")]
        assert max(gaps) >= PERIOD_S * 1e6, (
            f"safe-state entries {other} without any plant stall (max State gaps {gaps} us)")
    after = [r for r in resumes if r["t_us"] > start2["t_us"]]
    return silent, start2, caused, other, after


def test_emulator_silent_enters_safe_state_within_two_periods(boot):
    s = section(boot, "faults")
    silent, _, caused, other, _ = fault_events(s)
    assert len(caused) == 1, caused
    e = caused[0]
    # The rule itself: the second consecutive period without a valid State.
    assert e["k"] - e["last_valid_k"] == 2, e
    delay = (e["t_us"] - silent["last_state_t_us"]) * 1e-6
    sched = (e["release_us"] - silent["last_state_t_us"]) * 1e-6
    # How long the plant's last State sat in the controller's socket before it was drained.
    waited = (e["last_valid_t_us"] - silent["last_state_t_us"]) * 1e-6
    save_report("safe_state", {"last_state_to_safe_ms": round(delay * 1e3, 2),
                               "last_state_to_safe_release_ms": round(sched * 1e3, 2),
                               "last_state_waited_ms": round(waited * 1e3, 2),
                               "entries_from_vm_stalls": len(other)})
    # The controller's side, exact whatever the scheduling: the last valid State was drained
    # after release k-2 (the drain follows the sleep), and the safe state begins at release k.
    assert e["release_us"] - e["last_valid_t_us"] <= 2 * PERIOD_S * 1e6, e
    # Before that the frame waited in the socket for the next drain: at most a period plus
    # the wake-up latency on a quiet host (9.5 ms measured), longer when a loaded 2-core host
    # stalls the VM: a 3-period bound from the plant's send failed 1 run in 10 that way
    # (50 ms from send to the safe release). A frame left undrained for 0.1 s would be a
    # receive-path bug, not scheduling.
    assert 0 <= waited <= 0.1, waited
    # The wall clock adds release k's wake-up latency; only a loose bound on it.
    assert delay <= 2 * PERIOD_S + waited + 0.050, (delay, waited)
    # The plant saw it: from shortly after the silence on, Commands carry Enable off.
    after = [r for r in steps(s, "plant1.log", "PLANT")
             if r["t_us"] > e["t_us"] + 5000]
    assert after, "plant1 logged nothing after the safe state began"
    assert all(r["enable"] == 0 and r["i_ma"] == 0 for r in after), after[:3]


def test_emulator_restart_resumes_after_valid_frames(boot):
    s = section(boot, "faults")
    _, start2, caused, other, after = fault_events(s)
    assert after, "the controller never resumed after the plant restarted"
    r = after[0]
    assert r["valid_frames"] >= RESUME_FRAMES
    # K frames at 1 kHz cannot have arrived sooner than (K - 1) ms after the restart.
    assert (r["t_us"] - start2["t_us"]) * 1e-6 >= (RESUME_FRAMES - 1) * TICK_S
    recs = steps(s, "ctl.log", "CTL")
    by_k = {x["k"]: x for x in recs}
    assert by_k[r["k"]]["safe"] == 0 and by_k[r["k"] - 1]["safe"] == 1
    # Every transition out of the safe state happened with K consecutive valid frames.
    for x in recs:
        if by_k.get(x["k"] + 1) and x["safe"] == 1 and by_k[x["k"] + 1]["safe"] == 0:
            assert by_k[x["k"] + 1]["streak"] >= RESUME_FRAMES
    summ = one(s.lines("ctl.log", "CTL SUMMARY"), "CTL SUMMARY")
    assert summ["safe_entries"] == len(caused) + len(other), summ
    assert summ["resumes"] == summ["safe_entries"], summ
    save_report("restart", {"restart_to_resume_ms": round((r["t_us"] - start2["t_us"]) / 1e3, 2),
                            "valid_frames_at_resume": r["valid_frames"]})
    # And it controls again: plant2 got enabled Commands after the resume.
    p2 = steps(s, "plant2.log", "PLANT")
    assert any(p["enable"] == 1 and p["t_us"] > r["t_us"] for p in p2)


def test_bad_frames_rejected_counted_never_used(boot):
    s = section(boot, "faults")
    assert "inject rc=0" in s.files["_shell.log"], s.files
    sent = one(s.lines("inject.log", "INJ SENT"), "INJ SENT")
    can = one(s.lines("ctl.log", "CTL CAN"), "CTL CAN")
    summ = one(s.lines("ctl.log", "CTL SUMMARY"), "CTL SUMMARY")
    save_report("rejections", {"sent": sent, "controller": {
        k: v for k, v in can.items()
        if k.startswith(("rej", "err")) or k in ("lost_frames", "resyncs")}})
    assert can["rej_crc"] == sent["crc"]
    assert can["rej_dlc"] == sent["dlc"]
    # The alive counter. Stale frames (repeats and replays of older counters) are rejected as
    # repeated or wrong sequence, which of the two depends on how many genuine States went out
    # in between, and never cost a genuine frame. The only genuine frames the counter check
    # costs are those of plant2's restart, which starts State and Status at counter 0: what
    # that costs follows from plant1's last counters (README, "Alive-counter check").
    expect = {"repeats": 0, "resyncs": 0, "lost": 0}
    jumps = {}
    for msg in ("state", "status"):
        last = (one(s.lines("plant1.log", "PLANT RTSUMMARY"), "plant1 RTSUMMARY")
                [f"next_{msg}_counter"] - 1) % 16
        jumps[msg] = jump = (0 - last) % 16
        if 1 <= jump <= MAX_DELTA:
            expect["lost"] += jump - 1
        elif jump == 0:
            expect["repeats"] += 1
        else:
            expect["resyncs"] += 1
    save_report("restart_counter_jumps", jumps)
    assert can["rej_repeated"] + can["rej_wrong_seq"] == sent["stale"] + expect["repeats"], \
        (can, jumps)
    assert can["rej_resync"] == RESYNC_FRAMES * expect["resyncs"], (can, jumps)
    assert can["resyncs"] == expect["resyncs"], (can, jumps)
    assert can["lost_frames"] == expect["lost"], (can, jumps)
    assert can["rej_counter"] == can["rej_repeated"] + can["rej_wrong_seq"] + can["rej_resync"]
    # Unknown IDs in our block, and the injected Commands (an ID the controller never takes).
    assert can["rej_id"] == sent["id"] + sent["cmd_crc"]
    # Outside the block or extended: dropped by the kernel filter before the driver.
    assert can["rej_format"] == 0
    assert can["err_busoff"] == sent["err_busoff"] and can["err_ctrl"] == sent["err_ctrl"]
    # None reached the controller: no accepted State ever carried the poison values.
    assert summ["max_abs_counts"] < POISON_COUNTS // 2
    assert summ["max_abs_vel"] < 20.0
    # The plant rejected the injected Commands too.
    pcan = one(s.lines("plant2.log", "PLANT CAN"), "PLANT CAN")
    assert pcan["rej_crc"] == sent["cmd_crc"]
    # It sees the controller's Commands from its start on: nothing lost, nothing out of order.
    assert pcan["rej_counter"] == 0 and pcan["lost_frames"] == 0, pcan
    # The injection did not interrupt the loop: only the silence (or a VM stall, see
    # fault_events) put it into the safe state.
    fault_events(s)


@pytest.mark.parametrize("name", ["realtime", "faults"])
def test_state_used_only_in_the_period_it_arrived(boot, name):
    """The data-age limit behind the alive counter's blind spots (README): a Command is
    computed only from a State received in its own period; a period without one holds the
    last Command (status -2) instead of stepping the controller on an older State."""
    s = section(boot, name)
    recs = steps(s, "ctl.log", "CTL")
    summ = one(s.lines("ctl.log", "CTL SUMMARY"), "CTL SUMMARY")
    assert recs and len(recs) == summ["periods"], (len(recs), summ["periods"])
    held = 0
    for prev, r in zip(recs, recs[1:]):
        if r["safe"]:
            assert r["status"] == -1, r
        elif r["fresh"]:
            assert r["status"] >= 0, r
        else:
            held += 1
            assert r["status"] == -2 and r["i_ma"] == prev["i_ma"] and not prev["safe"], (prev, r)
    assert held == summ["held_periods"] == sum(1 for r in recs if r["status"] == -2)
    if name == "faults":
        # The silence: the period after the last State is held, the next one is safe.
        _, _, caused, _, _ = fault_events(s)
        by_k = {r["k"]: r for r in recs}
        k = caused[0]["k"]
        assert by_k[k - 1]["fresh"] == 0 and by_k[k - 1]["status"] == -2, by_k[k - 1]
        assert by_k[k]["safe"] == 1
    save_report(f"held_periods_{name}", held)


def test_controller_stop_zeroes_current_within_50ms(boot):
    s = section(boot, "crash")
    trips = [ints(kv(l)) for l in s.lines("plant.log", "PLANT WATCHDOG_TRIP")]
    # The stop's trip is the last one (the current stays 0 after it, checked below). A stall
    # of the whole VM (the loaded host does not run it for 50 ms) may trip the watchdog
    # earlier, while the controller still runs: the tripping tick then ran long after its
    # release (measured: 52 ms late, against 0.2 ms for the stop's trip). That is the
    # watchdog doing its job, and the controller takes over again; any other earlier trip
    # is a failure.
    assert trips, "the watchdog never tripped"
    t, earlier = trips[-1], trips[:-1]
    assert len(earlier) <= 2 and all(e["t_us"] - e["tick_release_us"] > STALL_US for e in earlier), trips
    recs = steps(s, "plant.log", "PLANT")
    before = [r for r in recs if r["t_us"] < t["last_cmd_t_us"]]
    after = [r for r in recs if r["t_us"] > t["t_us"]]
    assert any(r["i_ma"] != 0 for r in before), "the controller never drove the plant"
    assert after and all(r["i_ma"] == 0 and r["watchdog"] == 1 for r in after)
    sched_us = t["tick_release_us"] - t["last_cmd_t_us"]
    save_report("watchdog", {"last_command_to_zero_ms": t["age_us"] / 1e3,
                             "last_command_to_zero_tick_release_ms": sched_us / 1e3})
    # The plant judges the Command's age on the wall clock after draining the bus, once per
    # 1 ms tick. When its tick loop keeps up, the tick that zeroes the current is scheduled
    # less than 50 ms after the last Command (plant time). When the VM stalls (a loaded
    # host: once a tick released at 29.544 s ran at 29.668 s), the loop catches up and the
    # last Command may arrive after the late tick's release: then only the wall-clock
    # bounds below say anything, and they must still hold.
    if t["tick_release_us"] > t["last_cmd_t_us"]:
        assert sched_us < WATCHDOG_S * 1e6, t
    else:
        assert t["t_us"] - t["tick_release_us"] > 1000, ("a Command after its tick's release, yet the tick ran "
                                                        "on time", t)
    # never early: the age crossed the 49 ms threshold; and on the wall clock the trip
    # tick's own wake-up latency comes on top of 50 ms: only a loose bound
    assert t["age_us"] >= WATCHDOG_S * 1e6 - 1000, t
    assert t["age_us"] <= WATCHDOG_S * 1e6 + 50_000, t


def settled_offsets(recs) -> list:
    """|counts - r1| in encoder counts over the last OFFSET_WINDOW_S of each reference
    segment (max over the window), from the controller's records: what it measured. The
    segments are found by r1, the times by the release (a loaded VM skips periods, so k is
    not time); the offline simulator, which has no clock, by k. Safe and held periods
    record no reference (r1 0) and are left out."""
    recs = [r for r in recs if r["fresh"] and not r["safe"]]
    times = [r["t_us"] * 1e-6 if r["t_us"] else r["k"] * PERIOD_S for r in recs]
    segments, start = [], 0
    for i in range(1, len(recs) + 1):
        if i == len(recs) or recs[i]["r1"] != recs[start]["r1"]:
            segments.append((start, i))
            start = i
    assert len(segments) == len(OFFSET_ENDS), [recs[a]["r1"] for a, _ in segments]
    out = []
    for a, b in segments:
        end = times[b - 1]
        win = [r for r, t in zip(recs[a:b], times[a:b]) if t > end - OFFSET_WINDOW_S]
        # a stalled VM drops periods; a tenth of the window still says where the load sat
        assert len(win) >= 0.1 * OFFSET_WINDOW_S / PERIOD_S, (recs[a]["r1"], len(win))
        out.append(max(abs(r["counts"] - r["r1"] / ENC_RES) for r in win))
    return out


# Command latencies of the offline runs: the rig's measured p50 is 0.7 ms and its p99 6.5 ms
# (TCG). Where the load sticks depends on them: with the DSP's 5 ms velocity the estimator's
# worst of three 4 s segments was 0.41 counts at 0 ms and 2.81, 3.81, 2.41, 1.41 at 1, 2, 4 and
# 8 ms; with the counts differenced over the period (ecp220_loop.h), 0.41 at each.
LATENCIES_US = (0, 1000, 2000, 4000, 8000)
SKIP_LATENCY_US = 1000
# A skipped period is replayed at every second period of each segment's first 4 s: the
# approach, the breakaway and the settling (within a count 2.6 to 2.9 s after the step); later
# the load sits still and the held Command is the one it already has.
SKIP_WINDOW_S = 4.0
SKIP_EVERY = 2
CTL_STEP = re.compile(r"^CTL STEP k=(\d+) .*?counts=(-?\d+) .*?r1=(\S+) .*?safe=(\d) fresh=(\d)", re.M)


def offline_offsets(sim, latency_us: int, skip=None) -> list:
    """settled_offsets of an ecp220_sim run of the offset scenario (its CTL STEP lines
    parsed for the fields used only: the skip sweep runs it hundreds of times)."""
    args = ["--latency-us", str(latency_us)] + (["--skip", str(skip)] if skip is not None else [])
    proc = subprocess.run([str(sim), "--steps", str(OFFSET_STEPS), "--ref", OFFSET_REF,
                           "--x0", "0,0", *MISMATCH.split(), *args],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    recs = [{"k": int(k), "t_us": 0, "counts": int(c), "r1": float(r), "safe": int(sf),
             "fresh": int(fr)} for k, c, r, sf, fr in CTL_STEP.findall(proc.stdout)]
    assert len(recs) == OFFSET_STEPS - (skip is not None), (len(recs), args)
    return [round(e, 2) for e in settled_offsets(recs)]


def test_offline_estimator_removes_the_offset_of_the_mismatched_emulator():
    # The same runs as the rig's offset section, without CAN transport or scheduling, the
    # Command reaching the amplifier 0 to 8 ms after its State.
    bins = build_binaries()
    got = {}
    for lat in LATENCIES_US:
        for tag, sim in (("plain", "ecp220_sim"), ("est", "ecp220_sim_est")):
            got.setdefault(tag, {})[lat] = offline_offsets(bins[sim], lat)
    save_report("offset_offline_counts", got)
    assert all(max(e) <= 1.0 for e in got["est"].values()), got["est"]
    assert all(min(e) >= 20.0 for e in got["plain"].values()), got["plain"]


def test_offline_estimator_settles_after_a_skipped_period():
    # What a loaded VM does to the real-time loop, one period at a time: the skipped period's
    # Command is the previous one, the next step has no prediction to compare its State with.
    sim = build_binaries()["ecp220_sim_est"]
    starts = [int(round((end - OFFSET_SEGMENT_S) / PERIOD_S)) for end in OFFSET_ENDS]
    positions = [k for a in starts for k in range(a, a + int(round(SKIP_WINDOW_S / PERIOD_S)), SKIP_EVERY)]
    got = {k: offline_offsets(sim, SKIP_LATENCY_US, skip=k) for k in positions}
    off = {k: e for k, e in got.items() if max(e) > 1.0}
    worst = max(got, key=lambda k: max(got[k]))
    save_report("offset_offline_skipped_period", {"positions": len(positions), "over_one_count": len(off),
                                                  "worst": {"skip": worst, "counts": got[worst]}})
    assert not off, f"{len(off)} of {len(positions)} skipped periods left a segment more than a count off: {off}"


def test_realtime_estimator_removes_the_offset_over_socketcan(boot):
    s = section(boot, "offset")
    log = s.files["_shell.log"]
    for tag in ("plain", "est"):
        assert f"ctl_{tag} rc=0" in log and f"plant_{tag} rc=0" in log, log
    start = one(s.lines("plant_est.log", "PLANT START"), "PLANT START")
    assert (start["J2"], start["tau_c"]) == (pytest.approx(1.2 * 3.39e-2), pytest.approx(9.39e-2 + 0.02)), start
    got, held = {}, {}
    for tag in ("plain", "est"):
        recs = steps(s, f"ctl_{tag}.log", "CTL")
        got[tag] = [round(e, 2) for e in settled_offsets(recs)]
        summ = one(s.lines(f"ctl_{tag}.log", "CTL SUMMARY"), "CTL SUMMARY")
        held[tag] = {k: summ[k] for k in ("periods", "held_periods", "skipped_periods", "safe_entries")}
    save_report("offset_realtime_counts", {"without_estimator": got["plain"], "with_estimator": got["est"],
                                           "loop": held, "accel": boot.accel})
    # Within an encoder count while the loop keeps its 100 Hz. Measured: 0.19, 0.41, 0.41
    # counts in each of six boots on a quiet host (0 to 3 of 3,620 periods missed) and in two
    # with both host cores busy beside the VM (42 and 22 missed). A run that missed more than
    # 1 % of its periods is not a 100 Hz run, and is held to two counts.
    missed = held["est"]["skipped_periods"] + held["est"]["held_periods"]
    bound = 1.0 if missed <= 0.01 * held["est"]["periods"] else 2.0
    if max(got["est"]) > bound:
        kept = keep_section(s, "offset-failure")
        pytest.fail(f"settled {got} counts (bound {bound} with the estimator), loop {held['est']}; "
                    f"the section's logs are in {kept}")
    assert min(got["plain"]) >= 20.0, got
