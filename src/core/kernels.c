/* kernels.c — the vector kernels, written once over simd.h and compiled once per
 * target (Makefile: -DTSIM_KT_AVX512 with -march=x86-64-v4, -DTSIM_KT_AVX2 with
 * -march=x86-64-v3, -DTSIM_KT_NEON on aarch64), each into its own table
 * tsim_kernels_<target>_.  dispatch.c calls only the table the CPU can run.
 *
 * Each kernel does, lane by lane, the operations of the scalar reference
 * (kernels_scalar.c) in the same order, so every target gives the same bits:
 *   force_slice  VD rows of a slice at a time; lane l accumulates row l's contacts one
 *                by one in the row's order (partner id); contacts are selected with a
 *                bit mask, so there is no data-dependent branch but "no contact in any
 *                lane";
 *   filter_row   VF candidate slots at a time, float, compressed in slot order;
 *   gauss3       Philox4x32-10 in 64-bit lanes (the 32×32→64 product), the 53-bit
 *                uniforms, then Box–Muller with tsim's own log and sincos (rng.h);
 *   euler_block  the update of kern_loops.h, vectorised by the compiler for the target.
 */
#include <math.h>

#include "kernels.h"
#include "nlist_impl.h"
#include "rng.h"
#include "simd.h"

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define KT(x) CAT(CAT(x, TSIM_KT_NAME), _)
#define STR_(x) #x
#define STR(x) STR_(x)

/* ---- forces ---------------------------------------------------------------- */

typedef struct { vd fx, fy, fz, ks, sxx, syy, szz, sxy, sxz, syz; } acc_t;

/* Rows o .. o+VD−1 of slice g: contacts in column order, sums per lane. */
static inline __attribute__((always_inline)) void
rows_force(const tsim_force_in *in, int g, int o, acc_t *a, const int want_stress, const int want_stab)
{
    const tsim_nldata *d = in->d;
    const int32_t *E = d->gent[g];
    const double *P = d->gpref[g], *pos = in->spos;
    const int w = d->gw[g];
    const vd vL = vd_set1(in->L), vinvL = vd_set1(in->invL), vdel = vd_set1(in->delta), c15 = vd_set1(1.5);
    vd xi, yi, zi, Ri;
    vd_rows(pos, d->rslot + g * TSIM_SLICE + o, &xi, &yi, &zi, &Ri);
    const vd len = vd_from_i32(d->rlen + g * TSIM_SLICE + o);
    for (int k = 0; k < w; k++) {
        const vdm live = vd_lt(vd_set1((double)k), len);
        vd xj, yj, zj, Rj;
        vd_rows(pos, E + TSIM_SLICE * k + o, &xj, &yj, &zj, &Rj);
        vd dx = xi - xj, dy = yi - yj, dz = zi - zj;
        const vd ny = vd_round(dy * vinvL); /* minimage.h: y first, its δ into x */
        dy = dy - ny * vL;
        dx = dx - ny * vdel;
        dx = dx - vd_round(dx * vinvL) * vL;
        dz = dz - vd_round(dz * vinvL) * vL;
        const vd r2 = (dx * dx + dy * dy) + dz * dz, s = Ri + Rj;
        const vdm c = vdm_and(live, vd_lt(r2, s * s));
        if (!vdm_any(c)) continue;
        const vd p = vd_load(P + TSIM_SLICE * k + o);
        const vd rr = vd_sqrt(r2), h = s - rr, sh = vd_sqrt(h); /* hertz.h, lane by lane */
        const vd fr = ((p * h) * sh) / rr;
        const vd cx = fr * dx, cy = fr * dy, cz = fr * dz;
        a->fx = a->fx + vd_keep(c, cx);
        a->fy = a->fy + vd_keep(c, cy);
        a->fz = a->fz + vd_keep(c, cz);
        if (want_stress) {
            a->sxx = a->sxx + vd_keep(c, dx * cx);
            a->syy = a->syy + vd_keep(c, dy * cy);
            a->szz = a->szz + vd_keep(c, dz * cz);
            a->sxy = a->sxy + vd_keep(c, dx * cy);
            a->sxz = a->sxz + vd_keep(c, dx * cz);
            a->syz = a->syz + vd_keep(c, dy * cz);
        }
        if (want_stab) a->ks = a->ks + vd_keep(c, (c15 * p) * sh);
    }
}

