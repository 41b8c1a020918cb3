/* kern_loops.h — kernel loops that are plain C and left to the compiler to vectorise
 * for each target: included by kernels_scalar.c (baseline) and kernels.c (once per
 * vector target).  No FMA contraction and no reassociation (-ffp-contract=off, no
 * -ffast-math), so every build of a loop gives the same bits; the max is exact.
 */
#ifndef TSIM_KERN_LOOPS_H
#define TSIM_KERN_LOOPS_H
#include <math.h>

static inline unsigned char tsim_cell_flag_(const double *x, double L)
{
    if (!(fabs(x[0]) + fabs(x[1]) + fabs(x[2]) < 1e300)) return 2;
    return (x[0] < 0 || x[0] >= L || x[1] < 0 || x[1] >= L || x[2] < 0 || x[2] >= L) ? 1 : 0;
}

/* The Euler–Maruyama update of cnt cells (kernels.h, euler_block). */
static inline double tsim_euler_block_(double *restrict pos, double *restrict disp, const double *restrict f,
                                const double *restrict ia, const double *restrict nx, const double *restrict ny,
                                const double *restrict nz, int cnt, double h, double ga, double gb, double L,
                                unsigned char *restrict flag)
{
    double bm = 0;
    for (int l = 0; l < cnt; l++) {
        double *xp = pos + 4 * l, *d = disp + 3 * l;
        const double ux = f[3 * l] * ia[l] * h + nx[l], uy = f[3 * l + 1] * ia[l] * h + ny[l];
        const double uz = f[3 * l + 2] * ia[l] * h + nz[l];
        xp[0] += ux + ga * xp[1] * gb;
        xp[1] += uy;
        xp[2] += uz;
        d[0] += ux;
        d[1] += uy;
        d[2] += uz;
        const double s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        bm = s > bm ? s : bm;
        flag[l] = tsim_cell_flag_(xp, L);
    }
    return bm;
}

/* The ranks of k distinct keys (rank[a] = how many keys are below key[a]): the
 * branch-free O(k²) count the list build sorts its short rows with (kernels.h,
 * rank_keys; integer work, so every target gives the same ranks). */
static inline void tsim_rank_keys_(const int *restrict key, int k, int *restrict rank)
{
    for (int a = 0; a < k; a++) { /* vectorised over b */
        const int ka = key[a];
        int r = 0;
        for (int b = 0; b < k; b++) r += key[b] < ka;
        rank[a] = r;
    }
}

/* The Hertz prefactors p[k] = c[k] / sqrt(invRi + invR[k]) of a row (hertz.h,
 * tsim_hertz_pref_inv), in place of invR (kernels.h, prefactors). */
static inline void tsim_prefactors_(const double *restrict c, double invRi, double *restrict invR, int n)
{
    for (int k = 0; k < n; k++) invR[k] = c[k] / sqrt(invRi + invR[k]);
}
#endif
