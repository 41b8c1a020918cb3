/* test_alloc_fail — every allocation of libtsim's public entry points fails in turn
 * (issue 22 item 3).  The test is linked with -Wl,--wrap=malloc,--wrap=calloc,
 * --wrap=realloc,--wrap=aligned_alloc (the Makefile's rule for this one program), so
 * each call of those from libtsim's objects goes through the wrappers below; armed
 * with k, the k-th call returns NULL (ENOMEM) and every other call is served.  For
 * each entry point the call runs with k = 1, 2, ... until it makes fewer than k
 * allocations, twice: only the k-th call failing, then every call from the k-th on
 * (memory that stays short: error paths that allocate fail too).  Each run is a
 * child process (fork), which passes only when
 *   - the call returns an error status (or NULL) with a message, and
 *   - the object it worked on is still usable: the call, repeated without a failure,
 *     succeeds (a failure leaves no half-built state), and freeing it is clean;
 * a crash, a hang (20 s), a success despite the failed allocation or an error without
 * a message fails it.  The child frees all it made and exits with exit(), so that
 * under the ASan build (`make asan`, or build-asan/tests/test_alloc_fail) a leak is
 * reported by LeakSanitizer and the child's exit code is not one of the verdicts.
 * Allocations inside libc, HDF5 or GSL are not wrapped (only libtsim's own calls).
 * To find a failing allocation: build with -DAF_TRACE -rdynamic and run with AF_CASE
 * (a case's name as printed) and AF_K (the k): the case runs once, in this process,
 * and the failed call's backtrace is printed on stderr. */
#include "tsim.h"
#include "analysis/bond_order.h"
#include "check.h"

#include <errno.h>
#ifdef AF_TRACE
#include <execinfo.h>
#endif
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- the failing allocator ---------------------------------------------------------- */
void *__real_malloc(size_t n);
void *__real_calloc(size_t m, size_t n);
void *__real_realloc(void *p, size_t n);
void *__real_aligned_alloc(size_t a, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t m, size_t n);
void *__wrap_realloc(void *p, size_t n);
void *__wrap_aligned_alloc(size_t a, size_t n);

static long g_fail_at; /* 0: disarmed; else the call (counted from arming) that fails */
static long g_calls;   /* calls since arming */
static int g_failed;   /* the armed failure happened */
static int g_persist;  /* 1: every call from the g_fail_at-th on fails too (memory stays short) */

static int fail_now(void)
{
    if (!g_fail_at) return 0;
    ++g_calls;
    if (g_persist ? g_calls < g_fail_at : g_calls != g_fail_at) return 0;
    g_failed = 1;
    errno = ENOMEM;
#ifdef AF_TRACE
    void *bt[16];
    backtrace_symbols_fd(bt, backtrace(bt, 16), 2);
#endif
    return 1;
}
void *__wrap_malloc(size_t n) { return fail_now() ? NULL : __real_malloc(n); }
void *__wrap_calloc(size_t m, size_t n) { return fail_now() ? NULL : __real_calloc(m, n); }
void *__wrap_realloc(void *p, size_t n) { return fail_now() ? NULL : __real_realloc(p, n); }
void *__wrap_aligned_alloc(size_t a, size_t n) { return fail_now() ? NULL : __real_aligned_alloc(a, n); }

static void arm(long k) { g_fail_at = k, g_calls = 0, g_failed = 0; }
static void disarm(void) { g_fail_at = 0; }

/* ---- verdicts --------------------------------------------------------------------- */
/* What a child reports (its exit code is 40 + this; LeakSanitizer exits 23, ASan 1). */
enum {
    V_DONE = 0,       /* fewer than k allocations: the call ran to its end and succeeded  */
    V_CLEAN = 1,      /* the failure gave an error with a message; the object is usable   */
    V_SILENT = 2,     /* an error without a message                                        */
    V_IGNORED = 3,    /* the call succeeded although an allocation failed                  */
    V_SPURIOUS = 4,   /* an error although no allocation failed                            */
    V_BROKEN = 5,     /* after the failure, the call repeated without one fails            */
    V_SETUP = 6,      /* the case's own setup failed                                       */
};
static const char *const V_TEXT[] = {"done", "clean", "an error without a message",
                                     "success although an allocation failed", "an error without a failed allocation",
                                     "the object unusable after the failure (the call repeated fails)",
                                     "the case's setup failed"};

