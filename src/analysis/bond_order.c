/* bond_order — Steinhardt q4, q6 and Q4, Q6 with k nearest neighbours.  See
 * bond_order.h. */
#include "bond_order.h"

#include <gsl/gsl_sf_legendre.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/minimage.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* the k nearest neighbours of cell i: their bond vectors d[3k] (insertion into a sorted list) */
static void nearest(const double *pos, size_t n, size_t i, const double L[3], const double invL[3], double offset, int k,
                    double *r2, double *d)
{
    int have = 0;
    for (size_t j = 0; j < n; j++) {
        if (j == i) continue;
        double v[3] = {pos[3 * j] - pos[3 * i], pos[3 * j + 1] - pos[3 * i + 1], pos[3 * j + 2] - pos[3 * i + 2]};
        tsim_le_min_image(v, L, invL, offset, NULL);
        double q = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if (have == k && q >= r2[k - 1]) continue;
        int p = have < k ? have++ : k - 1;
        while (p > 0 && r2[p - 1] > q) {
            r2[p] = r2[p - 1];
            memcpy(d + 3 * p, d + 3 * (p - 1), 3 * sizeof(double));
            p--;
        }
        r2[p] = q;
        memcpy(d + 3 * p, v, 3 * sizeof(double));
    }
}

/* add Y_lm(r̂) for m = 0 … l (re, im) to acc[2 (l + 1)] with weight w */
static void add_ylm(int l, const double v[3], double w, double *acc)
{
    double r = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), ct = v[2] / r, phi = atan2(v[1], v[0]);
    if (ct > 1) ct = 1;
    if (ct < -1) ct = -1;
    for (int m = 0; m <= l; m++) {
        double p = gsl_sf_legendre_sphPlm(l, m, ct);
        acc[2 * m] += w * p * cos(m * phi);
        acc[2 * m + 1] += w * p * sin(m * phi);
    }
}

/* q_l from q_lm, m >= 0 (Y_l,−m = (−1)^m conj Y_lm: |q_l,−m| = |q_lm|) */
static double norm_l(int l, const double *acc)
{
    double s = acc[0] * acc[0] + acc[1] * acc[1];
    for (int m = 1; m <= l; m++) s += 2 * (acc[2 * m] * acc[2 * m] + acc[2 * m + 1] * acc[2 * m + 1]);
    return sqrt(4 * M_PI / (2 * l + 1) * s);
}

static int check(const char *fn, const double *pos, size_t n, const double box[3], double offset, int k, tsim_err *e)
{
    if (!pos || !box) return tsim_err_set(e, TSIM_EINVAL, "%s: pos and box must not be NULL", fn);
    if (n < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 2 cells, got %zu", fn, n);
    if (k < 1 || k > TSIM_BOND_KMAX || (size_t)k > n - 1)
        return tsim_err_set(e, TSIM_EINVAL, "%s: k (neighbours) must be in 1 .. %d and below the %zu cells, got %d", fn,
                            TSIM_BOND_KMAX, n, k);
    for (int a = 0; a < 3; a++)
        if (!(box[a] > 0) || !isfinite(box[a]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: box[%d] must be a finite edge > 0 (µm), got %g", fn, a + 1, box[a]);
    if (!isfinite(offset)) return tsim_err_set(e, TSIM_EINVAL, "%s: offset must be finite, got %g", fn, offset);
    for (size_t i = 0; i < 3 * n; i++)
        if (!isfinite(pos[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: pos[%zu] must be finite", fn, i / 3 + 1);
    return TSIM_OK;
}

int tsim_bond_order(const double *pos, size_t n, const double box[3], double offset, int k, tsim_bond_order_result *out,
                    tsim_err *e)
{
    const char *fn = "tsim_bond_order";
    int s = check(fn, pos, n, box, offset, k, e);
    if (s) return s;
    memset(out, 0, sizeof *out);
    double L[3] = {box[0], box[1], box[2]}, invL[3] = {1 / box[0], 1 / box[1], 1 / box[2]};
    double r2[TSIM_BOND_KMAX], d[3 * TSIM_BOND_KMAX], G4[10] = {0}, G6[14] = {0};
    double s4 = 0, s6 = 0, ss4 = 0, ss6 = 0;
    for (size_t i = 0; i < n; i++) {
        double a4[10] = {0}, a6[14] = {0};
        nearest(pos, n, i, L, invL, offset, k, r2, d);
        for (int j = 0; j < k; j++) {
            add_ylm(4, d + 3 * j, 1.0 / k, a4);
            add_ylm(6, d + 3 * j, 1.0 / k, a6);
        }
        for (int m = 0; m < 10; m++) G4[m] += a4[m] / (double)n;
        for (int m = 0; m < 14; m++) G6[m] += a6[m] / (double)n;
        double q4 = norm_l(4, a4), q6 = norm_l(6, a6);
        s4 += q4, s6 += q6, ss4 += q4 * q4, ss6 += q6 * q6;
    }
    double N = (double)n;
    out->q4 = s4 / N;
    out->q6 = s6 / N;
    out->q6_sq = ss6 / N;
    out->q4_se = sqrt(fmax(0, ss4 / N - out->q4 * out->q4) * N / (N - 1) / N);
    out->q6_se = sqrt(fmax(0, ss6 / N - out->q6 * out->q6) * N / (N - 1) / N);
    out->Q4 = norm_l(4, G4);
    out->Q6 = norm_l(6, G6);
    out->k = k;
    return TSIM_OK;
}
