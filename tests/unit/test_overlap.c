/* test_overlap — overlap Q and χ4 (src/analysis/overlap.c): hand values and the binomial
 * variance of an ensemble.  Every check can fail (known answers, brute force). */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/overlap.h"
#include "check.h"

static gsl_rng *rng;

static void test_overlap_chi4(void)
{
    double f[6] = {1, 5, 19.9, 20, 25, NAN};
    double q;
    size_t used;
    tsim_err e;
    int s = tsim_overlap(f, 6, 20, &q, &used, &e);
    CHECK(s == 0 && used == 5, "overlap: NaN entries skipped");
    CHECK_REL(q, 0.8, 1e-15, "overlap: Q = 4/5 (D2min <= Dc^2 counts)");
    /* three fields of 10 with Q = 0.2, 0.4, 0.6 -> <Q> = 0.4, chi4 = 10 * 0.08/3 */
    double data[30];
    size_t off[3] = {0, 10, 20}, len[3] = {10, 10, 10};
    for (int fi = 0; fi < 3; fi++)
        for (int i = 0; i < 10; i++) data[fi * 10 + i] = i < 2 * (fi + 1) ? 1.0 : 100.0;
    double qm, chi, qe[3];
    s = tsim_chi4(data, off, len, 3, 20, &qm, &chi, qe, &e);
    CHECK(s == 0 && fabs(qe[1] - 0.4) < 1e-15, "chi4: per-field Q");
    CHECK_REL(qm, 0.4, 1e-14, "chi4: <Q> = 0.4");
    CHECK_REL(chi, 10 * 0.08 / 3, 1e-12, "chi4: N(<Q^2> - <Q>^2) = 0.2667");
    /* independent cells below the cutoff with probability p: chi4 -> p(1-p) */
    size_t M = 3000, N = 100;
    double *big = malloc(M * N * sizeof(double));
    size_t *o2 = malloc(M * sizeof(size_t)), *l2 = malloc(M * sizeof(size_t));
    double pq = 0.3;
    for (size_t m = 0; m < M; m++) {
        o2[m] = m * N;
        l2[m] = N;
        for (size_t i = 0; i < N; i++) big[m * N + i] = gsl_rng_uniform(rng) < pq ? 5.0 : 50.0;
    }
    s = tsim_chi4(big, o2, l2, M, 20, &qm, &chi, NULL, &e);
    double want = pq * (1 - pq);
    CHECK(s == 0 && fabs(qm - pq) < 5 * sqrt(want / (M * N)), "chi4 binomial: <Q> = p");
    CHECK(fabs(chi - want) < 5 * want * sqrt(2.0 / M), "chi4 binomial: chi4 = p(1-p) within 5 sigma");
    double allnan[3] = {NAN, NAN, NAN};
    s = tsim_overlap(allnan, 3, 20, &q, &used, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "no valid"), "overlap error: all NaN");
    s = tsim_overlap(f, 6, -1, &q, &used, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "cutoff"), "overlap error: negative cutoff");
    free(big); free(o2); free(l2);
}

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_overlap_chi4();
    gsl_rng_free(rng);
    CHECK_DONE();
}