/* the verdict of a call's status st (0 = success) and its message */
static int judge(int st, const tsim_err *e)
{
    if (!g_failed) return st == TSIM_OK ? V_DONE : V_SPURIOUS;
    if (st == TSIM_OK) return V_IGNORED;
    return e->msg[0] ? V_CLEAN : V_SILENT;
}

/* A case: setup (unarmed), the call with failure k armed, the repeat, the cleanup;
 * returns a verdict. */
typedef int (*case_fn)(long k);

/* Run case c with k = 1, 2, ... in children until it is done (in mode persist);
 * returns the allocations tried, or -1 after reporting a failure. */
static long run_mode(const char *name, const char *label, case_fn c, int persist)
{
    for (long k = 1; k <= 100000; k++) {
        fflush(stdout);
        pid_t pid = fork();
        if (pid == 0) {
            alarm(20);
            g_persist = persist;
            exit(40 + c(k));
        }
        int status = 0;
        waitpid(pid, &status, 0);
        const char *how = persist ? "every allocation from" : "allocation";
        if (WIFSIGNALED(status)) {
            check_report_(0, label, "%s %ld failing: the child died of signal %d", how, k, WTERMSIG(status));
            return -1;
        }
        int code = WEXITSTATUS(status) - 40;
        if (code == V_DONE) return k - 1;
        if (code == V_CLEAN) continue;
        if (code >= 0 && code <= V_SETUP)
            check_report_(0, label, "%s %ld failing: %s", how, k, V_TEXT[code]);
        else
            check_report_(0, label, "%s %ld failing: the child exited with %d (a sanitizer's report?)", how, k,
                          WEXITSTATUS(status));
        return -1;
    }
    check_report_(0, label, "%s: more than 100000 allocations", name);
    return -1;
}

/* Run case c in both modes; one check line. */
static void run_case(const char *name, case_fn c)
{
#ifdef AF_TRACE
    const char *only = getenv("AF_CASE");
    if (only) {
        if (strcmp(only, name) == 0) printf("verdict %d\n", c(atol(getenv("AF_K"))));
        return;
    }
#endif
    char label[200];
    snprintf(label, sizeof label, "%s: each allocation failing in turn gives a clean error", name);
    long na = run_mode(name, label, c, 0);
    if (na < 0 || run_mode(name, label, c, 1) < 0) return;
    if (na == 0) { /* nothing to fail: the call succeeds making none of its own */
        snprintf(label, sizeof label, "%s: succeeds without an allocation of its own (nothing to fail)", name);
        check_report_(1, label, "");
        return;
    }
    check_report_(1, label, "");
    printf("# %s: %ld allocations, each failed once and from it on\n", name, na);
}

/* ---- fixtures --------------------------------------------------------------------- */
static tsim_tissue *small(int n)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = n;
    p.phi = 0.7;
    tsim_err e = {0, ""};
    return tsim_tissue_new(&p, &e);
}

/* the call on a fresh tissue, armed; then the repeat unarmed must succeed */
typedef int (*tissue_call)(tsim_tissue *t, tsim_err *e);
static int on_tissue(long k, int n, tissue_call f)
{
    tsim_tissue *t = small(n);
    if (!t) return V_SETUP;
    tsim_err e = {0, ""};
    arm(k);
    int st = f(t, &e);
    disarm();
    int v = judge(st, &e);
    if (v == V_CLEAN) {
        tsim_err e2 = {0, ""};
        if (f(t, &e2) != TSIM_OK) v = V_BROKEN;
    }
    tsim_tissue_free(t);
    return v;
}

