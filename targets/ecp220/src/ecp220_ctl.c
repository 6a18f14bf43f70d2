/* ECP 220 controller app: runs the generated MPTSC controller (ecp220_mptsc.h) against the
 * plant over SocketCAN.
 *
 * Real time (default): a 100 Hz loop on clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME).
 * Each period drains the socket, keeps the newest valid State, runs one controller step and
 * sends the Command. A State is used only in the period it was received in: a period without
 * one does not step the controller on an older State but sends the last Command again
 * (held); two consecutive periods without a valid State put it into the safe state (zero
 * current, Enable off). It leaves the safe state only after --resume-frames consecutive
 * valid States (it also starts in it, waiting for the plant). This rule bounds how long ago
 * the State behind a Command was received; the 4-bit alive counter alone cannot tell a frame
 * 16 k - 1 counts old from the successor (ecp220_e2e.h).
 *
 * --lockstep: one controller step per received State, for deterministic tests.
 *
 * Output: "CTL <EVENT> key=value..." lines; per-period records and the counters are printed
 * when the run ends (SIGINT/SIGTERM, --duration or --steps) so printing never disturbs the
 * loop. */
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ecp220_can.h"
#include "ecp220_loop.h"
#include "ecp220_plant_model.h"
#include "ecp220_rt.h"

typedef struct {
    uint32_t k;
    uint64_t t_us;             /* release time (real time) or State arrival (lock-step) */
    int32_t counts;
    int16_t vel_raw;
    int16_t current_ma;
    float r1;
    int status;                /* MPTSC_*, STATUS_SAFE or STATUS_HELD */
    int safe;
    int fresh;                 /* a valid State was received in this period */
    uint32_t streak;
    uint32_t lat_us;           /* release -> Command sent */
    uint32_t wake_us;          /* release -> woken up */
} rec_t;

typedef struct {
    const char *ifname;
    int lockstep;
    long steps;
    double duration;
    int period_us;
    int resume_frames;
    int prio;
    double first_timeout_s;
    ecp220_ref_t ref;
} opts_t;

enum { STATUS_SAFE = -1, STATUS_HELD = -2 };

static ecp220_can_t bus;
static ecp220_ctl_t ctl;
static ecp220_velocity_t vel;
static struct ecp220_frames_command_t last_cmd;   /* the last one computed from a State */
static rec_t *recs;
static size_t nrec, caprec;
static uint32_t *lat, *wake;
static size_t nlat;

static struct {
    uint64_t periods, deadline_misses, skipped_periods, safe_entries, resumes, held_periods;
    uint64_t st_ok, st_infeasible, st_bad_input, st_other, state_frames_used;
    uint64_t max_abs_counts;
    double max_abs_vel;
    int have_status;
    struct ecp220_frames_status_t status;
} cnt;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ecp220_ctl --ref 't,x1,x2;t,x1,x2;...' [--if vcan0]\n"
            "                  [--lockstep --steps N | --duration S] [--period-us 10000]\n"
            "                  [--resume-frames K] [--prio P] [--first-timeout S]\n");
}

