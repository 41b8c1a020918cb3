/* parallel — the fork/join pool of parallel.h.
 *
 * Workers sleep on a condition variable between jobs (after a short spin, so that
 * the few joins per time step of a large tissue cost microseconds, not a
 * scheduler round trip).  A job is published under the mutex with a generation
 * count; the caller runs chunk 0 itself and waits until every worker has
 * finished.  After fork() the child starts without workers (pthread_atfork).
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

#include "parallel.h"
#include "tsim.h"

#define MAXT 256
#define SPIN 20000

int tsim_par_min_ = 8192;

static struct {
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    int nworkers;           /* threads started (ids 1..nworkers)               */
    atomic_ulong gen;       /* job generation                                  */
    atomic_int pending;     /* workers still running the current job           */
    tsim_par_fn fn;
    void *arg;
    int nchunks;
    int threads;            /* configured; 0: not yet decided                  */
    int atfork;
    atomic_flag busy;       /* a job is running (calls from two user threads)  */
} P = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, PTHREAD_COND_INITIALIZER, 0, 0, 0, NULL, NULL, 0, 0, 0,
       ATOMIC_FLAG_INIT};

static void child_after_fork(void)
{
    atomic_flag_clear(&P.busy);
    pthread_mutex_init(&P.mu, NULL);
    pthread_cond_init(&P.go, NULL);
    pthread_cond_init(&P.done, NULL);
    P.nworkers = 0;
    atomic_store(&P.pending, 0);
}

static unsigned long start_gen[MAXT];

static void *worker(void *p)
{
    int id = (int)(long)p;
    unsigned long seen = start_gen[id]; /* the generation before its first job */
    for (;;) {
        /* wait for a new job: spin a little, then sleep */
        int spins = 0;
        while (atomic_load_explicit(&P.gen, memory_order_acquire) == seen && spins < SPIN) spins++;
        if (atomic_load_explicit(&P.gen, memory_order_acquire) == seen) {
            pthread_mutex_lock(&P.mu);
            while (atomic_load(&P.gen) == seen) pthread_cond_wait(&P.go, &P.mu);
            pthread_mutex_unlock(&P.mu);
        }
        seen = atomic_load(&P.gen);
        if (id < P.nchunks) P.fn(P.arg, id, P.nchunks);
        if (atomic_fetch_sub_explicit(&P.pending, 1, memory_order_acq_rel) == 1) {
            pthread_mutex_lock(&P.mu);
            pthread_cond_signal(&P.done);
            pthread_mutex_unlock(&P.mu);
        }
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

/* Start workers so that ids 1 .. k-1 exist; returns the number available. */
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
        start_gen[P.nworkers + 1] = atomic_load(&P.gen);
        int rc = pthread_create(&th, &at, worker, (void *)(long)(P.nworkers + 1));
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
    if (nchunks <= 1) { serial(nchunks < 1 ? 1 : nchunks, fn, arg); return; }
    /* the pool serves one job at a time: a second caller (another user thread, or
     * a nested call) runs its chunks in turn on its own thread — same results */
    if (atomic_flag_test_and_set(&P.busy)) { serial(nchunks, fn, arg); return; }
    if (ensure_workers(nchunks) < nchunks) {
        atomic_flag_clear(&P.busy);
        serial(nchunks, fn, arg);
        return;
    }
    pthread_mutex_lock(&P.mu);
    P.fn = fn;
    P.arg = arg;
    P.nchunks = nchunks;
    atomic_store(&P.pending, P.nworkers);
    atomic_fetch_add_explicit(&P.gen, 1, memory_order_release);
    pthread_cond_broadcast(&P.go);
    pthread_mutex_unlock(&P.mu);
    fn(arg, 0, nchunks);
    int spins = 0;
    while (atomic_load_explicit(&P.pending, memory_order_acquire) != 0 && spins < SPIN) spins++;
    if (atomic_load_explicit(&P.pending, memory_order_acquire) != 0) {
        pthread_mutex_lock(&P.mu);
        while (atomic_load(&P.pending) != 0) pthread_cond_wait(&P.done, &P.mu);
        pthread_mutex_unlock(&P.mu);
    }
    atomic_flag_clear(&P.busy);
}