/* ---- the entry points ------------------------------------------------------------- */
static int c_new(long k)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = 60;
    p.phi = 0.7;
    tsim_err e = {0, ""};
    arm(k);
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    disarm();
    int v = judge(t ? TSIM_OK : TSIM_ENOMEM, &e);
    tsim_tissue_free(t);
    return v;
}

static int c_from_cells(long k)
{
    enum { N = 27 };
    double xyz[3 * N], R[N];
    int ti[N];
    for (int i = 0; i < N; i++) {
        xyz[3 * i] = 10.0 * (i % 3) + 5, xyz[3 * i + 1] = 10.0 * (i / 3 % 3) + 5, xyz[3 * i + 2] = 10.0 * (i / 9) + 5;
        R[i] = 5.5, ti[i] = 0;
    }
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    strcpy(ct.name, "A");
    tsim_err e = {0, ""};
    arm(k);
    tsim_tissue *t = tsim_tissue_from_cells(N, 30.0, xyz, R, ti, &ct, 1, 7, 1.0, &e);
    disarm();
    int v = judge(t ? TSIM_OK : TSIM_ENOMEM, &e);
    tsim_tissue_free(t);
    return v;
}

static int c_clone(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    tsim_err e = {0, ""};
    arm(k);
    tsim_tissue *c = tsim_tissue_clone(t, &e);
    disarm();
    int v = judge(c ? TSIM_OK : TSIM_ENOMEM, &e);
    tsim_tissue_free(c);
    tsim_tissue_free(t);
    return v;
}

static int f_forces(tsim_tissue *t, tsim_err *e)
{
    double *f = __real_malloc(3 * (size_t)tsim_tissue_n(t) * sizeof *f);
    int st = tsim_forces(t, f, e);
    free(f);
    return st;
}
static int c_forces(long k) { return on_tissue(k, 60, f_forces); }

static int f_stress(tsim_tissue *t, tsim_err *e)
{
    double s[6];
    return tsim_stress(t, s, e);
}
static int c_stress(long k) { return on_tissue(k, 60, f_stress); }

static int f_energy(tsim_tissue *t, tsim_err *e)
{
    double en;
    long c;
    return tsim_energy_ex(t, &en, &c, e);
}
static int c_energy(long k) { return on_tissue(k, 60, f_energy); }

static int f_relax(tsim_tissue *t, tsim_err *e)
{
    tsim_relax_params p;
    tsim_relax_params_default(t, &p);
    p.max_iter = 50;
    tsim_relax_result r;
    return tsim_relax(t, &p, &r, e);
}
static int c_relax(long k) { return on_tissue(k, 60, f_relax); }

static int f_relax_cg(tsim_tissue *t, tsim_err *e)
{
    tsim_relax_params p;
    tsim_relax_params_default(t, &p);
    p.max_iter = 20;
    p.method = tsim_minimiser_cg;
    tsim_relax_result r;
    return tsim_relax(t, &p, &r, e);
}
static int c_relax_cg(long k) { return on_tissue(k, 60, f_relax_cg); }

static int f_advance(tsim_tissue *t, tsim_err *e)
{
    tsim_run_params p;
    tsim_run_params_default(&p);
    p.steps = 20, p.dt = 10, p.rate = 1e-4;
    tsim_run_stats s = {0};
    return tsim_advance(t, &p, &s, e);
}
static int c_advance(long k) { return on_tissue(k, 60, f_advance); }

static int f_advance_path(tsim_tissue *t, tsim_err *e)
{
    tsim_strain_path path;
    memset(&path, 0, sizeof path);
    path.kind = TSIM_PATH_SINE, path.amplitude = 0.01, path.period = 1000;
    tsim_run_params p;
    tsim_run_params_default(&p);
    p.steps = 10, p.dt = 10, p.path = &path;
    return tsim_advance(t, &p, NULL, e);
}
static int c_advance_path(long k) { return on_tissue(k, 60, f_advance_path); }

