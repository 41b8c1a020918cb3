/* l_mpi — tsim.mpi, the message passing under a sweep run by mpirun (MPI=1 builds only;
 * the whole file is empty otherwise).  Opened by tsimL_open_proc (l_proc.c).
 *
 *   tsim.mpi.launched()          true when started by mpirun/mpiexec (the launcher's
 *                                environment: OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_RANK)
 *   tsim.mpi.init()              MPI_Init once (MPI_Finalize at exit) -> rank, size
 *   tsim.mpi.send(dest, tag, s)  the bytes of s to rank dest
 *   tsim.mpi.recv(src, tag)      -> src, tag, s   (blocking; src/tag -1: any)
 *   tsim.mpi.recv_any(secs)      -> src, tag, s, or nil after secs
 *   tsim.mpi.bcast(s | nil)      rank 0 gives s, every rank returns it
 *   tsim.mpi.abort(code)         MPI_Abort(MPI_COMM_WORLD, code)
 *
 * Waiting is a probe loop with short sleeps (not MPI's busy polling), so a rank that
 * waits for work (rank 0, mostly) leaves its core to the ranks that compute; a
 * pending interruption (Ctrl-C) raises "interrupted".
 */
#ifdef TSIM_MPI
#define _DEFAULT_SOURCE 1
#include <mpi.h>

#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lua/interrupt.h"
#include "lua/lbind.h"

int tsimL_open_mpi(lua_State *L);

static void finalize_at_exit(void)
{
    int fin = 0;
    MPI_Finalized(&fin);
    if (!fin) MPI_Finalize();
}

static int m_launched(lua_State *L)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS", NULL};
    int yes = 0;
    for (int i = 0; vars[i]; i++)
        if (getenv(vars[i]) != NULL) yes = 1;
    lua_pushboolean(L, yes);
    return 1;
}

static void ensure_init(lua_State *L)
{
    int ini = 0;
    MPI_Initialized(&ini);
    if (ini) return;
    int provided;
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        tsimL_error(L, "tsim.mpi.init", "MPI_Init failed");
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    atexit(finalize_at_exit);
}

static int m_init(lua_State *L)
{
    ensure_init(L);
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    lua_pushinteger(L, rank);
    lua_pushinteger(L, size);
    return 2;
}

static int m_send(lua_State *L)
{
    ensure_init(L);
    int dest = (int)luaL_checkinteger(L, 1);
    int tag = (int)luaL_checkinteger(L, 2);
    size_t n;
    const char *s = luaL_checklstring(L, 3, &n);
    if (n > INT_MAX) return tsimL_error(L, "tsim.mpi.send", "message of %zu bytes is too long", n);
    if (MPI_Send(s, (int)n, MPI_BYTE, dest, tag, MPI_COMM_WORLD) != MPI_SUCCESS)
        return tsimL_error(L, "tsim.mpi.send", "MPI_Send to rank %d failed", dest);
    lua_pushboolean(L, 1);
    return 1;
}

static void nap(long ns)
{
    struct timespec ts = {0, ns};
    nanosleep(&ts, NULL);
}

/* Probe until a message matches (src, tag) or secs pass (secs < 0: forever).
 * 1 found (*st filled), 0 timed out. */
static int probe(lua_State *L, int src, int tag, double secs, MPI_Status *st)
{
    struct timespec t0, now;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    long sleep_ns = 0;
    for (;;) {
        int flag = 0;
        if (MPI_Iprobe(src, tag, MPI_COMM_WORLD, &flag, st) != MPI_SUCCESS)
            tsimL_error(L, "tsim.mpi.recv", "MPI_Iprobe failed");
        if (flag) return 1;
        if (tsim_interrupt_pending()) tsimL_interrupted(L);
        clock_gettime(CLOCK_MONOTONIC, &now);
        double el = (double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec);
        if (secs >= 0 && el >= secs) return 0;
        /* spin for the first 0.2 ms, then sleep 50 µs growing to 2 ms */
        if (el > 2e-4) {
            sleep_ns = sleep_ns ? sleep_ns * 2 : 50000;
            if (sleep_ns > 2000000) sleep_ns = 2000000;
            nap(sleep_ns);
        }
    }
}

