/* tracks — cell tracks from CSV files (id, frame, x, y[, z]).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_TRACKS_H
#define TSIM_ANALYSIS_TRACKS_H
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Tracks: CSV "id,frame,x,y[,z]" (a header line naming the columns is allowed and then
 * sets the column order; '#' comments and blank lines are skipped).  Records are stored
 * sorted by frame, then id.
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_tracks {
    int dim;
    size_t nrec, nframes;
    long long *frames;      /* [nframes] distinct frame numbers, increasing */
    size_t *frame_start;    /* [nframes+1]: records of frame k are [start[k], start[k+1]) */
    long long *id;          /* [nrec] */
    double *pos;            /* [nrec*dim] */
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
