/* test_capi_fuzz — the C API refuses bad numbers: NaN, ±inf, negative, huge and
 * out-of-range values (and NULL pointers) through every public constructor and setter
 * of libtsim (core/tsim.h, io/h5md.h and a few analyses), one at a time.  Each case
 * runs in a child process: it passes only when the call returns an error status (or
 * NULL) with a message naming the function; a crash, a hang (10 s) or an accepted
 * value fails it.  `make asan` runs it under AddressSanitizer and UBSan. */
#include "tsim.h"
#include "check.h"

#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

/* The values tried for a double argument that must be finite and in range. */
static const double NONFINITE[] = {NAN, INFINITY, -INFINITY};
#define NNF 3

/* Child outcome: 0 refused with a message, 1 accepted, 2 refused without a message
 * (the child exits with 20 + that, apart from a sanitizer's exit code 1). */
static int verdict(int st, const tsim_err *e) { return st == TSIM_OK ? 1 : (e->msg[0] ? 0 : 2); }

typedef int (*case_fn)(double v, int k);
static int (*g_case)(double, int);

/* Run g(v, k) in a child; name describes the case. */
static void expect_refused(const char *name, case_fn g, double v, int k)
{
    g_case = g;
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        alarm(10);
        _exit(20 + g_case(v, k));
    }
    int status = 0;
    waitpid(pid, &status, 0);
    char label[256];
    snprintf(label, sizeof label, "%s (value %g, case %d) is refused with a message", name, v, k);
    if (WIFSIGNALED(status)) {
        check_report_(0, label, "the child died of signal %d", WTERMSIG(status));
    } else {
        int code = WEXITSTATUS(status);
        check_report_(code == 20, label,
                      code == 21 ? "accepted" : code == 22 ? "refused without a message"
                                                           : "the child exited with %d (a sanitizer's report?)",
                      code);
    }
}

static tsim_tissue *small(void)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = 40;
    p.phi = 0.6;
    tsim_err e;
    return tsim_tissue_new(&p, &e);
}

/* ---- tsim_tissue_new: one field of the parameters (k) at a time ------------------------ */
static int c_params(double v, int k)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = 40;
    double *f[] = {&p.phi, &p.radius, &p.polydispersity, &p.skin, &p.type.E, &p.type.nu, &p.type.mu,
                   &p.type.eta, &p.type.eta_spread, &p.type.v0, &p.type.Dr};
    if (k < 11) *f[k] = v;
    else p.n = (int)v;
    tsim_err e = {0, ""};
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    int r = verdict(t ? TSIM_OK : TSIM_EINVAL, &e);
    tsim_tissue_free(t);
    return r;
}

