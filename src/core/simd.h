/* simd.h — the width-generic vector layer under tsim's kernels (kernels.c).
 *
 * One kernel source, several instruction sets: kernels.c is compiled once per
 * vector target with that target's flags and one of
 *   TSIM_KT_AVX512  (x86-64-v4: AVX-512 F/VL/DQ/BW; 8 doubles, 16 floats a register)
 *   TSIM_KT_AVX2    (x86-64-v3: AVX2;               4 doubles,  8 floats)
 *   TSIM_KT_NEON    (aarch64 Advanced SIMD;         2 doubles,  4 floats)
 * and this header gives it the same small API on each: vector types with the C
 * operators (+ − * / ^ & | >> on GCC/Clang vector types), and the few primitives
 * whose instructions differ per ISA — sqrt, round to nearest (ties to even),
 * lane masks, loading the coordinate rows of VD cells (x, y, z, R; row loads and
 * transposes, not gathers: gathers are slow on AVX2), compressing accepted lanes,
 * the 32×32→64-bit product of Philox and the exact conversion of a 53-bit integer
 * to double.  Everything else — the algorithms — is written once in kernels.c.
 *
 * The same bits on every target: every primitive is an IEEE-rounded operation that
 * the scalar reference (kernels_scalar.c, force.c's slice_scalar) performs on each
 * lane in the same order; FMA contraction is off (-ffp-contract=off), masked-off
 * lanes are zeroed with a bit mask, never blended through arithmetic.  The tests
 * hold every target equal to the scalar path (tests/unit/test_perfpaths.c).
 */
#ifndef TSIM_SIMD_H
#define TSIM_SIMD_H
#include <stdint.h>
#include <string.h>

#if defined(TSIM_KT_AVX512)
#include <immintrin.h>
#define TSIM_KT_NAME avx512
#define VD 8  /* doubles per vector */
#define VF 16 /* floats per vector  */
typedef __m512d vd;
typedef __mmask8 vdm;   /* a mask of VD lanes */
typedef __m512 vf;
typedef __mmask16 vfm;  /* a mask of VF lanes */
typedef uint64_t vu __attribute__((vector_size(64)));

