/* l_fit — tsim.fit.*: line, power_law, herschel_bulkley, gaussian, stretched_exp,
 * d2min_small, d2min_large and gmm, each result with eval / density.  Registered by
 * l_analysis.c.  Reference: docs/analysis.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ------------------------------------------------------------------- fits ---- */

/* f(x) or obj:f(x) for x a number or an array of numbers: the value(s) of eval(p, x) */
static int map_numbers(lua_State *L, const char *name, double (*eval)(const void *, double), const void *p)
{
    int a = (lua_type(L, 1) == LUA_TTABLE && lua_gettop(L) >= 2) ? 2 : 1;
    if (lua_type(L, a) == LUA_TNUMBER) {
        lua_pushnumber(L, eval(p, lua_tonumber(L, a)));
        return 1;
    }
    size_t n;
    double *x = tsimL_check_numarray(L, a, name, "argument x", 0, &n);
    for (size_t i = 0; i < n; i++) x[i] = eval(p, x[i]);
    tsimL_push_numarray(L, x, n);
    return 1;
}

static double fit_value(const void *r, double x) { return tsim_fit_eval((const tsim_fit *)r, x); }
static double gmm_value(const void *g, double x) { return tsim_gmm_density((const tsim_gmm *)g, x); }

/* r.eval(x): upvalue 1 is the fit */
static int fit_eval(lua_State *L) { return map_numbers(L, "eval", fit_value, lua_touserdata(L, lua_upvalueindex(1))); }

static void push_fit(lua_State *L, const tsim_fit *r)
{
    lua_createtable(L, 0, 20);
    lua_createtable(L, 0, r->np + 1);
    lua_createtable(L, 0, r->np);
    for (int k = 0; k < r->np; k++) {
        lua_pushnumber(L, r->p[k]);
        lua_setfield(L, -4, r->name[k]);
        lua_pushnumber(L, r->se[k]);
        lua_setfield(L, -3, r->name[k]);
        lua_pushboolean(L, r->fixed[k]);
        lua_setfield(L, -2, r->name[k]);
    }
    lua_setfield(L, -3, "fixed");
    if (r->model == TSIM_FIT_HERSCHEL_BULKLEY) {
        lua_pushnumber(L, r->tau_c_se);
        lua_setfield(L, -2, "tau_c");
    }
    lua_setfield(L, -2, "se");
    if (r->model == TSIM_FIT_HERSCHEL_BULKLEY) {
        tsimL_set_num(L, "tau_c", r->tau_c);
        tsimL_set_num(L, "tau_c_se", r->tau_c_se);
        if (r->tau_c_note) tsimL_set_str(L, "tau_c_note", r->tau_c_note);
        tsimL_set_bool(L, "at_bound", r->at_bound);
        if (r->at_bound) tsimL_set_num(L, "sigma0_upper", r->upper);
    }
    if (r->warning) tsimL_set_str(L, "warning", r->warning);
    tsimL_set_str(L, "model", tsim_fit_model_name(r->model));
    tsimL_set_num(L, "chi2", r->chi2);
    tsimL_set_num(L, "dof", r->dof);
    tsimL_set_num(L, "chi2_dof", r->chi2_dof);
    tsimL_set_num(L, "r2", r->r2);
    tsimL_set_int(L, "npoints", (long long)r->n); /* not "n": that is the HB exponent */
    tsimL_set_int(L, "iterations", r->iterations);
    tsimL_set_bool(L, "log", r->logspace);
    tsimL_set_bool(L, "weighted", r->weighted);
    tsimL_set_bool(L, "linear", r->linear);
    tsim_fit *u = lua_newuserdatauv(L, sizeof *u, 0);
    *u = *r;
    lua_pushcclosure(L, fit_eval, 1);
    lua_setfield(L, -2, "eval");
}

typedef int (*fit_fn)(const double *, const double *, size_t, const tsim_fit_opts *, tsim_fit *, tsim_err *);

/* shared driver: xname/yname the data fields (yalt an accepted alias for yname),
 * fixname the fixable parameter's field (or NULL), required: it must be given */