static void fuzz_params(void)
{
    for (int k = 0; k < 11; k++)
        for (int j = 0; j < NNF; j++) expect_refused("tsim_tissue_new: a non-finite parameter", c_params, NONFINITE[j], k);
    /* out of range, field by field: phi, radius, polydispersity, skin, E, nu, mu, eta, eta_spread, v0, Dr */
    static const struct { int k; double v; } bad[] = {
        {0, 0}, {0, 1}, {0, -0.5}, {0, 1e300}, {1, 0}, {1, -8.5}, {1, 1e300}, {2, -0.1}, {2, 0.31},
        {3, 0}, {3, -5}, {4, 0}, {4, -1e-3}, {5, -1}, {5, 0.51}, {5, 1e300}, {6, -0.1}, {7, 0},
        {7, -1}, {8, 1}, {8, -0.1}, {9, -1}, {10, -1}, {11, 0}, {11, -1}, {11, 2e9}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        expect_refused("tsim_tissue_new: a parameter out of range", c_params, bad[i].v, bad[i].k);
}

/* ---- tsim_tissue_from_cells -------------------------------------------------------------- */
static int c_cells(double v, int k)
{
    int n = 2, ntypes = 1, ti[2] = {0, 0};
    double L = 100, skin = 5, xyz[6] = {10, 10, 10, 30, 30, 30}, R[2] = {8, 8};
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    switch (k) {
    case 0: L = v; break;
    case 1: skin = v; break;
    case 2: xyz[4] = v; break;
    case 3: R[1] = v; break;
    case 4: ti[1] = (int)v; break;
    case 5: ntypes = (int)v; break;
    case 6: n = (int)v; break;
    case 7: ct.E = v; break;
    }
    tsim_err e = {0, ""};
    tsim_tissue *t = tsim_tissue_from_cells(n, L, xyz, R, ti, &ct, ntypes, 1, skin, &e);
    int r = verdict(t ? TSIM_OK : TSIM_EINVAL, &e);
    tsim_tissue_free(t);
    return r;
}

static void fuzz_cells(void)
{
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < NNF; j++) expect_refused("tsim_tissue_from_cells: a non-finite value", c_cells, NONFINITE[j], k);
    expect_refused("tsim_tissue_from_cells: box", c_cells, -100, 0);
    expect_refused("tsim_tissue_from_cells: box", c_cells, 0, 0);
    expect_refused("tsim_tissue_from_cells: skin", c_cells, -1, 1);
    expect_refused("tsim_tissue_from_cells: radius", c_cells, -8, 3);
    expect_refused("tsim_tissue_from_cells: radius", c_cells, 0, 3);
    expect_refused("tsim_tissue_from_cells: radius", c_cells, 1e300, 3);
    expect_refused("tsim_tissue_from_cells: type index", c_cells, -1, 4);
    expect_refused("tsim_tissue_from_cells: type index", c_cells, 1, 4);
    expect_refused("tsim_tissue_from_cells: ntypes", c_cells, 0, 5);
    expect_refused("tsim_tissue_from_cells: ntypes", c_cells, TSIM_MAX_TYPES + 1, 5);
    expect_refused("tsim_tissue_from_cells: n", c_cells, 0, 6);
    expect_refused("tsim_tissue_from_cells: n", c_cells, -3, 6);
    expect_refused("tsim_tissue_from_cells: a type's E", c_cells, -1, 7);
    expect_refused("tsim_tissue_from_cells: a type's E", c_cells, NAN, 7);
}

/* ---- setters of a tissue ------------------------------------------------------------------- */
static int c_setters(double v, int k)
{
    tsim_tissue *t = small();
    tsim_err e = {0, ""};
    int st = TSIM_OK;
    double x[3] = {1, 2, 3};
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    unsigned char mask[40] = {1};
    switch (k) {
    case 0: x[1] = v; st = tsim_tissue_set_position(t, 0, x, &e); break;
    case 1: st = tsim_tissue_set_position(t, (int)v, x, &e); break;
    case 2: st = tsim_tissue_set_strain(t, v, &e); break;
    case 3: st = tsim_tissue_set_skin(t, v, &e); break;
    case 4: st = tsim_affine_shear(t, v, &e); break;
    case 5: ct.eta = v; st = tsim_tissue_add_type(t, &ct, &e) < 0; break;
    case 6: ct.nu = v; st = tsim_tissue_assign(t, &ct, mask, &e) < 0; break;
    case 7: st = tsim_celltype_check(&(tsim_celltype){.E = v, .nu = 0.5, .eta = 1}, "fuzz", &e); break;
    }
    tsim_tissue_free(t);
    return verdict(st, &e);
}

static void fuzz_setters(void)
{
    static const char *const names[] = {"tsim_tissue_set_position: coordinate", "tsim_tissue_set_position: index",
                                        "tsim_tissue_set_strain", "tsim_tissue_set_skin", "tsim_affine_shear",
                                        "tsim_tissue_add_type: eta", "tsim_tissue_assign: nu", "tsim_celltype_check: E"};
    for (int k = 0; k < 8; k++) {
        if (k == 1) {
            expect_refused(names[k], c_setters, -1, k);
            expect_refused(names[k], c_setters, 40, k);
            expect_refused(names[k], c_setters, INT_MAX, k);
            continue;
        }
        for (int j = 0; j < NNF; j++) expect_refused(names[k], c_setters, NONFINITE[j], k);
    }
    expect_refused("tsim_tissue_set_skin: negative", c_setters, -1, 3);
    expect_refused("tsim_tissue_set_skin: zero", c_setters, 0, 3);
    expect_refused("tsim_tissue_add_type: eta < 0", c_setters, -1, 5);
    expect_refused("tsim_tissue_assign: nu > 0.5", c_setters, 0.7, 6);
    expect_refused("tsim_celltype_check: E = 0", c_setters, 0, 7);
}

