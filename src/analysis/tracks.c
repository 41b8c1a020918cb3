/* tracks — read microscopy tracks from CSV "id,frame,x,y[,z]" into frames.
 * See analysis.h and docs/analysis.md. */
#include "tracks.h"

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

/* strip one pair of surrounding double quotes */
static char *unquote(char *s)
{
    size_t n = strlen(s);
    if (n >= 2 && s[0] == '"' && s[n - 1] == '"') {
        s[n - 1] = '\0';
        return trim(s + 1);
    }
    return s;
}

void tsim_tracks_free(tsim_tracks *t)
{
    if (!t) return;
    free(t->frames);
    free(t->frame_start);
    free(t->id);
    free(t->pos);
    free(t->time);
    memset(t, 0, sizeof *t);
}

/* Column name groups by priority for each field (NULL ends a group, "" ends the list). */
static const char *const *const GROUPS[TSIM_TRK_NCOL] = {
    (const char *const[]){"track_id", "trackid", "track", NULL, "particle", NULL, "cell_id", "cell", NULL, "id", NULL, ""},
    (const char *const[]){"frame", "frame_id", NULL, "timepoint", "t", NULL, ""},
    (const char *const[]){"position_x", "x", "pos_x", NULL, ""},
    (const char *const[]){"position_y", "y", "pos_y", NULL, ""},
    (const char *const[]){"position_z", "z", "pos_z", NULL, ""},
    (const char *const[]){"position_t", "time", NULL, ""},
};
static const char *const FIELD[TSIM_TRK_NCOL] = {"id", "frame", "x", "y", "z", "time"};

static int is_untracked(const char *s)
{
    return !*s || strcasecmp(s, "none") == 0 || strcasecmp(s, "nan") == 0 || strcasecmp(s, "null") == 0;
}

/* the header's column names, for messages */
static void list_columns(char *buf, size_t cap, char **f, int nf)
{
    size_t k = 0;
    buf[0] = '\0';
    for (int i = 0; i < nf && k + 4 < cap; i++) {
        int w = snprintf(buf + k, cap - k, "%s'%s'", i ? ", " : "", f[i]);
        if (w < 0) break;
        k += (size_t)w;
        if (k >= cap) { k = cap - 1; break; }
    }
}

/* map header names to fields; col[f] = column index or -1.  Returns 0, or an error. */
static int map_columns(const char *fn, const char *path, size_t lineno, char **f, int nf, int col[TSIM_TRK_NCOL],
                       tsim_tracks *t, tsim_err *e)
{
    char cols[1024];
    list_columns(cols, sizeof cols, f, nf);
    int used[64] = {0};
    for (int q = 0; q < TSIM_TRK_NCOL; q++) {
        col[q] = -1;
        const char *const *g = GROUPS[q];
        while (**g) { /* one group per pass; "" ends the list */
            int hit = -1, hit2 = -1;
            for (; *g; g++)
                for (int i = 0; i < nf; i++)
                    if (!used[i] && strcasecmp(f[i], *g) == 0) {
                        if (hit < 0) hit = i;
                        else if (i != hit && hit2 < 0) hit2 = i;
                    }
            g++; /* past the NULL */
            if (hit2 >= 0)
                return tsim_err_set(e, TSIM_EINVAL,
                                    "%s: %s line %zu: ambiguous columns for '%s': '%s' and '%s' (rename or remove one); "
                                    "the columns are %s",
                                    fn, path, lineno, FIELD[q], f[hit], f[hit2], cols);
            if (hit >= 0) { col[q] = hit; used[hit] = 1; break; }
        }
        if (col[q] >= 0) snprintf(t->column[q], sizeof t->column[q], "%s", f[col[q]]);
    }
    static const int need[] = {TSIM_TRK_ID, TSIM_TRK_FRAME, TSIM_TRK_X, TSIM_TRK_Y};
    for (int q = 0; q < 4; q++)
        if (col[need[q]] < 0)
            return tsim_err_set(e, TSIM_EINVAL,
                                "%s: %s line %zu: no column for '%s' (expected id,frame,x,y[,z], TrackMate's TRACK_ID, FRAME, "
                                "POSITION_X/Y/Z/T or trackpy's particle, frame, x, y[, z]); the columns are %s",
                                fn, path, lineno, FIELD[need[q]], cols);
    return 0;
}

