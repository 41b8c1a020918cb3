/* tsim.h — public C interface of the tsim core (libtsim).
 *
 * A tissue is N soft spherical cells in a cubic periodic box of edge L with
 * Lees–Edwards boundaries (flow x, gradient y).  Units everywhere: length µm,
 * time s, force µN, modulus MPa (= µN/µm²), viscosity µN·s/µm².  Stress is
 * returned in Pa (1 µN/µm² = 1e6 Pa).  Conventions are written down in
 * docs/model.md; every function that can fail returns a TSIM_* status (err.h), or
 * NULL for a constructor, and fills an optional tsim_err with a message naming the
 * function and the field.  The rule is errno's: e is filled on failure and need not be
 * touched on success, so read it only after a call has reported one (err.h).
 *
 * The core knows nothing of Lua; the binding (src/lua/) sits on top of this file.
 */
#ifndef TSIM_H
#define TSIM_H
#include "api.h"
#include <stddef.h>
#include <stdint.h>

#include "err.h"

/* The version: the Makefile passes -DTSIM_VERSION from the VERSION file to every
 * compile; this is the one fallback (a compile by hand). */
#ifndef TSIM_VERSION
#define TSIM_VERSION "unknown"
#endif

/* The C API's version: 2 since the geometry constructors take a tsim_err * (1 before;
 * docs/embedding.md lists the changes).  Hosts can test it with #if. */
#define TSIM_API_VERSION 2

#define TSIM_MAX_TYPES 64
#define TSIM_NAME_LEN 32

/* ---- cell types ---------------------------------------------------------- */
typedef struct tsim_celltype {
    char name[TSIM_NAME_LEN];
    double E;          /* Young's modulus, MPa, > 0                                   */
    double nu;         /* Poisson ratio, (-1, 0.5]                                    */
    double mu;         /* active white-noise strength, µm/√s, >= 0                    */
    double eta;        /* medium viscosity, µN·s/µm² (paper: kg/(µm·s)), > 0          */
    double eta_spread; /* relative half-width of per-cell uniform η variation, [0,1)  */
    double v0;         /* active-Brownian self-propulsion speed, µm/s, >= 0           */
    double Dr;         /* rotational diffusion of the ABP direction, 1/s, >= 0        */
} tsim_celltype;

/* Defaults: E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005, eta_spread = 0.1 (±10 %),
 * v0 = Dr = 0 (docs/model.md gives the sources). */
TSIM_API void tsim_celltype_default(tsim_celltype *ct);
/* Same name and parameters (bytes after the name's NUL are ignored). */
TSIM_API int tsim_celltype_equal(const tsim_celltype *a, const tsim_celltype *b);
/* Check every field; returns TSIM_EINVAL with a message naming the field. */
TSIM_API int tsim_celltype_check(const tsim_celltype *ct, const char *fn, tsim_err *e);

/* ---- tissue --------------------------------------------------------------- */
typedef struct tsim_tissue tsim_tissue;

typedef struct tsim_tissue_params {
    int n;                 /* number of cells, >= 1                                   */
    double phi;            /* nominal packing fraction Σ(4/3)πR³/L³, (0, 1)           */
    double radius;         /* mean radius R̄, µm (default 8.5; docs/model.md)          */
    double polydispersity; /* Σ = std(d)/mean(d), [0, 0.3]; normal, truncated at ±3Σ  */
    uint64_t seed;         /* radii, placement, per-cell η and all noise derive from it */
    double skin;           /* neighbour-list skin, µm (default 5.0)                   */
    tsim_celltype type;    /* initial type of every cell                              */
} tsim_tissue_params;

TSIM_API void tsim_tissue_params_default(tsim_tissue_params *p);
/* Random polydisperse radii and uniform random placement at φ (overlaps remain:
 * call tsim_relax). */
TSIM_API tsim_tissue *tsim_tissue_new(const tsim_tissue_params *p, tsim_err *e);
/* Explicit cells: n positions (xyz, µm), radii (µm), per-cell type index into
 * types[0..ntypes-1].  Positions are wrapped into [0, L). */
