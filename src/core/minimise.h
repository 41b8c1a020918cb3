/* minimise — the descriptor of an energy minimiser (GSL style) and the helpers
 * the methods share.  Internal to src/core: tsim_relax (relax.c) drives a method
 * (minimise_fire.c: FIRE 2.0 and classic FIRE; minimise_cg.c: Polak–Ribière CG).
 *
 * The driver evaluates the forces at the start (t->force, c->fmax, c->lambda),
 * calls setup(), then
 * iterate() until max |F_i| <= ftol or max_iter; iterate() moves the cells and
 * leaves t->force, c->fmax (and c->evals) up to date at the new positions. */
#ifndef TSIM_MINIMISE_H
#define TSIM_MINIMISE_H
#include "tissue_impl.h"

typedef struct tsim_min_ctx_ {
    long iter;      /* iterations done before this call                          */
    long evals;     /* force evaluations so far                                  */
    double fmax;    /* max_i |F_i| of t->force                                   */
    double lambda;  /* before setup(): Gershgorin bound on the largest eigenvalue of
                       the Hessian at the start (unit masses, µN/µm), see relax.c */
    int stop;       /* set by iterate(): no progress possible (CG: a line search
                       along the steepest descent could not lower the energy)    */
} tsim_min_ctx_;

struct tsim_minimiser_type {
    const char *name;
    size_t size; /* bytes of the method's state (zeroed by the driver)            */
    /* after the first force evaluation: allocate work arrays, set the adaptive
     * state (p->dt: warm start, or 0; c->lambda)                                */
    int (*setup)(void *s, tsim_tissue *t, const tsim_relax_params *p, const tsim_min_ctx_ *c, tsim_err *e);
    /* one iteration: FIRE one MD step, CG one line search and a new direction   */
    int (*iterate)(void *s, tsim_tissue *t, const tsim_relax_params *p, tsim_min_ctx_ *c, tsim_err *e);
    double (*step)(const void *s); /* the adaptive step now (the result's dt)      */
    void (*release)(void *s);
};

/* Forces at the current positions into t->force; c->fmax, c->evals updated;
 * TSIM_EUNSTABLE on a non-finite force.  lambda != NULL: also, in the same pass,
 * the Gershgorin bound 2·max_i Σ_j k_ij on the largest eigenvalue of the Hertz
 * Hessian (unit masses, µN/µm). */
int tsim_min_forces_(tsim_tissue *t, tsim_min_ctx_ *c, double *lambda, tsim_err *e);
/* Move cell i by dx (position, unwrapped displacement; wrapped back into the box). */
void tsim_min_move_(tsim_tissue *t, int i, const double dx[3]);
/* Stiffness scale of the stiffest contact type at h = 0.2 R̄ with ~12 contacts
 * (µN/µm): the cold-start FIRE step is 0.1/sqrt(kmax) (unit masses). */
double tsim_min_kmax_(const tsim_tissue *t);

/* Test hook (tests/unit/test_relax.c): called by the CG line search after each
 * trial with its step length, energy and whether it was accepted. */
extern void (*tsim_min_trace_)(tsim_tissue *t, long iter, int trial, double alpha, double E, int accepted);
#endif
