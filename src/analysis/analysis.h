/* analysis — tsim's trajectory and stress analyses (paper: Methods, Results, Appendix).
 *
 * Everything here is plain C over arrays of doubles: no Lua, no global state, no
 * printing.  Units: length µm, time s, strain dimensionless; stresses are whatever the
 * caller passes (tsim reports Pa).  Positions are row-major, `dim` doubles per cell
 * (dim 2 or 3): pos[i*dim + c].  Frames of a trajectory are consecutive blocks of
 * n*dim doubles: pos[(f*n + i)*dim + c].
 *
 * Every function that can fail returns TSIM_OK or a code from err.h and fills the
 * tsim_err* (may be NULL) with "tsim_<function>: <argument> must be ..., got ...".
 * Output arrays are supplied by the caller with the sizes stated; optional outputs may
 * be NULL.  The full reference is docs/analysis.md.
 */
#ifndef TSIM_ANALYSIS_H
#define TSIM_ANALYSIS_H
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Geometry shared by the neighbour-based analyses (D²min, g(r)).
 *   periodic = 0: open space (no images).
 *   periodic = 1: orthogonal periodic box of edges box[0..dim-1] (µm), optionally with
 *   a Lees–Edwards offset: the image of a cell at y + L_y sits at x + offset (µm).
 *   The minimum image is: s_y = round(dy/L_y); dy -= s_y L_y; dx -= s_y offset;
 *   s_x = round(dx/L_x); dx -= s_x L_x; s_z likewise.
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_geom {
    int dim;        /* 2 or 3 */
    int periodic;   /* 0 or 1 */
    double box[3];  /* µm, > 0 when periodic (box[2] unused in 2D) */
    double offset;  /* µm, Lees–Edwards offset (flow x, gradient y); 0 for a plain box */
} tsim_geom;

/* For each cell j (0..n-1, in order) report every other cell i with |r_i - r_j| < rc
 * (minimum image when periodic): fn(j, i, d, shift, ctx) with d = r_i - r_j (image
 * chosen) and shift the image vector subtracted from r_i - r_j (zero when open).
 * A cell list makes this O(n).  rc must be > 0 and, when periodic, smaller than half
 * the smallest perpendicular width of the (sheared) cell.  fn returns 0 to continue,
 * non-zero to stop (that value is returned). */
typedef int (*tsim_pair_fn)(size_t j, size_t i, const double *d, const double *shift,
                            void *ctx);
int tsim_neighbours_foreach(const double *pos, size_t n, const tsim_geom *g, double rc,
                            tsim_pair_fn fn, void *ctx, tsim_err *e);

/* ------------------------------------------------------------------------------------
 * D²min (Falk–Langer), normalised by the neighbour count NN(j) as in the paper:
 *   neighbours i of j: |Δr_ref| < cutoff in the reference state;
 *   X = Σ Δr_ref ⊗ Δr_ref, Y = Σ Δr_cur ⊗ Δr_ref, J = Y X⁻¹,
 *   D²min_j = (1/NN) Σ |Δr_cur − J Δr_ref|²            (µm²)
 *   u_j^NA  = −(1/NN) Σ (Δr_cur − J Δr_ref)
 *           = (cur_j − c̄) − J (ref_j − r̄),  c̄, r̄ the neighbours' centroids (µm).
 * Positions are UNWRAPPED (continuous trajectories).  When periodic, Δr_ref is the
 * minimum image in the reference frame and Δr_cur the same image carried to the
 * current frame: Δr_cur = (cur_i − cur_j) − shift_ref − s_y·strain·L_y x̂, where strain is
 * the shear strain accumulated between the two frames (0 if the box is not sheared).
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_d2min_opts {
    tsim_geom geom;      /* dim, periodic, box, offset (of the reference frame) */
    double cutoff;       /* µm; <= 0 or NaN: the first minimum of g(r) of ref */
    double strain;       /* shear strain from ref to cur (periodic only); default 0 */
    int min_neighbours;  /* fewer -> invalid; default (0) dim + 1; must be >= dim */
    double max_cond;     /* condition number of X above which the cell is invalid; 0 -> 1e8 */
} tsim_d2min_opts;
void tsim_d2min_opts_init(tsim_d2min_opts *o, int dim);