TSIM_API tsim_tissue *tsim_tissue_from_cells(int n, double L, const double *xyz, const double *R,
                                    const int *type_index, const tsim_celltype *types,
                                    int ntypes, uint64_t seed, double skin, tsim_err *e);
TSIM_API void tsim_tissue_free(tsim_tissue *t); /* NULL-safe */
/* Deep copy (same state, same future trajectory). */
TSIM_API tsim_tissue *tsim_tissue_clone(const tsim_tissue *t, tsim_err *e);

TSIM_API int tsim_tissue_n(const tsim_tissue *t);
TSIM_API double tsim_tissue_box(const tsim_tissue *t);
TSIM_API double tsim_tissue_strain(const tsim_tissue *t);      /* accumulated γ, unbounded  */
TSIM_API double tsim_tissue_le_offset(const tsim_tissue *t);   /* γ·L mod L, in [0, L), µm  */
TSIM_API double tsim_tissue_time(const tsim_tissue *t);
TSIM_API long tsim_tissue_step(const tsim_tissue *t);
TSIM_API uint64_t tsim_tissue_seed(const tsim_tissue *t);
TSIM_API double tsim_tissue_phi(const tsim_tissue *t);

/* Copy out per-cell data in cell order.  pos: 3n, wrapped into [0,L).
 * unwrapped: 3n, continuous trajectories in the sheared infinite lattice
 * (x_u = x + n_x L + n_y·γL, y_u = y + n_y L, z_u = z + n_z L). */
TSIM_API void tsim_tissue_positions(const tsim_tissue *t, double *pos);
TSIM_API void tsim_tissue_unwrapped(const tsim_tissue *t, double *pos);
TSIM_API void tsim_tissue_images(const tsim_tissue *t, int *img);
TSIM_API void tsim_tissue_radii(const tsim_tissue *t, double *R);
TSIM_API void tsim_tissue_species(const tsim_tissue *t, int *species);
TSIM_API int tsim_tissue_ntypes(const tsim_tissue *t);
TSIM_API const tsim_celltype *tsim_tissue_type(const tsim_tissue *t, int k);
/* Per-cell friction α_i = 6π η_i R_i (µN·s/µm). */
TSIM_API void tsim_tissue_friction(const tsim_tissue *t, double *alpha);

/* Move cell i to (x,y,z) (wrapped).  Invalidates the neighbour list. */
TSIM_API int tsim_tissue_set_position(tsim_tissue *t, int i, const double x[3], tsim_err *e);
/* Set the accumulated strain (the Lees–Edwards offset becomes γL mod L) without
 * moving any cell. */
TSIM_API int tsim_tissue_set_strain(tsim_tissue *t, double strain, tsim_err *e);
/* Register (or find) a cell type; returns its species index >= 0 or -status. */
TSIM_API int tsim_tissue_add_type(tsim_tissue *t, const tsim_celltype *ct, tsim_err *e);
/* Give type ct to every cell with mask[i] != 0.  Returns the number of cells
 * changed (>= 0) or -status. */
TSIM_API int tsim_tissue_assign(tsim_tissue *t, const tsim_celltype *ct, const unsigned char *mask,
                       tsim_err *e);

/* ---- geometries (cell selectors) ------------------------------------------ */
/* Every constructor checks its arguments and returns NULL with e set (TSIM_EINVAL
 * naming the function and the argument, TSIM_ENOMEM) on failure; e may be NULL.
 * (API 2: the tsim_err * argument is new; docs/embedding.md.) */
typedef struct tsim_geometry tsim_geometry;
/* count >= 0 selects exactly count cells (checked against n at selection time);
 * count = -1: fraction in [0,1] of n (rounded). */
TSIM_API tsim_geometry *tsim_geometry_random(long count, double fraction, uint64_t seed, int has_seed,
                                    tsim_err *e);
