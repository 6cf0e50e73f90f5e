/* Replays QP sequences through the vendored DAQP as slipwalk's Python backend drives the
 * installed daqp (solvers/daqp_backend.py, daqp.Model): set up on the first solve of a
 * sequence (default settings, then slipwalk's primal tolerance), after that only the
 * gradient and bounds are updated (and the rows, with the active set kept, when a solve
 * brings new ones), each solve warm-started from the last one of its sequence.
 *
 * stdin: P, then per sequence "n m K", H (n n), A (m n), then K solves, each "a" (1: new
 * rows follow), [A (m n)], f (n), blower (m), bupper (m). tests/test_vendored_daqp.py
 * writes it. stdout: per solve "exitflag iterations x_1 .. x_n lam_1 .. lam_m", or
 * "setup <code>" for a set-up that failed (the next solve sets up again, as in Python).
 */
#include <stdio.h>
#include <stdlib.h>

#include "api.h"
#include "constants.h"
#include "daqp.h"
#include "types.h"
#include "utils.h"

#define PRIMAL_TOL 1e-9 /* solvers/daqp_backend.py's PRIMAL_TOL */

static int read_doubles(double *out, long count) {
    long i;
    for (i = 0; i < count; i++)
        if (scanf("%lf", &out[i]) != 1) return 0;
    return 1;
}

int main(void) {
    int P, p;
    if (scanf("%d", &P) != 1) return 2;
    for (p = 0; p < P; p++) {
        int n, m, K, k, i, ready = 0;
        double *H, *A, *f, *bl, *bu, *x, *lam;
        int *sense;
        DAQPWorkspace *work;
        DAQPProblem qp;
        if (scanf("%d %d %d", &n, &m, &K) != 3) return 2;
        H = malloc(sizeof(double) * (size_t)n * (size_t)n);
        A = malloc(sizeof(double) * (size_t)m * (size_t)n);
        f = malloc(sizeof(double) * (size_t)n);
        bl = malloc(sizeof(double) * (size_t)m);
        bu = malloc(sizeof(double) * (size_t)m);
        x = malloc(sizeof(double) * (size_t)n);
        lam = malloc(sizeof(double) * (size_t)m);
        sense = calloc((size_t)m, sizeof(int));
        work = calloc(1, sizeof(DAQPWorkspace));
        if (!H || !A || !f || !bl || !bu || !x || !lam || !sense || !work) return 2;
        if (!read_doubles(H, (long)n * n) || !read_doubles(A, (long)m * n)) return 2;
        allocate_daqp_settings(work); /* daqp.Model() */
        for (k = 0; k < K; k++) {
            int rows, flag;
            DAQPResult res = {0};
            if (scanf("%d", &rows) != 1) return 2;
            if (rows && !read_doubles(A, (long)m * n)) return 2;
            if (!read_doubles(f, n) || !read_doubles(bl, m) || !read_doubles(bu, m)) return 2;
            if (!ready) { /* Model.setup(H, f, A, bupper, blower), then the settings */
                DAQPSettings defaults = *work->settings;
                for (i = 0; i < m; i++) sense[i] = 0;
                qp.n = n;
                qp.m = m;
                qp.ms = 0;
                qp.H = H;
                qp.f = f;
                qp.A = A;
                qp.bupper = bu;
                qp.blower = bl;
                qp.sense = sense;
                qp.break_points = NULL;
                qp.nh = 0;
                qp.problem_type = 0;
                flag = setup_daqp_main(&qp, work, NULL, 0);
                if (flag < 0) {
                    printf("setup %d\n", flag);
                    allocate_daqp_settings(work);
                    *work->settings = defaults;
                    continue;
                }
                *work->settings = defaults;
                work->settings->primal_tol = PRIMAL_TOL;
                ready = 1;
            } else { /* Model.update(f=, bupper=, blower= [, A=]) */
                int mask = DAQP_UPDATE_v | DAQP_UPDATE_d;
                if (rows) {
                    mask |= DAQP_UPDATE_M | DAQP_UPDATE_sense;
                    qp.sense = work->sense; /* the active set of the last solve is kept */
                }
                daqp_update_ldp(mask, work, &qp);
            }
            res.x = x;
            res.lam = lam;
            daqp_solve(&res, work);
            printf("%d %d", res.exitflag, res.iter);
            for (i = 0; i < n; i++) printf(" %.17g", x[i]);
            for (i = 0; i < m; i++) printf(" %.17g", lam[i]);
            printf("\n");
        }
        if (ready) {
            free_daqp_workspace(work);
            free_daqp_ldp(work);
        } else {
            free(work->settings);
        }
        free(work);
        free(H);
        free(A);
        free(f);
        free(bl);
        free(bu);
        free(x);
        free(lam);
        free(sense);
    }
    return 0;
}
