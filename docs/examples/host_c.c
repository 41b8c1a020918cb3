/* host_c.c -- a C program that uses the tsim engine directly (no Lua): build a
 * tissue, relax it, shear it, read the stress.  docs/embedding.md.
 *
 *   cc -o host_c host_c.c $(pkg-config --cflags --libs tsim)
 *   ./host_c [n] [steps]
 *
 * Prints the shear stress sigma_xy (Pa) with 17 significant digits, so it can be
 * compared bitwise with the same scene run by the tsim program:
 *   tsim -e 't = tsim.tissue{n = 300, phi = 0.8, seed = 7}; t:relax();
 *           t:advance{steps = 100, dt = 10, rate = 1e-4};
 *           print(("%.17g"):format(t:stress().xy))'
 */
#include <stdio.h>
#include <stdlib.h>

#include "core/tsim.h"

static int fail(const char *what, const tsim_err *e)
{
    fprintf(stderr, "host_c: %s: %s\n", what, e->msg);
    return 1;
}

int main(int argc, char **argv)
{
    tsim_err e = {0};

    /* 1. a random polydisperse tissue: n cells at packing fraction phi */
    tsim_tissue_params p;
    tsim_tissue_params_default(&p); /* R = 4.5 um, E = 1e-3 MPa, mu = 0.045 um/s^0.5, ... */
    p.n = argc > 1 ? atoi(argv[1]) : 300;
    p.phi = 0.8;
    p.seed = 7;
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    if (t == NULL)
        return fail("tsim_tissue_new", &e);

    /* 2. remove the overlaps of the random placement (FIRE, default tolerances) */
    tsim_relax_params rp;
    tsim_relax_params_default(t, &rp);
    tsim_relax_result rr;
    if (tsim_relax(t, &rp, &rr, &e) != TSIM_OK)
        return fail("tsim_relax", &e);

    /* 3. shear: overdamped active dynamics at shear rate 1e-4 1/s, dt = 10 s */
    tsim_run_params run;
    tsim_run_params_default(&run);
    run.steps = argc > 2 ? atol(argv[2]) : 100;
    run.dt = 10.0;
    run.rate = 1e-4;
    if (tsim_advance(t, &run, NULL, &e) != TSIM_OK)
        return fail("tsim_advance", &e);

    /* 4. the virial stress {xx, yy, zz, xy, xz, yz} in Pa */
    double s[6];
    if (tsim_stress(t, s, &e) != TSIM_OK)
        return fail("tsim_stress", &e);

    printf("cells %d box %.6f um relaxed in %ld iterations\n", tsim_tissue_n(t),
           tsim_tissue_box(t), rr.iterations);
    printf("strain %.6f time %.1f s contacts %ld\n", tsim_tissue_strain(t), tsim_tissue_time(t),
           tsim_contacts(t));
    printf("sigma_xy %.17g\n", s[3]);
    tsim_tissue_free(t);
    return 0;
}
