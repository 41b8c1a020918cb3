/* parallel.h — a tiny fork/join pool of POSIX threads for the core's O(n) loops.
 *
 * tsim_par_run_(k, fn, arg) calls fn(arg, c, k) for c = 0 .. k-1 on the caller
 * and the pool's threads (each chunk once: each thread first its own range of
 * chunks, then the others' unclaimed ones; parallel.c), and returns when all are
 * done.  Work is split by the caller into k contiguous ranges, and every
 * reduction over chunks is done by the caller in chunk order, so results do not
 * depend on the thread count or on which thread ran which chunk.  No OpenMP
 * runtime is needed (only -lpthread).
 *
 * Threads: tsim_set_threads(k) (tsim.h), else the environment variable
 * TSIM_THREADS, else the number of online processors.  Loops over fewer than
 * tsim_par_min_cells_() cells run on the caller alone.
 */
#ifndef TSIM_PARALLEL_H
#define TSIM_PARALLEL_H

typedef void (*tsim_par_fn)(void *arg, int chunk, int nchunks);

/* The most chunks a loop is cut into (and so the size of every per-chunk array). */
#define TSIM_MAX_CHUNKS 256

void tsim_par_run_(int nchunks, tsim_par_fn fn, void *arg);
int tsim_par_threads_(void);   /* configured threads (>= 1)                     */
/* cells below which loops stay on one thread (default 8192; tests lower it) */
int tsim_par_min_cells_(void);
void tsim_par_set_min_cells_(int n);

/* Chunks to split a loop over n cells into: 1 below tsim_par_min_cells_() cells or with
 * one thread, else 4 per thread (at most TSIM_MAX_CHUNKS). */
static inline int tsim_nthreads_(int n)
{
    if (n < tsim_par_min_cells_()) return 1;
    int t = tsim_par_threads_();
    return t <= 1 ? 1 : (4 * t < TSIM_MAX_CHUNKS ? 4 * t : TSIM_MAX_CHUNKS);
}

/* [lo, hi) of chunk c of k over 0 .. n-1. */
static inline void tsim_par_range_(long n, int c, int k, long *lo, long *hi)
{
    *lo = n * c / k;
    *hi = n * (c + 1) / k;
}
#endif