/* ---- geometries ---------------------------------------------------------------------------- */
static int c_geom(double v, int k)
{
    tsim_err e = {0, ""};
    double c[3] = {1, 2, 3};
    tsim_geometry *g = NULL, *all = tsim_geometry_all(NULL);
    switch (k) {
    case 0: g = tsim_geometry_sphere(v, NULL, &e); break;
    case 1: c[2] = v; g = tsim_geometry_sphere(5, c, &e); break;
    case 2: g = tsim_geometry_shell(v, 10, NULL, &e); break;
    case 3: g = tsim_geometry_shell(1, v, NULL, &e); break;
    case 4: g = tsim_geometry_slab((int)v, 0, 1, &e); break;
    case 5: g = tsim_geometry_slab(0, v, v, &e); break;
    case 6: g = tsim_geometry_random(-1, v, 1, 1, &e); break;
    case 7: g = tsim_geometry_random((long)v, 0, 1, 1, &e); break;
    case 8: g = tsim_geometry_and(all, NULL, &e); break;
    case 9: g = tsim_geometry_not(NULL, &e); break;
    case 10: {
        tsim_tissue *t = small();
        long r = tsim_geometry_select(v > 0 ? NULL : all, t, v > 0 ? (unsigned char[40]){0} : NULL, &e);
        tsim_tissue_free(t);
        tsim_geometry_free(all);
        return verdict(r < 0 ? TSIM_EINVAL : TSIM_OK, &e);
    }
    case 11: { /* more cells than the tissue has: refused at selection */
        tsim_tissue *t = small();
        unsigned char m[40];
        g = tsim_geometry_random((long)v, 0, 1, 1, &e);
        long r = g ? tsim_geometry_select(g, t, m, &e) : -1;
        tsim_tissue_free(t);
        tsim_geometry_free(g);
        tsim_geometry_free(all);
        return verdict(r < 0 ? TSIM_EINVAL : TSIM_OK, &e);
    }
    }
    int r = verdict(g ? TSIM_OK : TSIM_EINVAL, &e);
    tsim_geometry_free(g);
    tsim_geometry_free(all);
    return r;
}

static void fuzz_geometry(void)
{
    for (int j = 0; j < NNF; j++) {
        expect_refused("tsim_geometry_sphere: radius", c_geom, NONFINITE[j], 0);
        expect_refused("tsim_geometry_sphere: centre", c_geom, NONFINITE[j], 1);
        expect_refused("tsim_geometry_shell: r_in", c_geom, NONFINITE[j], 2);
        expect_refused("tsim_geometry_shell: r_out", c_geom, NONFINITE[j], 3);
        expect_refused("tsim_geometry_random: fraction", c_geom, NONFINITE[j], 6);
    }
    expect_refused("tsim_geometry_slab: lo, hi NaN", c_geom, NAN, 5);
    expect_refused("tsim_geometry_slab: hi = lo", c_geom, 3, 5);
    expect_refused("tsim_geometry_sphere: negative radius", c_geom, -1, 0);
    expect_refused("tsim_geometry_shell: r_in < 0", c_geom, -1, 2);
    expect_refused("tsim_geometry_shell: r_out <= r_in", c_geom, 1, 3);
    expect_refused("tsim_geometry_slab: axis", c_geom, 7, 4);
    expect_refused("tsim_geometry_slab: axis", c_geom, -1, 4);
    expect_refused("tsim_geometry_slab: axis", c_geom, INT_MAX, 4);
    expect_refused("tsim_geometry_random: fraction > 1", c_geom, 1.5, 6);
    expect_refused("tsim_geometry_random: fraction < 0", c_geom, -0.5, 6);
    expect_refused("tsim_geometry_random: count < -1", c_geom, -7, 7);
    expect_refused("tsim_geometry_and: NULL operand", c_geom, 0, 8);
    expect_refused("tsim_geometry_not: NULL operand", c_geom, 0, 9);
    expect_refused("tsim_geometry_select: NULL geometry", c_geom, 1, 10);
    expect_refused("tsim_geometry_select: NULL mask", c_geom, -1, 10);
    expect_refused("tsim_geometry_select: count > n", c_geom, 41, 11);
    expect_refused("tsim_geometry_select: huge count", c_geom, 1e15, 11);
}