static int parse(int argc, char **argv, opts_t *o)
{
    static const struct option lo[] = {
        {"if", required_argument, 0, 'i'},        {"lockstep", no_argument, 0, 'l'},
        {"steps", required_argument, 0, 'n'},     {"duration", required_argument, 0, 'd'},
        {"period-us", required_argument, 0, 't'}, {"resume-frames", required_argument, 0, 'k'},
        {"prio", required_argument, 0, 'p'},      {"ref", required_argument, 0, 'r'},
        {"first-timeout", required_argument, 0, 'f'}, {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    int c, li = 0, have_ref = 0;
    char *end, err[256];
    memset(o, 0, sizeof *o);
    o->ifname = "vcan0";
    o->period_us = 10000;
    o->resume_frames = 20;
    o->prio = 90;
    o->first_timeout_s = 10.0;
    while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
        switch (c) {
        case 'i': o->ifname = optarg; break;
        case 'l': o->lockstep = 1; break;
        case 'n': o->steps = strtol(optarg, &end, 10); if (*end || o->steps <= 0) goto bad; break;
        case 'd': o->duration = strtod(optarg, &end); if (*end || o->duration <= 0) goto bad; break;
        case 't': o->period_us = (int)strtol(optarg, &end, 10); if (*end || o->period_us < 100) goto bad; break;
        case 'k': o->resume_frames = (int)strtol(optarg, &end, 10); if (*end || o->resume_frames < 1) goto bad; break;
        case 'p': o->prio = (int)strtol(optarg, &end, 10); if (*end) goto bad; break;
        case 'f': o->first_timeout_s = strtod(optarg, &end); if (*end || o->first_timeout_s <= 0) goto bad; break;
        case 'r':
            if (ecp220_ref_parse(&o->ref, optarg, err, sizeof err) != 0) {
                fprintf(stderr, "ecp220_ctl: --ref: %s\n", err);
                return -1;
            }
            have_ref = 1;
            break;
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return -1;
        }
    }
    if (optind != argc || !have_ref || (o->lockstep ? o->steps <= 0 : o->duration <= 0)) {
        fprintf(stderr, "ecp220_ctl: %s\n",
                optind != argc ? "unexpected argument"
                : !have_ref    ? "--ref is required"
                : o->lockstep  ? "--lockstep needs --steps N"
                               : "real-time mode needs --duration S");
        usage(stderr);
        return -1;
    }
    return 0;
bad:
    fprintf(stderr, "ecp220_ctl: bad value '%s' for --%s\n", optarg, lo[li].name);
    return -1;
}

static void note_state(const struct ecp220_frames_state_t *s)
{
    uint64_t a = (uint64_t)(s->position < 0 ? -(int64_t)s->position : (int64_t)s->position);
    double v = fabs(ecp220_frames_state_velocity_decode(s->velocity));
    if (a > cnt.max_abs_counts)
        cnt.max_abs_counts = a;
    if (v > cnt.max_abs_vel)
        cnt.max_abs_vel = v;
}

static void count_status(int st)
{
    if (st == MPTSC_OK) cnt.st_ok++;
    else if (st == MPTSC_INFEASIBLE) cnt.st_infeasible++;
    else if (st == MPTSC_BAD_INPUT || st == MPTSC_DIVERGED) cnt.st_bad_input++;
    else cnt.st_other++;
}

static rec_t *new_rec(void)
{
    if (nrec >= caprec)
        return NULL;
    memset(&recs[nrec], 0, sizeof recs[nrec]);
    return &recs[nrec++];
}

/* One controller step on State s at scenario time t, `ticks` plant ticks after the State
 * the previous step used (0: unknown); sends the Command. */
static int control_and_send(const opts_t *o, const struct ecp220_frames_state_t *s, double t,
                            int ticks, rec_t *rc)
{
    ecp220_real_t x[ECP220_NX], r[ECP220_NX];
    struct ecp220_frames_command_t cmd;
    ecp220_decision_t dec;
    ecp220_measure(&vel, s, ticks, x);
    ecp220_ref_at(&o->ref, t, r);
    ecp220_control(&ctl, x, r, &cmd, &dec);
    count_status(dec.status);
    cnt.state_frames_used++;
    last_cmd = cmd;
    if (rc) {
        rc->counts = s->position;
        rc->vel_raw = s->velocity;
        rc->current_ma = dec.current_ma;
        rc->r1 = (float)r[0];
        rc->status = dec.status;
        rc->fresh = 1;
    }
    return ecp220_can_send_command(&bus, &cmd);
}

/* The safe state: the controller restarts from a fresh State, its velocity from the DSP. */
static void forget_for_safe_state(void)
{
    ecp220_missed_period(&ctl);
    ecp220_velocity_forget(&vel);
}

/* Real time: plant ticks between two newest States of consecutive periods. The plant
 * publishes one State per tick, so the alive counters differ by the ticks mod 16; the
 * reception times (taken when the socket is drained) give the multiple of 16, which is
 * what only a late wake-up changes. 0 (the DSP's velocity) when the two disagree by more
 * than four ticks: a plant that stalled. */
static int ticks_between(uint64_t t_prev_us, unsigned c_prev, uint64_t t_us, unsigned c)
{
    int est = (int)(((t_us - t_prev_us) * ECP220_PLANT_HZ + 500000u) / 1000000u);
    int delta = (int)((c - c_prev) & 0x0Fu);
    int off = ((delta - est) % 16 + 16 + 8) % 16 - 8;
    if (off < -4 || off > 4 || est + off <= 0)
        return 0;
    return est + off;
}

/* No State of this period: the actuator keeps what the last fresh State asked for, the
 * controller is not stepped on data a period old. */
static int hold_and_send(const struct ecp220_frames_state_t *s, rec_t *rc)
{
    cnt.held_periods++;
    ecp220_missed_period(&ctl);
    if (rc) {
        rc->counts = s->position;
        rc->vel_raw = s->velocity;
        rc->current_ma = last_cmd.current_setpoint;
        rc->status = STATUS_HELD;
    }
    return ecp220_can_send_command(&bus, &last_cmd);
}

static int send_safe(void)
{
    struct ecp220_frames_command_t cmd;
    ecp220_safe_command(&cmd);
    return ecp220_can_send_command(&bus, &cmd);
}

static void take(const ecp220_rx_t *rx)
{
    if (rx->msg == ECP220_MSG_STATE)
        note_state(&rx->u.state);
    else if (rx->msg == ECP220_MSG_STATUS) {
        cnt.status = rx->u.status;
        cnt.have_status = 1;
    }
}

static int run_lockstep(const opts_t *o)
{
    long k;
    ecp220_rx_t rx;
    for (k = 0; k < o->steps && !ecp220_stop; k++) {
        uint64_t deadline = ecp220_now_us() +
                            (uint64_t)((k == 0 ? o->first_timeout_s : 2.0) * 1e6);
        int got = 0;
        rec_t *rc;
        while (!got && !ecp220_stop) {
            uint64_t now = ecp220_now_us();
            ecp220_rx_result_t r;
            if (now >= deadline)
                break;
            r = ecp220_can_recv(&bus, (int64_t)(deadline - now), &rx);
            if (r == ECP220_RX_IO_ERROR) {
                perror("ecp220_ctl: receive");
                return 1;
            }
            if (r == ECP220_RX_VALID) {
                take(&rx);
                got = rx.msg == ECP220_MSG_STATE;
            }
        }
        if (!got) {
            printf("CTL ERROR lockstep: no valid State for step %ld\n", k);
            return 1;
        }
        rc = new_rec();
        if (rc) {
            rc->k = (uint32_t)k;
            rc->t_us = rx.t_us;
        }
        /* the lock-step plant applies each Command for one control period */
        if (control_and_send(o, &rx.u.state, (double)k * o->period_us * 1e-6,
                             (int)((long)o->period_us * ECP220_PLANT_HZ / 1000000L), rc) != 0) {
            perror("ecp220_ctl: send Command");
            return 1;
        }
        cnt.periods++;
    }
    send_safe();
    return 0;
}

static int run_realtime(const opts_t *o)
{
    const uint64_t T = (uint64_t)o->period_us;
    uint64_t t0 = ecp220_now_us(), next = t0;
    uint64_t end = t0 + (uint64_t)(o->duration * 1e6);
    uint32_t k, streak = 0, missing = 0;
    int64_t last_valid_k = -1;
    uint64_t last_valid_t = 0, used_t = 0;
    unsigned used_counter = 0;
    int safe = 1, have_state = 0;
    struct ecp220_frames_state_t newest;
    ecp220_rx_t rx;

    memset(&newest, 0, sizeof newest);
    printf("CTL WAITING t_us=%" PRIu64 " resume_frames=%d\n", t0, o->resume_frames);
    for (k = 0; !ecp220_stop; k++) {
        uint64_t woke, done;
        ecp220_rx_result_t r;
        int got = 0, rc_send;
        rec_t *rc;

        next += T;
        if (next >= end)
            break;
        ecp220_sleep_until_us(next);
        woke = ecp220_now_us();
        while ((r = ecp220_can_recv(&bus, 0, &rx)) != ECP220_RX_TIMEOUT) {
            if (r == ECP220_RX_IO_ERROR) {
                perror("ecp220_ctl: receive");
                return 1;
            }
            if (r == ECP220_RX_VALID) {
                take(&rx);
                if (rx.msg == ECP220_MSG_STATE) {
                    newest = rx.u.state;
                    last_valid_t = rx.t_us;
                    have_state = got = 1;
                    streak++;
                }
            } else if (r == ECP220_RX_REJECTED) {
                streak = 0;   /* "consecutive" valid frames: any rejected frame restarts it */
            }
        }
        if (got) {
            missing = 0;
            last_valid_k = k;
        } else {
            missing++;
            streak = 0;
        }
        if (!safe && missing >= 2) {
            safe = 1;
            cnt.safe_entries++;
            printf("CTL SAFE_ENTER k=%" PRIu32 " t_us=%" PRIu64 " release_us=%" PRIu64
                   " last_valid_k=%" PRId64 " last_valid_t_us=%" PRIu64
                   " reason=no_valid_state_for_2_periods\n", k, woke, next, last_valid_k,
                   last_valid_t);
        } else if (safe && have_state && streak >= (uint32_t)o->resume_frames) {
            safe = 0;
            if (cnt.safe_entries > 0)
                cnt.resumes++;
            /* A fresh controller: u_prev from before the outage says nothing about now. */
#ifdef ECP220_ND
            {
                /* The disturbance estimates are the plant's (friction, inertia), which the
                 * outage did not change: the fresh controller starts from them, with no
                 * prediction to compare the first State with. */
                ecp220_real_t d[ECP220_ND];
                memcpy(d, ctl.d_hat, sizeof d);
                ecp220_init(&ctl);
                memcpy(ctl.d_hat, d, sizeof d);
            }
#else
            ecp220_init(&ctl);
#endif
            printf("CTL RESUME k=%" PRIu32 " t_us=%" PRIu64 " valid_frames=%" PRIu32 "\n", k,
                   woke, streak);
        }
        rc = new_rec();
        if (rc) {
            rc->k = k;
            rc->t_us = next;
            rc->safe = safe;
            rc->fresh = got;
            rc->streak = streak;
            rc->status = STATUS_SAFE;
        }
        if (safe) {
            forget_for_safe_state();
            rc_send = send_safe();
        } else if (got) {
            rc_send = control_and_send(o, &newest, (double)(next - t0) * 1e-6,
                                       ticks_between(used_t, used_counter, last_valid_t,
                                                     newest.alive_counter), rc);
            used_t = last_valid_t;
            used_counter = newest.alive_counter;
        } else {
            rc_send = hold_and_send(&newest, rc);
        }
        if (rc_send) {
            perror("ecp220_ctl: send Command");
            return 1;
        }
        done = ecp220_now_us();
        if (nlat < caprec) {
            lat[nlat] = (uint32_t)(done - next);
            wake[nlat] = (uint32_t)(woke - next);
            nlat++;
        }
        if (rc) {
            rc->lat_us = (uint32_t)(done - next);
            rc->wake_us = (uint32_t)(woke - next);
        }
        cnt.periods++;
        if (done > next + T) {
            /* The Command of this period went out after the next release: a missed deadline.
             * Releases that already passed are skipped rather than run back to back. */
            cnt.deadline_misses++;
            while (next + T < done) {
                next += T;
                cnt.skipped_periods++;
                ecp220_missed_period(&ctl);
            }
        }
    }
    send_safe();
    return 0;
}

int main(int argc, char **argv)
{
    opts_t o;
    char err[256], line[1024];
    size_t i;
    int rc;

    setvbuf(stdout, NULL, _IOLBF, 0);
    if (parse(argc, argv, &o) != 0)
        return 2;
    ecp220_install_stop_handlers();
    caprec = o.lockstep ? (size_t)o.steps
                        : (size_t)(o.duration * 1e6 / o.period_us) + 16;
    recs = calloc(caprec, sizeof *recs);
    lat = calloc(caprec, sizeof *lat);
    wake = calloc(caprec, sizeof *wake);
    if (!recs || !lat || !wake) {
        fprintf(stderr, "ecp220_ctl: cannot allocate %zu log records\n", caprec);
        return 1;
    }
    if (ecp220_can_open(&bus, o.ifname, ECP220_ROLE_CONTROLLER, err, sizeof err) != 0) {
        fprintf(stderr, "ecp220_ctl: %s\n", err);
        return 1;
    }
    ecp220_init(&ctl);
    printf("CTL START mode=%s if=%s period_us=%d t_us=%" PRIu64 "\n",
           o.lockstep ? "lockstep" : "realtime", o.ifname, o.period_us, ecp220_now_us());
    if (!o.lockstep)
        ecp220_rt_setup(stdout, "CTL", o.prio);
    rc = o.lockstep ? run_lockstep(&o) : run_realtime(&o);

    for (i = 0; i < nrec; i++) {
        const rec_t *r = &recs[i];
        printf("CTL STEP k=%" PRIu32 " t_us=%" PRIu64 " counts=%" PRId32 " vel_raw=%d r1=%.6f"
               " i_ma=%d status=%d safe=%d fresh=%d streak=%" PRIu32 " lat_us=%" PRIu32
               " wake_us=%" PRIu32 "\n", r->k, r->t_us, r->counts, r->vel_raw, (double)r->r1,
               r->current_ma, r->status, r->safe, r->fresh, r->streak, r->lat_us, r->wake_us);
    }
    qsort(lat, nlat, sizeof *lat, ecp220_cmp_u32);
    qsort(wake, nlat, sizeof *wake, ecp220_cmp_u32);
    printf("CTL SUMMARY periods=%" PRIu64 " deadline_misses=%" PRIu64 " skipped_periods=%" PRIu64
           " safe_entries=%" PRIu64 " resumes=%" PRIu64 " held_periods=%" PRIu64
           " status_ok=%" PRIu64 " status_infeasible=%" PRIu64 " status_bad_input=%" PRIu64
           " status_other=%" PRIu64
           " states_used=%" PRIu64 " lat_p50_us=%" PRIu32 " lat_p99_us=%" PRIu32
           " lat_max_us=%" PRIu32 " wake_p50_us=%" PRIu32 " wake_p99_us=%" PRIu32
           " wake_max_us=%" PRIu32 " max_abs_counts=%" PRIu64 " max_abs_vel=%.3f\n",
           cnt.periods, cnt.deadline_misses, cnt.skipped_periods, cnt.safe_entries, cnt.resumes,
           cnt.held_periods, cnt.st_ok, cnt.st_infeasible, cnt.st_bad_input, cnt.st_other,
           cnt.state_frames_used,
           ecp220_quantile(lat, nlat, 0.50), ecp220_quantile(lat, nlat, 0.99),
           ecp220_quantile(lat, nlat, 1.0), ecp220_quantile(wake, nlat, 0.50),
           ecp220_quantile(wake, nlat, 0.99), ecp220_quantile(wake, nlat, 1.0),
           cnt.max_abs_counts, cnt.max_abs_vel);
    if (cnt.have_status)
        printf("CTL PLANT_STATUS watchdog_active=%u setpoint_clamped=%u drive_enabled=%u"
               " watchdog_trips=%u command_rejects=%u applied_ma=%d\n",
               cnt.status.watchdog_active, cnt.status.setpoint_clamped,
               cnt.status.drive_enabled, cnt.status.watchdog_trips, cnt.status.command_rejects,
               cnt.status.applied_current);
    ecp220_can_format_stats(&bus, "CTL CAN", line, sizeof line);
    puts(line);
    printf("CTL END rc=%d\n", rc);
    ecp220_can_close(&bus);
    return rc;
}
