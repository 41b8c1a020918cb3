/* h5md_write — the H5MD writer: create, parameters, particles, frames, observables,
 * datasets under /tsim, flush, close.  Layout in h5md.h and docs/output.md; helpers
 * shared with the reader in h5md_common.c.
 *
 * Implementation notes
 *  - Every entry point switches HDF5's automatic error printing off (it is per thread
 *    in a thread-safe HDF5) and turns failures into TSIM_EIO with the innermost HDF5
 *    message (often the OS error, e.g. "Permission denied").
 *  - Files use the default (earliest) format: no "file is open for writing" flag in the
 *    superblock, so a file left by a killed writer opens without h5clear.
 *  - Time series: step (int64) / time (double, "s") / value, each 1-D or N-D, extensible
 *    along the first axis, chunked.  Appends write value first, then time, then step; a
 *    reader takes the shortest of the three, so a torn append is never read.
 */
#include "h5md_impl.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#ifndef TSIM_VERSION
#define TSIM_VERSION "unknown"
#endif

/* ------------------------------------------------------------------------------ */
/* small HDF5 writers (return <0 on failure, HDF5 error stack left for h5fail)      */

/* ------------------------------------------------------------------------------ */
/* writer state                                                                     */

typedef struct tseries {
    hid_t step, time, value;
    hsize_t count;          /* samples appended                               */
    int trank;              /* rank of one sample (0, 1 or 2)                 */
    hsize_t tdims[2];       /* its dims                                       */
    hid_t mtype;            /* memory type of the value                       */
    char name[96];          /* observables: the name                          */
    char unit[UNIT_MAX];
} tseries;

struct tsim_h5 {
    hid_t file;
    char *path;
    tsim_err err;
    char first_fail[512];   /* the first failed write (for close(complete=1)) */
    int failed;
    int n;                  /* cells; 0 until particles() or the first frame  */
    int have_particles;
    int have_box;
    int image_mode;         /* -1 unknown, 0 frames without image, 1 with     */
    int frames_ready;
    long nframes;
    tseries pos, img, edges, le_off, le_dir, le_norm, strain;
    tseries *obs;
    int nobs, cap;
};

static void ts_zero(tseries *t)
{
    memset(t, 0, sizeof *t);
    t->step = t->time = t->value = H5I_INVALID_HID;
}

static void ts_close(tseries *t)
{
    if (t->step >= 0) H5Dclose(t->step);
    if (t->time >= 0) H5Dclose(t->time);
    if (t->value >= 0) H5Dclose(t->value);
    t->step = t->time = t->value = H5I_INVALID_HID;
}