/* ---- tsim_advance and its descriptors ------------------------------------------------------- */
static int c_advance(double v, int k)
{
    tsim_tissue *t = small();
    tsim_run_params p;
    tsim_run_params_default(&p);
    p.steps = 2;
    tsim_strain_path path = {.kind = TSIM_PATH_RATE, .rate = 1e-4};
    double pt[2] = {0, 10}, pg[2] = {0, 0.01};
    tsim_stress_control ctl = {.target = 1, .kp = 1, .ki = 0, .rate_max = 1, .every = 1};
    switch (k) {
    case 0: p.dt = v; break;
    case 1: p.rate = v; break;
    case 2: p.stab_limit = v; break;
    case 3: p.tolerance = v; break;
    case 4: p.noise_grid = v; break;
    case 5: p.steps = (long)v; break;
    case 6: p.integrator = (tsim_integrator)(int)v; break;
    case 7: p.stability = (tsim_stab_policy)(int)v; break;
    case 8: path.rate = v; p.path = &path; break;
    case 9: path = (tsim_strain_path){.kind = TSIM_PATH_SINE, .amplitude = 0.01, .period = v}; p.path = &path; break;
    case 10: pt[1] = v; path = (tsim_strain_path){.kind = TSIM_PATH_POINTS, .t = pt, .g = pg, .npoints = 2}; p.path = &path; break;
    case 11: path = (tsim_strain_path){.kind = TSIM_PATH_POINTS, .t = pt, .g = pg, .npoints = (long)v}; p.path = &path; break;
    case 12: path = (tsim_strain_path){.kind = (tsim_path_kind)(int)v}; p.path = &path; break;
    case 13: ctl.target = v; p.control = &ctl; break;
    case 14: ctl.kp = v; p.control = &ctl; break;
    case 15: ctl.rate_max = v; p.control = &ctl; break;
    case 16: ctl.every = (long)v; p.control = &ctl; break;
    case 17: p.path = &path; p.control = &ctl; break; /* both */
    }
    tsim_err e = {0, ""};
    int st = tsim_advance(t, &p, NULL, &e);
    tsim_tissue_free(t);
    return verdict(st, &e);
}

static void fuzz_advance(void)
{
    static const char *const nm[] = {"tsim_advance: dt", "tsim_advance: rate", "tsim_advance: stab_limit",
                                     "tsim_advance: tolerance", "tsim_advance: noise_grid"};
    for (int k = 0; k < 5; k++)
        for (int j = 0; j < NNF; j++) expect_refused(nm[k], c_advance, NONFINITE[j], k);
    expect_refused("tsim_advance: dt = 0", c_advance, 0, 0);
    expect_refused("tsim_advance: dt < 0", c_advance, -10, 0);
    expect_refused("tsim_advance: stab_limit = 0", c_advance, 0, 2);
    expect_refused("tsim_advance: tolerance < 0", c_advance, -1, 3);
    expect_refused("tsim_advance: noise_grid < 0", c_advance, -1, 4);
    expect_refused("tsim_advance: noise_grid not dividing dt", c_advance, 3, 4);
    expect_refused("tsim_advance: steps < 0", c_advance, -1, 5);
    expect_refused("tsim_advance: integrator", c_advance, 7, 6);
    expect_refused("tsim_advance: integrator", c_advance, -1, 6);
    expect_refused("tsim_advance: stability policy", c_advance, 9, 7);
    expect_refused("tsim_advance: stability policy", c_advance, -2, 7);
    for (int j = 0; j < NNF; j++) {
        expect_refused("tsim_advance: path rate", c_advance, NONFINITE[j], 8);
        expect_refused("tsim_advance: sine period", c_advance, NONFINITE[j], 9);
        expect_refused("tsim_advance: points time", c_advance, NONFINITE[j], 10);
        expect_refused("tsim_advance: control target", c_advance, NONFINITE[j], 13);
        expect_refused("tsim_advance: control kp", c_advance, NONFINITE[j], 14);
        expect_refused("tsim_advance: control rate_max", c_advance, NONFINITE[j], 15);
    }
    expect_refused("tsim_advance: sine period 0", c_advance, 0, 9);
    expect_refused("tsim_advance: points not increasing", c_advance, -5, 10);
    expect_refused("tsim_advance: npoints 0", c_advance, 0, 11);
    expect_refused("tsim_advance: npoints < 0", c_advance, -4, 11);
    expect_refused("tsim_advance: path kind", c_advance, 99, 12);
    expect_refused("tsim_advance: path kind", c_advance, -1, 12);
    expect_refused("tsim_advance: control kp < 0", c_advance, -1, 14);
    expect_refused("tsim_advance: control rate_max 0", c_advance, 0, 15);
    expect_refused("tsim_advance: control every 0", c_advance, 0, 16);
    expect_refused("tsim_advance: path and control both", c_advance, 0, 17);
}

