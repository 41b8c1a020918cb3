/* l_proc — process primitives for the sweep runner (lua/sweep.lua): tsim.proc.
 *
 * Not a general-purpose process library: just what a fork-based worker pool and an
 * append-only journal need.  Everything is POSIX (plus Linux's PR_SET_PDEATHSIG
 * where available).
 *
 *   tsim.proc.ncpu()             online cores, sysconf(_SC_NPROCESSORS_ONLN)
 *   tsim.proc.pid(), ppid()      getpid(), getppid()
 *   tsim.proc.spawn()            fork a worker joined to the parent by a socket pair.
 *                                parent: returns pid, fd (its end); child: 0, fd.
 *                                In the child: stdio was flushed before the fork; every
 *                                descriptor this module opened in the parent is closed;
 *                                SIGINT is ignored (the parent handles Ctrl-C and kills
 *                                its workers), SIGTERM/SIGHUP/SIGPIPE get their default
 *                                action; on Linux the child is killed when the parent
 *                                dies (PR_SET_PDEATHSIG).
 *   tsim.proc.send(fd, s)        one message: 8-byte length (native order) + bytes.
 *                                true, or nil + message (peer gone: no SIGPIPE).
 *   tsim.proc.recv(fd)           one message (blocking) -> string, or nil + "eof" when
 *                                the peer closed (a partial message counts as eof), or
 *                                nil + message on another error.
 *   tsim.proc.poll(fds, secs)    the subset of fds that are readable or hung up (a
 *                                list), empty after secs (negative: wait forever).  A
 *                                pending interruption (Ctrl-C) raises "interrupted".
 *   tsim.proc.wait(pid [, nohang]) -> "exited", code | "signaled", signo, name |
 *                                nil (nohang and still running) | nil, message
 *   tsim.proc.kill(pid, sig)     sig: a number or "KILL", "TERM", "INT", "HUP"
 *   tsim.proc.close(fd)
 *   tsim.proc.exit([code])       fflush(NULL) then _exit: no atexit handlers, no Lua
 *                                finalizers (a worker must never close the parent's
 *                                HDF5 files)
 *   tsim.proc.open_append(path)  fd opened O_WRONLY|O_APPEND|O_CREAT (0644)
 *   tsim.proc.write(fd, s)       the whole string (retries partial writes) -> true
 *   tsim.proc.fsync(fd)          fsync -> true
 *   tsim.proc.truncate(path, n)  truncate a file to n bytes -> true
 *   tsim.proc.fnv1a(s)           64-bit FNV-1a of s as 16 hex digits (journal checksum)
 *   tsim.proc.signame(n)         "SIGKILL", ... (strsignal-free, a short table)
 * Errors of the world return nil + message (the Lua layer decides); bad arguments
 * raise.
 */
#define _DEFAULT_SOURCE 1
#include "lua/lbind.h"
#include "lua/interrupt.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

/* Descriptors opened by this module in this process: closed in a new child. */
#define MAX_OWNED 1024
static int owned[MAX_OWNED];
static int nowned = 0;

static void own(int fd)
{
    if (nowned < MAX_OWNED) owned[nowned++] = fd;
}

static void disown(int fd)
{
    for (int i = 0; i < nowned; i++)
        if (owned[i] == fd) {
            owned[i] = owned[--nowned];
            return;
        }
}

static int push_fail(lua_State *L, const char *what)
{
    lua_pushnil(L);
    lua_pushfstring(L, "%s: %s", what, strerror(errno));
    return 2;
}

static int check_fd(lua_State *L, int idx, const char *fn)
{
    lua_Integer fd = luaL_checkinteger(L, idx);
    if (fd < 0 || fd > 1 << 20) tsimL_error(L, fn, "bad file descriptor %d", (int)fd);
    return (int)fd;
}

static int p_ncpu(lua_State *L)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    lua_pushinteger(L, n > 0 ? n : 1);
    return 1;
}

static int p_pid(lua_State *L)
{
    lua_pushinteger(L, (lua_Integer)getpid());
    return 1;
}

static int p_ppid(lua_State *L)
{
    lua_pushinteger(L, (lua_Integer)getppid());
    return 1;
}

static void set_default(int sig, void (*h)(int))
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = h;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, NULL);
}

