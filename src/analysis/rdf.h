/* rdf — the pair correlation g(r) and its landmarks (first peak, first minimum).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_RDF_H
#define TSIM_ANALYSIS_RDF_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"
#include "pairs.h"

/* ------------------------------------------------------------------------------------
 * Pair correlation g(r) and its landmarks.
 * g(r) = V/(n(n−1)/2) · pairs(r, r+dr) / shell(r, r+dr), shell = 4π r² dr (3D),
 * 2π r dr (2D) integrated exactly over the bin.  V = box volume when periodic, else
 * opts.volume if > 0, else the bounding box of the positions (no edge correction:
 * g falls below 1 at large r for an open cloud; peaks and minima stay put).
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_rdf_opts {
    tsim_geom geom;
    double rmax;     /* µm; <= 0: min(3 spacings, half width) with spacing (V/n)^(1/dim) */
    size_t nbins;    /* 0 -> 60 */
    double volume;   /* µm³ (µm² in 2D) for open systems; <= 0: bounding box */
} tsim_rdf_opts;
TSIM_API void tsim_rdf_opts_init(tsim_rdf_opts *o, int dim);
/* r, g: [nbins] (bin centres, g); *rmax_used may be NULL. */
TSIM_API int tsim_rdf(const double *pos, size_t n, const tsim_rdf_opts *o, double *r, double *g,
             double *rmax_used, tsim_err *e);
/* Landmarks of g(r): g is smoothed `smooth` times with the (1/4,1/2,1/4) kernel;
 * r_peak = position of the maximum of the smoothed g (parabolic refinement);
 * r_min = first minimum after the peak: the minimum of the smoothed g between the peak
 * and the first point where it climbs back above 1 after having dropped below 1 (or,
 * if it never drops below 1, the first local minimum after the peak).  Returns
 * TSIM_ENOCONV (outputs NaN) when there is no peak or no minimum. */
TSIM_API int tsim_rdf_landmarks(const double *r, const double *g, size_t nbins, int smooth,
                       double *r_peak, double *g_peak, double *r_min, tsim_err *e);

#endif