#define MAXF 64
/* The reader's state while it goes through the file's lines. */
typedef struct reader {
    const char *fn, *path;
    tsim_tracks *t;
    tsim_err *e;
    int col[TSIM_TRK_NCOL], dim, ncolmin, header, in_data, seen_first;
    size_t lineno, nrec, rcap, untracked, hdr_rows;
    rec *R;
    double *P, *Tm; /* positions (3 a record) and times of the records, in file order */
} reader;

/* The first row: a header (names the columns) or the first record (id,frame,x,y[,z]).
 * Sets *skip when the row is a header and holds no record. */
static int first_row(reader *rd, char **f, int nf, int *skip)
{
    double tmp;
    *skip = 0;
    rd->seen_first = 1;
    if (!parse_num(f[0], &tmp)) { /* header */
        int s = map_columns(rd->fn, rd->path, rd->lineno, f, nf, rd->col, rd->t, rd->e);
        if (s) return s;
        rd->header = 1;
        rd->dim = rd->col[TSIM_TRK_Z] >= 0 ? 3 : 2;
        rd->ncolmin = 0;
        for (int q = 0; q < TSIM_TRK_NCOL; q++)
            if (rd->col[q] + 1 > rd->ncolmin) rd->ncolmin = rd->col[q] + 1;
        *skip = 1;
        return 0;
    }
    if (nf != 4 && nf != 5)
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: expected 4 or 5 columns (id,frame,x,y[,z]), got %d",
                            rd->fn, rd->path, rd->lineno, nf);
    rd->dim = nf == 5 ? 3 : 2;
    rd->ncolmin = nf;
    if (rd->dim == 2) rd->col[TSIM_TRK_Z] = -1;
    static const char *const pos_names[] = {"1 (id)", "2 (frame)", "3 (x)", "4 (y)", "5 (z)"};
    for (int q = 0; q < nf; q++) snprintf(rd->t->column[q], sizeof rd->t->column[q], "column %s", pos_names[q]);
    return 0;
}

/* an extra header row (TrackMate) before the first record: no number in frame or x */
static int extra_header_row(const reader *rd, char **f, int nf)
{
    double a, b;
    return nf < rd->ncolmin || !parse_num(f[rd->col[TSIM_TRK_FRAME]], &a) || !parse_num(f[rd->col[TSIM_TRK_X]], &b);
}

/* room for one more record */
static int grow(reader *rd)
{
    if (rd->nrec < rd->rcap) return 0;
    size_t nc = rd->rcap ? 2 * rd->rcap : 1024;
    rec *r2 = realloc(rd->R, nc * sizeof(rec));
    if (!r2) return tsim_err_set(rd->e, TSIM_ENOMEM, "%s: out of memory", rd->fn);
    rd->R = r2;
    double *p2 = realloc(rd->P, nc * 3 * sizeof(double));
    if (!p2) return tsim_err_set(rd->e, TSIM_ENOMEM, "%s: out of memory", rd->fn);
    rd->P = p2;
    double *t2 = realloc(rd->Tm, nc * sizeof(double));
    if (!t2) return tsim_err_set(rd->e, TSIM_ENOMEM, "%s: out of memory", rd->fn);
    rd->Tm = t2;
    rd->rcap = nc;
    return 0;
}