static int f_affine(tsim_tissue *t, tsim_err *e) { return tsim_affine_shear(t, 1e-3, e); }
static int c_affine(long k) { return on_tissue(k, 60, f_affine); }

static int f_skin(tsim_tissue *t, tsim_err *e) { return tsim_tissue_set_skin(t, 2.0, e); }
static int c_skin(long k) { return on_tissue(k, 60, f_skin); }

static int f_add_type(tsim_tissue *t, tsim_err *e)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    strcpy(ct.name, "B");
    ct.E *= 2;
    int st = tsim_tissue_add_type(t, &ct, e);
    return st < 0 ? st : TSIM_OK;
}
static int c_add_type(long k)
{
    /* the repeat adds the same type again (allowed: it is found, or added once more) */
    return on_tissue(k, 60, f_add_type);
}

static const char *ckpt_path(void)
{
    static char p[64];
    snprintf(p, sizeof p, "/tmp/tsim_alloc_fail_%d.ckpt", (int)getpid());
    return p;
}
static int c_ckpt_write(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_checkpoint_write(t, ckpt_path(), &e);
    disarm();
    int v = judge(st, &e);
    tsim_tissue_free(t);
    unlink(ckpt_path());
    return v;
}
static int c_ckpt_read(long k)
{
    tsim_tissue *t = small(60);
    tsim_err e = {0, ""};
    if (!t || tsim_checkpoint_write(t, ckpt_path(), &e) != TSIM_OK) return V_SETUP;
    tsim_tissue_free(t);
    arm(k);
    tsim_tissue *r = tsim_checkpoint_read(ckpt_path(), &e);
    disarm();
    int v = judge(r ? TSIM_OK : TSIM_ENOMEM, &e);
    tsim_tissue_free(r);
    unlink(ckpt_path());
    return v;
}

/* geometries: a combination made and evaluated, then assigned a type by it */
static int c_geometry(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    unsigned char mask[60];
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    strcpy(ct.name, "B");
    tsim_err e = {0, ""};
    arm(k);
    int st = TSIM_OK;
    tsim_geometry *a = tsim_geometry_sphere(20, NULL, &e), *b = NULL, *c = NULL;
    if (a) b = tsim_geometry_slab(1, 0, 30, &e);
    if (b) c = tsim_geometry_not(b, &e);
    tsim_geometry *d = c ? tsim_geometry_or(a, c, &e) : NULL;
    if (!d) st = TSIM_ENOMEM;
    if (d && tsim_geometry_select(d, t, mask, &e) < 0) st = e.code;
    if (st == TSIM_OK) {
        int m = tsim_tissue_assign(t, &ct, mask, &e);
        if (m < 0) st = m;
    }
    disarm();
    int v = judge(st, &e);
    tsim_geometry_free(d), tsim_geometry_free(c), tsim_geometry_free(b), tsim_geometry_free(a);
    tsim_tissue_free(t);
    return v;
}

