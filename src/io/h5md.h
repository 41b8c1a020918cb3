/* h5md — tsim's HDF5 output in the H5MD 1.1 layout (h5md_write.c) and a small reader
 * for stored runs (h5md_read.c); shared helpers in h5md_common.c (private header
 * h5md_impl.h).  Plain-text frame export is in xyz.h.
 *
 * The file layout, every dataset with its unit, and the Lees–Edwards convention are
 * described in docs/output.md.  In short:
 *
 *   /h5md                          version = [1, 1]; author/name; creator/name = "tsim", version;
 *                                  modules/units (system "SI"; unit strings in its grammar)
 *   /particles/cells/position      {step, time, value[frames][n][3]}  value unit "um" (µm)
 *   /particles/cells/image         {value[frames][n][3]}  int, optional; R = r + image·edges
 *   /particles/cells/box           dimension = 3, boundary = periodic ×3
 *   /particles/cells/box/edges     {value[frames][3][3]}  rows: the sheared lattice's vectors
 *                                  (step and time of position, image, box/edges: one dataset,
 *                                  hard-linked)
 *   /particles/cells/lees_edwards/ offset, direction, normal (as ESPResSo), strain (tsim)
 *   /particles/cells/species       enum int32[n] (members: the type names)
 *   /particles/cells/radius        double[n]                           unit "um"
 *   /observables/<name>            {step, time, value[samples](...)}   unit given by caller
 *   /parameters/...                scene parameters, one scalar dataset each (with unit)
 *   /tsim                          attributes complete (0/1), version, created; results
 *
 * Errors.  The rule of the rest of libtsim (err.h): writer functions return TSIM_OK or
 * a code and, on failure, fill their last argument, a tsim_err * (may be NULL), with the
 * message naming the function, the file and the operation (API 2; before, the message
 * was only kept in the handle).  The handle keeps it too: tsim_h5_error(h), a thin
 * accessor.  HDF5's own error printing is switched off; HDF5 failures become TSIM_EIO.
 * After any failed write the file can no longer be closed as complete:
 * tsim_h5_close(h, 1) then returns TSIM_EIO and the file keeps complete = 0.
 *
 * A full disk, a quota or a file size limit is met at the write that needs the space:
 * before each append the writer reserves the disk blocks HDF5 may write up to the next
 * flush (fallocate with FALLOC_FL_KEEP_SIZE, Linux; where a file system cannot, HDF5
 * meets the failure itself, as before).  The call then returns TSIM_EIO with the
 * operating system's reason ("No space left on device") naming the file, flushes what
 * was appended before it (within the reservation), and every later write returns the
 * same error: the file stays a valid H5MD file of the frames and samples written before,
 * complete = 0, and closes cleanly (no HDF5 file left open for its exit handler).
 *
 * Durability.  `complete` is 0 from creation on and becomes 1 only in
 * tsim_h5_close(h, 1).  tsim_h5_flush makes every sample appended so far durable: a writer
 * killed after a flush leaves a file readable up to that flush, reported incomplete.
 */
#ifndef TSIM_H5MD_H
#define TSIM_H5MD_H
#include "core/api.h"
#include "core/err.h"

#include <stddef.h>

/* ---- writer ---------------------------------------------------------------------- */
typedef struct tsim_h5 tsim_h5;

/* The layout written (/tsim layout_version): 1 up to commit a38c344 (box/edges a vector,
 * species plain int, engine image counts, UTF-8 attributes), 2 since (docs/output.md). */
#define TSIM_H5_LAYOUT 2

/* Create path.  overwrite = 0 and the path exists -> NULL, e->code = TSIM_EEXIST.
 * tsim_version may be NULL (then TSIM_VERSION or "unknown").  The H5MD author name is
 * taken from the environment variable TSIM_AUTHOR, else USER, else "unknown"
 * (tsim_h5_author replaces it). */
TSIM_API tsim_h5 *tsim_h5_create(const char *path, int overwrite, const char *tsim_version, tsim_err *e);
/* The commit this library was built from (git rev-parse --short HEAD, or "unknown") and
 * the host name (or "unknown"): what /tsim git_commit and host record. */
