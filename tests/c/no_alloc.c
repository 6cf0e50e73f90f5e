/* After sw_mpc_new, the per-tick function allocates nothing and makes no system call.
 *
 * Linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free: every call the
 * library makes to the allocator goes through the counters below. The walk (stdin, as
 * examples/c/receding_horizon.c reads it; a footstep plan is handed over before the loop)
 * is read first; between the two marker writes
 * the program runs only the loop, so `strace` shows any system call the loop makes.
 * Prints "allocations N frees N ticks K statuses s0 s1 s2 s3".
 */
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "slipwalk_mpc.h"

static int counting = 0, allocations = 0, frees = 0;
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t s);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n) { allocations += counting; return __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t s) { allocations += counting; return __real_calloc(n, s); }
void *__wrap_realloc(void *p, size_t n) { allocations += counting; return __real_realloc(p, n); }
void __wrap_free(void *p) { frees += counting; __real_free(p); }

int main(void) {
    int K, N, P, k, i, statuses[4] = {0};
    double x0, y0, yaw0, com[2][3] = {{0}};
    static double input[20000 * (5 + SW_N)], steps[1000][3];
    sw_support support;
    sw_plan plan;
    sw_mpc *mpc = sw_mpc_new();
    if (mpc == NULL || scanf("%d %d %d %lf %lf %lf", &K, &N, &P, &x0, &y0, &yaw0) != 6 ||
        N != SW_N || K > 20000 || P > 1000)
        return 2;
    for (i = 0; i < 3 * P; i++)
        if (scanf("%lf", &steps[i / 3][i % 3]) != 1) return 2;
    for (i = 0; i < K * (5 + SW_N); i++)
        if (scanf("%lf", &input[i]) != 1) return 2;
    if (P >= 0 && sw_mpc_follow(mpc, (const double(*)[3])steps, P) < 0) return 2;
    sw_support_heading(&support, x0, y0, yaw0);
    com[0][0] = x0;
    com[1][0] = y0;
    if (write(2, "loop-begin\n", 11) != 11) return 2;
    counting = 1;
    for (k = 0; k < K; k++) {
        const double *row = input + k * (5 + SW_N);
        com[0][1] += row[3];
        com[1][1] += row[4];
        if (sw_mpc_plan(mpc, (const double(*)[3])com, &support, row, row + 5, &plan) < 0)
            return 1;
        statuses[plan.status]++;
        sw_lipm_step(mpc, com, plan.jerk);  /* com = A com + B jerk */
        sw_support_advance(mpc, &support, plan.footsteps[0]);
    }
    counting = 0;
    if (write(2, "loop-end\n", 9) != 9) return 2;
    printf("allocations %d frees %d ticks %d statuses %d %d %d %d\n", allocations, frees, K,
           statuses[0], statuses[1], statuses[2], statuses[3]);
    sw_mpc_free(mpc);
    return 0;
}