/* Record an HDF5 failure of operation op (printf-style) in h; returns TSIM_EIO. */
static int h5fail(tsim_h5 *h, const char *fn, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int h5fail(tsim_h5 *h, const char *fn, const char *fmt, ...)
{
    char why[256], op[256];
    h5i_take_reason(why);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(op, sizeof op, fmt, ap);
    va_end(ap);
    tsim_err_set(&h->err, TSIM_EIO, "%s: '%s': %s failed%s%s", fn, h->path, op, why[0] ? ": " : "",
                 why);
    if (!h->failed) snprintf(h->first_fail, sizeof h->first_fail, "%s", h->err.msg);
    h->failed = 1;
    return TSIM_EIO;
}

static int inval(tsim_h5 *h, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static int inval(tsim_h5 *h, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(h->err.msg, sizeof h->err.msg, fmt, ap);
    va_end(ap);
    h->err.code = TSIM_EINVAL;
    return TSIM_EINVAL;
}

/* Create or overwrite a scalar attribute. */
static int attr_write(hid_t obj, const char *name, hid_t ftype, hid_t mtype, int nvals,
                      const void *buf)
{
    hid_t s = -1, a = -1;
    int rc = -1;
    if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
    if (nvals == 0) s = H5Screate(H5S_SCALAR);
    else {
        hsize_t d = (hsize_t)nvals;
        s = H5Screate_simple(1, &d, NULL);
    }
    if (s < 0) goto out;
    a = H5Acreate2(obj, name, ftype, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) goto out;
    if (H5Awrite(a, mtype, buf) < 0) goto out;
    rc = 0;
out:
    if (rc) h5i_save_reason();
    if (a >= 0) H5Aclose(a);
    if (s >= 0) H5Sclose(s);
    return rc;
}

static int attr_str(hid_t obj, const char *name, const char *v)
{
    hid_t t = h5i_vlen_str_type();
    if (t < 0) return -1;
    int rc = attr_write(obj, name, t, t, 0, &v);
    H5Tclose(t);
    return rc;
}

static int attr_strs(hid_t obj, const char *name, const char *const *v, int n)
{
    hid_t t = h5i_vlen_str_type();
    if (t < 0) return -1;
    int rc = attr_write(obj, name, t, t, n, v);
    H5Tclose(t);
    return rc;
}

static int attr_int(hid_t obj, const char *name, int v)
{
    return attr_write(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT, 0, &v);
}

static hid_t group_create(hid_t loc, const char *path)
{
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    if (lcpl < 0) return -1;
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t g = H5Gcreate2(loc, path, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) h5i_save_reason();
    H5Pclose(lcpl);
    return g;
}

/* Rows of a chunk along the first axis: about 64 KiB per chunk, 1..1024 rows. */
static hsize_t chunk_rows(size_t row_bytes)
{
    size_t r = row_bytes ? 65536 / row_bytes : 1024;
    if (r < 1) r = 1;
    if (r > 1024) r = 1024;
    return (hsize_t)r;
}

/* An empty dataset extensible along axis 0; sample shape tdims[trank]. */
static hid_t ext_dataset(hid_t loc, const char *name, hid_t ftype, int trank, const hsize_t *tdims,
                         size_t elem)
{
    hsize_t dims[3] = {0, 0, 0}, maxd[3] = {H5S_UNLIMITED, 0, 0}, chunk[3] = {1, 1, 1};
    size_t row = elem;
    for (int i = 0; i < trank; i++) {
        dims[i + 1] = maxd[i + 1] = tdims[i];
        chunk[i + 1] = tdims[i];
        row *= (size_t)tdims[i];
    }
    /* keep a chunk at most 65536 rows of the second axis (positions of many cells) */
    if (trank >= 1 && chunk[1] > 65536) {
        row = row / (size_t)chunk[1] * 65536;
        chunk[1] = 65536;
    }
    chunk[0] = chunk_rows(row);
    hid_t s = H5Screate_simple(trank + 1, dims, maxd);
    if (s < 0) return -1;
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (dcpl < 0 || H5Pset_chunk(dcpl, trank + 1, chunk) < 0) {
        h5i_save_reason();
        if (dcpl >= 0) H5Pclose(dcpl);
        H5Sclose(s);
        return -1;
    }
    hid_t d = H5Dcreate2(loc, name, ftype, s, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (d < 0) h5i_save_reason();
    H5Pclose(dcpl);
    H5Sclose(s);
    return d;
}

/* Append one row (shape tdims[trank]) to the extensible dataset ds holding k rows. */
static int ext_append(hid_t ds, hsize_t k, int trank, const hsize_t *tdims, hid_t mtype,
                      const void *buf)
{
    hsize_t dims[3], start[3] = {0, 0, 0}, cnt[3];
    dims[0] = k + 1;
    start[0] = k;
    cnt[0] = 1;
    for (int i = 0; i < trank; i++) dims[i + 1] = cnt[i + 1] = tdims[i];
    if (H5Dset_extent(ds, dims) < 0) return -1;
    hid_t fs = H5Dget_space(ds);
    if (fs < 0) return -1;
    int rc = -1;
    hid_t ms = -1;
    if (H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0) goto out;
    ms = H5Screate_simple(trank + 1, cnt, NULL);
    if (ms < 0) goto out;
    if (H5Dwrite(ds, mtype, ms, fs, H5P_DEFAULT, buf) < 0) goto out;
    rc = 0;
out:
    if (rc) h5i_save_reason();
    if (ms >= 0) H5Sclose(ms);
    H5Sclose(fs);
    return rc;
}

/* Create the time-dependent group gpath with step, time and value.  unit NULL: none. */
static int ts_create(tsim_h5 *h, tseries *t, const char *fn, const char *gpath, hid_t ftype,
                     hid_t mtype, size_t elem, int trank, const hsize_t *tdims, const char *unit)
{
    ts_zero(t);
    t->trank = trank;
    for (int i = 0; i < trank; i++) t->tdims[i] = tdims[i];
    t->mtype = mtype;
    if (unit) snprintf(t->unit, sizeof t->unit, "%s", unit);
    hid_t g = group_create(h->file, gpath);
    if (g < 0) return h5fail(h, fn, "creating group %s", gpath);
    t->step = ext_dataset(g, "step", H5T_STD_I64LE, 0, NULL, 8);
    if (t->step < 0) goto fail;
    t->time = ext_dataset(g, "time", H5T_IEEE_F64LE, 0, NULL, 8);
    if (t->time < 0 || attr_str(t->time, "unit", "s") < 0) goto fail;
    t->value = ext_dataset(g, "value", ftype, trank, tdims, elem);
    if (t->value < 0) goto fail;
    if (unit && attr_str(t->value, "unit", unit) < 0) goto fail;
    H5Gclose(g);
    return TSIM_OK;
fail:;
    h5i_save_reason();
    int rc = h5fail(h, fn, "creating time series %s", gpath);
    H5Gclose(g);
    ts_close(t);
    return rc;
}

static int ts_append(tsim_h5 *h, tseries *t, const char *fn, const char *what, long step,
                     double time, const void *val)
{
    int64_t st = (int64_t)step;
    if (ext_append(t->value, t->count, t->trank, t->tdims, t->mtype, val) < 0 ||
        ext_append(t->time, t->count, 0, NULL, H5T_NATIVE_DOUBLE, &time) < 0 ||
        ext_append(t->step, t->count, 0, NULL, H5T_NATIVE_INT64, &st) < 0)
        return h5fail(h, fn, "appending to %s", what);
    t->count++;
    return TSIM_OK;
}

static int valid_unit(const char *u)
{
    if (!u || !*u || strlen(u) >= UNIT_MAX) return 0;
    for (const char *c = u; *c; c++)
        if (*c < 0x20 || *c > 0x7e) return 0;
    return 1;
}

#define CHECK_UNIT(fn, unit)                                                                    \
    do {                                                                                        \
        if (!valid_unit(unit))                                                                  \
            return inval(h, "%s: unit must be 1..%d printable ASCII characters (µm is written "  \
                            "\"um\"), got \"%s\"", fn, UNIT_MAX - 1, unit);                      \
    } while (0)

/* ------------------------------------------------------------------------------ */
/* create / close                                                                   */

static void iso_now(char *buf, size_t len)
{
    time_t t = time(NULL);
    struct tm tm;
    if (gmtime_r(&t, &tm)) strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm);
    else snprintf(buf, len, "unknown");
}

static int write_header(tsim_h5 *h, const char *version)
{
    static const char *fn = "tsim_h5_create";
    hid_t g = -1, a = -1, c = -1, t = -1;
    int ver[2] = {1, 1};
    const char *author = getenv("TSIM_AUTHOR");
    if (!author || !*author) author = getenv("USER");
    if (!author || !*author) author = "unknown";
    char created[64];
    iso_now(created, sizeof created);

    g = H5Gcreate2(h->file, "/h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0 || attr_write(g, "version", H5T_STD_I32LE, H5T_NATIVE_INT, 2, ver) < 0) goto fail;
    a = H5Gcreate2(g, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || attr_str(a, "name", author) < 0) goto fail;
    c = H5Gcreate2(g, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (c < 0 || attr_str(c, "name", "tsim") < 0 || attr_str(c, "version", version) < 0) goto fail;
    t = H5Gcreate2(h->file, "/tsim", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (t < 0 || attr_int(t, "complete", 0) < 0 || attr_str(t, "version", version) < 0 ||
        attr_str(t, "created", created) < 0 || attr_int(t, "layout_version", 1) < 0)
        goto fail;
    H5Gclose(t);
    H5Gclose(c);
    H5Gclose(a);
    H5Gclose(g);
    return TSIM_OK;
fail:;
    int rc = h5fail(h, fn, "writing the /h5md and /tsim headers");
    if (t >= 0) H5Gclose(t);
    if (c >= 0) H5Gclose(c);
    if (a >= 0) H5Gclose(a);
    if (g >= 0) H5Gclose(g);
    return rc;
}

static void h_free(tsim_h5 *h)
{
    free(h->obs);
    free(h->path);
    free(h);
}

tsim_h5 *tsim_h5_create(const char *path, int overwrite, const char *tsim_version, tsim_err *e)
{
    static const char *fn = "tsim_h5_create";
    h5i_quiet();
    tsim_err_clear(e);
    if (!path || !*path) {
        tsim_err_set(e, TSIM_EINVAL, "%s: path must be a non-empty string", fn);
        return NULL;
    }
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            tsim_err_set(e, TSIM_EIO, "%s: cannot create '%s': it is a directory", fn, path);
            return NULL;
        }
        if (!overwrite) {
            tsim_err_set(e, TSIM_EEXIST,
                         "%s: '%s' already exists; pass overwrite = true to replace it", fn, path);
            return NULL;
        }
    }
    tsim_h5 *h = calloc(1, sizeof *h);
    if (!h || !(h->path = malloc(strlen(path) + 1))) {
        free(h);
        tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        return NULL;
    }
    strcpy(h->path, path);
    h->image_mode = -1;
    ts_zero(&h->pos); ts_zero(&h->img); ts_zero(&h->edges); ts_zero(&h->le_off);
    ts_zero(&h->le_dir); ts_zero(&h->le_norm); ts_zero(&h->strain);

    int err_no = 0;
    char why[256];
    h->file = h5i_open_file(path, overwrite ? H5I_CREATE_TRUNC : H5I_CREATE_EXCL, why, &err_no);
    if (h->file < 0) {
        if (!overwrite && err_no == EEXIST)
            tsim_err_set(e, TSIM_EEXIST,
                         "%s: '%s' already exists; pass overwrite = true to replace it", fn, path);
        else
            tsim_err_set(e, TSIM_EIO, "%s: cannot create '%s': %s", fn, path,
                         why[0] ? why : (err_no ? strerror(err_no) : "HDF5 error"));
        h_free(h);
        return NULL;
    }
    const char *ver = tsim_version && *tsim_version ? tsim_version : TSIM_VERSION;
    if (write_header(h, ver) != TSIM_OK || H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) {
        if (!h->failed) h5fail(h, fn, "flushing the header");
        if (e) *e = h->err;
        H5Fclose(h->file);
        h_free(h);
        return NULL;
    }
    return h;
}

int tsim_h5_close_e(tsim_h5 *h, int complete, tsim_err *e)
{
    static const char *fn = "tsim_h5_close";
    tsim_err_clear(e);
    if (!h) return TSIM_OK;
    h5i_quiet();
    int rc = TSIM_OK;
    /* everything else is on disk before the marker is set */
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) rc = h5fail(h, fn, "flushing");
    int mark = complete && !h->failed;
    hid_t t = H5Gopen2(h->file, "/tsim", H5P_DEFAULT);
    if (t < 0 || attr_int(t, "complete", mark) < 0) rc = h5fail(h, fn, "setting /tsim complete");
    if (t >= 0) H5Gclose(t);
    ts_close(&h->pos); ts_close(&h->img); ts_close(&h->edges); ts_close(&h->le_off);
    ts_close(&h->le_dir); ts_close(&h->le_norm); ts_close(&h->strain);
    for (int i = 0; i < h->nobs; i++) ts_close(&h->obs[i]);
    if (H5Fclose(h->file) < 0) rc = h5fail(h, fn, "closing");
    if (rc == TSIM_OK && complete && !mark) {
        tsim_err_set(e, TSIM_EIO, "%s: '%s' left marked incomplete because an earlier write failed (%s)",
                     fn, h->path, h->first_fail);
        rc = TSIM_EIO;
    } else if (rc != TSIM_OK && e) {
        *e = h->err;
    }
    h_free(h);
    return rc;
}

int tsim_h5_close(tsim_h5 *h, int complete) { return tsim_h5_close_e(h, complete, NULL); }

int tsim_h5_flush(tsim_h5 *h)
{
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) return h5fail(h, "tsim_h5_flush", "H5Fflush");
    return TSIM_OK;
}

const tsim_err *tsim_h5_error(const tsim_h5 *h)
{
    static const tsim_err none = {TSIM_EINVAL, "tsim_h5: NULL handle"};
    return h ? &h->err : &none;
}

long tsim_h5_nframes(const tsim_h5 *h) { return h ? h->nframes : 0; }

/* ------------------------------------------------------------------------------ */
/* parameters and datasets                                                          */

/* Prepare the link at absolute path for a new dataset: the parent path must not pass
 * through a dataset; an existing dataset at path is removed; an existing group is an
 * error.  Returns TSIM_OK or an error code (message set). */
static int prepare_link(tsim_h5 *h, const char *fn, const char *path)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *c = buf + 1; *c; c++) {
        if (*c != '/') continue;
        *c = '\0';
        if (h5i_path_exists(h->file, buf) && !h5i_is_group(h->file, buf)) {
            int rc = inval(h, "%s: cannot write '%s': '%s' is a dataset, not a group", fn, path, buf);
            return rc;
        }
        *c = '/';
    }
    if (h5i_path_exists(h->file, path)) {
        if (h5i_is_group(h->file, path))
            return inval(h, "%s: cannot write '%s': it is a group (of parameters or results)", fn, path);
        if (H5Ldelete(h->file, path, H5P_DEFAULT) < 0) return h5fail(h, fn, "replacing %s", path);
    }
    return TSIM_OK;
}