/* radius finite, >= 0 (µm); centre NULL: the box centre at selection time, else three
 * finite coordinates (µm).  Cells whose centre lies within radius (minimum image) are
 * selected. */
TSIM_API tsim_geometry *tsim_geometry_sphere(double radius, const double *centre, tsim_err *e);
/* Cells with lo <= coordinate[axis] < hi (wrapped coordinates); axis 0, 1, 2 (x, y, z);
 * lo and hi not NaN (±inf allowed), hi > lo. */
TSIM_API tsim_geometry *tsim_geometry_slab(int axis, double lo, double hi, tsim_err *e);
/* Cells with r_in <= distance from centre < r_out; 0 <= r_in < r_out, finite. */
TSIM_API tsim_geometry *tsim_geometry_shell(double r_in, double r_out, const double *centre, tsim_err *e);
TSIM_API tsim_geometry *tsim_geometry_all(tsim_err *e);
/* Combinations take references (reference counted; free each handle you own); NULL
 * operands are refused. */
TSIM_API tsim_geometry *tsim_geometry_and(tsim_geometry *a, tsim_geometry *b, tsim_err *e);
TSIM_API tsim_geometry *tsim_geometry_or(tsim_geometry *a, tsim_geometry *b, tsim_err *e);
TSIM_API tsim_geometry *tsim_geometry_not(tsim_geometry *a, tsim_err *e);
TSIM_API tsim_geometry *tsim_geometry_ref(tsim_geometry *g);
TSIM_API void tsim_geometry_free(tsim_geometry *g); /* drops one reference; NULL-safe */
/* Evaluate on t: mask[i] = 1 if selected.  Returns selected count or -status. */
TSIM_API long tsim_geometry_select(const tsim_geometry *g, const tsim_tissue *t, unsigned char *mask,
                          tsim_err *e);

/* ---- forces and stress ------------------------------------------------------ */
/* Hertz contact forces (µN) on every cell, 3n, in cell order, at the current
 * positions and Lees–Edwards offset, via the neighbour list. */
TSIM_API int tsim_forces(tsim_tissue *t, double *f, tsim_err *e);
/* The paper's virial stress σ_ab = (1/L³) Σ_{i<j} r_ij^a F_ij^b in Pa, as
 * {xx, yy, zz, xy, xz, yz}.  Repulsion: diagonal > 0; forward shear: σ_xy < 0. */
TSIM_API int tsim_stress(tsim_tissue *t, double s[6], tsim_err *e);
/* O(N²·images) reference implementations (tests). */
TSIM_API int tsim_forces_brute(const tsim_tissue *t, double *f, double s[6]);
/* Hertz elastic energy Σ (2/5)·c_ij·h^{5/2} (µN·µm = pJ) and the number of contacts
 * (pairs with h > 0), each if its pointer is not NULL; TSIM_ENOMEM with a message when
 * the list cannot be built. */
TSIM_API int tsim_energy_ex(tsim_tissue *t, double *energy, long *contacts, tsim_err *e);
/* The same without the message: NaN (energy) or −1 (contacts) on that failure. */
TSIM_API double tsim_energy(tsim_tissue *t);
TSIM_API long tsim_contacts(tsim_tissue *t);

/* ---- dynamics --------------------------------------------------------------- */
typedef enum { TSIM_EULER = 0, TSIM_HEUN = 1 } tsim_integrator;
typedef enum { TSIM_STAB_SUBSTEP = 0, TSIM_STAB_ERROR = 1, TSIM_STAB_IGNORE = 2 } tsim_stab_policy;

/* A prescribed strain path γ(τ) (dimensionless; τ in s since the path's origin),
 * like LAMMPS's fix deform styles.  tsim_advance moves the Lees–Edwards offset and
 * the affine velocity by the exact increment γ(τ+h) − γ(τ) of every (sub-)step.
 * Constant descriptors, owned by the caller; nothing of a scripting language. */
