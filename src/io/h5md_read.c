/* h5md_read — the reader of tsim's H5MD files (h5md.h): info, frames, particles,
 * observables, parameters.  Reads every layout_version tsim has written (docs/output.md).
 * Helpers shared with the writer in h5md_common.c. */
#include "h5md_impl.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ------------------------------------------------------------------------------ */
/* reader                                                                           */

struct tsim_h5r {
    hid_t file;
    char *path;
    tsim_h5r_info info;
    int edges_matrix;       /* box/edges/value is [frames][3][3] (layout 2), else [frames][3] */
};

static int r_fail(const tsim_h5r *r, tsim_err *e, const char *fn, const char *op)
{
    char why[256];
    h5i_reason(why);
    return tsim_err_set(e, TSIM_EIO, "%s: '%s': %s failed%s%s", fn, r->path, op, why[0] ? ": " : "", why);
}

/* Length of axis 0 of dataset path, or -1 if absent; *rank and dims (up to 3) if wanted. */
static long r_len(hid_t file, const char *path, int *rank, hsize_t *dims)
{
    if (!h5i_path_exists(file, path)) return -1;
    hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    if (d < 0) {
        H5Eclear2(H5E_DEFAULT);
        return -1;
    }
    hid_t s = H5Dget_space(d);
    hsize_t dd[H5S_MAX_RANK];
    int rk = s >= 0 ? H5Sget_simple_extent_dims(s, dd, NULL) : -1;
    if (s >= 0) H5Sclose(s);
    H5Dclose(d);
    if (rk < 0) {
        H5Eclear2(H5E_DEFAULT);
        return -1;
    }
    if (rank) *rank = rk;
    if (dims)
        for (int i = 0; i < rk && i < 3; i++) dims[i] = dd[i];
    return rk == 0 ? 1 : (long)dd[0];
}

/* Shortest of step, time, value of the time series at gpath (-1 if absent). */
static long r_series_len(hid_t file, const char *gpath, int *rank, hsize_t *dims)
{
    char p[256];
    snprintf(p, sizeof p, "%s/value", gpath);
    long n = r_len(file, p, rank, dims);
    if (n < 0) return -1;
    snprintf(p, sizeof p, "%s/step", gpath);
    long m = r_len(file, p, NULL, NULL);
    if (m >= 0 && m < n) n = m;
    snprintf(p, sizeof p, "%s/time", gpath);
    m = r_len(file, p, NULL, NULL);
    if (m >= 0 && m < n) n = m;
    return n;
}