/* one record's id, frame, position and time, appended to the records */
static int parse_record(reader *rd, char **f)
{
    const int *col = rd->col;
    const char *fn = rd->fn, *path = rd->path;
    size_t lineno = rd->lineno, n = rd->nrec;
    rec *r = &rd->R[n];
    if (!parse_int(f[col[TSIM_TRK_ID]], &r->id))
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: field 'id' (column '%s') must be an integer, got '%s'", fn,
                            path, lineno, rd->t->column[TSIM_TRK_ID], f[col[TSIM_TRK_ID]]);
    if (!parse_int(f[col[TSIM_TRK_FRAME]], &r->frame))
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: field 'frame' (column '%s') must be an integer, got '%s'",
                            fn, path, lineno, rd->t->column[TSIM_TRK_FRAME], f[col[TSIM_TRK_FRAME]]);
    static const char *const cn[] = {"x", "y", "z"};
    for (int c = 0; c < rd->dim; c++)
        if (!parse_num(f[col[TSIM_TRK_X + c]], &rd->P[n * 3 + (size_t)c]))
            return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: field '%s' must be a finite number, got '%s'", fn, path,
                                lineno, cn[c], f[col[TSIM_TRK_X + c]]);
    rd->Tm[n] = NAN;
    if (col[TSIM_TRK_TIME] >= 0 && !parse_num(f[col[TSIM_TRK_TIME]], &rd->Tm[n]))
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: field 'time' (column '%s') must be a finite number, got '%s'",
                            fn, path, lineno, rd->t->column[TSIM_TRK_TIME], f[col[TSIM_TRK_TIME]]);
    r->row = n;
    rd->nrec++;
    return 0;
}

/* one line of the file: skipped (blank, comment, header), or one record */
static int read_line(reader *rd, char *line)
{
    char *l = trim(line);
    if (!*l || *l == '#') return 0;
    char *f[MAXF];
    int nf = split(l, f, MAXF), s, skip;
    if (nf > MAXF) nf = MAXF;
    for (int i = 0; i < nf; i++) f[i] = unquote(f[i]);
    if (!rd->seen_first) {
        if ((s = first_row(rd, f, nf, &skip))) return s;
        if (skip) return 0;
    }
    if (rd->header && !rd->in_data && extra_header_row(rd, f, nf)) {
        rd->hdr_rows++;
        return 0;
    }
    rd->in_data = 1;
    if (nf < rd->ncolmin)
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s line %zu: expected %d columns, got %d", rd->fn, rd->path, rd->lineno,
                            rd->ncolmin, nf);
    if (is_untracked(f[rd->col[TSIM_TRK_ID]])) {
        rd->untracked++;
        return 0;
    }
    if ((s = grow(rd))) return s;
    return parse_record(rd, f);
}

/* at least one record, sorted by frame then id, no id twice in a frame */
static int sort_records(reader *rd)
{
    if (rd->nrec == 0)
        return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s holds no track records%s", rd->fn, rd->path,
                            rd->untracked ? " (only spots without a track id)" : "");
    rec *R = rd->R;
    qsort(R, rd->nrec, sizeof(rec), rec_cmp);
    for (size_t i = 1; i < rd->nrec; i++)
        if (R[i].frame == R[i - 1].frame && R[i].id == R[i - 1].id)
            return tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s: cell id %lld appears twice in frame %lld", rd->fn, rd->path,
                                R[i].id, R[i].frame);
    return 0;
}

/* the coordinates kept (keep[0..nd-1]): a constant coordinate of a 3D file is dropped
 * (e.g. POSITION_Z = 0 everywhere); returns nd */
static int kept_coordinates(reader *rd, int keep[3])
{
    int nd = rd->dim;
    rd->t->dropped = 0;
    if (rd->dim != 3) return nd;
    int nconst = 0, which = -1;
    for (int c = 0; c < 3; c++) {
        int cst = 1;
        for (size_t i = 1; i < rd->nrec && cst; i++) cst = rd->P[i * 3 + (size_t)c] == rd->P[(size_t)c];
        if (cst) { nconst++; which = c; }
    }
    if (nconst == 1) {
        nd = 2;
        for (int c = 0, k = 0; c < 3; c++)
            if (c != which) keep[k++] = c;
        rd->t->dropped = "xyz"[which];
    }
    return nd;
}

