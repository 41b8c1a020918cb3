/* h5md_impl — private to src/io/h5md_*.c: the helpers the H5MD writer (h5md_write.c)
 * and reader (h5md_read.c) share (h5md_common.c), and the paths of the layout.
 * Not installed, not included outside src/io. */
#ifndef TSIM_H5MD_IMPL_H
#define TSIM_H5MD_IMPL_H
#include "h5md.h"

#include <hdf5.h>
#include <stddef.h>

#define PARTICLES "/particles/cells"
#define UNIT_MAX 64

/* HDF5 errors.  h5i_quiet at every entry point: no automatic error printing (per
 * thread), no stale saved reason.  h5i_reason: the innermost message of the current
 * error stack into buf (256 chars; "" if none), stack cleared.  Every HDF5 call clears
 * the stack, so code that cleans up after a failure calls h5i_save_reason first;
 * h5i_take_reason returns the current reason, else the saved one. */
void h5i_quiet(void);
void h5i_reason(char *buf);
void h5i_save_reason(void);
void h5i_take_reason(char *buf);

/* The one file-open routine of the writer and the reader: H5F_CLOSE_STRONG, the
 * default (oldest compatible) format.  mode H5I_READ (read-only), H5I_CREATE_EXCL,
 * H5I_CREATE_TRUNC.  Returns the file id or <0 with why (256 chars) the HDF5 reason and
 * *err_no the errno of the attempt (err_no may be NULL). */
enum { H5I_READ = 0, H5I_CREATE_EXCL = 1, H5I_CREATE_TRUNC = 2 };
hid_t h5i_open_file(const char *path, int mode, char *why, int *err_no);

/* Reserve the disk blocks of bytes [from, to) of the open file fd without changing its
 * size (Linux fallocate, FALLOC_FL_KEEP_SIZE): HDF5's later writes into that range
 * cannot fail for want of space.  0, or the errno (ENOSPC, EDQUOT, EFBIG beyond the
 * process's file size limit, ...; EOPNOTSUPP where the file system or the system
 * cannot). */
int h5i_reserve(int fd, long long from, long long to);
/* Give back the reserved blocks past the file's end, up to byte to (before closing fd). */
void h5i_release(int fd, long long to);

/* A variable-length string type (UTF-8 cset; for string datasets). */
hid_t h5i_vlen_str_type(void);
/* A string attribute (is_attr) or scalar string dataset, variable or fixed length, in
 * any character set, into buf.  0 or -1. */
/* A string attribute (is_attr) or dataset into buf: 0, -1 (not a string, a failed
 * read) or H5I_NOMEM (out of memory). */
enum { H5I_NOMEM = -2 };
int h5i_read_str(hid_t obj, int is_attr, char *buf, size_t len);

/* Does every component of the absolute path exist?  Is the object at path a group? */
int h5i_path_exists(hid_t file, const char *path);
int h5i_is_group(hid_t file, const char *path);
/* Names of [A-Za-z0-9_.+-] separated by single '/' (allow_slash), no "." or "..". */
int h5i_valid_key(const char *k, int allow_slash);
/* A unit string in the grammar of H5MD's units module: factors separated by one space,
 * each a symbol with an optional signed integer power ("um+2 s-1"), at most one numeric
 * factor, first; "1" if dimensionless.  Accepts tsim's older spellings ("1/s", "um/s",
 * "uN s/um^2", "um^2").  -1 if it cannot (a fractional power, "um/s^0.5"). */
int h5i_unit_canon(const char *in, char *out, size_t len);

/* The XDMF sidecar (h5md_xdmf.c).  h5i_xdmf_path: "<path without .h5/.hdf5/.hdf/.h5md>
 * .xdmf" (malloc'd; NULL when out of memory).  h5i_xdmf_sync: the frames
 * [st->written, fr->nframes) appended to it (created at the first; exclusively unless
 * st->overwrite); called after a successful flush of the H5MD file, whose frame views
 * /tsim/xdmf/position/<k> exist by then.  TSIM_OK or an error in e naming fn. */
#include "core/err.h"
typedef struct h5i_xdmf {
    int mode;      /* TSIM_XDMF_*                                  */
    int overwrite; /* may replace an existing sidecar              */
    long views;    /* frames with a view /tsim/xdmf/position/<k>   */
    long written;  /* frames in the sidecar                        */
    long tail;     /* offset of its closing tags                   */
} h5i_xdmf;
typedef struct h5i_xdmf_frames {
    long nframes;
    int n, has_radius, has_species;
    const double *time; /* the frames' times (s) */
} h5i_xdmf_frames;
char *h5i_xdmf_path(const char *path);
int h5i_xdmf_sync(h5i_xdmf *st, const char *path, const h5i_xdmf_frames *fr, const char *fn, tsim_err *e);
/* At close of a file written with overwrite and no frame in its sidecar: remove the
 * sidecar the replaced file may have left (it would name frames that are gone).
 * 0, or -1 if it cannot be removed. */
int h5i_xdmf_drop_stale(const h5i_xdmf *st, const char *path);
#endif
