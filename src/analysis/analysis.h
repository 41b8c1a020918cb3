/* analysis — tsim's trajectory and stress analyses (paper: Methods, Results, Appendix).
 *
 * Everything here is plain C over arrays of doubles: no Lua, no global state, no
 * printing.  Units: length µm, time s, strain dimensionless; stresses are whatever the
 * caller passes (tsim reports Pa).  Positions are row-major, `dim` doubles per cell
 * (dim 2 or 3): pos[i*dim + c].  Frames of a trajectory are consecutive blocks of
 * n*dim doubles: pos[(f*n + i)*dim + c].
 *
 * Every function that can fail returns TSIM_OK or a code from err.h and fills the
 * tsim_err* (may be NULL) with "tsim_<function>: <argument> must be ..., got ...".
 * Output arrays are supplied by the caller with the sizes stated; optional outputs may
 * be NULL.  The full reference is docs/analysis.md.
 */
/* analysis.h is only the umbrella: one header per analysis, each including only
 * core headers and the headers of this folder it needs (pairs.h for the geometry). */
#ifndef TSIM_ANALYSIS_H
#define TSIM_ANALYSIS_H
#include "pairs.h"
#include "d2min.h"
#include "rdf.h"
#include "histogram.h"
#include "overlap.h"
#include "dynamics.h"
#include "rheology.h"
#include "gmm.h"
#include "tracks.h"
#include "tracks_dynamics.h"
#include "oscillatory.h"
#include "relaxation.h"
#include "creep.h"
#include "avalanches.h"

#endif
