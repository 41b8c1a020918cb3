/* kernels_scalar.c — the scalar reference of the kernels (kernels.h): plain C, one
 * lane at a time, built for the baseline of the build.  It defines what every vector
 * target must reproduce bit for bit (simd.h, kernels.c), and it is the path of a CPU
 * with no supported vector extension (TSIM_SIMD=scalar forces it).
 */
#include <math.h>

#include "hertz.h"
#include "kern_loops.h"
#include "kernels.h"
#include "minimage.h"
#include "nlist_impl.h"
#include "rng.h"

/* One slice, row by row: each row's contacts in the row's order (partner id). */
static void force_slice(const tsim_force_in *in, int g, double *f, double stab_c, tsim_stab_acc *sa, double *part)
{
    const tsim_nldata *d = in->d;
    const double *pos = in->spos, L = in->L, invL = in->invL, delta = in->delta;
    const int32_t *E = d->gent[g];
    const double *P = d->gpref[g];
    for (int l = 0; l < TSIM_SLICE; l++) {
        const int r = g * TSIM_SLICE + l, i = d->rowid[r], si = d->rslot[r];
        if (i < 0) continue;
        const double xi = pos[4 * si], yi = pos[4 * si + 1], zi = pos[4 * si + 2], Ri = pos[4 * si + 3];
        double fx = 0, fy = 0, fz = 0, ks = 0;
        double sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
        for (int k = 0; k < d->rlen[r]; k++) {
            const int j = E[TSIM_SLICE * k + l];
            double dx = xi - pos[4 * j], dy = yi - pos[4 * j + 1], dz = zi - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            const double r2 = dx * dx + dy * dy + dz * dz, s = Ri + pos[4 * j + 3];
            if (!(r2 < s * s)) continue;
            const double rr = sqrt(r2), h = s - rr;
            double kc;
            const double fr = tsim_hertz(P[TSIM_SLICE * k + l], h, &kc, NULL) / rr;
            const double cx = fr * dx, cy = fr * dy, cz = fr * dz;
            fx += cx;
            fy += cy;
            fz += cz;
            ks += kc;
            if (part) {
                sxx += dx * cx; syy += dy * cy; szz += dz * cz;
                sxy += dx * cy; sxz += dx * cz; syz += dy * cz;
            }
        }
        f[3 * i] = fx;
        f[3 * i + 1] = fy;
        f[3 * i + 2] = fz;
        if (stab_c > 0) tsim_stab_take_(sa, stab_c * d->sia[si] * ks, i);
        if (part) {
            double *pp = part + 8 * (size_t)i;
            pp[0] = sxx; pp[1] = syy; pp[2] = szz; pp[3] = sxy; pp[4] = sxz; pp[5] = syz;
        }
    }
}

/* The candidate filter, slot by slot (float; minimage.h's rule when nr < 0). */
static int filter_row(const tsim_filter_in *in, int r, const tsim_run *ru, int nr, int32_t *out)
{
    const float xi = in->x[r], yi = in->y[r], zi = in->z[r], Ri = in->R[r];
    const float L = in->L, invL = in->invL, delta = in->delta, sk = in->skin;
    int cnt = 0;
    const int gen = nr < 0;
    if (gen) nr = -nr;
    for (int u = 0; u < nr; u++) {
        for (int q = ru[u].a; q < ru[u].b; q++) {
            float dx = xi - in->x[q], dy = yi - in->y[q], dz = zi - in->z[q];
            if (gen) {
                tsim_le_min_image_f(&dx, &dy, &dz, L, invL, delta);
            } else {
                dx = dx + ru[u].ox;
                dy = dy + ru[u].oy;
                dz = dz + ru[u].oz;
            }
            const float r2 = dx * dx + dy * dy + dz * dz, cut = (Ri + in->R[q]) + sk;
            if (r2 < cut * cut && q != r) out[cnt++] = q;
        }
    }
    return cnt;
}

const tsim_kernels tsim_kernels_scalar_ = {
    "scalar", 2, force_slice, filter_row, tsim_gauss3_batch_, tsim_euler_block_, tsim_rank_keys_, tsim_prefactors_,
};
