/* histogram — histograms with linear or logarithmic bins.
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_HISTOGRAM_H
#define TSIM_ANALYSIS_HISTOGRAM_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Histograms.  Bins equally spaced in x (log = 0) or in ln x (log = 1, all x > 0).
 * density = counts / (n_total · width in x): a pdf estimate in x-units, normalised by
 * ALL n values given (values outside [lo, hi] are counted in *outside, not binned).
 * centres: arithmetic (linear bins) or geometric (log bins) bin centres.
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_hist_opts {
    size_t nbins;   /* >= 1 */
    int log;        /* 0 or 1 */
    double lo, hi;  /* range; NaN: the data's min / max */
} tsim_hist_opts;
typedef struct tsim_hist {
    double *edges;    /* [nbins+1] */
    double *centres;  /* [nbins]   */
    double *counts;   /* [nbins]   */
    double *density;  /* [nbins]   */
    double peak, peak_at; /* max density and the centre of its bin */
    size_t outside;
} tsim_hist;
TSIM_API int tsim_histogram(const double *x, size_t n, const tsim_hist_opts *o, tsim_hist *h,
                   tsim_err *e);

#endif
