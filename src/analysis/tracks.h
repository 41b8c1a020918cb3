/* tracks — cell tracks from CSV files (TrackMate, trackpy, or id, frame, x, y[, z]).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_TRACKS_H
#define TSIM_ANALYSIS_TRACKS_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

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
TSIM_API int tsim_tracks_read(const char *path, tsim_tracks *t, tsim_err *e);
TSIM_API void tsim_tracks_free(tsim_tracks *t);
/* Cells present in both frame numbers f0 and f1: fills ref/cur [m*dim] and ids [m]
 * (each may be NULL to only count) and *m.  Capacity: the smaller frame's count. */
TSIM_API int tsim_tracks_pair(const tsim_tracks *t, long long f0, long long f1, double *ref,
                     double *cur, long long *ids, size_t *m, tsim_err *e);
/* Number of records in frame number f (0 if absent). */
TSIM_API size_t tsim_tracks_count(const tsim_tracks *t, long long f);

#endif