/* Write a new dataset at path (intermediate groups created): rank 0 (scalar), 1 or 2. */
static int write_dataset(tsim_h5 *h, const char *fn, const char *path, hid_t ftype, hid_t mtype,
                         int rank, const hsize_t *dims, const void *buf, const char *unit)
{
    int rc = prepare_link(h, fn, path);
    if (rc != TSIM_OK) return rc;
    hid_t s = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE), d = -1;
    if (s < 0 || lcpl < 0) goto fail;
    H5Pset_create_intermediate_group(lcpl, 1);
    d = H5Dcreate2(h->file, path, ftype, s, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0) goto fail;
    if (buf && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) goto fail;
    if (unit && attr_str(d, "unit", unit) < 0) goto fail;
    H5Dclose(d);
    H5Pclose(lcpl);
    H5Sclose(s);
    return TSIM_OK;
fail:
    rc = h5fail(h, fn, "writing %s", path);
    if (d >= 0) H5Dclose(d);
    if (lcpl >= 0) H5Pclose(lcpl);
    if (s >= 0) H5Sclose(s);
    return rc;
}

static int param_path(tsim_h5 *h, const char *fn, const char *key, char *out, size_t len)
{
    if (!h5i_valid_key(key, 1))
        return inval(h, "%s: key must be names of [A-Za-z0-9_.+-] separated by '/' (e.g. \"types/A/E\"), "
                        "got \"%s\"", fn, key ? key : "(null)");
    snprintf(out, len, "/parameters/%s", key);
    return TSIM_OK;
}

