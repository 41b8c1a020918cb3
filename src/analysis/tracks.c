/* tracks — read microscopy tracks from CSV "id,frame,x,y[,z]" into frames.
 * See analysis.h and docs/analysis.md. */
#include "analysis.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct rec { long long frame, id; size_t row; } rec;

static int rec_cmp(const void *a, const void *b)
{
    const rec *x = a, *y = b;
    if (x->frame != y->frame) return x->frame < y->frame ? -1 : 1;
    if (x->id != y->id) return x->id < y->id ? -1 : 1;
    return 0;
}

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s)) s++;
    char *end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1])) *--end = '\0';
    return s;
}

/* split line in place on commas; returns field count (<= maxf) */
static int split(char *line, char **f, int maxf)
{
    int n = 0;
    char *p = line;
    for (;;) {
        char *c = strchr(p, ',');
        if (c) *c = '\0';
        if (n < maxf) f[n] = trim(p);
        n++;
        if (!c) break;
        p = c + 1;
    }
    return n;
}

static int parse_num(const char *s, double *v)
{
    if (!*s) return 0;
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return *end == '\0' && isfinite(*v);
}

static int parse_int(const char *s, long long *v)
{
    double d;
    if (!parse_num(s, &d) || d != floor(d) || fabs(d) > 9.0e15) return 0;
    *v = (long long)d;
    return 1;
}

static int match(const char *name, const char *const *alias)
{
    for (; *alias; alias++)
        if (strcasecmp(name, *alias) == 0) return 1;
    return 0;
}

void tsim_tracks_free(tsim_tracks *t)
{
    if (!t) return;
    free(t->frames);
    free(t->frame_start);
    free(t->id);
    free(t->pos);
    memset(t, 0, sizeof *t);
}

#define MAXF 64
int tsim_tracks_read(const char *path, tsim_tracks *t, tsim_err *e)
{
    const char *fn = "tsim_tracks_read";
    if (!t) return tsim_err_set(e, TSIM_EINVAL, "%s: result must not be NULL", fn);
    memset(t, 0, sizeof *t);
    if (!path) return tsim_err_set(e, TSIM_EINVAL, "%s: path must not be NULL", fn);
    FILE *fp = fopen(path, "r");
    if (!fp) return tsim_err_set(e, TSIM_EIO, "%s: cannot open '%s': %s", fn, path, strerror(errno));
    static const char *const a_id[] = {"id", "track", "track_id", "trackid", "particle", "cell", "cell_id", NULL};
    static const char *const a_fr[] = {"frame", "t", "frame_id", "timepoint", NULL};
    static const char *const a_x[] = {"x", "pos_x", "position_x", NULL};
    static const char *const a_y[] = {"y", "pos_y", "position_y", NULL};
    static const char *const a_z[] = {"z", "pos_z", "position_z", NULL};
    int col[5] = {0, 1, 2, 3, 4}, dim = 0, ncolmin = 0;
    char *line = NULL;
    size_t cap = 0, lineno = 0, nrec = 0, rcap = 0;
    rec *R = NULL;
    double *P = NULL;
    int s = TSIM_OK, seen_first = 0;
    ssize_t len;
    while ((len = getline(&line, &cap, fp)) != -1) {
        lineno++;
        char *l = trim(line);
        if (!*l || *l == '#') continue;
        char *f[MAXF];
        int nf = split(l, f, MAXF);
        if (nf > MAXF) nf = MAXF;
        if (!seen_first) {
            seen_first = 1;
            double tmp;
            if (!parse_num(f[0], &tmp)) { /* header */
                int c[5] = {-1, -1, -1, -1, -1};
                for (int i = 0; i < nf; i++) {
                    if (match(f[i], a_id) && c[0] < 0) c[0] = i;
                    else if (match(f[i], a_fr) && c[1] < 0) c[1] = i;
                    else if (match(f[i], a_x) && c[2] < 0) c[2] = i;
                    else if (match(f[i], a_y) && c[3] < 0) c[3] = i;
                    else if (match(f[i], a_z) && c[4] < 0) c[4] = i;
                }
                static const char *const need[] = {"id", "frame", "x", "y"};
                for (int q = 0; q < 4; q++)
                    if (c[q] < 0) {
                        s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: the header has no '%s' column (expected id,frame,x,y[,z])",
                                         fn, path, lineno, need[q]);
                        goto out;
                    }
                memcpy(col, c, sizeof col);
                dim = c[4] >= 0 ? 3 : 2;
                ncolmin = 0;
                for (int q = 0; q < 5; q++)
                    if (col[q] + 1 > ncolmin) ncolmin = col[q] + 1;
                continue;
            }
            if (nf != 4 && nf != 5) {
                s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: expected 4 or 5 columns (id,frame,x,y[,z]), got %d",
                                 fn, path, lineno, nf);
                goto out;
            }
            dim = nf == 5 ? 3 : 2;
            ncolmin = nf;
            if (dim == 2) col[4] = -1;
        }
        if (nf < ncolmin) {
            s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: expected %d columns, got %d", fn, path, lineno, ncolmin, nf);
            goto out;
        }
        if (nrec == rcap) {
            size_t nc = rcap ? 2 * rcap : 1024;
            rec *r2 = realloc(R, nc * sizeof(rec));
            if (!r2) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn); goto out; }
            R = r2;
            double *p2 = realloc(P, nc * 3 * sizeof(double));
            if (!p2) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn); goto out; }
            P = p2;
            rcap = nc;
        }
        rec *r = &R[nrec];
        if (!parse_int(f[col[0]], &r->id)) {
            s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: field 'id' must be an integer, got '%s'", fn, path, lineno, f[col[0]]);
            goto out;
        }
        if (!parse_int(f[col[1]], &r->frame)) {
            s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: field 'frame' must be an integer, got '%s'", fn, path, lineno, f[col[1]]);
            goto out;
        }
        static const char *const cn[] = {"x", "y", "z"};
        for (int c = 0; c < dim; c++) {
            if (!parse_num(f[col[2 + c]], &P[nrec * 3 + (size_t)c])) {
                s = tsim_err_set(e, TSIM_EINVAL, "%s: %s line %zu: field '%s' must be a finite number, got '%s'", fn, path,
                                 lineno, cn[c], f[col[2 + c]]);
                goto out;
            }
        }
        r->row = nrec;
        nrec++;
    }
    if (nrec == 0) {
        s = tsim_err_set(e, TSIM_EINVAL, "%s: %s holds no track records", fn, path);
        goto out;
    }
    qsort(R, nrec, sizeof(rec), rec_cmp);
    for (size_t i = 1; i < nrec; i++)
        if (R[i].frame == R[i - 1].frame && R[i].id == R[i - 1].id) {
            s = tsim_err_set(e, TSIM_EINVAL, "%s: %s: cell id %lld appears twice in frame %lld", fn, path, R[i].id, R[i].frame);
            goto out;
        }
    size_t nfr = 1;
    for (size_t i = 1; i < nrec; i++)
        if (R[i].frame != R[i - 1].frame) nfr++;
    t->dim = dim;
    t->nrec = nrec;
    t->nframes = nfr;
    t->frames = malloc(nfr * sizeof(long long));
    t->frame_start = malloc((nfr + 1) * sizeof(size_t));
    t->id = malloc(nrec * sizeof(long long));
    t->pos = malloc(nrec * (size_t)dim * sizeof(double));
    if (!t->frames || !t->frame_start || !t->id || !t->pos) {
        tsim_tracks_free(t);
        s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        goto out;
    }
    size_t k = 0;
    for (size_t i = 0; i < nrec; i++) {
        if (i == 0 || R[i].frame != R[i - 1].frame) {
            t->frames[k] = R[i].frame;
            t->frame_start[k] = i;
            k++;
        }
        t->id[i] = R[i].id;
        for (int c = 0; c < dim; c++) t->pos[i * (size_t)dim + (size_t)c] = P[R[i].row * 3 + (size_t)c];
    }
    t->frame_start[nfr] = nrec;