typedef struct tsim_d2min_out {
    double *d2min;      /* [n] µm²; NaN where invalid (required)           */
    double *J;          /* [n*dim*dim] row-major J per cell, NaN if invalid, or NULL */
    double *nonaffine;  /* [n*dim] u^NA per cell (µm), NaN if invalid, or NULL */
    int *valid;         /* [n] 1/0, or NULL                                 */
    int *neighbours;    /* [n] NN(j), or NULL                               */
    double cutoff;      /* set on return: the cutoff used (µm)              */
    int cutoff_from_rdf;/* set on return: 1 if cutoff came from g(r)        */
    size_t n_valid;     /* set on return                                    */
} tsim_d2min_out;
int tsim_d2min(const double *ref, const double *cur, size_t n, const tsim_d2min_opts *o,
               tsim_d2min_out *out, tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Pair correlation g(r) and its landmarks.
 * g(r) = V/(n(n−1)/2) · pairs(r, r+dr) / shell(r, r+dr), shell = 4π r² dr (3D),
 * 2π r dr (2D) integrated exactly over the bin.  V = box volume when periodic, else
 * opts.volume if > 0, else the bounding box of the positions (no edge correction:
 * g falls below 1 at large r for an open cloud; peaks and minima stay put).
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_rdf_opts {
    tsim_geom geom;
    double rmax;     /* µm; <= 0: min(3 spacings, half width) with spacing (V/n)^(1/dim) */
    size_t nbins;    /* 0 -> 60 */
    double volume;   /* µm³ (µm² in 2D) for open systems; <= 0: bounding box */
} tsim_rdf_opts;
void tsim_rdf_opts_init(tsim_rdf_opts *o, int dim);
/* r, g: [nbins] (bin centres, g); *rmax_used may be NULL. */
int tsim_rdf(const double *pos, size_t n, const tsim_rdf_opts *o, double *r, double *g,
             double *rmax_used, tsim_err *e);
/* Landmarks of g(r): g is smoothed `smooth` times with the (1/4,1/2,1/4) kernel;
 * r_peak = position of the maximum of the smoothed g (parabolic refinement);
 * r_min = first minimum after the peak: the minimum of the smoothed g between the peak
 * and the first point where it climbs back above 1 after having dropped below 1 (or,
 * if it never drops below 1, the first local minimum after the peak).  Returns
 * TSIM_ENOCONV (outputs NaN) when there is no peak or no minimum. */
int tsim_rdf_landmarks(const double *r, const double *g, size_t nbins, int smooth,
                       double *r_peak, double *g_peak, double *r_min, tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Histograms.  Bins equally spaced in x (log = 0) or in ln x (log = 1, all x > 0).
 * density = counts / (n_total · width in x): a pdf estimate in x-units, normalised by
 * ALL n values given (values outside [lo, hi] are counted in *outside, not binned).
 * centres: arithmetic (linear bins) or geometric (log bins) bin centres.
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_hist_opts {
    size_t nbins;   /* >= 1 */
    int log;        /* 0 or 1 */
    double lo, hi;  /* range; NaN: the data's min / max */
} tsim_hist_opts;
typedef struct tsim_hist {
    double *edges;    /* [nbins+1] */
    double *centres;  /* [nbins]   */
    double *counts;   /* [nbins]   */
    double *density;  /* [nbins]   */
    double peak, peak_at; /* max density and the centre of its bin */
    size_t outside;
} tsim_hist;
int tsim_histogram(const double *x, size_t n, const tsim_hist_opts *o, tsim_hist *h,
                   tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Overlap Q and four-point susceptibility χ4 (paper Eqs. for Q(γ), χ4(γ)).
 * Q = (1/N) Σ W(D²min ≤ Dc²) over the finite entries (NaN = invalid cell, skipped).
 * For an ensemble of M fields: <Q> = mean of the M values, χ4 = N̄ (<Q²> − <Q>²) with the
 * population variance (1/M) and N̄ the mean number of finite entries per field.
 * ---------------------------------------------------------------------------------- */
int tsim_overlap(const double *d2min, size_t n, double dc2, double *q, size_t *n_used,
                 tsim_err *e);
/* fields: m fields, field f has len[f] entries starting at data + off[f].
 * q_each: [m] or NULL. */
int tsim_chi4(const double *data, const size_t *off, const size_t *len, size_t m,
              double dc2, double *q_mean, double *chi4, double *q_each, tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Dynamics: MSD with the affine part removed, F_s(k,t), D, τ_α (paper Appendix E).
 * Displacement of cell i from frame a to frame b:
 *   Δr_i = r_i(t_b) − r_i(t_a) − γ̇ ∫_{t_a}^{t_b} y_i dt x̂,
 * with the integral by the trapezoid rule over the frames between a and b, and y_i the
 * y of the (unwrapped) frames unless a separate y history is given.
 * Lags: origin_stride = 0 -> the only origin is frame 0, lag k is frame k, lag_t[k] =
 * t[k] − t[0]; origin_stride = s > 0 -> origins 0, s, 2s, ... and every lag k uses all
 * origins a with a + k < nframes (the times must then be equally spaced, rel. 1e-6),
 * lag_t[k] = t[k] − t[0].  MSD is the mean over cells and origins of |Δr|².
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_traj {
    const double *pos;    /* [nframes][n][dim], µm, unwrapped */
    size_t nframes, n;
    int dim;
    const double *t;      /* [nframes] s, strictly increasing; NULL -> 0, 1, 2, ... */
    double shear_rate;    /* 1/s; 0 -> no affine correction */
    const double *y;      /* [nframes][n] µm or NULL (use pos y) */
    size_t origin_stride; /* see above */
} tsim_traj;
/* lag_t, msd: [nframes]; msd_comp: [nframes*dim] or NULL; count: [nframes] samples or NULL */
int tsim_msd(const tsim_traj *tr, double *lag_t, double *msd, double *msd_comp,
             double *count, tsim_err *e);
/* F_s(k, lag) = mean over cells and origins of the direction average of exp(−i k·Δr):
 * mode 0 ("sphere"): the exact isotropic average, sin(k|Δr|)/(k|Δr|) in 3D, J0(k|Δr|) in 2D;
 * mode 1 ("axes"): mean over the dim coordinate axes of cos(k Δr_c).  k in 1/µm. */
enum { TSIM_ISF_SPHERE = 0, TSIM_ISF_AXES = 1 };
int tsim_isf(const tsim_traj *tr, double k, int mode, double *lag_t, double *fs,
             tsim_err *e);
/* D from the long-time slope: least-squares line msd = a + s t over t in [t_lo, t_hi]
 * (NaN: t_lo = half the last time, t_hi = the last time); D = s / (2 dim).  µm²/s. */
int tsim_diffusion(const double *t, const double *msd, size_t n, int dim, double t_lo,
                   double t_hi, double *D, double *D_se, double *intercept, tsim_err *e);
/* τ_α: the first time at which fs drops to `level` (NaN -> 1/e), by linear interpolation
 * between the bracketing samples.  TSIM_ENOCONV (τ = NaN) if it never does. */
int tsim_tau_alpha(const double *t, const double *fs, size_t n, double level, double *tau,
                   tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Rheology.
 * ---------------------------------------------------------------------------------- */
/* Yield (overshoot) point: the maximum of the stress after a centred moving average of
 * `window` samples (odd, >= 1; 1 = no smoothing; truncated at the ends).  Outputs the
 * smoothed peak value, the strain at that sample and its index; smoothed: [n] or NULL. */
int tsim_yield(const double *strain, const double *stress, size_t n, size_t window,
               double *sigma_p, double *strain_p, size_t *index, double *smoothed,
               tsim_err *e);
/* Steady state: mean, sd and standard error of the stress over samples with x in
 * [x_lo, x_hi] (NaN: x_lo = midpoint of the x range, x_hi = last x).  sem_block uses
 * `nblocks` contiguous blocks (0 -> 5; NaN if fewer than 2 samples per block). */
typedef struct tsim_steady {
    double mean, sd, sem, sem_block;
    size_t n;
    double x_lo, x_hi;
} tsim_steady;
int tsim_steady_state(const double *x, const double *stress, size_t n, double x_lo,
                      double x_hi, size_t nblocks, tsim_steady *out, tsim_err *e);
/* η = σ / γ̇ elementwise (γ̇ > 0); eta: [n]. Pa and 1/s give Pa·s. */
int tsim_viscosity(const double *stress, size_t n, double rate, double *eta, tsim_err *e);

/* ------------------------------------------------------------------------------------
 * Gaussian mixture (1D, EM).  With log = 1 the mixture is fitted to ln x (x > 0 required);
 * means and sds are then in ln units and the density in x is
 *   p(x) = Σ w_k N(ln x; m_k, s_k) / x.
 * loglik, bic, aic are of the fitted (transformed) data; loglik_data = loglik − Σ ln x_i
 * (log) is the log-likelihood of the original x.  bic = −2 loglik + (3K−1) ln n.
 * Several starts (k-means++-style seeding from a seeded RNG); the best loglik is kept.
 * Components are returned sorted by mean.
 * ---------------------------------------------------------------------------------- */
#define TSIM_GMM_MAXK 16
typedef struct tsim_gmm_opts {
    int k;               /* 1..TSIM_GMM_MAXK */
    int log;
    unsigned long seed;
    int n_starts;        /* 0 -> 10 */
    int max_iter;        /* 0 -> 2000 */
    double tol;          /* stop when |Δ loglik| per value < tol; 0 -> 1e-8 */
} tsim_gmm_opts;
void tsim_gmm_opts_init(tsim_gmm_opts *o);
typedef struct tsim_gmm {
    int k, log;
    double weights[TSIM_GMM_MAXK], means[TSIM_GMM_MAXK], sds[TSIM_GMM_MAXK];
    double loglik, loglik_data, bic, aic;
    size_t n;
    int iterations, converged;
} tsim_gmm;
int tsim_gmm_fit(const double *x, size_t n, const tsim_gmm_opts *o, tsim_gmm *g,
                 tsim_err *e);
/* Density at x in the original space (0 for x <= 0 when log). */
double tsim_gmm_density(const tsim_gmm *g, double x);

/* ------------------------------------------------------------------------------------
 * Tracks: CSV of one record per spot, as written by TrackMate ("Export spots to CSV":
 * LABEL,ID,TRACK_ID,…,POSITION_X,POSITION_Y,POSITION_Z,POSITION_T,FRAME,… followed by
 * three more header rows) or trackpy (…,x,y[,z],…,frame,particle), or plainly
 * "id,frame,x,y[,z]" (with or without a header; '#' comments and blank lines skipped).
 * Columns are matched by name (case-insensitive), by priority:
 *   id:    TRACK_ID | track_id | trackid | track  >  particle  >  cell_id | cell  >  id
 *   frame: frame | frame_id  >  timepoint | t
 *   x, y, z: position_x | x | pos_x (likewise y, z);   time: position_t | time (optional)
 * Two columns in the best group present for a field are ambiguous: the file is refused
 * with the list of its columns.  Rows after the header that hold no number where the
 * frame or x column is (TrackMate's extra header rows) are skipped before the first
 * record.  Spots without a track (id empty, None, NaN) are skipped and counted.  In a
 * 3D file with exactly one coordinate constant over all records, that coordinate is
 * dropped (2D).  Records are stored sorted by frame, then id.
 * ---------------------------------------------------------------------------------- */
enum { TSIM_TRK_ID = 0, TSIM_TRK_FRAME, TSIM_TRK_X, TSIM_TRK_Y, TSIM_TRK_Z, TSIM_TRK_TIME, TSIM_TRK_NCOL };
typedef struct tsim_tracks {
    int dim;
    size_t nrec, nframes;
    long long *frames;      /* [nframes] distinct frame numbers, increasing */
    size_t *frame_start;    /* [nframes+1]: records of frame k are [start[k], start[k+1]) */
    long long *id;          /* [nrec] */
    double *pos;            /* [nrec*dim] */
    double *time;           /* [nframes] s from the time column, or NULL */
    size_t untracked;       /* records without a track id, skipped */
    size_t header_rows;     /* extra header rows skipped */
    char column[TSIM_TRK_NCOL][64]; /* the column name that fed each field ("" if none) */
    int coord[3];           /* the source coordinate (0 x, 1 y, 2 z) of each stored one */
    char dropped;           /* 'x', 'y' or 'z': a constant coordinate dropped; else 0 */
} tsim_tracks;
int tsim_tracks_read(const char *path, tsim_tracks *t, tsim_err *e);
void tsim_tracks_free(tsim_tracks *t);
/* Cells present in both frame numbers f0 and f1: fills ref/cur [m*dim] and ids [m]
 * (each may be NULL to only count) and *m.  Capacity: the smaller frame's count. */
int tsim_tracks_pair(const tsim_tracks *t, long long f0, long long f1, double *ref,
                     double *cur, long long *ids, size_t *m, tsim_err *e);
/* Number of records in frame number f (0 if absent). */
size_t tsim_tracks_count(const tsim_tracks *t, long long f);

#endif