static int run_fit(lua_State *L, const char *fn, fit_fn f, const char *xname, const char *yname,
                   const char *yalt, const char *fixname, int fix_required, double fix_lo, int fix_open,
                   int bounded)
{
    const char *keys[16];
    int nk = 0;
    keys[nk++] = xname;
    keys[nk++] = yname;
    if (yalt) keys[nk++] = yalt;
    if (fixname) keys[nk++] = fixname;
    if (bounded) keys[nk++] = "nonnegative";
    static const char *const common[] = {"sigma", "log", "xmin", "xmax", "drop_zeros", "max_iter", NULL};
    for (int i = 0; common[i]; i++) keys[nk++] = common[i];
    keys[nk] = NULL;
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, ny, ns;
    double *x = tsimL_field_numarray(L, 1, fn, xname, TSIML_REQUIRED, 1, &n);
    const char *yn = yname;
    if (yalt) {
        lua_getfield(L, 1, yname);
        int has = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (!has) {
            lua_getfield(L, 1, yalt);
            if (!lua_isnil(L, -1)) yn = yalt;
            lua_pop(L, 1);
        }
    }
    double *y = tsimL_field_numarray(L, 1, fn, yn, TSIML_REQUIRED, 1, &ny);
    same_len(L, fn, yn, ny, xname, n);
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.sigma = tsimL_field_numarray(L, 1, fn, "sigma", 0, 1, &ns);
    if (o.sigma) same_len(L, fn, "sigma", ns, xname, n);
    o.logspace = tsimL_get_bool(L, 1, fn, "log", 0);
    o.xmin = tsimL_get_num(L, 1, fn, "xmin", NAN, -HUGE_VAL, HUGE_VAL, 0);
    o.xmax = tsimL_get_num(L, 1, fn, "xmax", NAN, -HUGE_VAL, HUGE_VAL, 0);
    o.drop_nonpositive = tsimL_get_bool(L, 1, fn, "drop_zeros", 0);
    o.max_iter = (int)tsimL_get_int(L, 1, fn, "max_iter", 500, 1, 1000000, 0);
    if (bounded) o.nonnegative = tsimL_get_bool(L, 1, fn, "nonnegative", 0);
    if (fixname)
        o.fixed = tsimL_get_num(L, 1, fn, fixname, NAN, fix_lo, HUGE_VAL,
                                (fix_required ? TSIML_REQUIRED : 0) | (fix_open ? TSIML_LO_OPEN : 0));
    tsim_fit r;
    tsim_err e = {0};
    if (f(x, y, n, &o, &r, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    push_fit(L, &r);
    return 1;
}

int l_fit_line(lua_State *L)
{
    return run_fit(L, "tsim.fit.line", tsim_fit_line, "x", "y", NULL, NULL, 0, 0, 0, 0);
}
int l_fit_power_law(lua_State *L)
{
    return run_fit(L, "tsim.fit.power_law", tsim_fit_power_law, "x", "y", NULL, "beta", 0, -HUGE_VAL, 0, 0);
}
int l_fit_hb(lua_State *L)
{
    return run_fit(L, "tsim.fit.herschel_bulkley", tsim_fit_herschel_bulkley, "rate", "stress", NULL, "n", 0, 0, 1, 1);
}
int l_fit_gaussian(lua_State *L)
{
    return run_fit(L, "tsim.fit.gaussian", tsim_fit_gaussian, "x", "y", NULL, NULL, 0, 0, 0, 0);
}
int l_fit_stretched(lua_State *L)
{
    return run_fit(L, "tsim.fit.stretched_exp", tsim_fit_stretched_exp, "x", "p", "y", "alpha", 0, 0, 1, 0);
}
int l_fit_d2min_small(lua_State *L)
{
    return run_fit(L, "tsim.fit.d2min_small", tsim_fit_d2min_small, "x", "p", "y", "Ng", 0, 0, 1, 0);
}
int l_fit_d2min_large(lua_State *L)
{
    return run_fit(L, "tsim.fit.d2min_large", tsim_fit_d2min_large, "x", "p", "y", "alpha", 1, 0, 1, 0);
}

/* g.density(x): upvalue 1 is the mixture */
static int gmm_density(lua_State *L)
{
    return map_numbers(L, "density", gmm_value, lua_touserdata(L, lua_upvalueindex(1)));
}

int l_fit_gmm(lua_State *L)
{
    const char *fn = "tsim.fit.gmm";
    static const char *const keys[] = {"data", "k", "log", "seed", "starts", "max_iter", "tol", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n;
    double *x = tsimL_field_numarray(L, 1, fn, "data", TSIML_REQUIRED, 1, &n);
    tsim_gmm_opts o;
    tsim_gmm_opts_init(&o);
    o.k = (int)tsimL_get_int(L, 1, fn, "k", 2, 1, TSIM_GMM_MAXK, 0);
    o.log = tsimL_get_bool(L, 1, fn, "log", 0);
    o.seed = (unsigned long)tsimL_get_int(L, 1, fn, "seed", 1, 0, 4294967295LL, 0);
    o.n_starts = (int)tsimL_get_int(L, 1, fn, "starts", 10, 1, 100000, 0);
    o.max_iter = (int)tsimL_get_int(L, 1, fn, "max_iter", 2000, 1, 100000000, 0);
    o.tol = tsimL_get_num(L, 1, fn, "tol", 1e-8, 0, HUGE_VAL, TSIML_LO_OPEN);
    tsim_gmm *g = lua_newuserdatauv(L, sizeof *g, 0);
    tsim_err e = {0};
    if (tsim_gmm_fit(x, n, &o, g, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    int gi = lua_gettop(L);
    lua_createtable(L, 0, 14);
    tsimL_push_numarray(L, g->weights, (size_t)g->k);
    lua_setfield(L, -2, "weights");
    tsimL_push_numarray(L, g->means, (size_t)g->k);
    lua_setfield(L, -2, "means");
    tsimL_push_numarray(L, g->sds, (size_t)g->k);
    lua_setfield(L, -2, "sds");
    tsimL_set_num(L, "loglik", g->loglik);
    tsimL_set_num(L, "loglik_data", g->loglik_data);
    tsimL_set_num(L, "bic", g->bic);
    tsimL_set_num(L, "aic", g->aic);
    tsimL_set_int(L, "k", g->k);
    tsimL_set_int(L, "n", (long long)g->n);
    tsimL_set_bool(L, "log", g->log);
    tsimL_set_bool(L, "converged", g->converged);
    tsimL_set_int(L, "iterations", g->iterations);
    lua_pushvalue(L, gi);
    lua_pushcclosure(L, gmm_density, 1);
    lua_setfield(L, -2, "density");
    return 1;
}