static inline vd vd_set1(double x) { return _mm512_set1_pd(x); }
static inline vd vd_zero(void) { return _mm512_setzero_pd(); }
static inline vd vd_load(const double *p) { return _mm512_loadu_pd(p); }
static inline void vd_store(double *p, vd v) { _mm512_storeu_pd(p, v); }
static inline vd vd_sqrt(vd v) { return _mm512_sqrt_pd(v); }
static inline vd vd_round(vd v) { return _mm512_roundscale_pd(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
static inline vd vd_from_i32(const int32_t *p) { return _mm512_cvtepi32_pd(_mm256_loadu_si256((const __m256i *)p)); }
static inline vdm vd_lt(vd a, vd b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
static inline vdm vdm_and(vdm a, vdm b) { return a & b; }
static inline int vdm_any(vdm m) { return m != 0; }
static inline vd vd_keep(vdm m, vd v) { return _mm512_maskz_mov_pd(m, v); } /* v where m, +0 elsewhere */
static inline vd vd_select(vdm m, vd a, vd b) { return _mm512_mask_blend_pd(m, b, a); } /* m ? a : b */
static inline vdm vd_eq(vd a, vd b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
static inline vdm vdm_or(vdm a, vdm b) { return a | b; }
static inline vu vd_bits(vd v) { return (vu)_mm512_castpd_si512(v); }
static inline vd vd_from_bits(vu b) { return _mm512_castsi512_pd((__m512i)b); }

/* x, y, z, R of the cells idx[0..7] (rows of pos, stride 4). */
static inline void vd_rows(const double *pos, const int32_t *idx, vd *X, vd *Y, vd *Z, vd *R)
{
#define ROW2(a, b) _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(pos + 4 * (long)idx[a])), \
                                      _mm256_loadu_pd(pos + 4 * (long)idx[b]), 1)
    const __m512d z0 = ROW2(0, 4), z1 = ROW2(1, 5), z2 = ROW2(2, 6), z3 = ROW2(3, 7);
#undef ROW2
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1), t1 = _mm512_unpackhi_pd(z0, z1);
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3), t3 = _mm512_unpackhi_pd(z2, z3);
    const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    *X = _mm512_permutex2var_pd(t0, lo, t2);
    *Z = _mm512_permutex2var_pd(t0, hi, t2);
    *Y = _mm512_permutex2var_pd(t1, lo, t3);
    *R = _mm512_permutex2var_pd(t1, hi, t3);
}

static inline vf vf_set1(float x) { return _mm512_set1_ps(x); }
static inline vf vf_load(const float *p) { return _mm512_loadu_ps(p); }
static inline vf vf_round(vf v) { return _mm512_roundscale_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
static inline vfm vf_lt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline vfm vfm_first(int n) { return n >= 16 ? (vfm)0xFFFF : (vfm)((1u << n) - 1); }
static inline vfm vfm_and(vfm a, vfm b) { return a & b; }
static inline vfm vfm_clear_lane(vfm m, int l) { return l >= 0 && l < 16 ? (vfm)(m & ~(1u << l)) : m; }
/* out[0..] = q0 + l for the lanes l of m, in lane order; returns their number. */
static inline int vfm_compress_iota(vfm m, int32_t q0, int32_t *out)
{
    const __m512i iota = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i qv = _mm512_add_epi32(_mm512_set1_epi32(q0), iota);
    _mm512_storeu_si512((void *)out, _mm512_maskz_compress_epi32(m, qv));
    return __builtin_popcount((unsigned)m);
}

/* the low 32 bits of each lane of a times those of b, as 64-bit products */
static inline vu vu_mul32(vu a, vu b) { return (vu)_mm512_mul_epu32((__m512i)a, (__m512i)b); }
/* (double)b for b < 2^53 (exact) */
static inline vd vu53_to_vd(vu b) { return _mm512_cvtepu64_pd((__m512i)b); }
static inline vu vu_iota(uint64_t a) { return (vu)_mm512_add_epi64(_mm512_set1_epi64((long long)a), _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0)); }

#elif defined(TSIM_KT_AVX2)
#include <immintrin.h>
#define TSIM_KT_NAME avx2
#define VD 4
#define VF 8
typedef __m256d vd;
typedef __m256d vdm;   /* all-ones / all-zeros lanes */
typedef __m256 vf;
typedef __m256 vfm;
typedef uint64_t vu __attribute__((vector_size(32)));

static inline vd vd_set1(double x) { return _mm256_set1_pd(x); }
static inline vd vd_zero(void) { return _mm256_setzero_pd(); }
static inline vd vd_load(const double *p) { return _mm256_loadu_pd(p); }
static inline void vd_store(double *p, vd v) { _mm256_storeu_pd(p, v); }
static inline vd vd_sqrt(vd v) { return _mm256_sqrt_pd(v); }
static inline vd vd_round(vd v) { return _mm256_round_pd(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
static inline vd vd_from_i32(const int32_t *p) { return _mm256_cvtepi32_pd(_mm_loadu_si128((const __m128i *)p)); }
static inline vdm vd_lt(vd a, vd b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
static inline vdm vdm_and(vdm a, vdm b) { return _mm256_and_pd(a, b); }
static inline int vdm_any(vdm m) { return _mm256_movemask_pd(m) != 0; }
static inline vd vd_keep(vdm m, vd v) { return _mm256_and_pd(m, v); }
static inline vd vd_select(vdm m, vd a, vd b) { return _mm256_blendv_pd(b, a, m); }
static inline vdm vd_eq(vd a, vd b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
static inline vdm vdm_or(vdm a, vdm b) { return _mm256_or_pd(a, b); }
static inline vu vd_bits(vd v) { return (vu)_mm256_castpd_si256(v); }
static inline vd vd_from_bits(vu b) { return _mm256_castsi256_pd((__m256i)b); }

/* x, y, z, R of the cells idx[0..3]: four row loads and a 4×4 transpose. */
static inline void vd_rows(const double *pos, const int32_t *idx, vd *X, vd *Y, vd *Z, vd *R)
{
    const __m256d r0 = _mm256_loadu_pd(pos + 4 * (long)idx[0]), r1 = _mm256_loadu_pd(pos + 4 * (long)idx[1]);
    const __m256d r2 = _mm256_loadu_pd(pos + 4 * (long)idx[2]), r3 = _mm256_loadu_pd(pos + 4 * (long)idx[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1); /* x0 x1 z0 z1 | y0 y1 R0 R1 */
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    *X = _mm256_permute2f128_pd(t0, t2, 0x20);
    *Z = _mm256_permute2f128_pd(t0, t2, 0x31);
    *Y = _mm256_permute2f128_pd(t1, t3, 0x20);
    *R = _mm256_permute2f128_pd(t1, t3, 0x31);
}

static inline vf vf_set1(float x) { return _mm256_set1_ps(x); }
static inline vf vf_load(const float *p) { return _mm256_loadu_ps(p); }
static inline vf vf_round(vf v) { return _mm256_round_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
static inline vfm vf_lt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline vfm vfm_first(int n)
{
    const __m256i iota = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
    return _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(n), iota));
}
static inline vfm vfm_and(vfm a, vfm b) { return _mm256_and_ps(a, b); }
static inline vfm vfm_clear_lane(vfm m, int l)
{
    const __m256i iota = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
    return _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_set1_epi32(l), iota)), m);
}
/* movemask + a permutation table (8 KiB, filled once by tsim_kern_avx2_init_). */
extern int32_t tsim_avx2_compress_lut_[256][8];
static inline int vfm_compress_iota(vfm m, int32_t q0, int32_t *out)
{
    const unsigned bits = (unsigned)_mm256_movemask_ps(m);
    const __m256i perm = _mm256_loadu_si256((const __m256i *)tsim_avx2_compress_lut_[bits]);
    const __m256i qv = _mm256_add_epi32(_mm256_set1_epi32(q0), perm);
    _mm256_storeu_si256((__m256i *)out, qv);
    return __builtin_popcount(bits);
}

static inline vu vu_mul32(vu a, vu b) { return (vu)_mm256_mul_epu32((__m256i)a, (__m256i)b); }
/* (double)b for b < 2^53, exact: hi and lo 32-bit halves through the 2^52 bias
 * (each exact), then hi·2^32 + lo (exact: an integer below 2^53). */
static inline vd vu53_to_vd(vu b)
{
    const vu bias = (vu)_mm256_set1_epi64x(0x4330000000000000ll);
    const vd two52 = _mm256_set1_pd(0x1.0p52);
    const vd hi = _mm256_castsi256_pd((__m256i)((b >> 32) | bias)) - two52;
    const vd lo = _mm256_castsi256_pd((__m256i)((b & 0xFFFFFFFFull) | bias)) - two52;
    return hi * 0x1.0p32 + lo;
}
static inline vu vu_iota(uint64_t a) { return (vu)_mm256_add_epi64(_mm256_set1_epi64x((long long)a), _mm256_set_epi64x(3, 2, 1, 0)); }

#elif defined(TSIM_KT_NEON)
#include <arm_neon.h>
#define TSIM_KT_NAME neon
#define VD 2
#define VF 4
typedef float64x2_t vd;
typedef uint64x2_t vdm;
typedef float32x4_t vf;
typedef uint32x4_t vfm;
typedef uint64x2_t vu;

static inline vd vd_set1(double x) { return vdupq_n_f64(x); }
static inline vd vd_zero(void) { return vdupq_n_f64(0.0); }
static inline vd vd_load(const double *p) { return vld1q_f64(p); }
static inline void vd_store(double *p, vd v) { vst1q_f64(p, v); }
static inline vd vd_sqrt(vd v) { return vsqrtq_f64(v); }
static inline vd vd_round(vd v) { return vrndnq_f64(v); }
static inline vd vd_from_i32(const int32_t *p) { return vcvtq_f64_s64(vmovl_s32(vld1_s32(p))); }
static inline vdm vd_lt(vd a, vd b) { return vcltq_f64(a, b); }
static inline vdm vdm_and(vdm a, vdm b) { return vandq_u64(a, b); }
static inline int vdm_any(vdm m) { return (vgetq_lane_u64(m, 0) | vgetq_lane_u64(m, 1)) != 0; }
static inline vd vd_keep(vdm m, vd v) { return vreinterpretq_f64_u64(vandq_u64(m, vreinterpretq_u64_f64(v))); }
static inline vd vd_select(vdm m, vd a, vd b) { return vbslq_f64(m, a, b); }
static inline vdm vd_eq(vd a, vd b) { return vceqq_f64(a, b); }
static inline vdm vdm_or(vdm a, vdm b) { return vorrq_u64(a, b); }
static inline vu vd_bits(vd v) { return vreinterpretq_u64_f64(v); }
static inline vd vd_from_bits(vu b) { return vreinterpretq_f64_u64(b); }

/* x, y, z, R of the cells idx[0..1]: two rows of two pairs, zipped. */
static inline void vd_rows(const double *pos, const int32_t *idx, vd *X, vd *Y, vd *Z, vd *R)
{
    const double *p0 = pos + 4 * (long)idx[0], *p1 = pos + 4 * (long)idx[1];
    const vd a0 = vld1q_f64(p0), b0 = vld1q_f64(p0 + 2), a1 = vld1q_f64(p1), b1 = vld1q_f64(p1 + 2);
    *X = vzip1q_f64(a0, a1);
    *Y = vzip2q_f64(a0, a1);
    *Z = vzip1q_f64(b0, b1);
    *R = vzip2q_f64(b0, b1);
}

static inline vf vf_set1(float x) { return vdupq_n_f32(x); }
static inline vf vf_load(const float *p) { return vld1q_f32(p); }
static inline vf vf_round(vf v) { return vrndnq_f32(v); }
static inline vfm vf_lt(vf a, vf b) { return vcltq_f32(a, b); }
static inline vfm vfm_first(int n)
{
    const int32_t io[4] = {0, 1, 2, 3};
    return vcltq_s32(vld1q_s32(io), vdupq_n_s32(n));
}
static inline vfm vfm_and(vfm a, vfm b) { return vandq_u32(a, b); }
static inline vfm vfm_clear_lane(vfm m, int l)
{
    const int32_t io[4] = {0, 1, 2, 3};
    return vbicq_u32(m, vceqq_s32(vld1q_s32(io), vdupq_n_s32(l)));
}
static inline int vfm_compress_iota(vfm m, int32_t q0, int32_t *out)
{
    uint32_t b[4];
    vst1q_u32(b, m);
    int c = 0;
    for (int l = 0; l < 4; l++) {
        out[c] = q0 + l;
        c += b[l] != 0;
    }
    return c;
}

static inline vu vu_mul32(vu a, vu b) { return vmull_u32(vmovn_u64(a), vmovn_u64(b)); }
static inline vd vu53_to_vd(vu b) { return vcvtq_f64_u64(b); } /* exact below 2^53 */
static inline vu vu_iota(uint64_t a)
{
    const uint64_t io[2] = {0, 1};
    return vaddq_u64(vdupq_n_u64(a), vld1q_u64(io));
}
#else
#error "simd.h: compile kernels.c with one of TSIM_KT_AVX512, TSIM_KT_AVX2, TSIM_KT_NEON"
#endif

static inline vu vu_set1(uint64_t x) { return (vu){0} + x; }
/* (double)b for b < 2^52, exact (the 2^52 bias) */
static inline vd vu52_to_vd(vu b) { return vd_from_bits(b | vu_set1(0x4330000000000000ull)) - vd_set1(0x1.0p52); }
#endif