static inline __attribute__((always_inline)) void
rows_store(const tsim_force_in *in, int g, int o, const acc_t *a, double *f, double stab_c, tsim_stab_acc *sa,
           double *part)
{
    const tsim_nldata *d = in->d;
    double ax[VD], ay[VD], az[VD], ak[VD];
    vd_store(ax, a->fx);
    vd_store(ay, a->fy);
    vd_store(az, a->fz);
    vd_store(ak, a->ks);
    for (int l = 0; l < VD; l++) {
        const int r = g * TSIM_SLICE + o + l, i = d->rowid[r];
        if (i < 0) continue;
        f[3 * i] = ax[l];
        f[3 * i + 1] = ay[l];
        f[3 * i + 2] = az[l];
        if (stab_c > 0) tsim_stab_take_(sa, stab_c * d->sia[d->rslot[r]] * ak[l], i);
    }
    if (!part) return;
    double q[6][VD];
    vd_store(q[0], a->sxx);
    vd_store(q[1], a->syy);
    vd_store(q[2], a->szz);
    vd_store(q[3], a->sxy);
    vd_store(q[4], a->sxz);
    vd_store(q[5], a->syz);
    for (int l = 0; l < VD; l++) {
        const int i = d->rowid[g * TSIM_SLICE + o + l];
        if (i < 0) continue;
        for (int c = 0; c < 6; c++) part[8 * (size_t)i + c] = q[c][l];
    }
}

static inline __attribute__((always_inline)) void
slice_v(const tsim_force_in *in, int g, double *f, double stab_c, tsim_stab_acc *sa, double *part,
        const int want_stress, const int want_stab)
{
    for (int o = 0; o < TSIM_SLICE; o += VD) {
        const vd z = vd_zero();
        acc_t a = {z, z, z, z, z, z, z, z, z, z};
        rows_force(in, g, o, &a, want_stress, want_stab);
        rows_store(in, g, o, &a, f, stab_c, sa, part);
    }
}

/* The four variants (stress or not, stability or not) as separate loops. */
static void force_slice(const tsim_force_in *in, int g, double *f, double stab_c, tsim_stab_acc *sa, double *part)
{
    if (part) {
        if (stab_c > 0) slice_v(in, g, f, stab_c, sa, part, 1, 1);
        else slice_v(in, g, f, stab_c, sa, part, 1, 0);
    } else {
        if (stab_c > 0) slice_v(in, g, f, stab_c, sa, NULL, 0, 1);
        else slice_v(in, g, f, stab_c, sa, NULL, 0, 0);
    }
}

/* ---- the list build's candidate filter ------------------------------------- */

static int filter_row(const tsim_filter_in *in, int r, const tsim_run *ru, int nr, int32_t *out)
{
    const vf xi = vf_set1(in->x[r]), yi = vf_set1(in->y[r]), zi = vf_set1(in->z[r]), Ri = vf_set1(in->R[r]);
    const vf vsk = vf_set1(in->skin), vL = vf_set1(in->L), vinvL = vf_set1(in->invL), vdel = vf_set1(in->delta);
    const int gen = nr < 0;
    int cnt = 0;
    if (gen) nr = -nr;
    for (int u = 0; u < nr; u++) {
        const vf ox = vf_set1(ru[u].ox), oy = vf_set1(ru[u].oy), oz = vf_set1(ru[u].oz);
        for (int q = ru[u].a; q < ru[u].b; q += VF) {
            vf dx = xi - vf_load(in->x + q), dy = yi - vf_load(in->y + q), dz = zi - vf_load(in->z + q);
            const vf Rj = vf_load(in->R + q);
            if (gen) {
                const vf ny = vf_round(dy * vinvL);
                dy = dy - ny * vL;
                dx = dx - ny * vdel;
                dx = dx - vf_round(dx * vinvL) * vL;
                dz = dz - vf_round(dz * vinvL) * vL;
            } else {
                dx = dx + ox;
                dy = dy + oy;
                dz = dz + oz;
            }
            const vf r2 = (dx * dx + dy * dy) + dz * dz, cut = (Ri + Rj) + vsk;
            vfm m = vfm_and(vfm_first(ru[u].b - q), vf_lt(r2, cut * cut));
            m = vfm_clear_lane(m, r - q);
            cnt += vfm_compress_iota(m, q, out + cnt);
        }
    }
    return cnt;
}

