/* sw_bench.c: what a C caller pays per tick, for `slipwalk bench`.
 *
 * Reads a walk as examples/c/receding_horizon.c does (stdin), runs it once to warm up
 * (caches, every phase's first set-up), then ROUNDS more times on the same controller
 * (warm starts carried on, as Python's bench does; the walk's memory, sw_mpc_new_walk,
 * forgotten each round), timing each sw_mpc_plan call with
 * CLOCK_MONOTONIC. Prints every timed tick's nanoseconds, one per line, then
 * "final x y" (the CoM at the end of the last round) and "status n0 n1 n2 n3".
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "slipwalk_mpc.h"

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

int main(int argc, char **argv) {
    int K, N, P, k, a, i, round, rounds = argc > 1 ? atoi(argv[1]) : 1, counts[4] = {0};
    double x0, y0, yaw0, com[2][3];
    double *input, *ns, (*steps)[3];
    sw_support support;
    sw_plan plan;
    sw_mpc *mpc = sw_mpc_new();
    if (mpc == NULL || scanf("%d %d %d %lf %lf %lf", &K, &N, &P, &x0, &y0, &yaw0) != 6 ||
        N != SW_N || K < 1)
        return 2;
    steps = (double(*)[3])malloc(sizeof(double) * 3 * (size_t)(P > 0 ? P : 1));
    input = (double *)malloc(sizeof(double) * (size_t)K * (5 + SW_N));
    ns = (double *)malloc(sizeof(double) * (size_t)K * (size_t)(rounds > 0 ? rounds : 1));
    if (steps == NULL || input == NULL || ns == NULL) return 2;
    for (i = 0; i < 3 * P; i++)
        if (scanf("%lf", &steps[i / 3][i % 3]) != 1) return 2;
    for (i = 0; i < K * (5 + SW_N); i++)
        if (scanf("%lf", &input[i]) != 1) return 2;
    for (round = -1; round < rounds; round++) {
        sw_mpc_new_walk(mpc);
        if (P >= 0 && sw_mpc_follow(mpc, (const double(*)[3])steps, P) < 0) return 2;
        for (a = 0; a < 2; a++)
            for (i = 0; i < 3; i++) com[a][i] = 0.0;
        com[0][0] = x0;
        com[1][0] = y0;
        sw_support_heading(&support, x0, y0, yaw0);
        for (k = 0; k < K; k++) {
            const double *row = input + (size_t)k * (5 + SW_N);
            double t0, t1;
            com[0][1] += row[3];
            com[1][1] += row[4];
            t0 = now_ns();
            if (sw_mpc_plan(mpc, (const double(*)[3])com, &support, row, row + 5, &plan) < 0)
                return 1;
            t1 = now_ns();
            if (round >= 0) {
                ns[round * K + k] = t1 - t0;
                counts[plan.status]++;
            }
            sw_lipm_step(mpc, com, plan.jerk);  /* com = A com + B jerk */
            sw_support_advance(mpc, &support, plan.footsteps[0]);
        }
    }
    for (i = 0; i < K * rounds; i++) printf("%.0f\n", ns[i]);
    printf("final %.17g %.17g\n", com[0][0], com[1][0]);
    printf("status %d %d %d %d\n", counts[0], counts[1], counts[2], counts[3]);
    free(steps);
    free(input);
    free(ns);
    sw_mpc_free(mpc);
    return 0;
}
