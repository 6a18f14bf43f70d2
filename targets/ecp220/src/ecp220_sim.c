/* Offline closed loop of the emulated plant and the generated controller, without CAN.
 * Every State and Command still goes through the DBC packing, the CRC/counter protection and
 * the driver's validation (ecp220_can_accept), so only the transport differs from a lock-step
 * run on the rig; it prints the same PLANT STEP / CTL STEP lines.
 *
 * What the real-time loop adds can be replayed deterministically: --latency-us, the time
 * from a State to its Command reaching the amplifier, and --skip, periods the loop skips
 * after a missed deadline (no step; the plant runs on the last Command). */
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ecp220_can.h"
#include "ecp220_loop.h"
#include "ecp220_plant_io.h"

#define MAX_SKIP 256

static int skipped(const long *skip, int nskip, long k)
{
    int i;
    for (i = 0; i < nskip; i++)
        if (skip[i] == k)
            return 1;
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: ecp220_sim --steps N --ref 't,x1,x2;...' [--x0 X1,X2] "
               "[--period-us 10000] [--latency-us 0] [--skip K,K,...]\n"
               "                  [--inertia-scale S] [--extra-coulomb NM]\n");
}

int main(int argc, char **argv)
{
    static const struct option lo[] = {
        {"steps", required_argument, 0, 'n'}, {"ref", required_argument, 0, 'r'},
        {"x0", required_argument, 0, 'x'},    {"period-us", required_argument, 0, 't'},
        {"latency-us", required_argument, 0, 'L'}, {"skip", required_argument, 0, 's'},
        {"inertia-scale", required_argument, 0, 'J'}, {"extra-coulomb", required_argument, 0, 'C'},
        {"help", no_argument, 0, 'h'},        {0, 0, 0, 0}};
    ecp220_ref_t ref;
    ecp220_can_t plant_side, ctl_side;
    ecp220_plant_t plant;
    ecp220_plant_params_t p;
    ecp220_ctl_t ctl;
    ecp220_velocity_t vel;
    long steps = 0, k, skip[MAX_SKIP];
    int nskip = 0, ticks = 0, period_us = 10000, latency_us = 0, c, li = 0, have_ref = 0, i;
    int period_ticks, late;
    double x0[2] = {0.0, 0.0}, inertia_scale = 1.0, extra_coulomb = 0.0;
    char *end, err[256];

    while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
        switch (c) {
        case 'n': steps = strtol(optarg, &end, 10); if (*end || steps <= 0) goto bad; break;
        case 't': period_us = (int)strtol(optarg, &end, 10); if (*end || period_us < 1000) goto bad; break;
        case 'x':
            x0[0] = strtod(optarg, &end);
            if (*end != ',') goto bad;
            x0[1] = strtod(end + 1, &end);
            if (*end) goto bad;
            break;
        case 'r':
            if (ecp220_ref_parse(&ref, optarg, err, sizeof err) != 0) {
                fprintf(stderr, "ecp220_sim: --ref: %s\n", err);
                return 2;
            }
            have_ref = 1;
            break;
        case 's':
            for (end = optarg; *end; end += *end == ',') {
                if (nskip == MAX_SKIP) goto bad;
                skip[nskip] = strtol(end, &end, 10);
                if (skip[nskip++] < 0 || (*end && *end != ',')) goto bad;
            }
            break;
        case 'L': latency_us = (int)strtol(optarg, &end, 10); if (*end || latency_us < 0) goto bad; break;
        case 'J': inertia_scale = strtod(optarg, &end); if (*end || !(inertia_scale > 0)) goto bad; break;
        case 'C': extra_coulomb = strtod(optarg, &end); if (*end || !(extra_coulomb >= 0)) goto bad; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (latency_us >= period_us) {
        fprintf(stderr, "ecp220_sim: --latency-us must be below --period-us\n");
        return 2;
    }
    if (optind != argc || !have_ref || steps <= 0) {
        fprintf(stderr, "ecp220_sim: --steps N and --ref are required\n");
        usage(stderr);
        return 2;
    }

    /* whole plant ticks: the Command reaches the amplifier `late` ticks into the period */
    period_ticks = period_us / (1000000 / ECP220_PLANT_HZ);
    late = latency_us / (1000000 / ECP220_PLANT_HZ);

    ecp220_can_init(&plant_side, ECP220_ROLE_PLANT);
    ecp220_can_init(&ctl_side, ECP220_ROLE_CONTROLLER);
    ecp220_plant_default_params(&p);
    (void)ecp220_plant_mismatch(&p, inertia_scale, extra_coulomb);   /* checked above */
    ecp220_plant_init(&plant, &p, x0[0], x0[1]);
    ecp220_init(&ctl);
    ecp220_velocity_forget(&vel);

    for (k = 0; k < steps; k++) {
        struct ecp220_frames_state_t s;
        struct ecp220_frames_command_t cmd;
        struct can_frame f;
        ecp220_rx_t rx_state, rx_cmd;
        ecp220_real_t x[ECP220_NX], r[ECP220_NX];
        ecp220_decision_t dec;
        int enabled;
        double theta = plant.theta, omega = plant.omega;

        ticks += period_ticks;
        if (skipped(skip, nskip, k)) {
            ecp220_missed_period(&ctl);
            for (i = 0; i < period_ticks; i++)
                ecp220_plant_step(&plant);
            continue;
        }
        ecp220_plant_fill_state(&plant, &s);
        if (ecp220_build_state(&f, (unsigned)k & 0x0Fu, &s) != 0 ||
            ecp220_can_accept(&ctl_side, &f, &rx_state) != ECP220_RX_VALID) {
            fprintf(stderr, "ecp220_sim: State of step %ld failed validation (%s)\n", k,
                    ecp220_reject_name(ctl_side.last_reject));
            return 1;
        }
        ecp220_measure(&vel, &rx_state.u.state, ticks, x);
        ticks = 0;
        ecp220_ref_at(&ref, (double)k * period_us * 1e-6, r);
        ecp220_control(&ctl, x, r, &cmd, &dec);
        if (ecp220_build_command(&f, (unsigned)k & 0x0Fu, &cmd) != 0 ||
            ecp220_can_accept(&plant_side, &f, &rx_cmd) != ECP220_RX_VALID) {
            fprintf(stderr, "ecp220_sim: Command of step %ld failed validation (%s)\n", k,
                    ecp220_reject_name(plant_side.last_reject));
            return 1;
        }
        /* The rig's Command reaches the amplifier after the State's transport and the
         * controller's computation: the plant runs on the last Command until then. */
        for (i = 0; i < late; i++)
            ecp220_plant_step(&plant);
        ecp220_plant_apply(&plant, &rx_cmd.u.command, &enabled);
        printf("PLANT STEP k=%ld t_us=0 theta=%.9f omega=%.9f counts=%" PRId32
               " vel_raw=%d i_ma=%d enable=%d watchdog=0\n", k, theta, omega, s.position,
               s.velocity, ecp220_plant_current_ma(&plant), enabled);
        printf("CTL STEP k=%ld t_us=0 counts=%" PRId32 " vel_raw=%d r1=%.6f i_ma=%d status=%d"
               " safe=0 fresh=1 streak=0 lat_us=0 wake_us=0\n", k, rx_state.u.state.position,
               rx_state.u.state.velocity, (double)r[0], dec.current_ma, dec.status);
        for (i = late; i < period_ticks; i++)
            ecp220_plant_step(&plant);
    }
    printf("SIM END steps=%ld\n", steps);
    return 0;
bad:
    fprintf(stderr, "ecp220_sim: bad value '%s' for --%s\n", optarg, lo[li].name);
    return 2;
}
