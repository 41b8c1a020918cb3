/* dispatch — which kernel table runs (kernels.h), chosen once at run time.
 *
 * The program, libtsim and the Lua module are built for the baseline of the
 * architecture (x86-64, or aarch64); only the kernel objects are built for a vector
 * target each.  At the first use the CPU is asked what it can run
 * (__builtin_cpu_supports, which also checks that the operating system saves the
 * vector registers), and the best table it can run is taken: avx512, then avx2,
 * then scalar on x86-64; neon on aarch64.  The environment variable TSIM_SIMD =
 * auto | avx512 | avx2 | neon | scalar forces one; a table this CPU cannot run is
 * refused with a message (tsim_simd_error), never executed.  Every table gives the
 * same bits, so the choice changes speed only.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"
#include "tsim.h"

typedef struct {
    const tsim_kernels *k;
    int (*usable)(void);
} entry;

static int yes(void) { return 1; }
#if defined(__x86_64__)
static int has_avx2(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
}
static int has_avx512(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") && has_avx2();
}
/* best first */
static const entry table[] = {
    {&tsim_kernels_avx512_, has_avx512}, {&tsim_kernels_avx2_, has_avx2}, {&tsim_kernels_scalar_, yes}};
#elif defined(__aarch64__)
static const entry table[] = {{&tsim_kernels_neon_, yes}, {&tsim_kernels_scalar_, yes}};
#else
static const entry table[] = {{&tsim_kernels_scalar_, yes}};
#endif
#define NTABLE ((int)(sizeof table / sizeof table[0]))

static const tsim_kernels *current;
static char error_msg[256];
static pthread_once_t once = PTHREAD_ONCE_INIT;

static int find(const char *name)
{
    for (int i = 0; i < NTABLE; i++)
        if (strcmp(table[i].k->name, name) == 0) return i;
    return -1;
}

#if defined(__x86_64__)
static pthread_once_t avx2_once = PTHREAD_ONCE_INIT;
#endif

static void set(const tsim_kernels *k)
{
#if defined(__x86_64__)
    if (k == &tsim_kernels_avx2_) pthread_once(&avx2_once, tsim_kern_avx2_init_); /* its table, once */
#endif
    __atomic_store_n(&current, k, __ATOMIC_RELEASE);
}

static void choose(void)
{
    const char *want = getenv("TSIM_SIMD");
    if (want && *want && strcmp(want, "auto") != 0) {
        int i = find(want);
        if (i >= 0 && table[i].usable()) { set(table[i].k); return; }
        snprintf(error_msg, sizeof error_msg, "TSIM_SIMD=%s: %s (allowed here: auto, %s)", want,
                 i < 0 ? "unknown kernel or not built for this architecture" : "this CPU cannot run it",
                 tsim_simd_available());
    }
    for (int i = 0; i < NTABLE; i++)
        if (table[i].usable()) { set(table[i].k); return; }
}

const tsim_kernels *tsim_kern_(void)
{
    const tsim_kernels *k = __atomic_load_n(&current, __ATOMIC_ACQUIRE);
    if (k) return k;
    pthread_once(&once, choose);
    return __atomic_load_n(&current, __ATOMIC_ACQUIRE);
}

int tsim_kern_use_(const char *name)
{
    tsim_kern_();
    int i = find(name);
    if (i < 0 || !table[i].usable()) return -1;
    set(table[i].k);
    return 0;
}

const char *tsim_simd_path(void) { return tsim_kern_()->name; }

const char *tsim_simd_error(void)
{
    tsim_kern_();
    return error_msg[0] ? error_msg : NULL;
}

static void append(char *buf, size_t cap, const char *w)
{
    size_t n = strlen(buf);
    snprintf(buf + n, cap - n, "%s%s", n ? ", " : "", w);
}

static char avail[64], features[160];
static pthread_once_t once_info = PTHREAD_ONCE_INIT;

static void fill_info(void)
{
    for (int i = 0; i < NTABLE; i++)
        if (table[i].usable()) append(avail, sizeof avail, table[i].k->name);
#if defined(__x86_64__)
    static const char *const feat[] = {"sse4.2", "popcnt", "avx", "avx2", "fma", "bmi2",
                                       "avx512f", "avx512dq", "avx512vl", "avx512bw"};
    __builtin_cpu_init();
    for (size_t i = 0; i < sizeof feat / sizeof feat[0]; i++) {
        int on = 0;
        switch (i) { /* __builtin_cpu_supports needs a literal */
        case 0: on = __builtin_cpu_supports("sse4.2"); break;
        case 1: on = __builtin_cpu_supports("popcnt"); break;
        case 2: on = __builtin_cpu_supports("avx"); break;
        case 3: on = __builtin_cpu_supports("avx2"); break;
        case 4: on = __builtin_cpu_supports("fma"); break;
        case 5: on = __builtin_cpu_supports("bmi2"); break;
        case 6: on = __builtin_cpu_supports("avx512f"); break;
        case 7: on = __builtin_cpu_supports("avx512dq"); break;
        case 8: on = __builtin_cpu_supports("avx512vl"); break;
        case 9: on = __builtin_cpu_supports("avx512bw"); break;
        }
        if (on) append(features, sizeof features, feat[i]);
    }
    if (!features[0]) snprintf(features, sizeof features, "x86-64 baseline only");
#elif defined(__aarch64__)
    snprintf(features, sizeof features, "aarch64 (Advanced SIMD)");
#else
    snprintf(features, sizeof features, "no vector extension known to tsim");
#endif
}

const char *tsim_simd_available(void)
{
    pthread_once(&once_info, fill_info);
    return avail;
}

const char *tsim_cpu_features(void)
{
    pthread_once(&once_info, fill_info);
    return features;
}

int tsim_simd_set(const char *name, tsim_err *e)
{
    if (!name) return tsim_err_set(e, TSIM_EINVAL, "tsim_simd_set: name is NULL");
    if (strcmp(name, "auto") == 0) {
        for (int i = 0; i < NTABLE; i++)
            if (table[i].usable()) { tsim_kern_(); set(table[i].k); return TSIM_OK; }
    }
    if (tsim_kern_use_(name) == 0) return TSIM_OK;
    return tsim_err_set(e, TSIM_EINVAL, "tsim_simd_set: kernel '%s' %s (allowed here: auto, %s)", name,
                        find(name) < 0 ? "is unknown or not built for this architecture" : "cannot run on this CPU",
                        tsim_simd_available());
}