int tsim_h5_param_num(tsim_h5 *h, const char *key, double v, const char *unit)
{
    static const char *fn = "tsim_h5_param_num";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    char path[256];
    int rc = param_path(h, fn, key, path, sizeof path);
    if (rc) return rc;
    if (!unit) unit = "1";
    CHECK_UNIT(fn, unit);
    return write_dataset(h, fn, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL, &v, unit);
}

int tsim_h5_param_int(tsim_h5 *h, const char *key, long long v, const char *unit)
{
    static const char *fn = "tsim_h5_param_int";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    char path[256];
    int rc = param_path(h, fn, key, path, sizeof path);
    if (rc) return rc;
    if (!unit) unit = "1";
    CHECK_UNIT(fn, unit);
    int64_t x = (int64_t)v;
    return write_dataset(h, fn, path, H5T_STD_I64LE, H5T_NATIVE_INT64, 0, NULL, &x, unit);
}

int tsim_h5_param_str(tsim_h5 *h, const char *key, const char *v)
{
    static const char *fn = "tsim_h5_param_str";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    char path[256];
    int rc = param_path(h, fn, key, path, sizeof path);
    if (rc) return rc;
    if (!v) return inval(h, "%s: value for \"%s\" is NULL", fn, key);
    hid_t t = h5i_vlen_str_type();
    if (t < 0) return h5fail(h, fn, "making a string type");
    rc = write_dataset(h, fn, path, t, t, 0, NULL, &v, NULL);
    H5Tclose(t);
    return rc;
}

