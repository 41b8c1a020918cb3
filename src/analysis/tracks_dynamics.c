/* tracks_dynamics — gap-aware MSD and F_s over tracks, optional drift removal.  See
 * tracks_dynamics.h and docs/analysis.md. */
#include "tracks_dynamics.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_bessel.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tsim_tracks_dyn_opts_init(tsim_tracks_dyn_opts *o)
{
    memset(o, 0, sizeof *o);
    o->dt = NAN;
    o->k = NAN;
    o->mode = TSIM_ISF_SPHERE;
}

size_t tsim_tracks_nlags(const tsim_tracks *t)
{
    if (!t || !t->frames || t->nframes < 1) return 0;
    return (size_t)(t->frames[t->nframes - 1] - t->frames[0]) + 1;
}

static double sinc(double x)
{
    if (fabs(x) < 1e-4) return 1 - x * x / 6;
    return sin(x) / x;
}

/* the time between frames: o->dt, or from a time column uniform in the frame number, or 1 */
static int frame_interval(const char *fn, const tsim_tracks *t, const tsim_tracks_dyn_opts *o, double *dt_out,
                          tsim_err *e)
{
    size_t nf = t->nframes;
    double dt = o->dt;
    if (!(dt > 0)) {
        dt = 1;
        if (t->time && nf > 1) {
            long long span = t->frames[nf - 1] - t->frames[0];
            dt = (t->time[nf - 1] - t->time[0]) / (double)span;
            if (!(dt > 0) || !isfinite(dt))
                return tsim_err_set(e, TSIM_EINVAL, "%s: the time column does not increase with the frame number", fn);
            for (size_t k = 0; k < nf; k++) {
                double want = t->time[0] + dt * (double)(t->frames[k] - t->frames[0]);
                if (fabs(t->time[k] - want) > 1e-6 * fmax(fabs(want), dt))
                    return tsim_err_set(e, TSIM_EINVAL,
                                        "%s: the times are not uniform in the frame number (frame %lld at %g s, expected %g s); give dt",
                                        fn, t->frames[k], t->time[k], want);
            }
        }
    }
    *dt_out = dt;
    return 0;
}

/* D[k d + c]: the cumulative mean displacement (drift) of the cells shared by consecutive frames */
static int cumulative_drift(const char *fn, const tsim_tracks *t, double *D, tsim_err *e)
{
    size_t nf = t->nframes, d = (size_t)t->dim;
    for (size_t k = 1; k < nf; k++) {
        size_t i = t->frame_start[k - 1], ie = t->frame_start[k], j = t->frame_start[k], je = t->frame_start[k + 1];
        double s[3] = {0, 0, 0}, m = 0;
        while (i < ie && j < je) {
            if (t->id[i] < t->id[j]) i++;
            else if (t->id[i] > t->id[j]) j++;
            else {
                for (size_t c = 0; c < d; c++) s[c] += t->pos[j * d + c] - t->pos[i * d + c];
                m += 1;
                i++;
                j++;
            }
        }
        if (m == 0)
            return tsim_err_set(e, TSIM_EINVAL, "%s: frames %lld and %lld share no track, so the drift between them is unknown",
                                fn, t->frames[k - 1], t->frames[k]);
        for (size_t c = 0; c < d; c++) D[k * d + c] = D[(k - 1) * d + c] + s[c] / m;
    }
    return 0;
}

/* the self-intermediate scattering function's term of one displacement */
static double fs_term(const tsim_tracks_dyn_opts *o, int dim, const double dr[3], double r2)
{
    if (o->mode == TSIM_ISF_AXES) {
        double v = 0;
        for (int c = 0; c < dim; c++) v += cos(o->k * dr[c]);
        return v / (double)dim;
    }
    double rr = sqrt(r2);
    return dim == 3 ? sinc(o->k * rr) : gsl_sf_bessel_J0(o->k * rr);
}

