/*
 * The tuned controller in C, proved the way the Rust firmware is (SPEC §6): the closed
 * loop of `tuner-host evaluate` -- pid-nostd's DualPid<f32> through the C library against
 * the plant-model preset GAINS_PLANT (with GAINS_PLANT_PARAMS when the header has them),
 * from rest, over the train and test routes (the header's GAINS_ROUTES when it has them,
 * a file tuned on `--routes`; else the paper's) -- printing one line per route:
 *
 *   route=<train|test> ae_linear=<v> ae_angular=<v>
 *
 * which CI diffs, byte for byte, with `tuner-host evaluate --gains gains.h --route ...`.
 * The loop and the AE are written here, in C, as firmware would write them; only the
 * controller, the plant model and the float formatting come from the library.
 *
 * Built twice from this one file (Makefile): for the Cortex-M4F under QEMU (startup.c,
 * newlib, output over semihosting) and for the host with `cc` (quick tests).
 */
#define PID_NOSTD_PLANT /* the plant-model part of the header (feature "plant") */
#include "pid_nostd.h"
/* tuner-host --emit gains.h, found on the include path (-I): none lies beside this file,
   which a quoted include would search first. */
#include "gains.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Caller-owned storage: statics, zeroed until initialised. */
static DualPidF32 pid;
static PidPlant plant;
static PidRoute current_route;

/* plant_model's divergence rule: a measurement beyond the limit, or not finite. */
static int valid(PidTwistF32 y) {
    return fabsf(y.linear) <= (float)PID_DIVERGENCE_LIMIT &&
           fabsf(y.angular) <= (float)PID_DIVERGENCE_LIMIT;
}

/*
 * One episode from rest, scored as plant_model::run_episode scores it: for each sample k,
 * e_k = r_k - y_k with y_0 = 0, u_k = update(r_k, y_k), y_{k+1} = step(u_k); AE is the
 * float sum of |e_k| in order, over the number of samples. From a divergence on, every
 * sample scores PID_DIVERGED_ERROR and the plant is no longer run.
 */
static PidTwistF32 episode_ae(const PidRoute *route) {
    dual_pid_reset(&pid);
    pid_plant_reset(&plant);
    const uint32_t samples = pid_route_len(route);
    PidTwistF32 y = {0.0f, 0.0f};
    float sum_linear = 0.0f, sum_angular = 0.0f;
    int diverged = 0;
    for (uint32_t k = 0; k < samples; k++) {
        if (!diverged && !valid(y)) {
            diverged = 1;
        }
        const PidTwistF32 r = pid_route_at(route, k);
        PidTwistF32 scored = y;
        if (diverged) {
            scored.linear = r.linear + (float)PID_DIVERGED_ERROR;
            scored.angular = r.angular + (float)PID_DIVERGED_ERROR;
        }
        sum_linear += fabsf(r.linear - scored.linear);
        sum_angular += fabsf(r.angular - scored.angular);
        if (!diverged) {
            const PidTwistF32 u = dual_pid_update(&pid, r, y);
            y = pid_plant_step(&plant, u);
        }
    }
    const float n = (float)(samples > 0 ? samples : 1);
    PidTwistF32 ae = {sum_linear / n, sum_angular / n};
    /* ChannelMetrics::reported_ae: what the tuner and evaluate print. */
    if (!isfinite(ae.linear)) ae.linear = FLT_MAX;
    if (!isfinite(ae.angular)) ae.angular = FLT_MAX;
    return ae;
}

static int print_ae_line(const char *name, PidTwistF32 ae) {
    char linear[32], angular[32], line[96];
    pid_format_f32(ae.linear, linear, sizeof linear);
    pid_format_f32(ae.angular, angular, sizeof angular);
    int n = snprintf(line, sizeof line, "route=%s ae_linear=%s ae_angular=%s\n", name, linear,
                     angular);
    return n > 0 && (size_t)n < sizeof line && fputs(line, stdout) >= 0 ? 0 : -1;
}

static int fail(const char *what, int32_t status) {
    char why[64];
    pid_error_message(status, why, sizeof why);
    fprintf(stderr, "firmware-c: %s: %s\n", what, why);
    return 1;
}

/* Route `which` (PID_ROUTE_TRAIN or PID_ROUTE_TEST) of the gains file into current_route. */
static int32_t load_route(uint32_t which) {
#ifdef GAINS_ROUTES_LEN
    /* The very routes the gains were tuned and tested on (--routes). */
    return pid_route_init_words(&current_route, which, GAINS_ROUTES, GAINS_ROUTES_LEN);
#else
    return pid_route_init(&current_route, which);
#endif
}

/* Runs route `which` and prints its line: 0, or 1 with a message on stderr. */
static int run_route(const char *name, uint32_t which) {
    const int32_t status = load_route(which);
    if (status != PID_OK) {
#ifdef GAINS_ROUTES_LEN
        return fail("GAINS_ROUTES refused", status);
#else
        return fail("the paper's route refused", status);
#endif
    }
    if (print_ae_line(name, episode_ae(&current_route)) != 0) {
        fputs("firmware-c: cannot write to stdout\n", stderr);
        return 1;
    }
    return 0;
}

int main(void) {
#ifdef GAINS_PLANT_PARAMS_LEN
    /* The very plant the gains were tuned on: its parameters and [controller] section. */
    int32_t status =
        pid_plant_init_words(&plant, GAINS_PLANT, GAINS_PLANT_PARAMS, GAINS_PLANT_PARAMS_LEN);
    if (status != PID_OK) {
        return fail("GAINS_PLANT_PARAMS refused", status);
    }
#else
    int32_t status = pid_plant_init(&plant, GAINS_PLANT);
    if (status != PID_OK) {
        fprintf(stderr, "firmware-c: GAINS_PLANT %s is not a plant-model preset\n", GAINS_PLANT);
        return 1;
    }
#endif
    status = dual_pid_init(&pid, &GAINS_CONFIG);
    if (status != PID_OK) {
        return fail("invalid GAINS_CONFIG", status);
    }
    /* The loop runs at the period the gains were tuned for, as the routes do. */
    if (GAINS_SAMPLE_TIME_S != GAINS_CONFIG.linear.sample_time_s) {
        fputs("firmware-c: GAINS_SAMPLE_TIME_S differs from the configuration's\n", stderr);
        return 1;
    }
    if (run_route("train", PID_ROUTE_TRAIN) != 0 || run_route("test", PID_ROUTE_TEST) != 0) {
        return 1;
    }
    return fflush(stdout) == 0 ? 0 : 1;
}