out:
    free(line);
    free(R);
    free(P);
    fclose(fp);
    return s;
}

static long frame_index(const tsim_tracks *t, long long f)
{
    size_t lo = 0, hi = t->nframes;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (t->frames[mid] < f) lo = mid + 1;
        else hi = mid;
    }
    return lo < t->nframes && t->frames[lo] == f ? (long)lo : -1;
}

size_t tsim_tracks_count(const tsim_tracks *t, long long f)
{
    if (!t || !t->frames) return 0;
    long k = frame_index(t, f);
    return k < 0 ? 0 : t->frame_start[k + 1] - t->frame_start[k];
}

int tsim_tracks_pair(const tsim_tracks *t, long long f0, long long f1, double *ref,
                     double *cur, long long *ids, size_t *m, tsim_err *e)
{
    const char *fn = "tsim_tracks_pair";
    if (!t || !m || !t->frames) return tsim_err_set(e, TSIM_EINVAL, "%s: tracks and m must not be NULL", fn);
    long a = frame_index(t, f0), b = frame_index(t, f1);
    if (a < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: frame %lld is not in the tracks", fn, f0);
    if (b < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: frame %lld is not in the tracks", fn, f1);
    size_t i = t->frame_start[a], ie = t->frame_start[a + 1], j = t->frame_start[b], je = t->frame_start[b + 1];
    size_t cnt = 0, d = (size_t)t->dim;
    while (i < ie && j < je) {
        if (t->id[i] < t->id[j]) i++;
        else if (t->id[i] > t->id[j]) j++;
        else {
            if (ref) memcpy(ref + cnt * d, t->pos + i * d, d * sizeof(double));
            if (cur) memcpy(cur + cnt * d, t->pos + j * d, d * sizeof(double));
            if (ids) ids[cnt] = t->id[i];
            cnt++; i++; j++;
        }
    }
    *m = cnt;
    return TSIM_OK;
}
