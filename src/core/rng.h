/* rng.h — counter-based random numbers (Philox4x32-10, as in Random123).
 *
 * Every random number in tsim is a pure function of (seed, cell id, step, stream,
 * sub-step): no generator state exists, so results do not depend on how work is
 * split between threads, and a restart needs only the step counter.
 *
 * Philox4x32-10 is written out here (Salmon et al., SC'11: ten rounds of two
 * 32×32→64-bit products, Weyl key schedule); it gives the same words as
 * Random123's philox4x32 (tests/unit/test_perfpaths.c checks this), and being plain
 * integer C in a loop the compiler vectorises it.
 *
 * Gaussians: Box–Muller, g0 = √(−2 ln u1) cos 2πu2, g1 = √(−2 ln u1) sin 2πu2,
 * with 53-bit uniforms u ∈ (0,1).  ln and sincos(2πu) are tsim's own (below):
 * accurate to about one ulp, branch-free, vectorisable, and the same bits on every
 * machine and in scalar or SIMD code — so a normal is exact to double precision
 * statistics (tests: moments, tail fraction, independence) and the batched noise
 * of the integrator equals the scalar tsim_gauss3_ bit for bit.
 *
 * Streams: */
#ifndef TSIM_RNG_H
#define TSIM_RNG_H
#include <math.h>
#include <stdint.h>
#include <string.h>

enum {
    TSIM_STREAM_NOISE = 1,   /* translational active noise, per step (and sub-step) */
    TSIM_STREAM_ORIENT = 2,  /* ABP rotational noise                                */
    TSIM_STREAM_ETA = 3,     /* per-cell viscosity factor (step 0)                   */
    TSIM_STREAM_RADIUS = 4,  /* polydisperse radii (step 0)                          */
    TSIM_STREAM_PLACE = 5,   /* initial placement (step 0)                           */
    TSIM_STREAM_SELECT = 6,  /* random geometries                                    */
    TSIM_STREAM_ORIENT0 = 7, /* initial ABP directions                               */
    TSIM_STREAM_GRID = 8     /* coupled noise: increments on a fixed time grid        */
};

typedef struct { uint32_t v[4]; } tsim_philox_out;

/* Philox4x32-10 of counter (c0..c3) under key (k0, k1). */
static inline tsim_philox_out tsim_philox_(uint32_t c0, uint32_t c1, uint32_t c2, uint32_t c3,
                                            uint32_t k0, uint32_t k1)
{
    for (int r = 0; r < 10; r++) {
        uint64_t p0 = (uint64_t)0xD2511F53u * c0, p1 = (uint64_t)0xCD9E8D57u * c2;
        uint32_t n0 = (uint32_t)(p1 >> 32) ^ c1 ^ k0, n2 = (uint32_t)(p0 >> 32) ^ c3 ^ k1;
        c1 = (uint32_t)p1;
        c3 = (uint32_t)p0;
        c0 = n0;
        c2 = n2;
        k0 += 0x9E3779B9u;
        k1 += 0xBB67AE85u;
    }
    tsim_philox_out o = {{c0, c1, c2, c3}};
    return o;
}

/* Four 32-bit words for (seed, id, step, stream, sub). */
static inline tsim_philox_out tsim_rng_words_(uint64_t seed, uint32_t id, uint64_t step,
                                              uint32_t stream, uint32_t sub)
{
    return tsim_philox_(id, (uint32_t)step, (uint32_t)(step >> 32), (stream << 24) ^ sub,
                        (uint32_t)seed, (uint32_t)(seed >> 32));
}

/* Uniform in (0, 1) with 53 random bits from two words. */
static inline double tsim_u01_(uint32_t hi, uint32_t lo)
{
    uint64_t b = (((uint64_t)hi << 32) | lo) >> 11;
    return ((double)b + 0.5) * 0x1.0p-53;
}

/* Natural log of a positive normal double: x = 2^e m, m ∈ [√½, √2),
 * ln m = 2 atanh(s), s = (m−1)/(m+1), |s| < 0.172, series to s^21 (truncation
 * < 1e-19 relative); e ln 2 with ln 2 split so that e·ln2_hi is exact. */
static inline double tsim_log_(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    int64_t e = (int64_t)(b >> 52) - 1023;
    uint64_t mb = (b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull;
    double m;
    memcpy(&m, &mb, sizeof m);
    int64_t big = m > 1.4142135623730951;
    m = big ? 0.5 * m : m;
    e += big;
    double f = m - 1.0; /* exact */
    double s = f / (2.0 + f), s2 = s * s;
    double P = 1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 * (1.0 / 13 +
               s2 * (1.0 / 15 + s2 * (1.0 / 17 + s2 * (1.0 / 19 + s2 * (1.0 / 21)))))))));
    double lm = 2.0 * s + 2.0 * s * (s2 * P);
    double de = (double)e;
    return de * 0.6931471803691238 + (de * 1.9082149292705877e-10 + lm);
}

/* cos 2πu and sin 2πu for any finite u: u − round(u) and the quadrant split are
 * exact, so the polynomials (Taylor to w^19 / w^18 on |w| <= 1/8, truncation
 * < 1e-20) see an exact argument. */