int tsim_h5_dataset(tsim_h5 *h, const char *path, const char *unit, const double *data, int rank,
                    const long *dims)
{
    static const char *fn = "tsim_h5_dataset";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    if (!path || strncmp(path, "/tsim/", 6) != 0 || !h5i_valid_key(path + 6, 1))
        return inval(h, "%s: path must be \"/tsim/\" followed by names of [A-Za-z0-9_.+-] separated "
                        "by '/', got \"%s\"", fn, path ? path : "(null)");
    if (!unit) unit = "1";
    CHECK_UNIT(fn, unit);
    if (rank != 1 && rank != 2) return inval(h, "%s: rank must be 1 or 2, got %d", fn, rank);
    hsize_t d[2];
    size_t total = 1;
    for (int i = 0; i < rank; i++) {
        if (!dims || dims[i] < 0) return inval(h, "%s: dims[%d] must be >= 0", fn, i);
        d[i] = (hsize_t)dims[i];
        total *= (size_t)dims[i];
    }
    if (total > 0 && !data) return inval(h, "%s: data is NULL", fn);
    return write_dataset(h, fn, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, d,
                         total ? data : NULL, unit);
}

/* ------------------------------------------------------------------------------ */
/* particles and frames                                                             */

/* /particles/cells/box with its attributes and the (empty) box and Lees–Edwards series. */
static int ensure_box(tsim_h5 *h, const char *fn)
{
    if (h->have_box) return TSIM_OK;
    static const char *const bnd[3] = {"periodic", "periodic", "periodic"};
    hid_t b = group_create(h->file, PARTICLES "/box");
    if (b < 0) return h5fail(h, fn, "creating " PARTICLES "/box");
    if (attr_int(b, "dimension", 3) < 0 || attr_strs(b, "boundary", bnd, 3) < 0) {
        int rc = h5fail(h, fn, "writing " PARTICLES "/box attributes");
        H5Gclose(b);
        return rc;
    }
    H5Gclose(b);
    hid_t le = group_create(h->file, PARTICLES "/lees_edwards");
    if (le < 0) return h5fail(h, fn, "creating " PARTICLES "/lees_edwards");
    if (attr_int(le, "shear_direction", 0) < 0 || attr_int(le, "shear_plane_normal", 1) < 0) {
        int rc = h5fail(h, fn, "writing " PARTICLES "/lees_edwards attributes");
        H5Gclose(le);
        return rc;
    }
    H5Gclose(le);
    hsize_t three = 3, one = 1;
    int rc;
    if ((rc = ts_create(h, &h->edges, fn, PARTICLES "/box/edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                        8, 1, &three, "um")) ||
        (rc = ts_create(h, &h->le_off, fn, PARTICLES "/lees_edwards/offset", H5T_IEEE_F64LE,
                        H5T_NATIVE_DOUBLE, 8, 1, &one, "um")) ||
        (rc = ts_create(h, &h->le_dir, fn, PARTICLES "/lees_edwards/direction", H5T_STD_I32LE,
                        H5T_NATIVE_INT, 4, 1, &one, NULL)) ||
        (rc = ts_create(h, &h->le_norm, fn, PARTICLES "/lees_edwards/normal", H5T_STD_I32LE,
                        H5T_NATIVE_INT, 4, 1, &one, NULL)) ||
        (rc = ts_create(h, &h->strain, fn, PARTICLES "/lees_edwards/strain", H5T_IEEE_F64LE,
                        H5T_NATIVE_DOUBLE, 8, 1, &one, "1")))
        return rc;
    h->have_box = 1;
    return TSIM_OK;
}

int tsim_h5_particles(tsim_h5 *h, int n, const int *species, const double *radius, double box_L)
{
    static const char *fn = "tsim_h5_particles";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    if (h->have_particles) return inval(h, "%s: particles were already written to '%s'", fn, h->path);
    if (n < 1) return inval(h, "%s: n must be >= 1, got %d", fn, n);
    if (h->n && n != h->n)
        return inval(h, "%s: n = %d differs from the %d cells of the frames already written", fn, n, h->n);
    if (!species) return inval(h, "%s: species is NULL", fn);
    if (!(box_L > 0) || !isfinite(box_L))
        return inval(h, "%s: box edge must be a finite number > 0 (um), got %g", fn, box_L);
    for (int i = 0; i < n; i++) {
        if (species[i] < 0)
            return inval(h, "%s: species[%d] must be >= 0, got %d", fn, i, species[i]);
        if (radius && (!(radius[i] > 0) || !isfinite(radius[i])))
            return inval(h, "%s: radius[%d] must be a finite number > 0 (um), got %g", fn, i, radius[i]);
    }
    int rc = ensure_box(h, fn);
    if (rc) return rc;
    hsize_t d = (hsize_t)n;
    if ((rc = write_dataset(h, fn, PARTICLES "/species", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &d,
                            species, NULL)))
        return rc;
    if (radius && (rc = write_dataset(h, fn, PARTICLES "/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                      1, &d, radius, "um")))
        return rc;
    if ((rc = write_dataset(h, fn, "/tsim/box_edge", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL,
                            &box_L, "um")))
        return rc;
    h->n = n;
    h->have_particles = 1;
    return TSIM_OK;
}

static int ensure_frames(tsim_h5 *h, const char *fn, int with_image)
{
    if (h->frames_ready) return TSIM_OK;
    int rc = ensure_box(h, fn);
    if (rc) return rc;
    hsize_t nd[2] = {(hsize_t)h->n, 3};
    if ((rc = ts_create(h, &h->pos, fn, PARTICLES "/position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 8,
                        2, nd, "um")))
        return rc;
    if (with_image && (rc = ts_create(h, &h->img, fn, PARTICLES "/image", H5T_STD_I32LE,
                                      H5T_NATIVE_INT, 4, 2, nd, NULL)))
        return rc;
    h->image_mode = with_image;
    h->frames_ready = 1;
    return TSIM_OK;
}

int tsim_h5_frame(tsim_h5 *h, long step, double time, int n, const double *pos, const int *image,
                  double L, double le_offset, double strain)
{
    static const char *fn = "tsim_h5_frame";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    if (n < 1) return inval(h, "%s: n must be >= 1, got %d", fn, n);
    if (h->n && n != h->n)
        return inval(h, "%s: n = %d, but '%s' holds %d cells per frame", fn, n, h->path, h->n);
    if (!pos) return inval(h, "%s: positions are NULL", fn);
    if (!isfinite(time)) return inval(h, "%s: time must be finite, got %g", fn, time);
    if (!(L > 0) || !isfinite(L)) return inval(h, "%s: box edge must be a finite number > 0 (um), got %g", fn, L);
    if (!isfinite(le_offset)) return inval(h, "%s: Lees-Edwards offset must be finite, got %g", fn, le_offset);
    if (!isfinite(strain)) return inval(h, "%s: strain must be finite, got %g", fn, strain);
    if (h->image_mode == 1 && !image)
        return inval(h, "%s: image counts are required: earlier frames of '%s' have them", fn, h->path);
    if (h->image_mode == 0 && image)
        return inval(h, "%s: earlier frames of '%s' were written without image counts", fn, h->path);
    if (!h->n) h->n = n;
    int rc = ensure_frames(h, fn, image != NULL);
    if (rc) return rc;
    double edges[3] = {L, L, L};
    int dir = 0, normal = 1;
    if ((rc = ts_append(h, &h->pos, fn, PARTICLES "/position", step, time, pos)) ||
        (image && (rc = ts_append(h, &h->img, fn, PARTICLES "/image", step, time, image))) ||
        (rc = ts_append(h, &h->edges, fn, PARTICLES "/box/edges", step, time, edges)) ||
        (rc = ts_append(h, &h->le_off, fn, PARTICLES "/lees_edwards/offset", step, time, &le_offset)) ||
        (rc = ts_append(h, &h->le_dir, fn, PARTICLES "/lees_edwards/direction", step, time, &dir)) ||
        (rc = ts_append(h, &h->le_norm, fn, PARTICLES "/lees_edwards/normal", step, time, &normal)) ||
        (rc = ts_append(h, &h->strain, fn, PARTICLES "/lees_edwards/strain", step, time, &strain)))
        return rc;
    h->nframes++;
    return TSIM_OK;
}

/* ------------------------------------------------------------------------------ */
/* observables                                                                      */

int tsim_h5_series(tsim_h5 *h, const char *name, const char *unit, long step, double time,
                   const double *value, int ncomp)
{
    static const char *fn = "tsim_h5_series";
    if (!h) return TSIM_EINVAL;
    h5i_quiet();
    tsim_err_clear(&h->err);
    if (!h5i_valid_key(name, 0) || strlen(name) >= sizeof h->obs[0].name)
        return inval(h, "%s: name must be 1..95 characters of [A-Za-z0-9_.+-], got \"%s\"", fn,
                     name ? name : "(null)");
    if (!unit) unit = "1";
    CHECK_UNIT(fn, unit);
    if (ncomp < 1 || ncomp > 1000000) return inval(h, "%s: ncomp must be in [1, 1e6], got %d", fn, ncomp);
    if (!value) return inval(h, "%s: value is NULL", fn);
    if (!isfinite(time)) return inval(h, "%s: time must be finite, got %g", fn, time);
    tseries *t = NULL;
    for (int i = 0; i < h->nobs; i++)
        if (strcmp(h->obs[i].name, name) == 0) t = &h->obs[i];
    if (t) {
        int have = t->trank == 0 ? 1 : (int)t->tdims[0];
        if (have != ncomp)
            return inval(h, "%s: series \"%s\" has %d components per sample, got %d", fn, name, have, ncomp);
        if (strcmp(t->unit, unit) != 0)
            return inval(h, "%s: series \"%s\" has unit \"%s\", got \"%s\"", fn, name, t->unit, unit);
    } else {
        if (h->nobs == h->cap) {
            int cap = h->cap ? 2 * h->cap : 8;
            tseries *o = realloc(h->obs, (size_t)cap * sizeof *o);
            if (!o) return tsim_err_set(&h->err, TSIM_ENOMEM, "%s: out of memory", fn);
            h->obs = o;
            h->cap = cap;
        }
        char gpath[160];
        snprintf(gpath, sizeof gpath, "/observables/%s", name);
        t = &h->obs[h->nobs];
        hsize_t nc = (hsize_t)ncomp;
        int rc = ts_create(h, t, fn, gpath, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 8, ncomp == 1 ? 0 : 1,
                           &nc, unit);
        if (rc) return rc;
        snprintf(t->name, sizeof t->name, "%s", name);
        h->nobs++;
    }
    char what[160];
    snprintf(what, sizeof what, "/observables/%s", name);
    return ts_append(h, t, fn, what, step, time, value);
}

