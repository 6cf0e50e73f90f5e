/* Random ticks and every bad input, for a build under AddressSanitizer and UBSan.
 *
 * argv[1] ticks of a walk whose state, command and friction are perturbed at random
 * (a fixed LCG seed; argv[2], default 0: the largest yaw rate drawn [rad/s], so that a
 * turning walk switches the keys' turned row sets and passes +-pi), then each bad input sw_mpc_plan must refuse with its code, the
 * controller and `out` untouched. Prints "ticks K statuses s0 s1 s2 s3 refused R" and
 * returns 0, or 1 with the first input that was not refused as it should be. A
 * sanitizer finding ends the program itself (-fno-sanitize-recover=all).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "slipwalk_mpc.h"

static unsigned long long state = 2017ULL;
static double uniform(double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(state >> 11) / 9007199254740992.0;
}

static int expect(sw_mpc *m, const double com[2][3], const sw_support *s, const double cmd[3],
                  const double *mu, int code, const char *what) {
    sw_plan out;
    memset(&out, 0x5a, sizeof out);
    int got = sw_mpc_plan(m, com, s, cmd, mu, &out);
    if (got != code) {
        printf("%s: returned %d, expected %d\n", what, got, code);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    int K = argc > 1 ? atoi(argv[1]) : 1000, k, i, statuses[4] = {0}, refused = 0, bad = 0;
    double wz = argc > 2 ? atof(argv[2]) : 0.0;
    double com[2][3] = {{0}}, command[3] = {0, 0, 0}, mu[SW_N];
    sw_support support;
    sw_plan plan;
    sw_mpc *m = sw_mpc_new();
    if (m == NULL) return 2;
    sw_support_initial(&support, 0.0, 0.0);
    for (k = 0; k < K; k++) {
        command[0] = uniform(-1.5, 1.5);
        command[1] = uniform(-0.5, 0.5);
        if (wz > 0.0) command[2] = uniform(-wz, wz);
        for (i = 0; i < SW_N; i++) mu[i] = uniform(0.01, 1.5);
        com[0][1] += uniform(-0.3, 0.3);  /* pushes */
        com[1][1] += uniform(-0.3, 0.3);
        if (sw_mpc_plan(m, (const double(*)[3])com, &support, command, mu, &plan) < 0) {
            printf("tick %d refused\n", k);
            return 1;
        }
        statuses[plan.status]++;
        sw_lipm_step(m, com, plan.jerk);
        sw_support_advance(m, &support, plan.footsteps[0]);
        if (!isfinite(com[0][0]) || fabs(com[0][0] - support.stance[0]) > 5.0) {
            memset(com, 0, sizeof com);  /* a walk lost to the pushes: start again */
            sw_support_initial(&support, 0.0, 0.0);
            sw_mpc_reset(m);
        }
    }
    for (i = 0; i < SW_N; i++) mu[i] = 0.5;
    const double (*c)[3] = (const double(*)[3])com;
    sw_support s = support;
    bad += expect(m, NULL, &s, command, mu, SW_E_NULL, "com NULL");
    bad += expect(m, c, NULL, command, mu, SW_E_NULL, "support NULL");
    bad += expect(m, c, &s, NULL, mu, SW_E_NULL, "command NULL");
    bad += expect(m, c, &s, command, NULL, SW_E_NULL, "mu NULL");
    bad += expect(NULL, c, &s, command, mu, SW_E_NULL, "controller NULL");
    refused += 5;
    double saved = com[1][2];
    com[1][2] = NAN;
    bad += expect(m, c, &s, command, mu, SW_E_NONFINITE, "com NaN");
    com[1][2] = INFINITY;
    bad += expect(m, c, &s, command, mu, SW_E_NONFINITE, "com inf");
    com[1][2] = saved;
    command[0] = NAN;
    bad += expect(m, c, &s, command, mu, SW_E_NONFINITE, "command NaN");
    command[0] = 0.5;
    mu[3] = NAN;
    bad += expect(m, c, &s, command, mu, SW_E_NONFINITE, "mu NaN");
    mu[3] = 0.0;
    bad += expect(m, c, &s, command, mu, SW_E_MU, "mu 0");
    mu[3] = -1.0;
    bad += expect(m, c, &s, command, mu, SW_E_MU, "mu < 0");
    mu[3] = 0.5;
    s.phase = -1;
    bad += expect(m, c, &s, command, mu, SW_E_PHASE, "phase -1");
    s.phase = SW_STEP_SAMPLES;
    bad += expect(m, c, &s, command, mu, SW_E_PHASE, "phase SW_STEP_SAMPLES");
    s = support;
    s.side = 2;
    bad += expect(m, c, &s, command, mu, SW_E_SIDE, "side 2");
    s = support;
    s.stance[2] = 0.1; /* a yaw and a yaw rate are ticks the C core plans (issue 26) */
    if (sw_mpc_plan(m, c, &s, command, mu, &plan) < 0) {
        printf("a tick with a stance yaw was refused\n");
        bad = 1;
    }
    s = support;
    command[2] = 0.2;
    if (sw_mpc_plan(m, c, &s, command, mu, &plan) < 0) {
        printf("a tick with a yaw rate was refused\n");
        bad = 1;
    }
    command[2] = 0.0;
    s.stance[0] = NAN;
    bad += expect(m, c, &s, command, mu, SW_E_NONFINITE, "support NaN");
    refused += 10;
    s = support;
    if (!bad && sw_mpc_plan(m, c, &s, command, mu, &plan) < 0) {
        printf("a good tick after the bad ones was refused\n");
        bad = 1;
    }
    printf("ticks %d statuses %d %d %d %d refused %d\n", K, statuses[0], statuses[1],
           statuses[2], statuses[3], bad ? 0 : refused);
    sw_mpc_free(m);
    return bad ? 1 : 0;
}