static inline void tsim_sincos2pi_(double u, double *c, double *s)
{
    double t = u - nearbyint(u);
    double q = nearbyint(4.0 * t);
    double w = t - 0.25 * q, w2 = w * w;
    double S = w * (6.283185307179586 + w2 * (-41.34170224039976 + w2 * (81.60524927607506 +
               w2 * (-76.70585975306139 + w2 * (42.058693944897655 + w2 * (-15.09464257682299 +
               w2 * (3.819952584848282 + w2 * (-0.7181223017785006 + w2 * (0.10422916220813984 +
               w2 * -0.012031585942120627)))))))));
    double C = 1.0 + w2 * (-19.739208802178716 + w2 * (64.9393940226683 + w2 * (-85.45681720669373 +
               w2 * (60.24464137187666 + w2 * (-26.4262567833744 + w2 * (7.903536371318469 +
               w2 * (-1.714390711088672 + w2 * (0.28200596845579123 + w2 * -0.03638284114254567))))))));
    int64_t k = ((int64_t)q) & 3;
    double cs = (k & 1) ? S : C, sn = (k & 1) ? C : S;
    *c = (k == 1 || k == 2) ? -cs : cs;
    *s = (k >= 2) ? -sn : sn;
}

/* Two independent standard normals (Box–Muller) from one Philox call. */
static inline void tsim_gauss2_(uint64_t seed, uint32_t id, uint64_t step, uint32_t stream,
                                uint32_t sub, double *g0, double *g1)
{
    tsim_philox_out r = tsim_rng_words_(seed, id, step, stream, sub);
    double u1 = tsim_u01_(r.v[0], r.v[1]);
    double u2 = tsim_u01_(r.v[2], r.v[3]);
    double rad = sqrt(-2.0 * tsim_log_(u1)), c, s;
    tsim_sincos2pi_(u2, &c, &s);
    *g0 = rad * c;
    *g1 = rad * s;
}

/* Three independent standard normals for one cell (two Philox calls, sub-indices
 * 2·sub and 2·sub+1; the fourth normal is not used). */
static inline void tsim_gauss3_(uint64_t seed, uint32_t id, uint64_t step, uint32_t stream,
                                uint32_t sub, double g[3])
{
    double spare;
    tsim_gauss2_(seed, id, step, stream, 2 * sub, &g[0], &g[1]);
    tsim_gauss2_(seed, id, step, stream, 2 * sub + 1, &g[2], &spare);
}

/* The four uniforms of tsim_gauss3_ for cells id0 .. id0+count-1 (count <= 64):
 * u[0..count) and u[64..) from the call with sub-index 2·sub, u[128..), u[192..)
 * from 2·sub+1.  The scalar reference of the vector kernels' uniforms (kernels.c):
 * integer work, then exact conversions, so every target gives the same bits. */
static inline void tsim_uniforms4_batch_(uint64_t seed, uint32_t id0, int count, uint64_t step,
                                         uint32_t stream, uint32_t sub, double *restrict u)
{
    const uint32_t k0 = (uint32_t)seed, k1 = (uint32_t)(seed >> 32);
    const uint32_t s0 = (uint32_t)step, s1 = (uint32_t)(step >> 32);
    for (int half = 0; half < 2; half++) {
        const uint32_t w3 = (stream << 24) ^ (2 * sub + (uint32_t)half);
        double *ua = u + 128 * half, *ub = ua + 64;
        int l = 0;
        for (; l < count; l++) {
            tsim_philox_out a = tsim_philox_(id0 + (uint32_t)l, s0, s1, w3, k0, k1);
            ua[l] = tsim_u01_(a.v[0], a.v[1]);
            ub[l] = tsim_u01_(a.v[2], a.v[3]);
        }
    }
}

/* Box–Muller on the uniforms of tsim_uniforms4_batch_ into gx, gy, gz (count <= 64):
 * the floating-point loop of every target (compiled per target, vectorised by the
 * compiler: kernels.c, kernels_scalar.c); the same bits as tsim_gauss3_. */
static inline void tsim_box_muller3_(const double *restrict u, int count, double *restrict gx,
                                     double *restrict gy, double *restrict gz)
{
#pragma omp simd
    for (int l = 0; l < count; l++) {
        double ra = sqrt(-2.0 * tsim_log_(u[l])), rb = sqrt(-2.0 * tsim_log_(u[128 + l]));
        double ca, sa, cb, sb;
        tsim_sincos2pi_(u[64 + l], &ca, &sa);
        tsim_sincos2pi_(u[192 + l], &cb, &sb);
        gx[l] = ra * ca;
        gy[l] = ra * sa;
        gz[l] = rb * cb;
        (void)sb;
    }
}

/* tsim_gauss3_ for cells id0 .. id0+count-1 (count <= 64) into gx, gy, gz: the
 * scalar reference of the kernels' gauss3 (kernels.h), the same bits as the
 * per-cell call. */
static inline void tsim_gauss3_batch_(uint64_t seed, uint32_t id0, int count, uint64_t step,
                                      uint32_t stream, uint32_t sub, double *restrict gx,
                                      double *restrict gy, double *restrict gz)
{
    double u[256];
    tsim_uniforms4_batch_(seed, id0, count, step, stream, sub, u);
    tsim_box_muller3_(u, count, gx, gy, gz);
}

/* One uniform (0,1) for (seed, id, stream, index). */
static inline double tsim_uniform_(uint64_t seed, uint32_t id, uint32_t stream, uint32_t index)
{
    tsim_philox_out r = tsim_rng_words_(seed, id, 0, stream, index);
    return tsim_u01_(r.v[0], r.v[1]);
}
#endif