static const char *h5_path(void)
{
    static char p[64];
    snprintf(p, sizeof p, "/tmp/tsim_alloc_fail_%d.h5", (int)getpid());
    return p;
}
/* a whole H5MD write: create, particles, two frames, a series, parameters, a dataset, close */
static int h5_write(const tsim_tissue *t, tsim_err *e)
{
    int n = tsim_tissue_n(t);
    double *pos = __real_malloc(3 * (size_t)n * sizeof *pos), *R = __real_malloc((size_t)n * sizeof *R);
    int *sp = __real_calloc((size_t)n, sizeof *sp), *img = __real_calloc(3 * (size_t)n, sizeof *img);
    tsim_tissue_positions(t, pos);
    tsim_tissue_radii(t, R);
    int st = TSIM_ENOMEM;
    tsim_h5 *h = tsim_h5_create(h5_path(), 1, NULL, e);
    if (h) {
        const char *names[] = {"A"};
        double sig[6] = {1, 2, 3, 4, 5, 6};
        long dims[1] = {6};
        st = tsim_h5_particles(h, n, sp, R, tsim_tissue_box(t), 1, names, e);
        for (int f = 0; f < 2 && st == TSIM_OK; f++)
            st = tsim_h5_frame(h, f, 10.0 * f, n, pos, img, tsim_tissue_box(t), 0, 0, e);
        if (st == TSIM_OK) st = tsim_h5_series(h, "stress", "Pa", 0, 0, sig, 6, e);
        if (st == TSIM_OK) st = tsim_h5_param_num(h, "dt", 10, "s", e);
        if (st == TSIM_OK) st = tsim_h5_param_str(h, "name", "alloc_fail", e);
        if (st == TSIM_OK) st = tsim_h5_dataset(h, "/tsim/analysis/x", "1", sig, 1, dims, e);
        int cst = tsim_h5_close_e(h, st == TSIM_OK, st == TSIM_OK ? e : NULL);
        if (st == TSIM_OK) st = cst;
    }
    free(pos), free(R), free(sp), free(img);
    return st;
}
static int c_h5_write(long k)
{
    tsim_tissue *t = small(30);
    if (!t) return V_SETUP;
    tsim_err e = {0, ""};
    arm(k);
    int st = h5_write(t, &e);
    disarm();
    int v = judge(st, &e);
    tsim_tissue_free(t);
    unlink(h5_path());
    return v;
}
/* a whole read: open, a frame, the particles, the series, parameters with units, a type name */
static int c_h5_read(long k)
{
    tsim_tissue *t = small(30);
    tsim_err e = {0, ""};
    if (!t || h5_write(t, &e) != TSIM_OK) return V_SETUP;
    double pos[90], R[30], val[6];
    char name[32];
    int nc;
    int sp[30], img[90];
    long step;
    double time;
    arm(k);
    int st = TSIM_ENOMEM;
    tsim_h5r *r = tsim_h5_open_read(h5_path(), &e);
    if (r) {
        st = tsim_h5r_frame(r, 1, pos, img, &step, &time, NULL, NULL, NULL, &e);
        if (st == TSIM_OK) st = tsim_h5r_particles(r, sp, R, &e);
        if (st == TSIM_OK) st = tsim_h5r_series(r, "stress", &step, &time, val, &e);
        if (st == TSIM_OK) st = tsim_h5r_param_str(r, "name", name, sizeof name, &e);
        if (st == TSIM_OK) st = tsim_h5r_series_info(r, "stress", &step, &nc, name, sizeof name, &e);
        if (st == TSIM_OK) st = tsim_h5r_param_num(r, "dt", &time, name, sizeof name, &e);
        if (st == TSIM_OK) st = tsim_h5r_type_name(r, 0, name, sizeof name, &e);
        tsim_h5r_close(r);
    }
    disarm();
    int v = judge(st, &e);
    tsim_tissue_free(t);
    unlink(h5_path());
    return v;
}

/* analyses on a tissue's positions */
static double *positions(const tsim_tissue *t)
{
    double *p = __real_malloc(3 * (size_t)tsim_tissue_n(t) * sizeof *p);
    tsim_tissue_unwrapped(t, p);
    return p;
}
static int c_msd(long k)
{
    tsim_tissue *t = small(30);
    if (!t) return V_SETUP;
    double traj[3 * 30 * 4], lag[4], msd[4];
    tsim_tissue_unwrapped(t, traj);
    for (int f = 1; f < 4; f++)
        for (int q = 0; q < 90; q++) traj[90 * f + q] = traj[q] + 0.1 * f * (q % 3);
    tsim_traj tr = {traj, 4, 30, 3, NULL, 1e-3, NULL, 0};
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_msd(&tr, lag, msd, NULL, NULL, &e);
    disarm();
    tsim_tissue_free(t);
    return judge(st, &e);
}
static int c_rdf(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    double *p = positions(t), r[30], g[30];
    tsim_rdf_opts o;
    tsim_rdf_opts_init(&o, 3);
    o.nbins = 30;
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_rdf(p, 60, &o, r, g, NULL, &e);
    disarm();
    free(p);
    tsim_tissue_free(t);
    return judge(st, &e);
}
static int c_d2min(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    double *ref = positions(t), *cur = positions(t), d2[60];
    for (int q = 0; q < 180; q++) cur[q] += 0.01 * ((q * 7) % 5);
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, 3);
    o.cutoff = 12;
    tsim_d2min_out out;
    memset(&out, 0, sizeof out);
    out.d2min = d2;
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_d2min(ref, cur, 60, &o, &out, &e);
    disarm();
    free(ref), free(cur);
    tsim_tissue_free(t);
    return judge(st, &e);
}
static int c_bond_order(long k)
{
    tsim_tissue *t = small(60);
    if (!t) return V_SETUP;
    double *p = __real_malloc(180 * sizeof *p), L = tsim_tissue_box(t);
    tsim_tissue_positions(t, p);
    double box[3] = {L, L, L};
    tsim_bond_order_result res;
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_bond_order(p, 60, box, 0, 12, &res, &e);
    disarm();
    free(p);
    tsim_tissue_free(t);
    return judge(st, &e);
}

