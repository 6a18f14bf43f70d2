/* ECP 220 plant emulator on SocketCAN: simulates drive 2 at 1 kHz (ecp220_plant_model),
 * publishes State every tick and Status every 100 ms, applies the newest valid Command and
 * zeroes the current on its own if no valid Command arrives for 50 ms.
 *
 * --lockstep instead publishes one State, waits for the Command that answers it, applies it
 * for one control period (10 ticks) and repeats, so a run does not depend on timing.
 *
 * Log lines on stdout, one "PLANT <EVENT> key=value..." each, printed when the run ends so
 * printing never disturbs the 1 kHz loop. */
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ecp220_can.h"
#include "ecp220_plant_io.h"
#include "ecp220_rt.h"

#define TICK_US (1000000u / ECP220_PLANT_HZ)

typedef struct {
    uint32_t k;
    uint64_t t_us;
    double theta, omega;
    int32_t counts;
    int16_t vel_raw;
    int16_t current_ma;
    int enable, watchdog;
} rec_t;

typedef struct {
    const char *ifname;
    int lockstep;
    long steps;                 /* lock-step: control periods to run */
    double duration;            /* real time: seconds to run (0: until SIGTERM) */
    double silent_at;           /* real time: stop publishing after this many seconds */
    double x0[2];
    int watchdog_ms;
    int ctl_period_ms;          /* lock-step: ticks per Command */
    int log_every;              /* real time: ticks between log records */
    int prio;
    double first_timeout_s;
    double inertia_scale;       /* mismatch: J2 times this */
    double extra_coulomb;       /* mismatch: Coulomb friction added to tau_c [N m] */
} opts_t;

static ecp220_can_t bus;
static ecp220_plant_t plant;
static rec_t *recs;
static size_t nrec, caprec;

static void record(uint32_t k, uint64_t t, int enable, int watchdog)
{
    rec_t *r;
    if (nrec >= caprec)
        return;
    r = &recs[nrec++];
    r->k = k;
    r->t_us = t;
    r->theta = plant.theta;
    r->omega = plant.omega;
    {
        struct ecp220_frames_state_t s;
        ecp220_plant_fill_state(&plant, &s);
        r->counts = s.position;
        r->vel_raw = s.velocity;
    }
    r->current_ma = ecp220_plant_current_ma(&plant);
    r->enable = enable;
    r->watchdog = watchdog;
}

static int publish_state(void)
{
    struct ecp220_frames_state_t s;
    ecp220_plant_fill_state(&plant, &s);
    return ecp220_can_send_state(&bus, &s);
}

static unsigned watchdog_trips, clamped_now, drive_enabled, watchdog_active;

static int publish_status(void)
{
    struct ecp220_frames_status_t s;
    uint64_t rej = bus.st.rej_dlc + bus.st.rej_crc + bus.st.rej_seq;
    memset(&s, 0, sizeof s);
    s.watchdog_active = (uint8_t)watchdog_active;
    s.setpoint_clamped = (uint8_t)clamped_now;
    s.drive_enabled = (uint8_t)drive_enabled;
    s.watchdog_trips = (uint8_t)(watchdog_trips > 255u ? 255u : watchdog_trips);
    s.command_rejects = (uint16_t)(rej > 65535u ? 65535u : rej);
    s.applied_current = ecp220_plant_current_ma(&plant);
    return ecp220_can_send_status(&bus, &s);
}

static void apply(const struct ecp220_frames_command_t *c)
{
    int en;
    clamped_now = (unsigned)ecp220_plant_apply(&plant, c, &en);
    drive_enabled = (unsigned)en;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ecp220_plant [--if vcan0] [--lockstep --steps N | --duration S]\n"
            "                    [--x0 X1,X2] [--silent-at S] [--watchdog-ms 50]\n"
            "                    [--log-every TICKS] [--prio P]\n"
            "                    [--inertia-scale S] [--extra-coulomb NM]\n");
}

