/* xyz — plain-text frame export that OVITO and VMD read: extended XYZ and LAMMPS text
 * dump.  Declarations and the format in xyz.h; the conventions in docs/output.md.
 *
 * The Lees–Edwards box is written as the triclinic cell of its image lattice:
 *   a = (L, 0, 0), b = (δ, L, 0), c = (0, 0, L),
 * with δ the offset wrapped into [-L/2, L/2) (any δ + mL gives the same lattice; the
 * smallest tilt draws best and is what LAMMPS itself accepts).  Positions are wrapped
 * into that cell (a shift by lattice vectors: the same periodic image), so viewers draw
 * every cell inside the box; TSIM_TEXT_WRAP_BOX writes them as given (the engine keeps
 * them in the orthogonal box [0, L)³, which tiles space with the same lattice).  The
 * dump's header is LAMMPS's (dump_modify units yes time yes): ITEM: UNITS on the first
 * frame, ITEM: TIME on every frame, before ITEM: TIMESTEP; TSIM_DUMP_PLAIN leaves both
 * out (MDAnalysis's DumpReader wants ITEM: TIMESTEP first and n + 9 lines a frame).
 */
#include "xyz.h"

#include "core/minimage.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

double tsim_le_tilt(double d, double L)
{
    double t = d - L * tsim_image_round(d / L); /* the engine's rounding; [-L/2, L/2) below */
    if (t >= 0.5 * L) t -= L;
    if (t == 0.0) t = 0.0; /* no "-0" in the files */
    return t;
}

/* p wrapped into the cell a = (L, 0, 0), b = (d, L, 0), c = (0, 0, L): y, z in [0, L)
 * and x − d·y/L in [0, L), by whole lattice vectors. */
static void cell_wrap(const double p[3], double L, double d, double q[3])
{
    double x = p[0], y = p[1], z = p[2];
    double ny = floor(y / L);
    y -= ny * L;
    x -= ny * d;
    if (y >= L) { y -= L; x -= d; }
    z -= floor(z / L) * L;
    if (z >= L) z -= L;
    x -= floor((x - d * y / L) / L) * L;
    q[0] = x;
    q[1] = y;
    q[2] = z;
}

/* The position of cell i as written: wrapped into the cell, or as given. */
static void out_pos(const double *pos, int i, double L, double d, int flags, double q[3])
{
    const double *p = pos + 3 * (size_t)i;
    if (flags & TSIM_TEXT_WRAP_BOX) {
        q[0] = p[0];
        q[1] = p[1];
        q[2] = p[2];
    } else {
        cell_wrap(p, L, d, q);
    }
}

static int check_args(const char *fn, const char *path, int n, const double *pos, double L,
                      double le_offset, double time, tsim_err *e)
{
    if (!path || !*path) return tsim_err_set(e, TSIM_EINVAL, "%s: path must be a non-empty string", fn);
    if (n < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: n must be >= 0, got %d", fn, n);
    if (n > 0 && !pos) return tsim_err_set(e, TSIM_EINVAL, "%s: positions are NULL", fn);
    if (!(L > 0) || !isfinite(L))
        return tsim_err_set(e, TSIM_EINVAL, "%s: box edge must be a finite number > 0 (um), got %g", fn, L);
    if (!isfinite(le_offset))
        return tsim_err_set(e, TSIM_EINVAL, "%s: Lees-Edwards offset must be finite, got %g", fn, le_offset);
    if (!isfinite(time)) return tsim_err_set(e, TSIM_EINVAL, "%s: time must be finite, got %g", fn, time);
    return TSIM_OK;
}

/* Check the arguments of a frame and open its file; NULL (and *rc set) on failure. */
static FILE *open_frame(const char *fn, const char *path, int append, int n, const double *pos, double L,
                        double le_offset, double time, int *rc, tsim_err *e)
{
    tsim_err_clear(e);
    *rc = check_args(fn, path, n, pos, L, le_offset, time, e);
    if (*rc) return NULL;
    FILE *f = fopen(path, append ? "a" : "w");
    if (!f) *rc = tsim_err_set(e, TSIM_EIO, "%s: cannot open '%s' for writing: %s", fn, path, strerror(errno));
    return f;
}

static int finish(const char *fn, const char *path, FILE *f, tsim_err *e)
{
    int bad = ferror(f);
    int err_no = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        err_no = errno;
    }
    if (bad) return tsim_err_set(e, TSIM_EIO, "%s: writing '%s' failed: %s", fn, path, strerror(err_no));
    return TSIM_OK;
}

/* The name of type k (0-based) for a text column: names[k] with blanks and control
 * characters as '_', or "type<k>" when there is none. */
static void type_name(char *buf, size_t len, const char *const *names, int ntypes, int k)
{
    if (names && k >= 0 && k < ntypes && names[k] && *names[k]) snprintf(buf, len, "%s", names[k]);
    else snprintf(buf, len, "type%d", k);
    for (char *c = buf; *c; c++)
        if ((unsigned char)*c <= 0x20 || *c == '"' || (unsigned char)*c == 0x7f) *c = '_';
}