typedef enum {
    TSIM_PATH_RATE = 0,   /* γ = rate·τ                                              */
    TSIM_PATH_SINE = 1,   /* γ = amplitude·sin(2π τ/period + phase)                  */
    TSIM_PATH_POINTS = 2, /* piecewise linear through (t[k], g[k]), t increasing;   */
                          /* held at g[0] before t[0] and at g[n-1] after t[n-1]     */
    TSIM_PATH_FUNCTION = 3 /* γ = fn(ctx, τ) (a C callback; must be pure)            */
} tsim_path_kind;

typedef struct tsim_strain_path {
    tsim_path_kind kind;
    double rate;                       /* RATE, 1/s                                  */
    double amplitude, period, phase;   /* SINE: 1, s, rad                            */
    const double *t, *g;               /* POINTS: times (s), strains                 */
    long npoints;                      /* POINTS: >= 1                               */
    double (*fn)(void *ctx, double tau); /* FUNCTION                                 */
    void *ctx;
} tsim_strain_path;
/* γ(τ) of the path (NaN for a malformed descriptor). */
TSIM_API double tsim_path_strain(const tsim_strain_path *path, double tau);
/* Check a descriptor: TSIM_EINVAL naming the field (fn: the caller's name). */
TSIM_API int tsim_path_check(const tsim_strain_path *path, const char *fn, tsim_err *e);

/* Stress control (creep): a PI controller sets the shear rate so that the shear
 * stress −σxy holds `target` (docs/protocols.md).  Every `every` steps, before
 * the step, the stress is computed and, with e = target − (−σxy) (Pa) and
 * Δt = every·dt,
 *     integral += e·Δt,   rate = clamp(kp·e + ki·integral, ±rate_max)
 * (when the clamp acts the integral increment is undone: no wind-up); the rate is
 * then held for `every` steps.  The state fields carry over between calls (save
 * them with a checkpoint to resume bitwise). */
typedef struct tsim_stress_control {
    double target;     /* −σxy to hold, Pa                                           */
    double kp;         /* proportional gain, 1/(Pa·s), >= 0                          */
    double ki;         /* integral gain, 1/(Pa·s²), >= 0                             */
    double rate_max;   /* bound on |γ̇|, 1/s, > 0                                     */
    long every;        /* steps between stress samples, >= 1                         */
    /* state */
    double rate;       /* the rate in force (1/s)                                    */
    double integral;   /* ∫ e dt (Pa·s)                                              */
    long count;        /* steps since the last sample (a sample is due at 0)         */
    double last;       /* the last sampled −σxy (Pa)                                 */
    long samples;      /* controller samples so far                                  */
    double sum_e, sum_e2; /* Σ e and Σ e² over the samples (Pa, Pa²)                 */
} tsim_stress_control;

typedef struct tsim_run_params {
    long steps;               /* steps to take (>= 0)                                   */
    double dt;                /* s, > 0                                                 */
    double rate;              /* shear rate γ̇, 1/s (0: no shear); used when path and
                                 control are NULL                                       */
    const tsim_strain_path *path; /* non-NULL: follow γ(τ) instead of rate            */
    double path_time;         /* τ of the path at the start of this call (s); step s,
                                 sub-step k of h: τ = path_time + s·dt + k·h           */
    tsim_stress_control *control; /* non-NULL: stress control (path must be NULL)     */
    tsim_integrator integrator;
    tsim_stab_policy stability; /* what to do when dt exceeds the explicit limit       */
    double stab_limit;        /* largest allowed stability number k·dt·(1/α_i+1/α_j)  */
    int noise;                /* 0: switch off all activity (µ and v0) for this run    */
    double tolerance;         /* > 0: adaptive sub-steps so that max_i |F_i/α_i|·h <= tolerance (µm) */
    double noise_grid;        /* > 0: coupled noise on this time grid (s; dt a multiple of it):
                                 runs with different dt share one Brownian path (for convergence studies) */
} tsim_run_params;
TSIM_API void tsim_run_params_default(tsim_run_params *p);

