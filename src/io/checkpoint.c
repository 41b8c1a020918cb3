/* checkpoint — the whole dynamical state in one binary file, so that a restarted
 * run continues bitwise identically (the random numbers are keyed by step, so no
 * generator state is needed; the neighbour-list schedule and the sub-step count
 * are saved too).  Written to "<path>.tmp.<pid>", flushed, fsync'ed, then renamed
 * over path: a crash leaves either the old or the new checkpoint, never half of one,
 * and two processes that write the same path at once (parallel scripts sharing one
 * preparation cache) do not write into each other's temporary file.
 * Layout: magic "TSIMCKP1", version (2), then fields in order (host byte order),
 * an optional opaque blob (the Lua layer stores its protocol state there), then a
 * 64-bit FNV-1a checksum of everything before it, and nothing after it: a file whose
 * length differs from the one its header implies (truncated, or with bytes appended)
 * is refused.  The tissue is seen only through core/tissue_state.h (the core's own
 * constructor and state view), never through its internal layout.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/tissue_state.h"

static const char MAGIC[8] = {'T', 'S', 'I', 'M', 'C', 'K', 'P', '1'};

typedef struct { FILE *f; uint64_t h; int bad; } wr;

static void fnv(uint64_t *h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) { *h ^= c[i]; *h *= 1099511628211ULL; }
}

static void put(wr *w, const void *p, size_t n)
{
    if (w->bad || n == 0) return;
    if (fwrite(p, 1, n, w->f) != n) w->bad = 1;
    fnv(&w->h, p, n);
}

static int get(wr *w, void *p, size_t n)
{
    if (w->bad || n == 0) return !w->bad;
    if (fread(p, 1, n, w->f) != n) { w->bad = 1; return 0; }
    fnv(&w->h, p, n);
    return 1;
}

int tsim_checkpoint_write(const tsim_tissue *t, const char *path, tsim_err *e)
{
    return tsim_checkpoint_write_ex(t, path, NULL, 0, e);
}

/* The fields in file order, after the magic (the layout of version 2). */
static void put_state(wr *w, const tsim_state_ *s, const char *blob, size_t blob_len)
{
    size_t n = (size_t)s->n;
    int32_t ver = 2;
    put(w, &ver, sizeof ver);
    put(w, &s->n, sizeof s->n);
    put(w, &s->L, sizeof s->L);
    put(w, &s->strain, sizeof s->strain);
    put(w, &s->time, sizeof s->time);
    put(w, &s->step, sizeof s->step);
    put(w, &s->seed, sizeof s->seed);
    put(w, &s->skin, sizeof s->skin);
    put(w, &s->ntypes, sizeof s->ntypes);
    put(w, s->types, (size_t)s->ntypes * sizeof *s->types);
    put(w, s->pos, 4 * n * sizeof(double));
    put(w, s->img, 3 * n * sizeof(int32_t));
    put(w, s->species, n * sizeof(uint16_t));
    put(w, s->disp, 3 * n * sizeof(double));
    put(w, &s->strain_at_build, sizeof(double));
    put(w, &s->nl_valid, sizeof s->nl_valid);
    put(w, &s->sub_m, sizeof s->sub_m);
    put(w, &s->sub_dt, sizeof(double));
    put(w, &s->sub_limit, sizeof(double));
    put(w, &s->sub_policy, sizeof s->sub_policy);
    put(w, &s->sub_valid, sizeof s->sub_valid);
    put(w, &s->rebuilds, sizeof s->rebuilds);
    put(w, &s->has_orient, sizeof s->has_orient);
    if (s->has_orient) put(w, s->orient, 3 * n * sizeof(double));
    uint64_t blen = blob ? (uint64_t)blob_len : 0;
    put(w, &blen, sizeof blen);
    if (blen) put(w, blob, (size_t)blen);
}