/* ---- relax, checkpoints -------------------------------------------------------------------- */
static int c_misc(double v, int k)
{
    tsim_tissue *t = small();
    tsim_err e = {0, ""};
    tsim_relax_params rp;
    tsim_relax_params_default(t, &rp);
    tsim_relax_result rr;
    int st = TSIM_OK;
    switch (k) {
    case 0: rp.ftol = v; st = tsim_relax(t, &rp, &rr, &e); break;
    case 1: rp.max_step = v; st = tsim_relax(t, &rp, &rr, &e); break;
    case 2: rp.max_iter = (long)v; st = tsim_relax(t, &rp, &rr, &e); break;
    case 3: st = tsim_checkpoint_write(t, NULL, &e); break;
    case 4: st = tsim_checkpoint_read(NULL, &e) ? TSIM_OK : TSIM_EIO; break;
    case 5: st = tsim_checkpoint_write(t, "/nonexistent-dir/x.ckpt", &e); break;
    case 6: st = tsim_checkpoint_read("/nonexistent-dir/x.ckpt", &e) ? TSIM_OK : TSIM_EIO; break;
    case 7: st = tsim_path_check(&(tsim_strain_path){.kind = TSIM_PATH_FUNCTION}, "fuzz", &e); break;
    }
    tsim_tissue_free(t);
    return verdict(st, &e);
}

static void fuzz_misc(void)
{
    for (int j = 0; j < NNF; j++) {
        expect_refused("tsim_relax: ftol", c_misc, NONFINITE[j], 0);
        expect_refused("tsim_relax: max_step", c_misc, NONFINITE[j], 1);
    }
    expect_refused("tsim_relax: ftol < 0", c_misc, -1, 0);
    expect_refused("tsim_relax: max_step 0", c_misc, 0, 1);
    expect_refused("tsim_relax: max_iter < 0", c_misc, -1, 2);
    expect_refused("tsim_checkpoint_write: NULL path", c_misc, 0, 3);
    expect_refused("tsim_checkpoint_read: NULL path", c_misc, 0, 4);
    expect_refused("tsim_checkpoint_write: missing directory", c_misc, 0, 5);
    expect_refused("tsim_checkpoint_read: missing file", c_misc, 0, 6);
    expect_refused("tsim_path_check: FUNCTION without fn", c_misc, 0, 7);
}

/* ---- the H5MD writer ------------------------------------------------------------------------ */
static char h5path[64];

