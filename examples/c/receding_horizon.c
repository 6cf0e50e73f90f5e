/* The README's receding-horizon loop in C, on an export of slipwalk's MPC.
 *
 *   slipwalk export-c paper-s2 --out s2 && make -C s2
 *   cc -std=c99 -Wall -Werror -Is2 examples/c/receding_horizon.c s2/libslipwalk_mpc.a -lm -o walk
 *   python -c "import slipwalk.export as e; print(e.Ticks.of(e.load('paper-s2')).text(), end='')" | ./walk
 *
 * Reads the walk on stdin ("K N P", the start "x0 y0 yaw0", P footsteps "x y yaw" of a
 * plan to follow (P = -1: none), then per tick "vx vy wz dvx dvy mu_1 .. mu_N": the
 * command, a push added to the CoM velocity, the friction preview) and prints per tick the
 * status, the CoM state after the sample (x x' x'' y y' y''), the jerk, the planned
 * footsteps (x y yaw) and the samples until the swing foot lands: what
 * slipwalk.export.Walk.parse reads back.
 */
#include <stdio.h>
#include <stdlib.h>

#include "slipwalk_mpc.h"

int main(void) {
    int K, N, P, k, a, i, j;
    double x0, y0, yaw0, com[2][3] = {{0}};
    double command[3], push[2], mu[SW_N], (*steps)[3] = NULL;
    sw_support support;
    sw_plan plan;
    sw_mpc *mpc = sw_mpc_new();
    if (mpc == NULL || scanf("%d %d %d %lf %lf %lf", &K, &N, &P, &x0, &y0, &yaw0) != 6 ||
        N != SW_N) {
        fprintf(stderr, "receding_horizon: no controller, or input not \"K %d P\" then x0 y0 yaw0\n",
                SW_N);
        return 2;
    }
    if (P >= 0) { /* a footstep plan: handed to the controller once */
        steps = (double(*)[3])malloc(sizeof(double) * 3 * (size_t)(P > 0 ? P : 1));
        if (steps == NULL) return 2;
        for (i = 0; i < 3 * P; i++)
            if (scanf("%lf", &steps[i / 3][i % 3]) != 1) return 2;
        if (sw_mpc_follow(mpc, (const double(*)[3])steps, P) < 0) {
            fprintf(stderr, "receding_horizon: the export follows no plan\n");
            return 2;
        }
        free(steps);
    }
    sw_support_heading(&support, x0, y0, yaw0);
    com[0][0] = x0;
    com[1][0] = y0;
    for (k = 0; k < K; k++) {
        if (scanf("%lf %lf %lf %lf %lf", &command[0], &command[1], &command[2], &push[0],
                  &push[1]) != 5)
            return 2;
        for (i = 0; i < SW_N; i++)
            if (scanf("%lf", &mu[i]) != 1) return 2;
        com[0][1] += push[0];
        com[1][1] += push[1];
        if (sw_mpc_plan(mpc, (const double(*)[3])com, &support, command, mu, &plan) < 0) {
            fprintf(stderr, "tick %d: %s\n", k, sw_status_string(plan.status));
            return 1;
        }
        sw_lipm_step(mpc, com, plan.jerk);  /* com = A com + B jerk */
        sw_support_advance(mpc, &support, plan.footsteps[0]);
        printf("%d", plan.status);
        for (a = 0; a < 2; a++)
            for (i = 0; i < 3; i++) printf(" %.17g", com[a][i]);
        printf(" %.17g %.17g", plan.jerk[0], plan.jerk[1]);
        for (j = 0; j < SW_M; j++)
            printf(" %.17g %.17g %.17g", plan.footsteps[j][0], plan.footsteps[j][1],
                   plan.footsteps[j][2]);
        printf(" %d\n", plan.remaining);
    }
    sw_mpc_free(mpc);
    return 0;
}