/* the result's arrays, sized for the sorted records */
static int alloc_tracks(reader *rd, int nd)
{
    tsim_tracks *t = rd->t;
    size_t nrec = rd->nrec, nfr = 1;
    for (size_t i = 1; i < nrec; i++)
        if (rd->R[i].frame != rd->R[i - 1].frame) nfr++;
    t->nrec = nrec;
    t->nframes = nfr;
    t->untracked = rd->untracked;
    t->header_rows = rd->hdr_rows;
    t->frames = malloc(nfr * sizeof(long long));
    t->frame_start = malloc((nfr + 1) * sizeof(size_t));
    t->id = malloc(nrec * sizeof(long long));
    t->pos = malloc(nrec * (size_t)nd * sizeof(double));
    if (rd->col[TSIM_TRK_TIME] >= 0) t->time = malloc(nfr * sizeof(double));
    if (!t->frames || !t->frame_start || !t->id || !t->pos || (rd->col[TSIM_TRK_TIME] >= 0 && !t->time)) {
        tsim_tracks_free(t);
        return tsim_err_set(rd->e, TSIM_ENOMEM, "%s: out of memory", rd->fn);
    }
    return 0;
}

/* frames, their first record and time, the ids and kept coordinates, in sorted order */
static int fill_tracks(reader *rd, const int keep[3], int nd)
{
    tsim_tracks *t = rd->t;
    const rec *R = rd->R;
    size_t k = 0;
    for (size_t i = 0; i < rd->nrec; i++) {
        double tr = rd->Tm[R[i].row];
        if (i == 0 || R[i].frame != R[i - 1].frame) {
            t->frames[k] = R[i].frame;
            t->frame_start[k] = i;
            if (t->time) t->time[k] = tr;
            k++;
        } else if (t->time && fabs(tr - t->time[k - 1]) > 1e-6 * fmax(1.0, fabs(tr))) {
            int s = tsim_err_set(rd->e, TSIM_EINVAL, "%s: %s: frame %lld has two times in column '%s': %g and %g s", rd->fn,
                                 rd->path, R[i].frame, t->column[TSIM_TRK_TIME], t->time[k - 1], tr);
            tsim_tracks_free(t);
            return s;
        }
        t->id[i] = R[i].id;
        for (int c = 0; c < nd; c++) t->pos[i * (size_t)nd + (size_t)c] = rd->P[R[i].row * 3 + (size_t)keep[c]];
    }
    t->frame_start[t->nframes] = rd->nrec;
    return 0;
}

/* the records into frames: sorted, checked, the constant coordinate dropped */
static int build_tracks(reader *rd)
{
    int s, keep[3] = {0, 1, 2};
    if ((s = sort_records(rd))) return s;
    int nd = kept_coordinates(rd, keep);
    rd->t->dim = nd;
    for (int c = 0; c < 3; c++) rd->t->coord[c] = c < nd ? keep[c] : -1;
    if ((s = alloc_tracks(rd, nd))) return s;
    return fill_tracks(rd, keep, nd);
}

int tsim_tracks_read(const char *path, tsim_tracks *t, tsim_err *e)
{
    const char *fn = "tsim_tracks_read";
    if (!t) return tsim_err_set(e, TSIM_EINVAL, "%s: result must not be NULL", fn);
    memset(t, 0, sizeof *t);
    if (!path) return tsim_err_set(e, TSIM_EINVAL, "%s: path must not be NULL", fn);
    FILE *fp = fopen(path, "r");
    if (!fp) return tsim_err_set(e, TSIM_EIO, "%s: cannot open '%s': %s", fn, path, strerror(errno));
    reader rd = {.fn = fn, .path = path, .t = t, .e = e, .col = {0, 1, 2, 3, 4, -1}};
    char *line = NULL;
    size_t cap = 0;
    int s = TSIM_OK;
    while (!s && getline(&line, &cap, fp) != -1) {
        rd.lineno++;
        s = read_line(&rd, line);
    }
    if (!s) s = build_tracks(&rd);
    free(line);
    free(rd.R);
    free(rd.P);
    free(rd.Tm);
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
