/* parallel — the fork/join pool of parallel.h.
 *
 * A job is k chunks.  Thread τ of T (the caller is τ = 0) owns the chunks
 * [τk/T, (τ+1)k/T): it runs those first, then takes whatever chunks of the other
 * threads are still unclaimed.  Owning the same range in every job keeps each
 * thread on the same cells from one loop to the next (the force pass reads the
 * positions the update just wrote), so the data stays in that core's cache
 * rather than moving between cores at every loop; taking the others' leftovers
 * means a thread descheduled by another job on a shared machine delays the join
 * only by the chunk it holds, not by its whole share.  A chunk is claimed by
 * compare-and-swap of its slot from an older generation to the job's generation
 * (so a thread that slept through a job can never claim a chunk of a newer one).
 * Which thread runs a chunk never changes what the chunk computes (each chunk
 * writes its own outputs; reductions over chunks are done by the caller in chunk
 * order), so results do not depend on the threads.
 *
 * Workers spin for the next job for up to 2 ms (longer than the serial part of
 * a list build), then sleep on a condition variable.
 * After fork() the child starts without workers (pthread_atfork).
 */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "parallel.h"
#include "tsim.h"

#define MAXT 256
#define SPIN 20000      /* caller's wait for the last chunks: spins before yielding */
#define SPIN_NS 2000000 /* a worker's wait for the next job before sleeping (ns)   */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static atomic_int par_min = 8192; /* cells below which loops stay on one thread */

int tsim_par_min_cells_(void) { return atomic_load_explicit(&par_min, memory_order_relaxed); }
void tsim_par_set_min_cells_(int n) { atomic_store_explicit(&par_min, n < 1 ? 1 : n, memory_order_relaxed); }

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
    atomic_uint_fast64_t gen;    /* generation of the current job                  */
    atomic_int done;        /* chunks of the current job finished                 */
    atomic_int nthreads;    /* threads taking part in the current job (T)        */
    job_t job[2];           /* descriptors of generations g (slot g & 1)          */
    int threads;            /* configured; 0: not yet decided                     */
    int atfork;
    atomic_flag busy;       /* a job is running (calls from two user threads)     */
} P = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, 0, 0, 0, 0, 0, {{NULL, NULL, 0}, {NULL, NULL, 0}},
       0, 0, ATOMIC_FLAG_INIT};

/* claim[c]: the generation that last claimed chunk c */
static atomic_uint_fast64_t claim[MAXT * 4];

static void child_after_fork(void)
{
    pthread_mutex_init(&P.mu, NULL);
    pthread_cond_init(&P.go, NULL);
    P.nworkers = 0;
    atomic_store(&P.sleepers, 0);
    atomic_flag_clear(&P.busy);
}

/* Claim chunk c for generation g: only if no thread has claimed it in g yet. */
static int take(int c, uint_fast64_t g)
{
    uint_fast64_t was = atomic_load(&claim[c]);
    return was < g && atomic_compare_exchange_strong(&claim[c], &was, g);
}

/* Thread tau runs its own chunks of job g, then the others' unclaimed ones. */
static void work(uint_fast64_t g, int tau)
{
    job_t *j = &P.job[g & 1];
    tsim_par_fn fn = atomic_load(&j->fn);
    void *arg = atomic_load(&j->arg);
    int k = atomic_load(&j->nchunks), T = atomic_load(&P.nthreads);
    if (k <= 0 || T <= 0) return;
    if (tau >= T) tau = tau % T;
    int c0 = (int)((long)k * tau / T);
    /* the descriptor read above is job g's whenever a claim below succeeds: job g
     * is then unfinished, so no later job has rewritten its slot */
    for (int q = 0; q < k; q++) {
        int c = c0 + q < k ? c0 + q : c0 + q - k;
        if (!take(c, g)) continue;
        fn(arg, c, k);
        atomic_fetch_add(&P.done, 1);
    }
}

static void *worker(void *p)
{
    int tau = (int)(intptr_t)p;
    uint_fast64_t seen = atomic_load(&P.gen);
    for (;;) {
        /* spin for up to SPIN_NS before sleeping: between two loops of a step the
         * caller is busy for microseconds (about a millisecond for the serial
         * counting sort of a list build at N = 5e4), while waking a sleeping
         * thread costs tens of microseconds on a virtual machine (the caller
         * would meanwhile take the sleeper's chunks and run the loop alone) */
        double t0 = now_s();
        for (int spins = 0; atomic_load(&P.gen) == seen; spins++) {
            if ((spins & 255) == 255 && now_s() - t0 > SPIN_NS * 1e-9) break;
        }
        if (atomic_load(&P.gen) == seen) {
            pthread_mutex_lock(&P.mu);
            atomic_fetch_add(&P.sleepers, 1);
            while (atomic_load(&P.gen) == seen) pthread_cond_wait(&P.go, &P.mu);
            atomic_fetch_sub(&P.sleepers, 1);
            pthread_mutex_unlock(&P.mu);
        }
        seen = atomic_load(&P.gen);
        work(seen, tau);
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
        int rc = pthread_create(&th, &at, worker, (void *)(intptr_t)(P.nworkers + 1));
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
    if (nchunks <= 1 || nt <= 1 || nchunks > MAXT * 4) { serial(nchunks < 1 ? 1 : nchunks, fn, arg); return; }
    /* the pool serves one job at a time: a second caller (another user thread, or
     * a nested call) runs its chunks in turn on its own thread — same results */
    if (atomic_flag_test_and_set(&P.busy)) { serial(nchunks, fn, arg); return; }
    if (ensure_workers(nt) < 2) {
        atomic_flag_clear(&P.busy);
        serial(nchunks, fn, arg);
        return;
    }
    uint_fast64_t g = atomic_load(&P.gen) + 1;
    job_t *j = &P.job[g & 1];
    atomic_store(&j->fn, fn);
    atomic_store(&j->arg, arg);
    atomic_store(&j->nchunks, nchunks);
    atomic_store(&P.done, 0);
    atomic_store(&P.nthreads, nt < P.nworkers + 1 ? nt : P.nworkers + 1);
    atomic_store(&P.gen, g);
    if (atomic_load(&P.sleepers) > 0) {
        pthread_mutex_lock(&P.mu);
        pthread_cond_broadcast(&P.go);
        pthread_mutex_unlock(&P.mu);
    }
    work(g, 0);
    /* wait for the chunks other threads hold */
    int spins = 0;
    while (atomic_load(&P.done) < nchunks) {
        if (++spins > SPIN) sched_yield();
    }
    atomic_flag_clear(&P.busy);
}