TSIM_API const char *tsim_h5_git_commit(void);
TSIM_API void tsim_h5_hostname(char *buf, size_t len);
/* /h5md/author: name (non-empty) and, if email is not NULL or "", email. */
TSIM_API int tsim_h5_author(tsim_h5 *h, const char *name, const char *email, tsim_err *e);

/* Scene parameters under /parameters.  key: names separated by '/', each of
 * [A-Za-z0-9_.+-] (e.g. "types/A/E"); subgroups are created as needed; writing a key
 * again replaces it.  unit NULL means dimensionless ("1"). */
TSIM_API int tsim_h5_param_num(tsim_h5 *h, const char *key, double v, const char *unit, tsim_err *e);
TSIM_API int tsim_h5_param_int(tsim_h5 *h, const char *key, long long v, const char *unit, tsim_err *e);
TSIM_API int tsim_h5_param_str(tsim_h5 *h, const char *key, const char *v, tsim_err *e);

/* The same under /tsim/<key> (tsim's own metadata: /tsim/provenance/...); key as above. */
TSIM_API int tsim_h5_meta_num(tsim_h5 *h, const char *key, double v, const char *unit, tsim_err *e);
TSIM_API int tsim_h5_meta_int(tsim_h5 *h, const char *key, long long v, const char *unit, tsim_err *e);
TSIM_API int tsim_h5_meta_str(tsim_h5 *h, const char *key, const char *v, tsim_err *e);

/* Static per-cell data: /particles/cells/species (an HDF5 enumeration over int32 whose
 * member k is the name of type k: names[k], k < ntypes; names NULL -> "type<k>") and
 * /particles/cells/radius (µm); box_L (µm) is the box edge at that moment, kept as
 * /tsim/box_edge.  At most once per file; fixes n (later frames must have the same n).
 * radius may be NULL. */
TSIM_API int tsim_h5_particles(tsim_h5 *h, int n, const int *species, const double *radius, double box_L,
                      int ntypes, const char *const *names, tsim_err *e);

/* One frame: positions n×3 row-major (µm, wrapped into the box), image counts n×3
 * (may be NULL; then never stored, and it must be NULL in every frame), box edge L (µm),
 * Lees–Edwards offset (µm, along x for images in y), strain γ (dimensionless).  Appends
 * to position, image, box/edges and the lees_edwards series with the same step and time.
 * Steps need not be increasing, but readers assume they are. */
TSIM_API int tsim_h5_frame(tsim_h5 *h, long step, double time, int n, const double *pos, const int *image,
                  double L, double le_offset, double strain, tsim_err *e);

/* Time series /observables/<name> (name: [A-Za-z0-9_.+-], no '/'): appends one sample of
 * ncomp doubles.  The first call fixes ncomp and unit (NULL -> "1"); later calls must
 * match.  value shape: [samples] for ncomp = 1, [samples][ncomp] otherwise. */
TSIM_API int tsim_h5_series(tsim_h5 *h, const char *name, const char *unit, long step, double time,
                   const double *value, int ncomp, tsim_err *e);

/* A whole dataset at path, which must begin with "/tsim/" (analysis results, fits).
 * rank 1 or 2, dims[rank]; writing the same path again replaces it (the old space is not
 * reclaimed).  unit NULL -> "1". */
TSIM_API int tsim_h5_dataset(tsim_h5 *h, const char *path, const char *unit, const double *data, int rank,
                    const long *dims, tsim_err *e);

/* The XDMF sidecar (docs/output.md), written by close when the file has frames, beside
 * the file ("run.h5" -> "run.xdmf"), for ParaView: its HDF5 path relative (the file's
 * name; default), absolute, or no sidecar. */
enum { TSIM_XDMF_NONE = 0, TSIM_XDMF_RELATIVE = 1, TSIM_XDMF_ABSOLUTE = 2 };
TSIM_API void tsim_h5_xdmf(tsim_h5 *h, int mode);

