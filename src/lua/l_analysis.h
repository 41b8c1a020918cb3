/* l_analysis.h — what the files of the analysis binding share (src/lua only): the
 * argument helpers of l_analysis_args.c and the bindings that l_analysis.c
 * registers.  The bindings by concern: l_structure.c (D²min, histogram, Q, χ4, g(r)),
 * l_dynamics.c (MSD, F_s, τ_α, D), l_rheology.c (yield, steady state, viscosity,
 * rheometer analyses), l_tracks.c (microscopy tracks), l_fit.c (tsim.fit). */
#ifndef TSIM_L_ANALYSIS_H
#define TSIM_L_ANALYSIS_H
#include <stddef.h>

#include "analysis/analysis.h"
#include "analysis/fit.h"
#include "analysis/avalanches.h"
#include "analysis/bond_order.h"
#include "analysis/creep.h"
#include "analysis/oscillatory.h"
#include "analysis/relaxation.h"
#include "analysis/tracks_dynamics.h"
#include "lua/lbind.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* helpers (l_analysis_args.c) */
double *check_numarray_nan(lua_State *L, int arr, const char *fn, const char *what, size_t *n);
void same_len(lua_State *L, const char *fn, const char *f1, size_t n1, const char *f2, size_t n2);
int get_box(lua_State *L, int idx, const char *fn, int dim, double box[3]);
void push_bools(lua_State *L, const int *v, size_t n);

/* the bindings, tsim.analysis.* and tsim.fit.* (registered in l_analysis.c) */
int l_avalanches(lua_State *L);
int l_bond_order(lua_State *L);
int l_chi4(lua_State *L);
int l_creep_analysis(lua_State *L);
int l_d2min(lua_State *L);
int l_diffusion(lua_State *L);
int l_fit_d2min_large(lua_State *L);
int l_fit_d2min_small(lua_State *L);
int l_fit_gaussian(lua_State *L);
int l_fit_gmm(lua_State *L);
int l_fit_hb(lua_State *L);
int l_fit_line(lua_State *L);
int l_fit_power_law(lua_State *L);
int l_fit_stretched(lua_State *L);
int l_histogram(lua_State *L);
int l_isf(lua_State *L);
int l_msd(lua_State *L);
int l_oscillatory(lua_State *L);
int l_overlap(lua_State *L);
int l_rdf(lua_State *L);
int l_read_tracks(lua_State *L);
int l_relaxation(lua_State *L);
int l_steady_state(lua_State *L);
int l_tau_alpha(lua_State *L);
int l_track_pair(lua_State *L);
int l_viscosity(lua_State *L);
int l_yield(lua_State *L);
/* msd{tracks =} and isf{tracks =} (l_tracks.c); the tsim.TracksBuffer __gc */
int l_tracks_dynamics(lua_State *L, const char *fn, int isf);
int tracks_gc(lua_State *L);
#endif
