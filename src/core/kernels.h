/* kernels.h — the hot kernels as a table, one table per instruction set, one chosen
 * at run time (dispatch.c).  Not public.
 *
 * Tables: "scalar" (kernels_scalar.c: plain C, the reference semantics, built for the
 * baseline), and the vector targets compiled from one source, kernels.c over simd.h:
 * "avx2" and "avx512" on x86-64, "neon" on aarch64.  Every table gives the same bits
 * (tests/unit/test_perfpaths.c compares each available one with "scalar").
 *
 * The kernels take narrow inputs — the list (nlist_impl.h), positions in slot order,
 * the box and the Lees–Edwards offset — never the tissue.
 */
#ifndef TSIM_KERNELS_H
#define TSIM_KERNELS_H
#include <stdint.h>

struct tsim_nldata;

/* The stability number's running maximum: the largest s, ties to the lowest id. */
typedef struct { double best; int bid; } tsim_stab_acc;

static inline void tsim_stab_take_(tsim_stab_acc *a, double s, int id)
{
    if (s > a->best || (s == a->best && s > 0 && id < a->bid)) { a->best = s; a->bid = id; }
}

/* Input of the force kernel over one slice: the list, positions (x, y, z, R) in slot
 * order, the cubic box and the offset. */
typedef struct {
    const struct tsim_nldata *d;
    const double *spos;
    double L, invL, delta;
} tsim_force_in;

/* Input of the candidate filter of the list build (float: the build's margin covers
 * the rounding): positions and radii by slot, the box, and the cut-off skin. */
typedef struct {
    const float *x, *y, *z, *R;
    float L, invL, delta, skin;
} tsim_filter_in;

/* One run of sorted slots [a, b) of a stencil, with the image offset o of its cells
 * (r_i − r_j + o is the separation), neighbour.c. */
typedef struct {
    int a, b;
    float ox, oy, oz;
} tsim_run;

typedef struct tsim_kernels {
    const char *name;
    /* the list build's stencil this filter is fastest with: 2 = grid cells >= rc/2 and
     * ±2 of them (fewer candidates, short runs), 1 = cells >= rc, ±1 (long runs, for
     * wide vectors).  The list is the same either way (the same pairs pass the same
     * float test, then rows are sorted by id): only the build's speed differs. */
    int stencil_reach;
    /* force.c: forces of slice g into f (3n, by cell id); if stab_c > 0 the rows'
     * stability numbers stab_c/α_i Σ_j k_ij into sa; if part, the rows' virials
     * Σ_j r_ij^a F_ij^b into part[8 i + 0..5] */
    void (*force_slice)(const tsim_force_in *in, int g, double *f, double stab_c, tsim_stab_acc *sa,
                        double *part);
    /* neighbour.c: the candidates of slot r among runs ru[0..nr) (nr < 0: image offsets
     * unknown, take the minimum image), appended to out in run and slot order (capacity
     * >= candidates + 16); returns their number */
    int (*filter_row)(const tsim_filter_in *in, int r, const tsim_run *ru, int nr, int32_t *out);
    /* rng.h: tsim_gauss3_ of cells id0 .. id0+count-1 (count <= 64) */
    void (*gauss3)(uint64_t seed, uint32_t id0, int count, uint64_t step, uint32_t stream, uint32_t sub,
                   double *gx, double *gy, double *gz);
    /* integrate.c: the Euler step of cnt cells (pos stride 4, disp/f stride 3): u = f/α h + noise,
     * x += u + ga·y·gb; disp += u; flag[l] 0 inside, 1 outside [0, L), 2 not finite;
     * returns max |disp|² */
    double (*euler_block)(double *pos, double *disp, const double *f, const double *ia, const double *nx,
                          const double *ny, const double *nz, int cnt, double h, double ga, double gb, double L,
                          unsigned char *flag);
    /* neighbour.c: the ranks of k distinct keys (the row sort of the list build) */
    void (*rank_keys)(const int *key, int k, int *rank);
    /* neighbour.c: a row's Hertz prefactors c[k] / sqrt(invRi + invR[k]), into invR */
    void (*prefactors)(const double *c, double invRi, double *invR, int n);
} tsim_kernels;

extern const tsim_kernels tsim_kernels_scalar_;
#if defined(__x86_64__)
extern const tsim_kernels tsim_kernels_avx2_, tsim_kernels_avx512_;
void tsim_kern_avx2_init_(void);
#elif defined(__aarch64__)
extern const tsim_kernels tsim_kernels_neon_;
#endif

/* The table in use (dispatch.c: chosen once from the CPU and TSIM_SIMD). */
const tsim_kernels *tsim_kern_(void);
/* Tests: use the table of that name ("scalar", "avx2", …) from now on; returns 0, or
 * −1 when this CPU or build cannot run it (nothing changed). */
int tsim_kern_use_(const char *name);
#endif