typedef struct tsim_run_stats {
    long steps;           /* steps taken                                              */
    long substeps;        /* extra sub-steps taken for stability                      */
    long rebuilds;        /* neighbour-list rebuilds                                  */
    double max_stability; /* largest stability number met                             */
    int worst_i, worst_j; /* the contact that set it                                  */
} tsim_run_stats;

/* Advance the tissue.  Polls tsim_interrupt_pending() every step (TSIM_EINTR);
 * a NaN/inf stops with TSIM_EUNSTABLE naming step, cell and cause; stats may be
 * NULL and accumulate (not reset) otherwise. */
TSIM_API int tsim_advance(tsim_tissue *t, const tsim_run_params *p, tsim_run_stats *stats, tsim_err *e);
/* Affine simple shear of the whole tissue by dgamma: x += dgamma·y for every cell
 * (wrapped coordinates; unwrapped ones move by dgamma·y_u), the strain (and so the
 * Lees–Edwards offset) by dgamma; the time does not advance.  A step strain. */
TSIM_API int tsim_affine_shear(tsim_tissue *t, double dgamma, tsim_err *e);
/* Largest stability number of the current contacts for step dt. */
TSIM_API double tsim_stability_number(tsim_tissue *t, double dt, int *ci, int *cj);

/* Energy minimisation of the Hertz energy (no noise, no shear), by a minimiser
 * chosen as a descriptor (GSL style, like gsl_multimin_fdfminimizer_type):
 *   tsim_minimiser_fire   FIRE 2.0 (Guénolé et al., Comput. Mater. Sci. 175, 109584
 *                         (2020)): semi-implicit Euler, half step back on P <= 0,
 *                         N_delay steps before dt grows, dt in [dt_min, dt_max]
 *                         (the default; parameters in minimise_fire.c);
 *   tsim_minimiser_cg     Polak–Ribière conjugate gradients with restarts and a line
 *                         search on the Hertz energy that never raises it;
 *   tsim_minimiser_fire1  classic FIRE (Bitzek et al. 2006), tsim 0.1's minimiser
 *                         and default, kept for comparison (the same bits).
 * Every method stops when max_i |F_i| <= ftol (LAMMPS: min_modify norm max) or after
 * max_iter iterations (converged = 0), and moves no cell by more than max_step per
 * iteration (FIRE) or per line search (CG). */
typedef struct tsim_minimiser_type tsim_minimiser_type;
extern const tsim_minimiser_type *const tsim_minimiser_fire;
extern const tsim_minimiser_type *const tsim_minimiser_cg;
extern const tsim_minimiser_type *const tsim_minimiser_fire1;
/* NULL for an unknown name ("fire", "cg", "fire1"). */
TSIM_API const tsim_minimiser_type *tsim_minimiser_by_name(const char *name);
TSIM_API const char *tsim_minimiser_name(const tsim_minimiser_type *m);

typedef struct tsim_relax_params {
    long max_iter;      /* default 20000                                               */
    double ftol;        /* stop when max |F_i| <= ftol (µN); default 1e-3 × F(h=0.1R̄) */
    double max_step;    /* largest move per iteration, µm; default 0.05·R̄             */
    const tsim_minimiser_type *method; /* default (and NULL) tsim_minimiser_fire      */
    double dt;          /* FIRE: the first step (unit masses); CG: the first trial step
                           length (µm/µN); 0 = the method's cold start.  A warm start
                           passes the previous result's dt.                          */
    /* Predictor (AQS): guess (3n, NULL = none) is a displacement of every cell tried
     * before the minimisation, scaled by guess_scale; it is kept only when it lowers
     * the Hertz energy (two energy evaluations, counted in evaluations), else the
     * cells are put back bit for bit.  moved (3n, NULL = not wanted) receives the
     * displacement of every cell by this call (an accepted guess included), the
     * minimum image of end − start (valid while no cell moves L/2).               */
    const double *guess;
    double guess_scale;
    double *moved;
} tsim_relax_params;
typedef struct tsim_relax_result {
    long iterations;    /* FIRE steps, or CG line searches                             */
    long evaluations;   /* force evaluations (CG: also energy evaluations)            */
    double max_force;   /* max_i |F_i| at the end, µN                                  */
    double energy;      /* Hertz energy at the end                                     */
    double dt;          /* the adaptive step at the end (for a warm start)             */
    int converged;      /* max_force <= ftol                                           */
    int guess_kept;     /* 1: the guess lowered the energy and was kept                */
    double guess_energy[2]; /* with a guess: the energy before it and with it           */
} tsim_relax_result;
TSIM_API void tsim_relax_params_default(const tsim_tissue *t, tsim_relax_params *p);
TSIM_API int tsim_relax(tsim_tissue *t, const tsim_relax_params *p, tsim_relax_result *r, tsim_err *e);