static int receive(lua_State *L, MPI_Status *st)
{
    int n;
    MPI_Get_count(st, MPI_BYTE, &n);
    luaL_Buffer b;
    char *p = luaL_buffinitsize(L, &b, (size_t)(n > 0 ? n : 1));
    MPI_Status st2;
    if (MPI_Recv(p, n, MPI_BYTE, st->MPI_SOURCE, st->MPI_TAG, MPI_COMM_WORLD, &st2) != MPI_SUCCESS)
        return tsimL_error(L, "tsim.mpi.recv", "MPI_Recv from rank %d failed", st->MPI_SOURCE);
    luaL_pushresultsize(&b, (size_t)n);
    lua_pushinteger(L, st->MPI_SOURCE);
    lua_insert(L, -2);
    lua_pushinteger(L, st->MPI_TAG);
    lua_insert(L, -2);
    return 3;
}

static int m_recv(lua_State *L)
{
    ensure_init(L);
    int src = (int)luaL_optinteger(L, 1, -1);
    int tag = (int)luaL_optinteger(L, 2, -1);
    MPI_Status st;
    probe(L, src < 0 ? MPI_ANY_SOURCE : src, tag < 0 ? MPI_ANY_TAG : tag, -1, &st);
    return receive(L, &st);
}

static int m_recv_any(lua_State *L)
{
    ensure_init(L);
    double secs = luaL_optnumber(L, 1, -1);
    MPI_Status st;
    if (!probe(L, MPI_ANY_SOURCE, MPI_ANY_TAG, secs, &st)) {
        lua_pushnil(L);
        return 1;
    }
    return receive(L, &st);
}

static int m_bcast(lua_State *L)
{
    ensure_init(L);
    int rank;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    size_t n = 0;
    const char *s = rank == 0 ? luaL_checklstring(L, 1, &n) : NULL;
    long long len = (long long)n;
    if (MPI_Bcast(&len, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD) != MPI_SUCCESS)
        return tsimL_error(L, "tsim.mpi.bcast", "MPI_Bcast failed");
    luaL_Buffer b;
    char *p = luaL_buffinitsize(L, &b, (size_t)(len > 0 ? len : 1));
    if (rank == 0) memcpy(p, s, (size_t)len);
    for (long long off = 0; off < len;) {
        long long piece = len - off > (1LL << 30) ? (1LL << 30) : len - off;
        if (MPI_Bcast(p + off, (int)piece, MPI_BYTE, 0, MPI_COMM_WORLD) != MPI_SUCCESS)
            return tsimL_error(L, "tsim.mpi.bcast", "MPI_Bcast failed");
        off += piece;
    }
    luaL_pushresultsize(&b, (size_t)len);
    return 1;
}

static int m_abort(lua_State *L)
{
    int code = (int)luaL_optinteger(L, 1, 1);
    int ini = 0;
    MPI_Initialized(&ini);
    if (ini) MPI_Abort(MPI_COMM_WORLD, code);
    exit(code);
    return 0;
}

static const luaL_Reg mpi_funcs[] = {
    {"launched", m_launched},
    {"init", m_init},
    {"send", m_send},
    {"recv", m_recv},
    {"recv_any", m_recv_any},
    {"bcast", m_bcast},
    {"abort", m_abort},
    {NULL, NULL}};

int tsimL_open_mpi(lua_State *L)
{
    tsimL_module(L, "mpi", mpi_funcs);
    return 0;
}
#else
typedef int tsim_l_mpi_unused; /* built without MPI (make MPI=1 compiles this file) */
#endif
