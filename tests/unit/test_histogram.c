/* test_histogram — histograms (src/analysis/histogram.c): counts, densities and log bins
 * against hand counts.  Every check can fail (known answers, brute force). */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/histogram.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

static void test_histogram(void)
{
    double x[6] = {1, 2, 2, 3, 3, 3};
    double edges[4], cen[3], cnt[3], den[3];
    tsim_hist h = {edges, cen, cnt, den, 0, 0, 0};
    tsim_hist_opts o = {3, 0, 0.5, 3.5};
    tsim_err e;
    int s = tsim_histogram(x, 6, &o, &h, &e);
    CHECK(s == 0 && cnt[0] == 1 && cnt[1] == 2 && cnt[2] == 3, "histogram: counts 1,2,3");
    CHECK_REL(den[2], 0.5, 1e-12, "histogram: density = count/(n width)");
    CHECK(h.peak == den[2] && h.peak_at == 3.0, "histogram: peak and its centre");
    /* log bins: density integrates to 1 and matches a log-uniform pdf 1/(x ln(b/a)) */
    size_t n = 20000;
    double *y = malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++) y[i] = exp(urand(0, log(1000.0)));
    double E[21], C[20], N[20], D[20];
    tsim_hist hl = {E, C, N, D, 0, 0, 0};
    tsim_hist_opts ol = {20, 1, 1, 1000};
    s = tsim_histogram(y, n, &ol, &hl, &e);
    double integ = 0, worst = 0;
    for (int k = 0; k < 20; k++) {
        integ += D[k] * (E[k + 1] - E[k]);
        double want = (log(E[k + 1]) - log(E[k])) / log(1000.0) / (E[k + 1] - E[k]);
        double z = fabs(D[k] - want) / (want / sqrt(n / 20.0));
        if (z > worst) worst = z;
    }
    CHECK(s == 0, "histogram log: status ok");
    CHECK_REL(integ, 1.0, 1e-12, "histogram log: density integrates to 1");
    CHECK(worst < 4.5, "histogram log: density = 1/(x ln 1000) within 4.5 sigma");
    CHECK_REL(C[0], sqrt(E[0] * E[1]), 1e-12, "histogram log: geometric centres");
    y[7] = -1;
    s = tsim_histogram(y, n, &ol, &hl, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "data[8]") && strstr(e.msg, "> 0"), "histogram error: non-positive value for log bins");
    y[7] = NAN;
    ol.log = 0;
    s = tsim_histogram(y, n, &ol, &hl, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "data[8]") && strstr(e.msg, "finite"), "histogram error: NaN named");
    free(y);
}

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_histogram();
    gsl_rng_free(rng);
    CHECK_DONE();
}