/* ---- neighbour list ---------------------------------------------------------- */
typedef struct tsim_nlist_info { long pairs; long rebuilds; double skin; double cutoff; int mode; } tsim_nlist_info;
/* mode: 0 cell list, 1 all pairs (small box), 2 all pairs with several images. */
TSIM_API void tsim_nlist_info_get(const tsim_tissue *t, tsim_nlist_info *info);
TSIM_API int tsim_tissue_set_skin(tsim_tissue *t, double skin, tsim_err *e);

/* ---- threads ------------------------------------------------------------- */
/* Threads for the O(n) loops of large tissues (forces, list build, update; only
 * tissues of >= 8192 cells use more than one).  k <= 0: the default, which is the
 * environment variable TSIM_THREADS or else the number of online processors.
 * Results are bitwise the same for every thread count. */
TSIM_API void tsim_set_threads(int k);
TSIM_API int tsim_get_threads(void);

/* ---- vector kernels ------------------------------------------------------ */
/* The hot kernels (forces, list build, noise, update) exist for several
 * instruction sets in one build and one is chosen at run time (src/core/dispatch.c,
 * docs/architecture.md "Kernels"): "avx512", "avx2" or "scalar" on x86-64, "neon"
 * or "scalar" on aarch64.  All give the same bits; only speed differs.  The first
 * use picks the best this CPU runs, or the environment variable TSIM_SIMD = auto |
 * avx512 | avx2 | neon | scalar. */
TSIM_API const char *tsim_simd_path(void);      /* the kernel in use, e.g. "avx2"             */
TSIM_API const char *tsim_simd_available(void); /* those this CPU can run, e.g. "avx2, scalar" */
TSIM_API const char *tsim_cpu_features(void);   /* the CPU features seen, e.g. "sse4.2, avx2"  */
/* NULL, or why TSIM_SIMD could not be honoured (then the best usable one runs). */
TSIM_API const char *tsim_simd_error(void);
/* Use kernel name from now on ("auto": the best); TSIM_EINVAL if this CPU or
 * build cannot run it (nothing changes then).  Not thread-safe against a running step. */
TSIM_API int tsim_simd_set(const char *name, tsim_err *e);

/* ---- checkpoint ---------------------------------------------------------- */
/* Binary checkpoint of the whole state (atomic: written to path.tmp, renamed). */
TSIM_API int tsim_checkpoint_write(const tsim_tissue *t, const char *path, tsim_err *e);
TSIM_API tsim_tissue *tsim_checkpoint_read(const char *path, tsim_err *e);
/* The same with an opaque blob (e.g. a protocol's progress) saved atomically with
 * the state; read_ex returns it malloc'd and NUL-terminated (free it), or NULL. */
TSIM_API int tsim_checkpoint_write_ex(const tsim_tissue *t, const char *path, const char *blob, size_t blob_len,
                             tsim_err *e);
TSIM_API tsim_tissue *tsim_checkpoint_read_ex(const char *path, char **blob, size_t *blob_len, tsim_err *e);

/* ---- interrupt ----------------------------------------------------------- */
#include "interrupt.h"
#endif
