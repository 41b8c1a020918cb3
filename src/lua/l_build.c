/* l_build — what this build is and which kernel runs: tsim.build_info(),
 * tsim.simd([name]).  The facts come from the core (tsim.h, "vector kernels"). */
#include <string.h>

#include "core/tsim.h"
#include "lbind.h"

#ifndef TSIM_BASELINE
#if defined(__x86_64__)
#define TSIM_BASELINE "x86-64"
#elif defined(__aarch64__)
#define TSIM_BASELINE "aarch64"
#else
#define TSIM_BASELINE "unknown"
#endif
#endif

/* tsim.build_info() -> { version, simd, simd_available, cpu_features, baseline,
 * compiler, simd_error } */
static int l_build_info(lua_State *L)
{
    lua_createtable(L, 0, 8);
    tsimL_set_str(L, "version", TSIM_VERSION);
    tsimL_set_str(L, "simd", tsim_simd_path());
    tsimL_set_str(L, "simd_available", tsim_simd_available());
    tsimL_set_str(L, "cpu_features", tsim_cpu_features());
#if defined(__AVX512F__)
    tsimL_set_str(L, "baseline", TSIM_BASELINE " (built with AVX-512 outside the kernels: this CPU class only)");
#elif defined(__AVX2__)
    tsimL_set_str(L, "baseline", TSIM_BASELINE " (built with AVX2 outside the kernels: this CPU class only)");
#else
    tsimL_set_str(L, "baseline", TSIM_BASELINE);
#endif
    tsimL_set_str(L, "compiler", __VERSION__);
    const char *err = tsim_simd_error();
    if (err) tsimL_set_str(L, "simd_error", err);
    return 1;
}

/* tsim.simd([name]) -> the kernel in use; with name ("auto", "avx512", "avx2",
 * "neon", "scalar") use that one from now on (an error if this CPU cannot run it). */
static int l_simd(lua_State *L)
{
    if (!lua_isnoneornil(L, 1)) {
        const char *name = luaL_checkstring(L, 1);
        tsim_err e;
        tsim_err_clear(&e);
        if (tsim_simd_set(name, &e)) return tsimL_error(L, "tsim.simd", "%s", e.msg);
    }
    lua_pushstring(L, tsim_simd_path());
    return 1;
}

static const luaL_Reg build_funcs[] = {{"build_info", l_build_info}, {"simd", l_simd}, {NULL, NULL}};

int tsimL_open_build(lua_State *L)
{
    const char *err = tsim_simd_error();
    if (err) return luaL_error(L, "%s", err);
    luaL_setfuncs(L, build_funcs, 0);
    return 0;
}