static int read_attr_int(hid_t file, const char *obj, const char *name, int *v)
{
    if (H5Aexists_by_name(file, obj, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return -1;
    }
    hid_t a = H5Aopen_by_name(file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return -1;
    herr_t r = H5Aread(a, H5T_NATIVE_INT, v);
    H5Aclose(a);
    return r < 0 ? -1 : 0;
}

/* A string attribute (variable or fixed length) into buf; -1 if absent, H5I_NOMEM
 * when out of memory. */
static int read_attr_str(hid_t file, const char *obj, const char *name, char *buf, size_t len)
{
    if (len) buf[0] = '\0';
    if (H5Aexists_by_name(file, obj, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return -1;
    }
    hid_t a = H5Aopen_by_name(file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return -1;
    int rc = h5i_read_str(a, 1, buf, len);
    H5Aclose(a);
    return rc;
}

/* the /tsim group's attributes (complete, layout_version, version) and box_edge;
 * -1 when the file is not a tsim file, H5I_NOMEM when out of memory */
static int r_info_tsim(tsim_h5r *r, tsim_h5r_info *in)
{
    int c = 0;
    if (!h5i_path_exists(r->file, "/tsim") || read_attr_int(r->file, "/tsim", "complete", &c) < 0) return -1;
    in->complete = c ? 1 : 0;
    in->layout = 1;
    int lv = 0;
    if (read_attr_int(r->file, "/tsim", "layout_version", &lv) == 0 && lv >= 1) in->layout = lv;
    if (read_attr_str(r->file, "/tsim", "version", in->version, sizeof in->version) == H5I_NOMEM) return H5I_NOMEM;
    in->box_edge = NAN;
    if (h5i_path_exists(r->file, "/tsim/box_edge")) {
        hid_t d = H5Dopen2(r->file, "/tsim/box_edge", H5P_DEFAULT);
        if (d >= 0) {
            H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &in->box_edge);
            H5Dclose(d);
        }
        H5Eclear2(H5E_DEFAULT);
    }
    return 0;
}

/* the frames: n from the positions' shape, nframes the shortest of the frame series
 * (0 without a box), the image flags and the box edges' layout; -1 on a bad shape */
static int r_info_frames(tsim_h5r *r, tsim_h5r_info *in)
{
    int rank = 0;
    hsize_t dims[3] = {0, 0, 0};
    long nf = r_series_len(r->file, PARTICLES "/position", &rank, dims);
    if (nf < 0) return 0;
    if (rank != 3 || dims[2] != 3) return -1;
    in->n = (int)dims[1];
    static const char *const others[] = {PARTICLES "/box/edges", PARTICLES "/lees_edwards/offset",
                                         PARTICLES "/lees_edwards/strain", PARTICLES "/image", NULL};
    for (int i = 0; others[i]; i++) {
        long m = r_series_len(r->file, others[i], NULL, NULL);
        if (i == 3) in->has_image = m >= 0;
        if (m >= 0 && m < nf) nf = m;
        if (m < 0 && i < 3) nf = 0; /* a frame needs its box */
    }
    in->nframes = nf;
    int erank = 0;
    hsize_t edims[3] = {0, 0, 0};
    if (r_len(r->file, PARTICLES "/box/edges/value", &erank, edims) >= 0)
        r->edges_matrix = erank == 3 && edims[1] == 3 && edims[2] == 3;
    return 0;
}

/* the particles' static data: species (and its enum's types), radius */
static void r_info_particles(tsim_h5r *r, tsim_h5r_info *in)
{
    long ns = r_len(r->file, PARTICLES "/species", NULL, NULL);
    if (ns <= 0) return;
    hid_t d = H5Dopen2(r->file, PARTICLES "/species", H5P_DEFAULT);
    hid_t t = d >= 0 ? H5Dget_type(d) : -1;
    if (t >= 0 && H5Tget_class(t) == H5T_ENUM) in->ntypes = H5Tget_nmembers(t);
    if (t >= 0) H5Tclose(t);
    if (d >= 0) H5Dclose(d);
    H5Eclear2(H5E_DEFAULT);
    in->has_particles = 1;
    if (!in->n) in->n = (int)ns;
    in->has_radius = r_len(r->file, PARTICLES "/radius", NULL, NULL) == ns;
}

/* the reader of path: its copy of the path and the file open for reading */
static tsim_h5r *r_open_file(const char *fn, const char *path, tsim_err *e)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        tsim_err_set(e, TSIM_EIO, "%s: cannot open '%s': %s", fn, path, strerror(errno));
        return NULL;
    }
    tsim_h5r *r = calloc(1, sizeof *r);
    if (!r || !(r->path = malloc(strlen(path) + 1))) {
        free(r);
        tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        return NULL;
    }
    strcpy(r->path, path);
    char why[256];
    r->file = h5i_open_file(path, H5I_READ, why, NULL);
    if (r->file < 0) {
        tsim_err_set(e, TSIM_EIO, "%s: cannot open '%s' as HDF5: %s", fn, path, why[0] ? why : "HDF5 error");
        free(r->path);
        free(r);
        return NULL;
    }
    return r;
}

/* the unit attribute of obj/path ("unit", else tsim's own "tsim_unit"; "" if neither)
 * into buf; H5I_NOMEM when out of memory, else 0 */
static int read_unit(hid_t obj, const char *path, char *buf, size_t len)
{
    int rc = read_attr_str(obj, path, "unit", buf, len);
    if (rc == -1) rc = read_attr_str(obj, path, "tsim_unit", buf, len);
    if (rc == -1) buf[0] = '\0';
    return rc == H5I_NOMEM ? H5I_NOMEM : 0;
}

tsim_h5r *tsim_h5_open_read(const char *path, tsim_err *e)
{
    static const char *fn = "tsim_h5_open_read";
    h5i_quiet();
    tsim_err_clear(e);
    if (!path || !*path) {
        tsim_err_set(e, TSIM_EINVAL, "%s: path must be a non-empty string", fn);
        return NULL;
    }
    tsim_h5r *r = r_open_file(fn, path, e);
    if (!r) return NULL;
    tsim_h5r_info *in = &r->info;
    int rc = r_info_tsim(r, in);
    if (rc == H5I_NOMEM) {
        tsim_err_set(e, TSIM_ENOMEM, "%s: '%s': out of memory reading /tsim version", fn, path);
        tsim_h5r_close(r);
        return NULL;
    }
    if (rc < 0) {
        tsim_err_set(e, TSIM_EIO, "%s: '%s' is not a tsim file (no /tsim group with a 'complete' attribute)",
                     fn, path);
        tsim_h5r_close(r);
        return NULL;
    }
    if (r_info_frames(r, in) < 0) {
        tsim_err_set(e, TSIM_EIO, "%s: '%s': " PARTICLES "/position/value must have shape (frames, n, 3)",
                     fn, path);
        tsim_h5r_close(r);
        return NULL;
    }
    r_info_particles(r, in);
    return r;
}

void tsim_h5r_info_get(const tsim_h5r *r, tsim_h5r_info *info)
{
    if (r && info) *info = r->info;
}

/* Read rows [k, k+count) of dataset path (row shape from the file) into buf. */
static int r_read_rows(tsim_h5r *r, const char *path, hsize_t k, hsize_t count, hid_t mtype, void *buf)
{
    hid_t d = H5Dopen2(r->file, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t fs = H5Dget_space(d), ms = -1;
    int rc = -1;
    hsize_t dims[H5S_MAX_RANK], start[H5S_MAX_RANK] = {0}, cnt[H5S_MAX_RANK];
    int rk = fs >= 0 ? H5Sget_simple_extent_dims(fs, dims, NULL) : -1;
    if (rk < 1 || k + count > dims[0]) goto out;
    start[0] = k;
    cnt[0] = count;
    for (int i = 1; i < rk; i++) cnt[i] = dims[i];
    if (H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0) goto out;
    ms = H5Screate_simple(rk, cnt, NULL);
    if (ms < 0 || H5Dread(d, mtype, ms, fs, H5P_DEFAULT, buf) < 0) goto out;
    rc = 0;
out:
    if (ms >= 0) H5Sclose(ms);
    if (fs >= 0) H5Sclose(fs);
    H5Dclose(d);
    return rc;
}

int tsim_h5r_frame(tsim_h5r *r, long k, double *pos, int *image, long *step, double *time, double *L,
                   double *le_offset, double *strain, tsim_err *e)
{
    static const char *fn = "tsim_h5r_frame";
    tsim_err_clear(e);
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: NULL reader", fn);
    h5i_quiet();
    if (k < 0 || k >= r->info.nframes)
        return tsim_err_set(e, TSIM_EINVAL, "%s: frame %ld out of range [0, %ld) in '%s'%s", fn, k,
                            r->info.nframes, r->path, r->info.complete ? "" : " (file is incomplete)");
    hsize_t kk = (hsize_t)k;
    if (pos && r_read_rows(r, PARTICLES "/position/value", kk, 1, H5T_NATIVE_DOUBLE, pos) < 0)
        return r_fail(r, e, fn, "reading position");
    double ed[9] = {0}, st = 0;
    int need_box = L || (image && r->info.has_image && r->edges_matrix);
    if (need_box && r_read_rows(r, PARTICLES "/box/edges/value", kk, 1, H5T_NATIVE_DOUBLE, ed) < 0)
        return r_fail(r, e, fn, "reading box/edges");
    if ((strain || (image && r->edges_matrix)) &&
        r_read_rows(r, PARTICLES "/lees_edwards/strain/value", kk, 1, H5T_NATIVE_DOUBLE, &st) < 0)
        return r_fail(r, e, fn, "reading lees_edwards/strain");
    if (image) {
        if (r->info.has_image) {
            if (r_read_rows(r, PARTICLES "/image/value", kk, 1, H5T_NATIVE_INT, image) < 0)
                return r_fail(r, e, fn, "reading image");
            if (r->edges_matrix) {
                /* layout 2 stores x-images against the tilt of box/edges (R = r + image·edges):
                 * back to the engine's count against the unbounded γL = tilt + mL */
                double Lb = ed[0], tilt = ed[3];
                long m = lround((st * Lb - tilt) / Lb);
                for (int i = 0; i < r->info.n; i++) image[3 * i] -= (int)(m * image[3 * i + 1]);
            }
        } else {
            memset(image, 0, (size_t)r->info.n * 3 * sizeof(int));
        }
    }
    if (step) {
        int64_t s;
        if (r_read_rows(r, PARTICLES "/position/step", kk, 1, H5T_NATIVE_INT64, &s) < 0)
            return r_fail(r, e, fn, "reading position/step");
        *step = (long)s;
    }
    if (time && r_read_rows(r, PARTICLES "/position/time", kk, 1, H5T_NATIVE_DOUBLE, time) < 0)
        return r_fail(r, e, fn, "reading position/time");
    if (L) *L = ed[0]; /* L of the vector (L, L, L) or of the matrix's first row (L, 0, 0) */
    if (le_offset && r_read_rows(r, PARTICLES "/lees_edwards/offset/value", kk, 1, H5T_NATIVE_DOUBLE,
                                 le_offset) < 0)
        return r_fail(r, e, fn, "reading lees_edwards/offset");
    if (strain) *strain = st;
    return TSIM_OK;
}

int tsim_h5r_particles(tsim_h5r *r, int *species, double *radius, tsim_err *e)
{
    static const char *fn = "tsim_h5r_particles";
    tsim_err_clear(e);
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: NULL reader", fn);
    h5i_quiet();
    if (!r->info.has_particles)
        return tsim_err_set(e, TSIM_EINVAL, "%s: '%s' has no " PARTICLES "/species", fn, r->path);
    hsize_t n = (hsize_t)r_len(r->file, PARTICLES "/species", NULL, NULL);
    if (species && r_read_rows(r, PARTICLES "/species", 0, n, H5T_NATIVE_INT, species) < 0)
        return r_fail(r, e, fn, "reading species");
    if (radius) {
        if (!r->info.has_radius)
            return tsim_err_set(e, TSIM_EINVAL, "%s: '%s' has no " PARTICLES "/radius", fn, r->path);
        if (r_read_rows(r, PARTICLES "/radius", 0, n, H5T_NATIVE_DOUBLE, radius) < 0)
            return r_fail(r, e, fn, "reading radius");
    }
    return TSIM_OK;
}

static int r_series_path(tsim_h5r *r, const char *fn, const char *name, char *g, size_t len, tsim_err *e)
{
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: NULL reader", fn);
    if (!h5i_valid_key(name, 0))
        return tsim_err_set(e, TSIM_EINVAL, "%s: bad series name \"%s\"", fn, name ? name : "(null)");
    snprintf(g, len, "/observables/%s", name);
    return TSIM_OK;
}

int tsim_h5r_series_info(tsim_h5r *r, const char *name, long *nsamples, int *ncomp, char *unit,
                         int unit_len, tsim_err *e)
{
    static const char *fn = "tsim_h5r_series_info";
    tsim_err_clear(e);
    char g[160], v[176];
    int rc = r_series_path(r, fn, name, g, sizeof g, e);
    if (rc) return rc;
    h5i_quiet();
    int rank = 0;
    hsize_t dims[3] = {0, 0, 0};
    long ns = r_series_len(r->file, g, &rank, dims);
    if (ns < 0)
        return tsim_err_set(e, TSIM_EINVAL, "%s: '%s' has no series %s", fn, r->path, g);
    if (nsamples) *nsamples = ns;
    if (ncomp) *ncomp = rank <= 1 ? 1 : (int)dims[1];
    if (unit && unit_len > 0) {
        snprintf(v, sizeof v, "%s/value", g);
        if (read_unit(r->file, v, unit, (size_t)unit_len) == H5I_NOMEM)
            return tsim_err_set(e, TSIM_ENOMEM, "%s: '%s': out of memory reading the unit of %s", fn, r->path, g);
    }
    return TSIM_OK;
}

int tsim_h5r_series(tsim_h5r *r, const char *name, long *step, double *time, double *value,
                    tsim_err *e)
{
    static const char *fn = "tsim_h5r_series";
    long ns;
    int nc;
    int rc = tsim_h5r_series_info(r, name, &ns, &nc, NULL, 0, e);
    if (rc) return rc;
    if (ns == 0) return TSIM_OK;
    char p[192];
    if (value) {
        snprintf(p, sizeof p, "/observables/%s/value", name);
        if (r_read_rows(r, p, 0, (hsize_t)ns, H5T_NATIVE_DOUBLE, value) < 0) return r_fail(r, e, fn, p);
    }
    if (time) {
        snprintf(p, sizeof p, "/observables/%s/time", name);
        if (r_read_rows(r, p, 0, (hsize_t)ns, H5T_NATIVE_DOUBLE, time) < 0) return r_fail(r, e, fn, p);
    }
    if (step) {
        snprintf(p, sizeof p, "/observables/%s/step", name);
        int64_t *tmp = malloc((size_t)ns * sizeof *tmp);
        if (!tmp) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        if (r_read_rows(r, p, 0, (hsize_t)ns, H5T_NATIVE_INT64, tmp) < 0) {
            free(tmp);
            return r_fail(r, e, fn, p);
        }
        for (long i = 0; i < ns; i++) step[i] = (long)tmp[i];
        free(tmp);
    }
    return TSIM_OK;
}

static int r_param_open(tsim_h5r *r, const char *fn, const char *key, hid_t *d, tsim_err *e)
{
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: NULL reader", fn);
    if (!h5i_valid_key(key, 1))
        return tsim_err_set(e, TSIM_EINVAL, "%s: bad parameter key \"%s\"", fn, key ? key : "(null)");
    h5i_quiet();
    char p[256];
    snprintf(p, sizeof p, "/parameters/%s", key);
    if (!h5i_path_exists(r->file, p) || h5i_is_group(r->file, p))
        return tsim_err_set(e, TSIM_EINVAL, "%s: '%s' has no parameter \"%s\"", fn, r->path, key);
    *d = H5Dopen2(r->file, p, H5P_DEFAULT);
    if (*d < 0) return r_fail(r, e, fn, p);
    return TSIM_OK;
}

int tsim_h5r_param_num(tsim_h5r *r, const char *key, double *v, char *unit, int unit_len, tsim_err *e)
{
    static const char *fn = "tsim_h5r_param_num";
    tsim_err_clear(e);
    hid_t d;
    int rc = r_param_open(r, fn, key, &d, e);
    if (rc) return rc;
    hid_t t = H5Dget_type(d);
    H5T_class_t cl = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    if (t >= 0) H5Tclose(t);
    if (cl != H5T_FLOAT && cl != H5T_INTEGER) {
        H5Dclose(d);
        return tsim_err_set(e, TSIM_EINVAL, "%s: parameter \"%s\" in '%s' is not a number", fn, key, r->path);
    }
    double x;
    if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &x) < 0) {
        H5Dclose(d);
        return r_fail(r, e, fn, "reading a parameter");
    }
    if (v) *v = x;
    if (unit && unit_len > 0) {
        char u[UNIT_MAX];
        if (read_unit(d, ".", u, sizeof u) == H5I_NOMEM) {
            H5Dclose(d);
            return tsim_err_set(e, TSIM_ENOMEM, "%s: parameter \"%s\" in '%s': out of memory reading its unit", fn, key,
                                r->path);
        }
        snprintf(unit, (size_t)unit_len, "%s", u);
    }
    H5Dclose(d);
    return TSIM_OK;
}