static int parse(int argc, char **argv, opts_t *o)
{
    static const struct option lo[] = {
        {"if", required_argument, 0, 'i'},       {"lockstep", no_argument, 0, 'l'},
        {"steps", required_argument, 0, 'n'},    {"duration", required_argument, 0, 'd'},
        {"silent-at", required_argument, 0, 's'}, {"x0", required_argument, 0, 'x'},
        {"watchdog-ms", required_argument, 0, 'w'}, {"log-every", required_argument, 0, 'e'},
        {"prio", required_argument, 0, 'p'},     {"first-timeout", required_argument, 0, 'f'},
        {"inertia-scale", required_argument, 0, 'J'}, {"extra-coulomb", required_argument, 0, 'C'},
        {"help", no_argument, 0, 'h'},           {0, 0, 0, 0}};
    int c, li = 0;
    char *end;
    memset(o, 0, sizeof *o);
    o->inertia_scale = 1.0;
    o->ifname = "vcan0";
    o->silent_at = -1.0;
    o->watchdog_ms = 50;
    o->ctl_period_ms = 10;
    o->log_every = 10;
    o->prio = 80;
    o->first_timeout_s = 10.0;
    while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
        switch (c) {
        case 'i': o->ifname = optarg; break;
        case 'l': o->lockstep = 1; break;
        case 'n': o->steps = strtol(optarg, &end, 10); if (*end || o->steps <= 0) goto bad; break;
        case 'd': o->duration = strtod(optarg, &end); if (*end || o->duration < 0) goto bad; break;
        case 's': o->silent_at = strtod(optarg, &end); if (*end) goto bad; break;
        case 'x':
            o->x0[0] = strtod(optarg, &end);
            if (*end != ',') goto bad;
            o->x0[1] = strtod(end + 1, &end);
            if (*end) goto bad;
            break;
        case 'w': o->watchdog_ms = (int)strtol(optarg, &end, 10); if (*end || o->watchdog_ms < 2) goto bad; break;
        case 'e': o->log_every = (int)strtol(optarg, &end, 10); if (*end || o->log_every < 1) goto bad; break;
        case 'p': o->prio = (int)strtol(optarg, &end, 10); if (*end) goto bad; break;
        case 'f': o->first_timeout_s = strtod(optarg, &end); if (*end) goto bad; break;
        case 'J': o->inertia_scale = strtod(optarg, &end); if (*end || !(o->inertia_scale > 0)) goto bad; break;
        case 'C': o->extra_coulomb = strtod(optarg, &end); if (*end || !(o->extra_coulomb >= 0)) goto bad; break;
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return -1;
        }
    }
    if (optind != argc || (o->lockstep && o->steps <= 0)) {
        fprintf(stderr, "ecp220_plant: %s\n", o->lockstep ? "--lockstep needs --steps N"
                                                          : "unexpected argument");
        usage(stderr);
        return -1;
    }
    return 0;
bad:
    fprintf(stderr, "ecp220_plant: bad value '%s' for --%s\n", optarg, lo[li].name);
    return -1;
}

/* Lock-step: state k out, its Command in, one control period simulated. */
static int run_lockstep(const opts_t *o)
{
    long k;
    int i;
    ecp220_rx_t rx;
    for (k = 0; k < o->steps && !ecp220_stop; k++) {
        uint64_t deadline;
        int got = 0;
        if (publish_state() != 0) {
            perror("ecp220_plant: send State");
            return 1;
        }
        if (k % 10 == 0)
            publish_status();
        deadline = ecp220_now_us() + (uint64_t)((k == 0 ? o->first_timeout_s : 2.0) * 1e6);
        while (!got && !ecp220_stop) {
            uint64_t now = ecp220_now_us();
            ecp220_rx_result_t r;
            if (now >= deadline)
                break;
            r = ecp220_can_recv(&bus, (int64_t)(deadline - now), &rx);
            if (r == ECP220_RX_VALID && rx.msg == ECP220_MSG_COMMAND)
                got = 1;
            else if (r == ECP220_RX_IO_ERROR) {
                perror("ecp220_plant: receive");
                return 1;
            }
        }
        if (!got) {
            printf("PLANT ERROR lockstep: no valid Command for step %ld\n", k);
            return 1;
        }
        apply(&rx.u.command);
        record((uint32_t)k, rx.t_us, (int)drive_enabled, 0);
        for (i = 0; i < o->ctl_period_ms * ECP220_PLANT_HZ / 1000; i++)
            ecp220_plant_step(&plant);
    }
    return 0;
}