/* H5Fflush: every sample appended so far is on disk. */
TSIM_API int tsim_h5_flush(tsim_h5 *h, tsim_err *e);

/* Set the complete attribute (1 only if complete != 0 and no write failed), close and
 * free.  NULL-safe (returns TSIM_OK).  The handle is gone afterwards whatever the result;
 * tsim_h5_close_e also reports the message. */
TSIM_API int tsim_h5_close(tsim_h5 *h, int complete);
TSIM_API int tsim_h5_close_e(tsim_h5 *h, int complete, tsim_err *e);

/* The last error of h (code TSIM_OK and empty message if none). */
TSIM_API const tsim_err *tsim_h5_error(const tsim_h5 *h);
/* Number of frames written so far. */
TSIM_API long tsim_h5_nframes(const tsim_h5 *h);

/* ---- reader ---------------------------------------------------------------------- */
typedef struct tsim_h5r tsim_h5r;

typedef struct tsim_h5r_info {
    long nframes;       /* frames readable (the shortest of the frame datasets)         */
    int n;              /* cells per frame (from position, else from species), 0 if none */
    int complete;       /* the /tsim complete attribute: 1 complete, 0 incomplete        */
    int has_image;      /* /particles/cells/image present                                */
    int has_particles;  /* species (and maybe radius) present                            */
    int has_radius;
    double box_edge;    /* /tsim/box_edge (µm) or NaN                                    */
    int layout;         /* /tsim layout_version (1 if absent)                            */
    int ntypes;         /* members of the species enumeration (layout 2), else 0         */
    char version[64];   /* tsim version that wrote it                                    */
} tsim_h5r_info;

/* Open a tsim H5MD file for reading.  Files written by a killed writer open fine (up to
 * the last flush) and have info.complete = 0.  Not a tsim file -> TSIM_EIO. */
TSIM_API tsim_h5r *tsim_h5_open_read(const char *path, tsim_err *e);
TSIM_API void tsim_h5r_info_get(const tsim_h5r *r, tsim_h5r_info *info);
/* Frame k (0-based, < nframes).  pos: n×3 doubles.  Every output may be NULL; image
 * needs has_image (else it is filled with zeros).  image are the engine's counts (x
 * counted against the unbounded strain, as t:images()) in every layout; L the box edge. */
TSIM_API int tsim_h5r_frame(tsim_h5r *r, long k, double *pos, int *image, long *step, double *time,
                   double *L, double *le_offset, double *strain, tsim_err *e);
/* species (n ints) and radius (n doubles); either may be NULL. */
TSIM_API int tsim_h5r_particles(tsim_h5r *r, int *species, double *radius, tsim_err *e);
/* /observables/<name>: number of samples and components, unit (may be NULL). */
TSIM_API int tsim_h5r_series_info(tsim_h5r *r, const char *name, long *nsamples, int *ncomp, char *unit,
                         int unit_len, tsim_err *e);
/* Read the whole series: step[ns], time[ns], value[ns*ncomp]; any may be NULL. */
TSIM_API int tsim_h5r_series(tsim_h5r *r, const char *name, long *step, double *time, double *value,
                    tsim_err *e);
/* /parameters/<key>: a number (integer parameters are converted) and its unit. */
TSIM_API int tsim_h5r_param_num(tsim_h5r *r, const char *key, double *v, char *unit, int unit_len,
                       tsim_err *e);
/* /parameters/<key>: a string parameter. */
TSIM_API int tsim_h5r_param_str(tsim_h5r *r, const char *key, char *buf, int len, tsim_err *e);
/* The name of species k (0-based): a member of the species enumeration (layout 2), else
 * /parameters/types/<k+1>/name (layout 1, as t:shear wrote it).  TSIM_EINVAL if none. */
TSIM_API int tsim_h5r_type_name(tsim_h5r *r, int k, char *buf, int len, tsim_err *e);
/* Close and free; NULL-safe. */
TSIM_API void tsim_h5r_close(tsim_h5r *r);

#endif