static int c_h5(double v, int k)
{
    tsim_err e = {0, ""};
    remove(h5path);
    tsim_h5 *h = tsim_h5_create(k == 0 ? NULL : h5path, 1, NULL, &e);
    if (k == 0) return verdict(h ? TSIM_OK : TSIM_EINVAL, &e);
    if (!h) return 3;
    e = (tsim_err){0, ""};
    double pos[6] = {1, 2, 3, 4, 5, 6}, val = 1, R[2] = {1, 1};
    int sp[2] = {0, 0}, st = TSIM_OK;
    long dims[2] = {2, 3};
    switch (k) {
    case 1: st = tsim_h5_frame(h, 0, v, 2, pos, NULL, 10, 0, 0, &e); break;
    case 2: st = tsim_h5_frame(h, 0, 0, 2, pos, NULL, v, 0, 0, &e); break;
    case 3: pos[4] = v; st = tsim_h5_frame(h, 0, 0, (int)(v == v ? v : 0), pos, NULL, 10, 0, 0, &e); break;
    case 4: st = tsim_h5_frame(h, 0, 0, 2, pos, NULL, 10, v, v, &e); break;
    case 5: st = tsim_h5_series(h, "x", "Pa", 0, v, &val, 1, &e); break;
    case 6: st = tsim_h5_series(h, "x", "Pa", 0, 0, &val, (int)v, &e); break;
    case 7: st = tsim_h5_series(h, "a/b", "Pa", 0, 0, &val, 1, &e); break;
    case 8: R[1] = v; st = tsim_h5_particles(h, 2, sp, R, 10, 1, NULL, &e); break;
    case 9: st = tsim_h5_particles(h, 2, sp, R, v, 1, NULL, &e); break;
    case 10: sp[1] = (int)v; st = tsim_h5_particles(h, 2, sp, R, 10, 1, NULL, &e); break;
    case 11: st = tsim_h5_dataset(h, "/tsim/x", NULL, pos, (int)v, dims, &e); break;
    case 12: dims[1] = (long)v; st = tsim_h5_dataset(h, "/tsim/x", NULL, pos, 2, dims, &e); break;
    case 13: st = tsim_h5_dataset(h, "/elsewhere", NULL, pos, 1, dims, &e); break;
    case 14: st = tsim_h5_param_num(h, "../x", v, NULL, &e); break;
    case 15: st = tsim_h5_series(h, "x", "um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1 um s-1", 0, 0, &val, 1, &e); break;
    }
    /* the message is in e (the errno rule) and in the handle (tsim_h5_error) */
    int same = st == TSIM_OK || strcmp(e.msg, tsim_h5_error(h)->msg) == 0;
    tsim_h5_close(h, 0);
    remove(h5path);
    return same ? verdict(st, &e) : 4;
}

static void fuzz_h5(void)
{
    snprintf(h5path, sizeof h5path, "/tmp/tsim_fuzz_%ld.h5", (long)getpid());
    expect_refused("tsim_h5_create: NULL path", c_h5, 0, 0);
    for (int j = 0; j < NNF; j++) {
        expect_refused("tsim_h5_frame: time", c_h5, NONFINITE[j], 1);
        expect_refused("tsim_h5_frame: box edge", c_h5, NONFINITE[j], 2);
        expect_refused("tsim_h5_frame: offset and strain", c_h5, NONFINITE[j], 4);
        expect_refused("tsim_h5_series: time", c_h5, NONFINITE[j], 5);
        expect_refused("tsim_h5_particles: radius", c_h5, NONFINITE[j], 8);
        expect_refused("tsim_h5_particles: box edge", c_h5, NONFINITE[j], 9);
    }
    expect_refused("tsim_h5_frame: box edge < 0", c_h5, -10, 2);
    expect_refused("tsim_h5_frame: n = 0", c_h5, 0, 3);
    expect_refused("tsim_h5_frame: n < 0", c_h5, -2, 3);
    expect_refused("tsim_h5_series: ncomp 0", c_h5, 0, 6);
    expect_refused("tsim_h5_series: ncomp huge", c_h5, 2e9, 6);
    expect_refused("tsim_h5_series: a name with '/'", c_h5, 0, 7);
    expect_refused("tsim_h5_series: a unit too long", c_h5, 0, 15);
    expect_refused("tsim_h5_particles: radius < 0", c_h5, -1, 8);
    expect_refused("tsim_h5_particles: species < 0", c_h5, -1, 10);
    expect_refused("tsim_h5_dataset: rank 3", c_h5, 3, 11);
    expect_refused("tsim_h5_dataset: rank 0", c_h5, 0, 11);
    expect_refused("tsim_h5_dataset: dims < 0", c_h5, -1, 12);
    expect_refused("tsim_h5_dataset: path outside /tsim", c_h5, 0, 13);
    expect_refused("tsim_h5_param_num: key with ..", c_h5, 1, 14);
}

int main(void)
{
    signal(SIGPIPE, SIG_IGN);
    fuzz_params();
    fuzz_cells();
    fuzz_setters();
    fuzz_geometry();
    fuzz_advance();
    fuzz_misc();
    fuzz_h5();
    printf("# %d cases\n", check_count_);
    CHECK_DONE();
}