static int c_gmm(long k)
{
    double x[200];
    for (int i = 0; i < 200; i++) x[i] = (i % 2 ? 5.0 : 1.0) + 0.01 * ((i * 37) % 23);
    tsim_gmm_opts o;
    tsim_gmm_opts_init(&o);
    o.k = 2, o.n_starts = 2, o.max_iter = 50;
    tsim_gmm g;
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_gmm_fit(x, 200, &o, &g, &e);
    disarm();
    return judge(st, &e);
}
static int c_oscillatory(long k)
{
    enum { NS = 400 };
    double tm[NS], g[NS], s[NS];
    for (int i = 0; i < NS; i++) {
        tm[i] = 10.0 * i;
        g[i] = 0.01 * sin(2 * M_PI * tm[i] / 1000);
        s[i] = 50 * sin(2 * M_PI * tm[i] / 1000 + 0.3) + 2 * sin(6 * M_PI * tm[i] / 1000);
    }
    tsim_osc_opts o;
    tsim_osc_opts_init(&o);
    o.period = 1000;
    tsim_osc out;
    tsim_osc_cycle cyc[8];
    tsim_err e = {0, ""};
    arm(k);
    int st = tsim_oscillatory(tm, g, s, NS, &o, &out, cyc, &e);
    disarm();
    return judge(st, &e);
}

int main(void)
{
    tsim_set_threads(1); /* one thread: the k-th call is the same call every run */
    run_case("tsim_tissue_new", c_new);
    run_case("tsim_tissue_from_cells", c_from_cells);
    run_case("tsim_tissue_clone", c_clone);
    run_case("tsim_forces", c_forces);
    run_case("tsim_stress", c_stress);
    run_case("tsim_energy_ex", c_energy);
    run_case("tsim_relax (fire)", c_relax);
    run_case("tsim_relax (cg)", c_relax_cg);
    run_case("tsim_advance (rate)", c_advance);
    run_case("tsim_advance (path)", c_advance_path);
    run_case("tsim_affine_shear", c_affine);
    run_case("tsim_tissue_set_skin", c_skin);
    run_case("tsim_tissue_add_type", c_add_type);
    run_case("tsim_checkpoint_write", c_ckpt_write);
    run_case("tsim_checkpoint_read", c_ckpt_read);
    run_case("geometry sphere/slab/not/or, select, assign", c_geometry);
    run_case("H5MD create, particles, frames, series, close", c_h5_write);
    run_case("H5MD open_read, frame, particles, series", c_h5_read);
    run_case("tsim_msd", c_msd);
    run_case("tsim_rdf", c_rdf);
    run_case("tsim_d2min", c_d2min);
    run_case("tsim_bond_order", c_bond_order);
    run_case("tsim_gmm_fit", c_gmm);
    run_case("tsim_oscillatory", c_oscillatory);
    return check_failures_ > 100 ? 100 : check_failures_;
}