/* info on one line: control characters as ' ', '"' as '\'' */
static void put_clean(FILE *f, const char *s)
{
    for (; *s; s++) fputc((unsigned char)*s < 0x20 ? ' ' : *s == '"' ? '\'' : *s, f);
}

int tsim_write_xyz_ex(const char *path, int append, long step, double time, int n, const double *pos,
                      const int *species, const double *radius, const char *const *names, int ntypes,
                      double L, double le_offset, const char *info, int flags, tsim_err *e)
{
    static const char *fn = "tsim_write_xyz";
    int rc;
    FILE *f = open_frame(fn, path, append, n, pos, L, le_offset, time, &rc, e);
    if (!f) return rc;
    double d = tsim_le_tilt(le_offset, L);
    fprintf(f, "%d\n", n);
    fprintf(f,
            "Lattice=\"%.17g 0 0 %.17g %.17g 0 0 0 %.17g\" Origin=\"0 0 0\" "
            "Properties=type:S:1:pos:R:3%s:type_id:I:1 pbc=\"T T T\" Time=%.17g Step=%ld "
            "lees_edwards_offset=%.17g units=\"length:um time:s\"",
            L, d, L, L, radius ? ":radius:R:1" : "", time, step, le_offset);
    if (info && *info) {
        fputs(" tsim_info=\"", f);
        put_clean(f, info);
        fputc('"', f);
    }
    fputc('\n', f);
    for (int i = 0; i < n; i++) {
        double p[3];
        out_pos(pos, i, L, d, flags, p);
        int s = species ? species[i] : 0;
        char nm[128];
        type_name(nm, sizeof nm, names, ntypes, s);
        fprintf(f, "%s %.10g %.10g %.10g", nm, p[0], p[1], p[2]);
        if (radius) fprintf(f, " %.10g", radius[i]);
        fprintf(f, " %d\n", s);
    }
    return finish(fn, path, f, e);
}

int tsim_write_dump_ex(const char *path, int append, long step, double time, int n, const double *pos,
                       const int *species, const double *radius, const char *const *names, int ntypes,
                       double L, double le_offset, const char *info, int flags, tsim_err *e)
{
    static const char *fn = "tsim_write_dump";
    (void)names;
    (void)ntypes;
    (void)info; /* the dump carries neither (docs/output.md): the XYZ and the H5MD do */
    int rc;
    FILE *f = open_frame(fn, path, append, n, pos, L, le_offset, time, &rc, e);
    if (!f) return rc;
    double xy = tsim_le_tilt(le_offset, L);
    /* LAMMPS triclinic bounds: xlo_bound = xlo + min(0, xy), xhi_bound = xhi + max(0, xy) */
    double xlo = xy < 0 ? xy : 0.0, xhi = L + (xy > 0 ? xy : 0.0);
    if (!(flags & TSIM_DUMP_PLAIN)) {
        if (!append) fputs("ITEM: UNITS\nlength:um time:s\n", f);
        fprintf(f, "ITEM: TIME\n%.17g\n", time);
    }
    fprintf(f, "ITEM: TIMESTEP\n%ld\n", step);
    fprintf(f, "ITEM: NUMBER OF ATOMS\n%d\n", n);
    fprintf(f, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n");
    fprintf(f, "%.17g %.17g %.17g\n", xlo, xhi, xy);
    fprintf(f, "0 %.17g 0\n", L);
    fprintf(f, "0 %.17g 0\n", L);
    fprintf(f, "ITEM: ATOMS id type x y z%s\n", radius ? " radius" : "");
    for (int i = 0; i < n; i++) {
        double p[3];
        out_pos(pos, i, L, xy, flags, p);
        fprintf(f, "%d %d %.10g %.10g %.10g", i + 1, (species ? species[i] : 0) + 1, p[0], p[1], p[2]);
        if (radius) fprintf(f, " %.10g", radius[i]);
        fputc('\n', f);
    }
    return finish(fn, path, f, e);
}

int tsim_write_xyz(const char *path, int append, long step, double time, int n, const double *pos,
                   const int *species, const double *radius, const char *const *names, int ntypes,
                   double L, double le_offset, const char *info, tsim_err *e)
{
    return tsim_write_xyz_ex(path, append, step, time, n, pos, species, radius, names, ntypes, L, le_offset,
                             info, 0, e);
}

int tsim_write_dump(const char *path, int append, long step, double time, int n, const double *pos,
                    const int *species, const double *radius, const char *const *names, int ntypes,
                    double L, double le_offset, const char *info, tsim_err *e)
{
    return tsim_write_dump_ex(path, append, step, time, n, pos, species, radius, names, ntypes, L, le_offset,
                              info, 0, e);
}