/* ---- noise ------------------------------------------------------------------- */

/* The four uniforms of tsim_gauss3_ for count cells (layout of tsim_uniforms4_batch_). */
static void uniforms4(uint64_t seed, uint32_t id0, int count, uint64_t step, uint32_t stream, uint32_t sub,
                      double *restrict u)
{
    const uint32_t k0 = (uint32_t)seed, k1 = (uint32_t)(seed >> 32), s0 = (uint32_t)step, s1 = (uint32_t)(step >> 32);
    const vu M0 = vu_set1(0xD2511F53u), M1 = vu_set1(0xCD9E8D57u), lo32 = vu_set1(0xFFFFFFFFu);
    const vd half = vd_set1(0.5), scale = vd_set1(0x1.0p-53);
    for (int hf = 0; hf < 2; hf++) {
        const uint32_t w3 = (stream << 24) ^ (2 * sub + (uint32_t)hf);
        double *ua = u + 128 * hf, *ub = ua + 64;
        int l = 0;
        for (; l + VD <= count; l += VD) {
            vu c0 = vu_iota(id0 + (uint32_t)l), c1 = vu_set1(s0), c2 = vu_set1(s1), c3 = vu_set1(w3);
            uint32_t ka = k0, kb = k1;
            for (int rd = 0; rd < 10; rd++) {
                /* only the low 32 bits of a lane are meaningful: vu_mul32 reads those,
                 * p >> 32 is the product's high word exactly */
                const vu p0 = vu_mul32(M0, c0), p1 = vu_mul32(M1, c2);
                const vu n0 = (p1 >> 32) ^ c1 ^ vu_set1(ka), n2 = (p0 >> 32) ^ c3 ^ vu_set1(kb);
                c1 = p1;
                c3 = p0;
                c0 = n0;
                c2 = n2;
                ka += 0x9E3779B9u;
                kb += 0xBB67AE85u;
            }
            const vu b1 = ((c0 << 32) | (c1 & lo32)) >> 11, b2 = ((c2 << 32) | (c3 & lo32)) >> 11;
            vd_store(ua + l, (vu53_to_vd(b1) + half) * scale);
            vd_store(ub + l, (vu53_to_vd(b2) + half) * scale);
        }
        for (; l < count; l++) {
            tsim_philox_out a = tsim_philox_(id0 + (uint32_t)l, s0, s1, w3, k0, k1);
            ua[l] = tsim_u01_(a.v[0], a.v[1]);
            ub[l] = tsim_u01_(a.v[2], a.v[3]);
        }
    }
}

#include "kern_loops.h"

/* tsim_log_ (rng.h) lane by lane: the same operations in the same order; the
 * exponent's conversion to double is exact either way. */
static inline vd v_log(vd x)
{
    const vu b = vd_bits(x);
    vd m = vd_from_bits((b & vu_set1(0x000FFFFFFFFFFFFFull)) | vu_set1(0x3FF0000000000000ull));
    const vdm big = vd_lt(vd_set1(1.4142135623730951), m);
    m = vd_select(big, 0.5 * m, m);
    const vd de = (vu52_to_vd(b >> 52) - 1023.0) + vd_keep(big, vd_set1(1.0));
    const vd f = m - 1.0;
    const vd s = f / (2.0 + f), s2 = s * s;
    const vd P = 1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 * (1.0 / 13 +
                 s2 * (1.0 / 15 + s2 * (1.0 / 17 + s2 * (1.0 / 19 + s2 * (1.0 / 21)))))))));
    const vd lm = 2.0 * s + 2.0 * s * (s2 * P);
    return de * 0.6931471803691238 + (de * 1.9082149292705877e-10 + lm);
}