int tsim_h5r_param_str(tsim_h5r *r, const char *key, char *buf, int len, tsim_err *e)
{
    static const char *fn = "tsim_h5r_param_str";
    tsim_err_clear(e);
    hid_t d;
    int rc = r_param_open(r, fn, key, &d, e);
    if (rc) return rc;
    hid_t ft = H5Dget_type(d);
    int is_str = ft >= 0 && H5Tget_class(ft) == H5T_STRING;
    if (ft >= 0) H5Tclose(ft);
    rc = TSIM_OK;
    if (!is_str)
        rc = tsim_err_set(e, TSIM_EINVAL, "%s: parameter \"%s\" in '%s' is not a string", fn, key, r->path);
    else if ((rc = h5i_read_str(d, 0, len > 0 ? buf : NULL, len > 0 ? (size_t)len : 0)) == H5I_NOMEM)
        rc = tsim_err_set(e, TSIM_ENOMEM, "%s: parameter \"%s\" in '%s': out of memory", fn, key, r->path);
    else if (rc < 0)
        rc = r_fail(r, e, fn, "reading a string parameter");
    H5Dclose(d);
    return rc;
}

int tsim_h5r_type_name(tsim_h5r *r, int k, char *buf, int len, tsim_err *e)
{
    static const char *fn = "tsim_h5r_type_name";
    tsim_err_clear(e);
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: NULL reader", fn);
    h5i_quiet();
    if (buf && len > 0) buf[0] = '\0';
    if (r->info.ntypes > 0) {
        hid_t d = H5Dopen2(r->file, PARTICLES "/species", H5P_DEFAULT);
        hid_t t = d >= 0 ? H5Dget_type(d) : -1;
        hid_t nt = t >= 0 ? H5Tget_native_type(t, H5T_DIR_DEFAULT) : -1; /* base: native int32 */
        int rc = -1;
        char nm[256];
        int32_t v32 = k; /* the member whose value is k */
        if (nt >= 0 && H5Tget_size(nt) == sizeof v32 && H5Tenum_nameof(nt, &v32, nm, sizeof nm) >= 0) rc = 0;
        if (nt >= 0) H5Tclose(nt);
        if (t >= 0) H5Tclose(t);
        if (d >= 0) H5Dclose(d);
        H5Eclear2(H5E_DEFAULT);
        if (rc == 0) {
            if (buf && len > 0) snprintf(buf, (size_t)len, "%s", nm);
            return TSIM_OK;
        }
        return tsim_err_set(e, TSIM_EINVAL, "%s: species %d has no name in '%s'", fn, k, r->path);
    }
    char key[64];
    snprintf(key, sizeof key, "types/%d/name", k + 1);
    tsim_err e2;
    if (tsim_h5r_param_str(r, key, buf, len, &e2) == TSIM_OK) return TSIM_OK;
    return tsim_err_set(e, TSIM_EINVAL, "%s: species %d has no name in '%s'", fn, k, r->path);
}

void tsim_h5r_close(tsim_h5r *r)
{
    if (!r) return;
    h5i_quiet();
    if (r->file >= 0) H5Fclose(r->file);
    free(r->path);
    free(r);
}
