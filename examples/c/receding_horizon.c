/* The README's receding-horizon loop in C, on an export of slipwalk's MPC.
 *
 *   slipwalk export-c paper-s2 --out s2 && make -C s2
 *   cc -std=c99 -Wall -Werror -Is2 examples/c/receding_horizon.c s2/libslipwalk_mpc.a -lm -o walk
 *   python -c "import slipwalk.export as e; print(e.Ticks.of(e.load('paper-s2')).text(), end='')" | ./walk
 *
 * Reads the walk on stdin ("K N", the start "x0 y0", then per tick "vx vy dvx dvy mu_1 ..
 * mu_N": the command, a push added to the CoM velocity, the friction preview) and prints
 * per tick the status, the CoM state after the sample (x x' x'' y y' y''), the jerk and
 * the planned footsteps: what slipwalk.export.Walk.parse reads back.
 */
#include <stdio.h>

#include "slipwalk_mpc.h"

int main(void) {
    int K, N, k, a, i, j;
    double x0, y0, com[2][3] = {{0}};
    double command[3] = {0.0, 0.0, 0.0}, push[2], mu[SW_N];
    sw_support support;
    sw_plan plan;
    sw_mpc *mpc = sw_mpc_new();
    if (mpc == NULL || scanf("%d %d %lf %lf", &K, &N, &x0, &y0) != 4 || N != SW_N) {
        fprintf(stderr, "receding_horizon: no controller, or input not \"K %d\" then x0 y0\n", SW_N);
        return 2;
    }
    sw_support_initial(&support, x0, y0);
    com[0][0] = x0;
    com[1][0] = y0;
    for (k = 0; k < K; k++) {
        if (scanf("%lf %lf %lf %lf", &command[0], &command[1], &push[0], &push[1]) != 4) return 2;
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
        for (j = 0; j < SW_M; j++) printf(" %.17g %.17g", plan.footsteps[j][0], plan.footsteps[j][1]);
        printf("\n");
    }
    sw_mpc_free(mpc);
    return 0;
}
