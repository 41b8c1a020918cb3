/* rng.h — counter-based random numbers (Philox4x32-10, Random123).
 *
 * Every random number in tsim is a pure function of (seed, cell id, step, stream,
 * sub-step): no generator state exists, so results do not depend on how work is
 * split between threads, and a restart needs only the step counter.  Streams:
 */
#ifndef TSIM_RNG_H
#define TSIM_RNG_H
#include <math.h>
#include <stdint.h>

#include <Random123/philox.h>

enum {
    TSIM_STREAM_NOISE = 1,   /* translational active noise, per step (and sub-step) */
    TSIM_STREAM_ORIENT = 2,  /* ABP rotational noise                                */
    TSIM_STREAM_ETA = 3,     /* per-cell viscosity factor (step 0)                   */
    TSIM_STREAM_RADIUS = 4,  /* polydisperse radii (step 0)                          */
    TSIM_STREAM_PLACE = 5,   /* initial placement (step 0)                           */
    TSIM_STREAM_SELECT = 6,  /* random geometries                                    */
    TSIM_STREAM_ORIENT0 = 7  /* initial ABP directions                               */
};

/* Four 32-bit words for (seed, id, step, stream, sub). */
static inline philox4x32_ctr_t tsim_rng_words_(uint64_t seed, uint32_t id, uint64_t step,
                                               uint32_t stream, uint32_t sub)
{
    philox4x32_ctr_t c = {{id, (uint32_t)step, (uint32_t)(step >> 32), (stream << 24) ^ sub}};
    philox4x32_key_t k = {{(uint32_t)seed, (uint32_t)(seed >> 32)}};
    return philox4x32(c, k);
}

/* Uniform in (0, 1) with 53 random bits from two words. */
static inline double tsim_u01_(uint32_t hi, uint32_t lo)
{
    uint64_t b = (((uint64_t)hi << 32) | lo) >> 11;
    return ((double)b + 0.5) * 0x1.0p-53;
}

/* Two independent standard normals (Box–Muller) from one Philox call. */
static inline void tsim_gauss2_(uint64_t seed, uint32_t id, uint64_t step, uint32_t stream,
                                uint32_t sub, double *g0, double *g1)
{
    philox4x32_ctr_t r = tsim_rng_words_(seed, id, step, stream, sub);
    double u1 = tsim_u01_(r.v[0], r.v[1]);
    double u2 = tsim_u01_(r.v[2], r.v[3]);
    double rad = sqrt(-2.0 * log(u1));
    double th = 6.283185307179586 * u2;
    *g0 = rad * cos(th);
    *g1 = rad * sin(th);
}

/* Three independent standard normals for one cell (two Philox calls). */
static inline void tsim_gauss3_(uint64_t seed, uint32_t id, uint64_t step, uint32_t stream,
                                uint32_t sub, double g[3])
{
    double spare;
    tsim_gauss2_(seed, id, step, stream, 2 * sub, &g[0], &g[1]);
    tsim_gauss2_(seed, id, step, stream, 2 * sub + 1, &g[2], &spare);
}

/* One uniform (0,1) for (seed, id, stream, index). */
static inline double tsim_uniform_(uint64_t seed, uint32_t id, uint32_t stream, uint32_t index)
{
    philox4x32_ctr_t r = tsim_rng_words_(seed, id, 0, stream, index);
    return tsim_u01_(r.v[0], r.v[1]);
}
#endif
