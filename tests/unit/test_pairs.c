/* test_pairs — neighbour (pair) search of the analyses (src/analysis/pairs.c): the cell
 * list with and without a Lees–Edwards offset against a brute-force pair count.  Every
 * check can fail (known answers, brute force). */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/pairs.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

static int counter(size_t j, size_t i, const double *d, const double *sh, void *c)
{
    (void)j; (void)i; (void)d; (void)sh;
    (*(long *)c)++;
    return 0;
}

/* neighbour search (cell list, LE offset) = brute force */
static void test_neighbours_bruteforce(void)
{
    size_t n = 800;
    double L[3] = {40, 30, 35}, off = 13.7, rc = 6.5;
    double *p = malloc(n * 3 * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        p[3 * i] = urand(-50, 90); p[3 * i + 1] = urand(-20, 60); p[3 * i + 2] = urand(0, 35);
    }
    for (int per = 0; per < 2; per++) {
        tsim_geom g = {3, per, {L[0], L[1], L[2]}, per ? off : 0};
        long cnt = 0;
        tsim_err e;
        int s = tsim_neighbours_foreach(p, n, &g, rc, counter, &cnt, &e);
        long bf = 0;
        for (size_t j = 0; j < n; j++)
            for (size_t i = 0; i < n; i++) {
                if (i == j) continue;
                double d[3];
                for (int c = 0; c < 3; c++) d[c] = p[3 * i + c] - p[3 * j + c];
                if (per) {
                    double sy = round(d[1] / L[1]);
                    d[1] -= sy * L[1]; d[0] -= sy * off;
                    d[0] -= L[0] * round(d[0] / L[0]);
                    d[2] -= L[2] * round(d[2] / L[2]);
                }
                if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc) bf++;
            }
        CHECK(s == 0 && cnt == bf && bf > 1000,
              per ? "neighbours: cell list with LE offset = brute force pair count"
                  : "neighbours: open cell list = brute force pair count");
    }
    free(p);
}

/* the smallest perpendicular width of a sheared cell: closed form Lx Ly / sqrt(Ly² + o²)
 * with o the offset reduced into [-Lx/2, Lx/2]; an offset of exactly Lx/2 (a tie of the
 * reduction) gives the same width either way */
static void test_min_width(void)
{
    tsim_geom g = {2, 1, {20, 30, 0}, 25};
    CHECK_REL(tsim_geom_min_width(&g), 600 / sqrt(900 + 25), 1e-15, "min width: offset 25 reduces to 5 (Lx = 20)");
    g.offset = 10;
    CHECK_REL(tsim_geom_min_width(&g), 600 / sqrt(900 + 100), 1e-15, "min width: offset Lx/2 (tie) = 600/sqrt(1000)");
    g.offset = -10;
    CHECK_REL(tsim_geom_min_width(&g), 600 / sqrt(900 + 100), 1e-15, "min width: offset -Lx/2 gives the same");
    g.offset = 0;
    CHECK(tsim_geom_min_width(&g) == 20, "min width: plain box = smallest edge (2D)");
    tsim_geom h = {3, 1, {40, 30, 12}, 13.7};
    CHECK(tsim_geom_min_width(&h) == 12, "min width: 3D, Lz smallest");
}

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_neighbours_bruteforce();
    test_min_width();
    gsl_rng_free(rng);
    CHECK_DONE();
}