/* tsim_sincos2pi_ (rng.h) lane by lane: the quadrant q ∈ {−2, …, 2} selects and
 * negates exactly as the scalar k = q & 3 does. */
static inline void v_sincos2pi(vd u, vd *c, vd *s)
{
    const vd t = u - vd_round(u);
    const vd q = vd_round(4.0 * t);
    const vd w = t - 0.25 * q, w2 = w * w;
    const vd S = w * (6.283185307179586 + w2 * (-41.34170224039976 + w2 * (81.60524927607506 +
                 w2 * (-76.70585975306139 + w2 * (42.058693944897655 + w2 * (-15.09464257682299 +
                 w2 * (3.819952584848282 + w2 * (-0.7181223017785006 + w2 * (0.10422916220813984 +
                 w2 * -0.012031585942120627)))))))));
    const vd C = 1.0 + w2 * (-19.739208802178716 + w2 * (64.9393940226683 + w2 * (-85.45681720669373 +
                 w2 * (60.24464137187666 + w2 * (-26.4262567833744 + w2 * (7.903536371318469 +
                 w2 * (-1.714390711088672 + w2 * (0.28200596845579123 + w2 * -0.03638284114254567))))))));
    const vdm q1 = vd_eq(q, vd_set1(1.0)), qm1 = vd_eq(q, vd_set1(-1.0));
    const vdm q2 = vdm_or(vd_eq(q, vd_set1(2.0)), vd_eq(q, vd_set1(-2.0)));
    const vdm odd = vdm_or(q1, qm1);                     /* k = 1 or 3 */
    const vd cs = vd_select(odd, S, C), sn = vd_select(odd, C, S);
    *c = vd_select(vdm_or(q1, q2), -cs, cs);             /* k = 1 or 2 */
    *s = vd_select(vdm_or(q2, qm1), -sn, sn);            /* k = 2 or 3 */
}

static void gauss3(uint64_t seed, uint32_t id0, int count, uint64_t step, uint32_t stream, uint32_t sub,
                   double *gx, double *gy, double *gz)
{
    double u[256];
    uniforms4(seed, id0, count, step, stream, sub, u);
    int l = 0;
    for (; l + VD <= count; l += VD) {
        const vd ra = vd_sqrt(-2.0 * v_log(vd_load(u + l))), rb = vd_sqrt(-2.0 * v_log(vd_load(u + 128 + l)));
        vd ca, sa, cb, sb;
        v_sincos2pi(vd_load(u + 64 + l), &ca, &sa);
        v_sincos2pi(vd_load(u + 192 + l), &cb, &sb);
        vd_store(gx + l, ra * ca);
        vd_store(gy + l, ra * sa);
        vd_store(gz + l, rb * cb);
    }
    for (; l < count; l++) { /* the tail: the scalar functions */
        double ra = sqrt(-2.0 * tsim_log_(u[l])), rb = sqrt(-2.0 * tsim_log_(u[128 + l])), ca, sa, cb, sb;
        tsim_sincos2pi_(u[64 + l], &ca, &sa);
        tsim_sincos2pi_(u[192 + l], &cb, &sb);
        gx[l] = ra * ca;
        gy[l] = ra * sa;
        gz[l] = rb * cb;
    }
}

#if defined(TSIM_KT_AVX2)
int32_t tsim_avx2_compress_lut_[256][8];
void tsim_kern_avx2_init_(void)
{
    for (unsigned b = 0; b < 256; b++) {
        int c = 0;
        for (int l = 0; l < 8; l++)
            if (b >> l & 1) tsim_avx2_compress_lut_[b][c++] = l;
        for (; c < 8; c++) tsim_avx2_compress_lut_[b][c] = 0;
    }
}
#endif

const tsim_kernels KT(tsim_kernels_) = {
    STR(TSIM_KT_NAME), VF >= 8 ? 1 : 2, force_slice, filter_row, gauss3, tsim_euler_block_, tsim_rank_keys_, tsim_prefactors_,
};
