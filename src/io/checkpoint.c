/* checkpoint — the whole dynamical state in one binary file, so that a restarted
 * run continues bitwise identically (the random numbers are keyed by step, so no
 * generator state is needed; the neighbour-list schedule and the sub-step count
 * are saved too).  Written to "<path>.tmp.<pid>", flushed, fsync'ed, then renamed
 * over path: a crash leaves either the old or the new checkpoint, never half of one,
 * and two processes that write the same path at once (parallel scripts sharing one
 * preparation cache) do not write into each other's temporary file.
 * Layout: magic "TSIMCKP1", version (2), then fields in order (host byte order),
 * an optional opaque blob (the Lua layer stores its protocol state there), then a
 * 64-bit FNV-1a checksum of everything before it.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/neighbour.h"
#include "core/tissue_impl.h"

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

int tsim_checkpoint_write_ex(const tsim_tissue *t, const char *path, const char *blob, size_t blob_len,
                             tsim_err *e)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp)
        return tsim_err_set(e, TSIM_EINVAL, "checkpoint: path too long");
    FILE *f = fopen(tmp, "wb");
    if (!f) return tsim_err_set(e, TSIM_EIO, "checkpoint: cannot create '%s': %s", tmp, strerror(errno));
    wr w = {f, 14695981039346656037ULL, 0};
    size_t n = (size_t)t->n;
    int32_t ver = 2, nn = t->n, nt = t->ntypes, has_orient = t->orient != NULL, valid = t->nl.valid;
    put(&w, MAGIC, 8);
    put(&w, &ver, sizeof ver);
    put(&w, &nn, sizeof nn);
    put(&w, &t->L, sizeof t->L);
    put(&w, &t->strain, sizeof t->strain);
    put(&w, &t->time, sizeof t->time);
    int64_t step = t->step;
    put(&w, &step, sizeof step);
    put(&w, &t->seed, sizeof t->seed);
    put(&w, &t->nl.skin, sizeof t->nl.skin);
    put(&w, &nt, sizeof nt);
    put(&w, t->types, (size_t)nt * sizeof *t->types);
    put(&w, t->pos, 4 * n * sizeof(double));
    put(&w, t->img, 3 * n * sizeof(int32_t));
    put(&w, t->species, n * sizeof(uint16_t));
    put(&w, t->disp, 3 * n * sizeof(double));
    put(&w, &t->nl.strain_at_build, sizeof(double));
    put(&w, &valid, sizeof valid);
    int32_t subm = t->sub_m, subp = t->sub_policy, subv = t->sub_valid;
    put(&w, &subm, sizeof subm);
    put(&w, &t->sub_dt, sizeof(double));
    put(&w, &t->sub_limit, sizeof(double));
    put(&w, &subp, sizeof subp);
    put(&w, &subv, sizeof subv);
    int64_t rebuilds = t->nl.rebuilds;
    put(&w, &rebuilds, sizeof rebuilds);
    put(&w, &has_orient, sizeof has_orient);
    if (has_orient) put(&w, t->orient, 3 * n * sizeof(double));
    uint64_t blen = blob ? (uint64_t)blob_len : 0;
    put(&w, &blen, sizeof blen);
    if (blen) put(&w, blob, (size_t)blen);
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

tsim_tissue *tsim_checkpoint_read_ex(const char *path, char **blob, size_t *blob_len, tsim_err *e)
{
    char *b = NULL;
    if (blob) *blob = NULL;
    if (blob_len) *blob_len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) { tsim_err_set(e, TSIM_EIO, "restore: cannot open '%s': %s", path, strerror(errno)); return NULL; }
    wr r = {f, 14695981039346656037ULL, 0};
    char magic[8];
    int32_t ver = 0, nn = 0, nt = 0;
    tsim_tissue *t = NULL;
    if (!get(&r, magic, 8) || memcmp(magic, MAGIC, 8) != 0) {
        tsim_err_set(e, TSIM_EIO, "restore: '%s' is not a tsim checkpoint", path);
        goto fail;
    }
    get(&r, &ver, sizeof ver);
    get(&r, &nn, sizeof nn);
    if (r.bad || (ver != 1 && ver != 2) || nn < 1 || nn > 100000000) {
        tsim_err_set(e, TSIM_EIO, "restore: '%s': unsupported version %d or bad cell count %d", path, ver, nn);
        goto fail;
    }
    t = calloc(1, sizeof *t);
    if (!t) goto oom;
    size_t n = (size_t)nn;
    t->n = nn;
    t->pos = aligned_alloc(64, ((4 * n * sizeof(double) + 63) / 64) * 64);
    t->img = malloc(3 * n * sizeof(int32_t));
    t->species = malloc(n * sizeof(uint16_t));
    t->inv_alpha = malloc(n * sizeof(double));
    t->force = calloc(3 * n, sizeof(double));
    t->disp = malloc(3 * n * sizeof(double));
    if (!t->pos || !t->img || !t->species || !t->inv_alpha || !t->force || !t->disp) goto oom;
    get(&r, &t->L, sizeof t->L);
    get(&r, &t->strain, sizeof t->strain);
    get(&r, &t->time, sizeof t->time);
    int64_t step = 0;
    get(&r, &step, sizeof step);
    t->step = (long)step;
    get(&r, &t->seed, sizeof t->seed);
    get(&r, &t->nl.skin, sizeof t->nl.skin);
    get(&r, &nt, sizeof nt);
    if (r.bad || nt < 1 || nt > TSIM_MAX_TYPES) { tsim_err_set(e, TSIM_EIO, "restore: '%s' is truncated or corrupt", path); goto fail; }
    t->ntypes = nt;
    get(&r, t->types, (size_t)nt * sizeof *t->types);
    get(&r, t->pos, 4 * n * sizeof(double));
    get(&r, t->img, 3 * n * sizeof(int32_t));
    get(&r, t->species, n * sizeof(uint16_t));
    get(&r, t->disp, 3 * n * sizeof(double));
    get(&r, &t->nl.strain_at_build, sizeof(double));
    int32_t valid = 0, subm = 1, subp = 0, subv = 0, has_orient = 0;
    get(&r, &valid, sizeof valid);
    get(&r, &subm, sizeof subm);
    get(&r, &t->sub_dt, sizeof(double));
    get(&r, &t->sub_limit, sizeof(double));
    get(&r, &subp, sizeof subp);
    get(&r, &subv, sizeof subv);
    int64_t rebuilds = 0;
    get(&r, &rebuilds, sizeof rebuilds);
    get(&r, &has_orient, sizeof has_orient);
    if (has_orient) {
        t->orient = malloc(3 * n * sizeof(double));
        if (!t->orient) goto oom;
        get(&r, t->orient, 3 * n * sizeof(double));
    }
    uint64_t blen = 0;
    if (ver >= 2) {
        get(&r, &blen, sizeof blen);
        if (r.bad || blen > ((uint64_t)1 << 34)) { tsim_err_set(e, TSIM_EIO, "restore: '%s' is truncated or corrupt", path); goto fail; }
        if (blen) {
            b = malloc((size_t)blen + 1);
            if (!b) goto oom;
            get(&r, b, (size_t)blen);
            b[blen] = '\0';
        }
    }
    uint64_t want = r.h, got = 0;
    if (r.bad || fread(&got, sizeof got, 1, f) != 1 || got != want) {
        tsim_err_set(e, TSIM_EIO, "restore: '%s' is truncated or corrupt (checksum mismatch)", path);
        goto fail;
    }
    for (int i = 0; i < nn; i++)
        if (t->species[i] >= nt) { tsim_err_set(e, TSIM_EIO, "restore: '%s': bad species", path); goto fail; }
    fclose(f);
    f = NULL;
    t->invL = 1.0 / t->L;
    t->sub_m = subm;
    t->sub_policy = subp;
    t->sub_valid = subv;
    t->nl.rebuilds = (long)rebuilds;
    tsim_refresh_pair_table_(t);
    {
        double rmax = 0, rsum = 0;
        for (int i = 0; i < nn; i++) { double R = t->pos[4 * i + 3]; if (R > rmax) rmax = R; rsum += R; }
        t->Rmax = rmax;
        t->Rmean = rsum / nn;
    }
    tsim_refresh_friction_(t);
    if (valid) {
        if (tsim_nlist_resume_(t, e)) goto fail;
    }
    if (blob) { *blob = b; if (blob_len) *blob_len = (size_t)blen; }
    else free(b);
    return t;
oom:
    tsim_err_set(e, TSIM_ENOMEM, "restore: out of memory");
fail:
    free(b);
    if (f) fclose(f);
    tsim_tissue_free(t);
    return NULL;
}