int tsim_checkpoint_write_ex(const tsim_tissue *t, const char *path, const char *blob, size_t blob_len,
                             tsim_err *e)
{
    char tmp[4096];
    if (!t || !path) return tsim_err_set(e, TSIM_EINVAL, "checkpoint: %s is NULL", !t ? "the tissue" : "path");
    if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp)
        return tsim_err_set(e, TSIM_EINVAL, "checkpoint: path too long");
    FILE *f = fopen(tmp, "wb");
    if (!f) return tsim_err_set(e, TSIM_EIO, "checkpoint: cannot create '%s': %s", tmp, strerror(errno));
    wr w = {f, 14695981039346656037ULL, 0};
    tsim_state_ s;
    tsim_state_get_(t, &s);
    put(&w, MAGIC, 8);
    put_state(&w, &s, blob, blob_len);
    uint64_t h = w.h;
    if (!w.bad && fwrite(&h, sizeof h, 1, f) != 1) w.bad = 1;
    if (fflush(f) != 0) w.bad = 1;
    if (!w.bad && fsync(fileno(f)) != 0) w.bad = 1;
    int err = errno;
    if (fclose(f) != 0) w.bad = 1;
    if (w.bad) {
        remove(tmp);
        return tsim_err_set(e, TSIM_EIO, "checkpoint: writing '%s' failed: %s (nothing replaced)", tmp, strerror(err));
    }
    if (rename(tmp, path) != 0) {
        err = errno;
        remove(tmp);
        return tsim_err_set(e, TSIM_EIO, "checkpoint: cannot rename '%s' to '%s': %s", tmp, path, strerror(err));
    }
    return TSIM_OK;
}

tsim_tissue *tsim_checkpoint_read(const char *path, tsim_err *e)
{
    return tsim_checkpoint_read_ex(path, NULL, NULL, e);
}

/* A restore in progress: the file, its length, the checksum, the tissue, the blob. */
typedef struct {
    const char *path;
    wr r;
    long size;          /* bytes in the file */
    int32_t ver;
    tsim_tissue *t;
    tsim_state_ s;
    char *blob;
    uint64_t blen;
} rd;

static int corrupt(rd *c, tsim_err *e)
{
    return tsim_err_set(e, TSIM_EIO, "restore: '%s' is truncated or corrupt", c->path);
}

/* magic, version, cell count; then the tissue of that many cells */
static int get_head(rd *c, tsim_err *e)
{
    char magic[8];
    int32_t nn = 0;
    if (!get(&c->r, magic, 8) || memcmp(magic, MAGIC, 8) != 0)
        return tsim_err_set(e, TSIM_EIO, "restore: '%s' is not a tsim checkpoint", c->path);
    get(&c->r, &c->ver, sizeof c->ver);
    get(&c->r, &nn, sizeof nn);
    if (c->r.bad || (c->ver != 1 && c->ver != 2) || nn < 1 || nn > 100000000)
        return tsim_err_set(e, TSIM_EIO, "restore: '%s': unsupported version %d or bad cell count %d", c->path,
                            c->ver, nn);
    /* the smallest file of nn cells: header, one type, the per-cell arrays, the checksum */
    if ((double)nn * (32 + 12 + 2 + 24) > (double)c->size) return corrupt(c, e);
    c->t = tsim_tissue_alloc_(nn, e);
    if (!c->t) return tsim_err_set(e, TSIM_ENOMEM, "restore: out of memory for %d cells", nn);
    tsim_state_get_(c->t, &c->s);
    c->s.n = nn;
    return TSIM_OK;
}

