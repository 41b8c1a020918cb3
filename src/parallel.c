/* parallel — the fork/join pool of parallel.h.
 *
 * A job is k chunks; the caller and the workers claim chunks one at a time from a
 * shared ticket (generation << 32 | next chunk) with compare-and-swap, so whoever
 * is running does the work: a worker descheduled by another job on a shared
 * machine delays the join only by the chunk it holds, not by its whole share.
 * Which thread runs a chunk never changes what the chunk computes (each chunk
 * writes its own outputs; reductions over chunks are done by the caller in chunk
 * order), so results do not depend on the threads.
 *
 * Workers spin briefly for the next job, then sleep on a condition variable.
 * After fork() the child starts without workers (pthread_atfork).
 */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include "parallel.h"
#include "tsim.h"

#define MAXT 256
#define SPIN 20000

int tsim_par_min_ = 8192;

typedef struct {
    _Atomic(tsim_par_fn) fn;
    _Atomic(void *) arg;
    atomic_int nchunks;
} job_t;

static struct {
    pthread_mutex_t mu;
    pthread_cond_t go;
    int nworkers;           /* threads started                                   */
    atomic_int sleepers;    /* workers waiting on go                              */
    atomic_uint_fast64_t ticket; /* generation << 32 | next unclaimed chunk       */
    atomic_int done;        /* chunks of the current job finished                 */
    job_t job[2];           /* descriptors of generations g (slot g & 1)          */
    int threads;            /* configured; 0: not yet decided                     */
    int atfork;
    atomic_flag busy;       /* a job is running (calls from two user threads)     */
} P = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, 0, 0, 0, 0, {{NULL, NULL, 0}, {NULL, NULL, 0}},
       0, 0, ATOMIC_FLAG_INIT};

static void child_after_fork(void)
{
    pthread_mutex_init(&P.mu, NULL);
    pthread_cond_init(&P.go, NULL);
    P.nworkers = 0;
    atomic_store(&P.sleepers, 0);
    atomic_flag_clear(&P.busy);
}

/* Claim and run chunks of the job of the current generation until none is left.
 * Returns the generation seen last. */
static uint32_t work(void)
{
    for (;;) {
        uint_fast64_t tk = atomic_load(&P.ticket);
        uint32_t g = (uint32_t)(tk >> 32), c = (uint32_t)tk;
        job_t *j = &P.job[g & 1];
        tsim_par_fn fn = atomic_load(&j->fn);
        void *arg = atomic_load(&j->arg);
        int k = atomic_load(&j->nchunks);
        if ((int)c >= k) return g;
        /* the descriptor read above is the job of generation g if the ticket still
         * says g when we take chunk c */
        if (!atomic_compare_exchange_weak(&P.ticket, &tk, tk + 1)) continue;
        fn(arg, (int)c, k);
        atomic_fetch_add(&P.done, 1);
    }
}

static void *worker(void *p)
{
    (void)p;
    uint32_t seen = (uint32_t)(atomic_load(&P.ticket) >> 32);
    for (;;) {
        int spins = 0;
        while ((uint32_t)(atomic_load(&P.ticket) >> 32) == seen && spins < SPIN) spins++;
        if ((uint32_t)(atomic_load(&P.ticket) >> 32) == seen) {
            pthread_mutex_lock(&P.mu);
            atomic_fetch_add(&P.sleepers, 1);
            while ((uint32_t)(atomic_load(&P.ticket) >> 32) == seen) pthread_cond_wait(&P.go, &P.mu);
            atomic_fetch_sub(&P.sleepers, 1);
            pthread_mutex_unlock(&P.mu);
        }
        seen = work();
    }
    return NULL;
}

static int default_threads(void)
{
    const char *s = getenv("TSIM_THREADS");
    if (s && *s) {
        int k = atoi(s);
        if (k >= 1) return k < MAXT ? k : MAXT;
    }
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    return c >= 1 ? (c < MAXT ? (int)c : MAXT) : 1;
}

int tsim_par_threads_(void)
{
    if (P.threads == 0) P.threads = default_threads();
    return P.threads;
}

void tsim_set_threads(int k)
{
    P.threads = k <= 0 ? default_threads() : (k < MAXT ? k : MAXT);
}

int tsim_get_threads(void) { return tsim_par_threads_(); }

/* Start workers up to k threads in all; returns the threads available. */
static int ensure_workers(int k)
{
    if (!P.atfork) {
        pthread_atfork(NULL, NULL, child_after_fork);
        P.atfork = 1;
    }
    while (P.nworkers < k - 1) {
        pthread_t th;
        pthread_attr_t at;
        pthread_attr_init(&at);
        pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
        int rc = pthread_create(&th, &at, worker, NULL);
        pthread_attr_destroy(&at);
        if (rc != 0) break;
        P.nworkers++;
    }
    return P.nworkers + 1;
}

static void serial(int nchunks, tsim_par_fn fn, void *arg)
{
    for (int c = 0; c < nchunks; c++) fn(arg, c, nchunks);
}

void tsim_par_run_(int nchunks, tsim_par_fn fn, void *arg)
{
    int nt = tsim_par_threads_();
    if (nchunks <= 1 || nt <= 1) { serial(nchunks < 1 ? 1 : nchunks, fn, arg); return; }
    /* the pool serves one job at a time: a second caller (another user thread, or
     * a nested call) runs its chunks in turn on its own thread — same results */
    if (atomic_flag_test_and_set(&P.busy)) { serial(nchunks, fn, arg); return; }
    if (ensure_workers(nt) < 2) {
        atomic_flag_clear(&P.busy);
        serial(nchunks, fn, arg);
        return;
    }
    uint32_t g = (uint32_t)(atomic_load(&P.ticket) >> 32) + 1;
    job_t *j = &P.job[g & 1];
    atomic_store(&j->fn, fn);
    atomic_store(&j->arg, arg);
    atomic_store(&j->nchunks, nchunks);
    atomic_store(&P.done, 0);
    atomic_store(&P.ticket, (uint_fast64_t)g << 32);
    if (atomic_load(&P.sleepers) > 0) {
        pthread_mutex_lock(&P.mu);
        pthread_cond_broadcast(&P.go);
        pthread_mutex_unlock(&P.mu);
    }
    work();
    /* wait for the chunks other threads hold */
    int spins = 0;
    while (atomic_load(&P.done) < nchunks) {
        if (++spins > SPIN) sched_yield();
    }
    atomic_flag_clear(&P.busy);
}