static int p_spawn(lua_State *L)
{
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) return push_fail(L, "socketpair");
    fcntl(sv[0], F_SETFD, FD_CLOEXEC);
    fcntl(sv[1], F_SETFD, FD_CLOEXEC);
    fflush(NULL); /* nothing buffered is written twice */
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        int err = errno;
        close(sv[0]);
        close(sv[1]);
        errno = err;
        return push_fail(L, "fork");
    }
    if (pid == 0) {
        close(sv[0]);
        for (int i = 0; i < nowned; i++) close(owned[i]);
        nowned = 0;
        own(sv[1]);
        set_default(SIGINT, SIG_IGN);
        set_default(SIGTERM, SIG_DFL);
        set_default(SIGHUP, SIG_DFL);
        set_default(SIGPIPE, SIG_DFL);
#ifdef __linux__
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(1); /* the parent died before prctl */
#else
        (void)parent;
#endif
        lua_pushinteger(L, 0);
        lua_pushinteger(L, sv[1]);
        return 2;
    }
    close(sv[1]);
    own(sv[0]);
    lua_pushinteger(L, (lua_Integer)pid);
    lua_pushinteger(L, sv[0]);
    return 2;
}

/* Write all n bytes to a socket (send, MSG_NOSIGNAL) or a file (write). */
static int put_all(int fd, const char *p, size_t n, int sock)
{
    while (n > 0) {
        ssize_t w = sock ? send(fd, p, n, MSG_NOSIGNAL) : write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* Read exactly n bytes: 1 done, 0 eof (even mid-way), -1 error. */
static int get_all(int fd, char *p, size_t n)
{
    while (n > 0) {
        ssize_t r = read(fd, p, n);
        if (r < 0) {
            if (errno == EINTR) continue;
            return -1;
        }
        if (r == 0) return 0;
        p += r;
        n -= (size_t)r;
    }
    return 1;
}

static int p_send(lua_State *L)
{
    int fd = check_fd(L, 1, "tsim.proc.send");
    size_t n;
    const char *s = luaL_checklstring(L, 2, &n);
    uint64_t len = (uint64_t)n;
    if (put_all(fd, (const char *)&len, sizeof len, 1) != 0 || put_all(fd, s, n, 1) != 0)
        return push_fail(L, "send");
    lua_pushboolean(L, 1);
    return 1;
}

static int p_recv(lua_State *L)
{
    int fd = check_fd(L, 1, "tsim.proc.recv");
    uint64_t len;
    int r = get_all(fd, (char *)&len, sizeof len);
    if (r < 0) return push_fail(L, "recv");
    if (r == 0) {
        lua_pushnil(L);
        lua_pushliteral(L, "eof");
        return 2;
    }
    if (len > ((uint64_t)1 << 40)) {
        lua_pushnil(L);
        lua_pushliteral(L, "recv: message length out of range (corrupt stream)");
        return 2;
    }
    luaL_Buffer b;
    char *p = luaL_buffinitsize(L, &b, (size_t)len);
    r = get_all(fd, p, (size_t)len);
    if (r <= 0) {
        if (r < 0) return push_fail(L, "recv");
        lua_pushnil(L);
        lua_pushliteral(L, "eof");
        return 2;
    }
    luaL_pushresultsize(&b, (size_t)len);
    return 1;
}

static int p_poll(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    double secs = luaL_optnumber(L, 2, -1);
    size_t n = (size_t)lua_rawlen(L, 1);
    struct pollfd *pf = (struct pollfd *)lua_newuserdatauv(L, (n ? n : 1) * sizeof *pf, 0);
    for (size_t i = 0; i < n; i++) {
        lua_rawgeti(L, 1, (lua_Integer)i + 1);
        pf[i].fd = (int)luaL_checkinteger(L, -1);
        pf[i].events = POLLIN;
        pf[i].revents = 0;
        lua_pop(L, 1);
    }
    int ms = secs < 0 ? -1 : (int)(secs * 1000 + 0.5);
    int r;
    for (;;) {
        r = poll(pf, (nfds_t)n, ms);
        if (tsim_interrupt_pending()) return tsimL_interrupted(L);
        if (r >= 0) break;
        if (errno != EINTR) return push_fail(L, "poll");
    }
    lua_createtable(L, r > 0 ? r : 0, 0);
    int k = 0;
    for (size_t i = 0; i < n; i++)
        if (pf[i].revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL)) {
            lua_pushinteger(L, pf[i].fd);
            lua_rawseti(L, -2, ++k);
        }
    return 1;
}

static const struct { int sig; const char *name; } signames[] = {
    {SIGHUP, "SIGHUP"},   {SIGINT, "SIGINT"},   {SIGQUIT, "SIGQUIT"}, {SIGILL, "SIGILL"},
    {SIGTRAP, "SIGTRAP"}, {SIGABRT, "SIGABRT"}, {SIGBUS, "SIGBUS"},   {SIGFPE, "SIGFPE"},
    {SIGKILL, "SIGKILL"}, {SIGUSR1, "SIGUSR1"}, {SIGSEGV, "SIGSEGV"}, {SIGUSR2, "SIGUSR2"},
    {SIGPIPE, "SIGPIPE"}, {SIGALRM, "SIGALRM"}, {SIGTERM, "SIGTERM"}, {SIGXCPU, "SIGXCPU"},
    {SIGXFSZ, "SIGXFSZ"}, {0, NULL}};

static const char *signame(int sig)
{
    for (int i = 0; signames[i].name; i++)
        if (signames[i].sig == sig) return signames[i].name;
    return "signal";
}

static int p_signame(lua_State *L)
{
    lua_pushstring(L, signame((int)luaL_checkinteger(L, 1)));
    return 1;
}

static int p_wait(lua_State *L)
{
    pid_t pid = (pid_t)luaL_checkinteger(L, 1);
    int nohang = lua_toboolean(L, 2);
    int st;
    pid_t r;
    do r = waitpid(pid, &st, nohang ? WNOHANG : 0);
    while (r < 0 && errno == EINTR);
    if (r < 0) return push_fail(L, "waitpid");
    if (r == 0) {
        lua_pushnil(L);
        return 1;
    }
    if (WIFSIGNALED(st)) {
        lua_pushliteral(L, "signaled");
        lua_pushinteger(L, WTERMSIG(st));
        lua_pushstring(L, signame(WTERMSIG(st)));
        return 3;
    }
    lua_pushliteral(L, "exited");
    lua_pushinteger(L, WIFEXITED(st) ? WEXITSTATUS(st) : -1);
    return 2;
}

static int p_kill(lua_State *L)
{
    pid_t pid = (pid_t)luaL_checkinteger(L, 1);
    int sig;
    if (lua_type(L, 2) == LUA_TSTRING) {
        static const char *const names[] = {"KILL", "TERM", "INT", "HUP", NULL};
        static const int sigs[] = {SIGKILL, SIGTERM, SIGINT, SIGHUP};
        sig = sigs[luaL_checkoption(L, 2, NULL, names)];
    } else {
        sig = (int)luaL_checkinteger(L, 2);
    }
    if (pid <= 0) return tsimL_error(L, "tsim.proc.kill", "pid must be > 0, got %d", (int)pid);
    if (kill(pid, sig) != 0) return push_fail(L, "kill");
    lua_pushboolean(L, 1);
    return 1;
}

static int p_close(lua_State *L)
{
    int fd = check_fd(L, 1, "tsim.proc.close");
    disown(fd);
    close(fd);
    return 0;
}

static int p_exit(lua_State *L)
{
    int code = (int)luaL_optinteger(L, 1, 0);
    fflush(NULL);
    _exit(code);
    return 0;
}

static int p_open_append(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    int fd = open(path, O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd < 0) return push_fail(L, path);
    fcntl(fd, F_SETFD, FD_CLOEXEC);
    own(fd);
    lua_pushinteger(L, fd);
    return 1;
}

static int p_write(lua_State *L)
{
    int fd = check_fd(L, 1, "tsim.proc.write");
    size_t n;
    const char *s = luaL_checklstring(L, 2, &n);
    if (put_all(fd, s, n, 0) != 0) return push_fail(L, "write");
    lua_pushboolean(L, 1);
    return 1;
}

static int p_fsync(lua_State *L)
{
    int fd = check_fd(L, 1, "tsim.proc.fsync");
    if (fsync(fd) != 0) return push_fail(L, "fsync");
    lua_pushboolean(L, 1);
    return 1;
}

static int p_truncate(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    lua_Integer n = luaL_checkinteger(L, 2);
    if (n < 0) return tsimL_error(L, "tsim.proc.truncate", "length must be >= 0");
    if (truncate(path, (off_t)n) != 0) return push_fail(L, path);
    lua_pushboolean(L, 1);
    return 1;
}

static int p_fnv1a(lua_State *L)
{
    size_t n;
    const unsigned char *s = (const unsigned char *)luaL_checklstring(L, 1, &n);
    uint64_t h = 14695981039346656037ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= s[i];
        h *= 1099511628211ULL;
    }
    char buf[17];
    snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    lua_pushstring(L, buf);
    return 1;
}

#ifdef TSIM_MPI
int tsimL_open_mpi(lua_State *L);
#endif

static const luaL_Reg proc_funcs[] = {
    {"ncpu", p_ncpu},
    {"pid", p_pid},
    {"ppid", p_ppid},
    {"spawn", p_spawn},
    {"send", p_send},
    {"recv", p_recv},
    {"poll", p_poll},
    {"wait", p_wait},
    {"kill", p_kill},
    {"close", p_close},
    {"exit", p_exit},
    {"open_append", p_open_append},
    {"write", p_write},
    {"fsync", p_fsync},
    {"truncate", p_truncate},
    {"fnv1a", p_fnv1a},
    {"signame", p_signame},
    {NULL, NULL}};

int tsimL_open_proc(lua_State *L)
{
    tsimL_module(L, "proc", proc_funcs);
#ifdef TSIM_MPI
    tsimL_open_mpi(L);
#endif
    return 0;
}