static int run_realtime(const opts_t *o)
{
    uint64_t t0 = ecp220_now_us(), next = t0, last_cmd_t = 0, last_state_t = 0, max_gap = 0;
    uint64_t wd_us = (uint64_t)(o->watchdog_ms - 1) * 1000u;   /* checked once per tick */
    uint64_t end = o->duration > 0 ? t0 + (uint64_t)(o->duration * 1e6) : UINT64_MAX;
    uint64_t silent = o->silent_at >= 0 ? t0 + (uint64_t)(o->silent_at * 1e6) : UINT64_MAX;
    uint32_t k;
    unsigned misses = 0, was_silent = 0;
    int have_cmd = 0;
    struct ecp220_frames_command_t cmd;
    ecp220_rx_t rx;

    watchdog_active = 1;   /* no command yet: current stays zero (not counted as a trip) */
    for (k = 0; !ecp220_stop; k++) {
        uint64_t now, tw;
        ecp220_rx_result_t r;
        next += TICK_US;
        ecp220_sleep_until_us(next);
        now = ecp220_now_us();
        if (now >= end)
            break;
        if (now > next + TICK_US)
            misses++;
        while ((r = ecp220_can_recv(&bus, 0, &rx)) != ECP220_RX_TIMEOUT) {
            if (r == ECP220_RX_IO_ERROR) {
                perror("ecp220_plant: receive");
                return 1;
            }
            if (r == ECP220_RX_VALID && rx.msg == ECP220_MSG_COMMAND) {
                cmd = rx.u.command;
                last_cmd_t = rx.t_us;
                have_cmd = 1;
            }
        }
        /* Taken after the drain: a command received during it is never "in the future". */
        tw = ecp220_now_us();
        if (have_cmd && tw - last_cmd_t < wd_us) {
            if (watchdog_active) {
                watchdog_active = 0;
                publish_status();
            }
            apply(&cmd);
        } else {
            if (!watchdog_active) {
                watchdog_active = 1;
                watchdog_trips++;
                printf("PLANT WATCHDOG_TRIP t_us=%" PRIu64 " tick_release_us=%" PRIu64
                       " last_cmd_t_us=%" PRIu64 " age_us=%" PRIu64 "\n", tw, next, last_cmd_t,
                       tw - last_cmd_t);
                publish_status();
            }
            drive_enabled = 0;
            ecp220_plant_set_current(&plant, 0.0);
        }
        ecp220_plant_step(&plant);
        if (now < silent) {
            if (publish_state() == 0) {
                uint64_t t = ecp220_now_us();
                if (last_state_t && t - last_state_t > max_gap)
                    max_gap = t - last_state_t;
                last_state_t = t;
            }
        } else if (!was_silent) {
            was_silent = 1;
            printf("PLANT SILENT t_us=%" PRIu64 " last_state_t_us=%" PRIu64 "\n", now,
                   last_state_t);
        }
        if (k % 100 == 0 && now < silent)
            publish_status();
        if (k % (uint32_t)o->log_every == 0)
            record(k, now, (int)drive_enabled, (int)watchdog_active);
    }
    /* The next alive counters let a test work out what a receiver saw across a restart. */
    printf("PLANT RTSUMMARY ticks=%" PRIu32 " tick_misses=%u watchdog_trips=%u t0_us=%" PRIu64
           " last_state_t_us=%" PRIu64 " max_state_gap_us=%" PRIu64 " next_state_counter=%u"
           " next_status_counter=%u\n", k, misses, watchdog_trips, t0, last_state_t, max_gap,
           bus.tx_counter[ECP220_MSG_STATE], bus.tx_counter[ECP220_MSG_STATUS]);
    return 0;
}

int main(int argc, char **argv)
{
    opts_t o;
    ecp220_plant_params_t p;
    char err[256], line[1024];
    size_t i;
    int rc;

    setvbuf(stdout, NULL, _IOLBF, 0);
    if (parse(argc, argv, &o) != 0)
        return 2;
    ecp220_install_stop_handlers();
    caprec = o.lockstep ? (size_t)o.steps
                        : (size_t)((o.duration > 0 ? o.duration : 600.0) * ECP220_PLANT_HZ /
                                   o.log_every) + 16;
    recs = calloc(caprec, sizeof *recs);
    if (!recs) {
        fprintf(stderr, "ecp220_plant: cannot allocate %zu log records\n", caprec);
        return 1;
    }
    if (ecp220_can_open(&bus, o.ifname, ECP220_ROLE_PLANT, err, sizeof err) != 0) {
        fprintf(stderr, "ecp220_plant: %s\n", err);
        return 1;
    }
    ecp220_plant_default_params(&p);
    (void)ecp220_plant_mismatch(&p, o.inertia_scale, o.extra_coulomb);   /* checked by parse */
    ecp220_plant_init(&plant, &p, o.x0[0], o.x0[1]);
    printf("PLANT START mode=%s if=%s t_us=%" PRIu64 " J2=%.6g tau_c=%.6g\n",
           o.lockstep ? "lockstep" : "realtime", o.ifname, ecp220_now_us(), p.J2, p.tau_c);
    if (!o.lockstep)
        ecp220_rt_setup(stdout, "PLANT", o.prio);
    rc = o.lockstep ? run_lockstep(&o) : run_realtime(&o);
    for (i = 0; i < nrec; i++) {
        const rec_t *r = &recs[i];
        printf("PLANT STEP k=%" PRIu32 " t_us=%" PRIu64 " theta=%.9f omega=%.9f counts=%" PRId32
               " vel_raw=%d i_ma=%d enable=%d watchdog=%d\n", r->k, r->t_us, r->theta, r->omega,
               r->counts, r->vel_raw, r->current_ma, r->enable, r->watchdog);
    }
    ecp220_can_format_stats(&bus, "PLANT CAN", line, sizeof line);
    puts(line);
    printf("PLANT END rc=%d\n", rc);
    ecp220_can_close(&bus);
    free(recs);
    return rc;
}