/* every field after the cell count, in the order put_state writes them */
static int get_body(rd *c, tsim_err *e)
{
    wr *r = &c->r;
    tsim_state_ *s = &c->s;
    size_t n = (size_t)s->n;
    get(r, &s->L, sizeof s->L);
    get(r, &s->strain, sizeof s->strain);
    get(r, &s->time, sizeof s->time);
    get(r, &s->step, sizeof s->step);
    get(r, &s->seed, sizeof s->seed);
    get(r, &s->skin, sizeof s->skin);
    get(r, &s->ntypes, sizeof s->ntypes);
    if (r->bad || s->ntypes < 1 || s->ntypes > TSIM_MAX_TYPES) return corrupt(c, e);
    get(r, s->types, (size_t)s->ntypes * sizeof *s->types);
    get(r, s->pos, 4 * n * sizeof(double));
    get(r, s->img, 3 * n * sizeof(int32_t));
    get(r, s->species, n * sizeof(uint16_t));
    get(r, s->disp, 3 * n * sizeof(double));
    get(r, &s->strain_at_build, sizeof(double));
    s->sub_m = 1;
    get(r, &s->nl_valid, sizeof s->nl_valid);
    get(r, &s->sub_m, sizeof s->sub_m);
    get(r, &s->sub_dt, sizeof(double));
    get(r, &s->sub_limit, sizeof(double));
    get(r, &s->sub_policy, sizeof s->sub_policy);
    get(r, &s->sub_valid, sizeof s->sub_valid);
    get(r, &s->rebuilds, sizeof s->rebuilds);
    get(r, &s->has_orient, sizeof s->has_orient);
    if (r->bad) return corrupt(c, e);
    if (s->has_orient) {
        if (tsim_state_orient_(c->t, s, e)) return tsim_err_set(e, TSIM_ENOMEM, "restore: out of memory");
        get(r, s->orient, 3 * n * sizeof(double));
    }
    return r->bad ? corrupt(c, e) : TSIM_OK;
}

/* the blob (version 2), the checksum, and the end of the file right after it */
static int get_tail(rd *c, tsim_err *e)
{
    if (c->ver >= 2) {
        get(&c->r, &c->blen, sizeof c->blen);
        if (c->r.bad || c->blen > (uint64_t)c->size) return corrupt(c, e);
        if (c->blen) {
            c->blob = malloc((size_t)c->blen + 1);
            if (!c->blob) return tsim_err_set(e, TSIM_ENOMEM, "restore: out of memory");
            get(&c->r, c->blob, (size_t)c->blen);
            c->blob[c->blen] = '\0';
        }
    }
    uint64_t want = c->r.h, got = 0;
    if (c->r.bad || fread(&got, sizeof got, 1, c->r.f) != 1 || got != want)
        return tsim_err_set(e, TSIM_EIO, "restore: '%s' is truncated or corrupt (checksum mismatch)", c->path);
    long end = ftell(c->r.f);
    if (end != c->size)
        return tsim_err_set(e, TSIM_EIO,
                            "restore: '%s' is corrupt (length mismatch: %ld bytes, the checkpoint ends at %ld: "
                            "%ld trailing bytes)",
                            c->path, c->size, end, c->size - end);
    return TSIM_OK;
}

tsim_tissue *tsim_checkpoint_read_ex(const char *path, char **blob, size_t *blob_len, tsim_err *e)
{
    if (blob) *blob = NULL;
    if (blob_len) *blob_len = 0;
    if (!path) { tsim_err_set(e, TSIM_EINVAL, "restore: path is NULL"); return NULL; }
    rd c = {.path = path, .r = {NULL, 14695981039346656037ULL, 0}};
    c.r.f = fopen(path, "rb");
    if (!c.r.f) { tsim_err_set(e, TSIM_EIO, "restore: cannot open '%s': %s", path, strerror(errno)); return NULL; }
    if (fseek(c.r.f, 0, SEEK_END) != 0 || (c.size = ftell(c.r.f)) < 0 || fseek(c.r.f, 0, SEEK_SET) != 0) {
        tsim_err_set(e, TSIM_EIO, "restore: cannot read '%s': %s", path, strerror(errno));
        fclose(c.r.f);
        return NULL;
    }
    int rc = get_head(&c, e);
    if (!rc) rc = get_body(&c, e);
    if (!rc) rc = get_tail(&c, e);
    fclose(c.r.f);
    if (!rc) rc = tsim_state_put_(c.t, &c.s, "restore", e);
    if (rc) {
        free(c.blob);
        tsim_tissue_free(c.t);
        return NULL;
    }
    if (blob) { *blob = c.blob; if (blob_len) *blob_len = (size_t)c.blen; }
    else free(c.blob);
    return c.t;
}