/* acc[L*5 + ...] += the displacements of the cells present in frames a and b (lag L) */
static void accumulate_pair(const tsim_tracks *t, const tsim_tracks_dyn_opts *o, const double *D, size_t a, size_t b,
                            int with_fs, double *acc, double *count)
{
    size_t d = (size_t)t->dim, L = (size_t)(t->frames[b] - t->frames[a]);
    size_t i = t->frame_start[a], ie = t->frame_start[a + 1], j = t->frame_start[b], je = t->frame_start[b + 1];
    while (i < ie && j < je) {
        if (t->id[i] < t->id[j]) { i++; continue; }
        if (t->id[i] > t->id[j]) { j++; continue; }
        double dr[3] = {0, 0, 0}, r2 = 0;
        for (size_t c = 0; c < d; c++) {
            dr[c] = (t->pos[j * d + c] - D[b * d + c]) - (t->pos[i * d + c] - D[a * d + c]);
            r2 += dr[c] * dr[c];
            acc[L * 5 + 1 + c] += dr[c] * dr[c];
        }
        acc[L * 5] += r2;
        if (with_fs) acc[L * 5 + 4] += fs_term(o, t->dim, dr, r2);
        count[L] += 1;
        i++;
        j++;
    }
}

int tsim_tracks_dynamics(const tsim_tracks *t, const tsim_tracks_dyn_opts *o, double *lag_t, double *msd,
                         double *comp, double *fs, double *count, double *drift, double *dt_used, tsim_err *e)
{
    const char *fn = "tsim_tracks_dynamics";
    gsl_set_error_handler_off();
    if (!t || !t->frames || !o || !lag_t || !count)
        return tsim_err_set(e, TSIM_EINVAL, "%s: tracks, opts, lag_t and count must not be NULL", fn);
    int dim = t->dim, s;
    if (dim != 2 && dim != 3) return tsim_err_set(e, TSIM_EINVAL, "%s: dim must be 2 or 3, got %d", fn, dim);
    if (fs && (!(o->k > 0) || !isfinite(o->k)))
        return tsim_err_set(e, TSIM_EINVAL, "%s: k must be a finite wave number > 0 (1/µm), got %g", fn, o->k);
    size_t nf = t->nframes, nl = tsim_tracks_nlags(t), d = (size_t)dim;
    for (size_t q = 0; q < t->nrec * d; q++)
        if (!isfinite(t->pos[q])) return tsim_err_set(e, TSIM_EINVAL, "%s: record %zu has a non-finite position", fn, q / d + 1);
    double dt = 1;
    if ((s = frame_interval(fn, t, o, &dt, e))) return s;
    if (dt_used) *dt_used = dt;
    double *D = calloc(nf * d + 1, sizeof(double)); /* cumulative drift per frame */
    if (!D) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    if (o->drift && (s = cumulative_drift(fn, t, D, e))) { free(D); return s; }
    if (drift) memcpy(drift, D, nf * d * sizeof(double));
    double *acc = calloc(nl * 5, sizeof(double)); /* msd, comp x3, fs */
    if (!acc) { free(D); return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn); }
    for (size_t L = 0; L < nl; L++) count[L] = 0;
    size_t na = o->all_origins ? nf : 1;
    for (size_t a = 0; a < na; a++)
        for (size_t b = a; b < nf; b++) accumulate_pair(t, o, D, a, b, fs != NULL, acc, count);
    for (size_t L = 0; L < nl; L++) {
        double c = count[L];
        lag_t[L] = dt * (double)L;
        if (msd) msd[L] = c > 0 ? acc[L * 5] / c : NAN;
        if (comp)
            for (size_t q = 0; q < d; q++) comp[L * d + q] = c > 0 ? acc[L * 5 + 1 + q] / c : NAN;
        if (fs) fs[L] = c > 0 ? acc[L * 5 + 4] / c : NAN;
    }
    free(acc);
    free(D);
    return TSIM_OK;
}
