/* The Lees–Edwards minimum image (src/core/minimage.h) against a brute-force search
 * over the images of a sheared box, and its tie convention (round half to even). */
#include <stdint.h>
#include <stdlib.h>

#include "check.h"
#include "core/minimage.h"

static double lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) * 0x1p-53;
}

/* the shortest r_i − r_j + a L x̂ + b (L ŷ + δ x̂) + c L ẑ over |a|, |b|, |c| <= 3 */
static double brute_r2(const double d0[3], const double L[3], double delta)
{
    double best = INFINITY;
    for (int b = -3; b <= 3; b++)
        for (int a = -4; a <= 4; a++)
            for (int c = -3; c <= 3; c++) {
                double x = d0[0] + a * L[0] + b * delta, y = d0[1] + b * L[1], z = d0[2] + c * L[2];
                double r2 = x * x + y * y + z * z;
                if (r2 < best) best = r2;
            }
    return best;
}

int main(void)
{
    uint64_t s = 2024;
    const double L[3] = {40, 30, 35}, iL[3] = {1 / 40.0, 1 / 30.0, 1 / 35.0};
    int bad = 0, bad_img = 0, tested = 0;
    for (int q = 0; q < 200000; q++) {
        double delta = 40 * lcg(&s), d0[3], d[3], n[3];
        for (int a = 0; a < 3; a++) d0[a] = d[a] = (lcg(&s) - 0.5) * 4 * L[a];
        tsim_le_min_image(d, L, iL, delta, n);
        double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        /* only pairs closer than a quarter of the smallest width have a unique image */
        if (r2 >= 0.0625 * 25 * 25) continue;
        tested++;
        double b2 = brute_r2(d0, L, delta);
        bad += fabs(r2 - b2) > 1e-9 * (1 + b2);
        /* the counts reproduce the image taken off */
        double x = d0[0] - n[0] * L[0] - n[1] * delta, y = d0[1] - n[1] * L[1], z = d0[2] - n[2] * L[2];
        bad_img += fabs(x - d[0]) > 1e-9 || fabs(y - d[1]) > 1e-9 || fabs(z - d[2]) > 1e-9;
    }
    char name[128];
    snprintf(name, sizeof name, "min image: shortest image = brute force over images (%d close pairs, sheared box)", tested);
    CHECK(bad == 0 && tested > 1000, name);
    CHECK(bad_img == 0, "min image: the image counts give the image taken off");
    /* ties: exactly half a box rounds to even (nearbyint), unlike floor(x + 0.5) */
    const double L2[3] = {2, 2, 2}, i2[3] = {0.5, 0.5, 0.5};
    double d[3] = {1, 3, -1}, n[3];
    tsim_le_min_image(d, L2, i2, 0, n);
    CHECK(n[0] == 0 && n[1] == 2 && n[2] == -0.0 && d[0] == 1 && d[1] == -1 && d[2] == -1,
          "min image: a tie (d = L/2, 3L/2, -L/2) rounds half to even");
    CHECK(tsim_image_round(0.49999999999999994) == 0, "min image: 0.5 - ulp rounds to 0 (floor(x + 0.5) gives 1)");
    CHECK_DONE();
}
