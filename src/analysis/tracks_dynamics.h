/* tracks_dynamics — MSD and F_s of microscopy tracks with gaps (no Lua).
 *
 * Lags are counted in frame numbers, L = 0 … last − first frame.  For each lag the mean
 * is taken over the pairs that exist: every track present at an origin frame f and at
 * f + L (origins: the first frame only, or every frame), so a track missing from some
 * frames (or a frame missing altogether) contributes where it is present; count[L] is
 * the number of pairs (0: no pair, the lag's values are NaN and the Lua binding leaves
 * the lag out).  drift = 1 first removes the drift: D(f_0) = 0 and
 * D(f_k) = D(f_{k−1}) + the mean displacement from frame f_{k−1} to f_k over the tracks
 * present in both (consecutive frames of the file), and positions become r − D(f).
 * Time of lag L: L·dt, dt = opts.dt if > 0, else from the tracks' time column (which must
 * then be uniform in the frame number, relative 1e-6), else 1 (frames). */
#ifndef TSIM_TRACKS_DYNAMICS_H
#define TSIM_TRACKS_DYNAMICS_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"
#include "dynamics.h" /* TSIM_ISF_SPHERE, TSIM_ISF_AXES */
#include "tracks.h"

typedef struct tsim_tracks_dyn_opts {
    int all_origins; /* 0: the first frame only; 1: every frame */
    int drift;       /* 1: remove the mean displacement per frame */
    double dt;       /* s per frame number; <= 0 or NaN: see above */
    double k;        /* F_s wave number (1/µm); needed when fs is asked for */
    int mode;        /* TSIM_ISF_SPHERE or TSIM_ISF_AXES */
} tsim_tracks_dyn_opts;
TSIM_API void tsim_tracks_dyn_opts_init(tsim_tracks_dyn_opts *o);

/* Number of lags: last − first frame number + 1. */
TSIM_API size_t tsim_tracks_nlags(const tsim_tracks *t);

/* Outputs of [nlags] (comp: [nlags*dim]; drift: [nframes*dim]); msd, comp, fs, drift may
 * be NULL; *dt_used set. */
TSIM_API int tsim_tracks_dynamics(const tsim_tracks *t, const tsim_tracks_dyn_opts *o, double *lag_t, double *msd,
                         double *comp, double *fs, double *count, double *drift, double *dt_used, tsim_err *e);
#endif
