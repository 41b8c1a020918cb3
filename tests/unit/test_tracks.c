/* test_tracks — track files (src/analysis/tracks.c): reading CSV with and without a
 * header, pairing frames, errors.  Every check can fail (known answers, brute force). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/tracks.h"
#include "check.h"

static void test_tracks(void)
{
    const char *path = "build/tests/test_analysis_tracks.csv";
    FILE *f = fopen(path, "w");
    if (!f) { path = "/tmp/test_analysis_tracks.csv"; f = fopen(path, "w"); }
    fprintf(f, "# comment\nframe, id, x, y\n");
    fprintf(f, "0,1,1.0,2.0\n0,2,3.0,4.0\n1,2,3.5,4.5\n1,1,1.5,2.5\n\n1,3,9,9\n2,3,9.5,9.5\n");
    fclose(f);
    tsim_tracks t;
    tsim_err e;
    int s = tsim_tracks_read(path, &t, &e);
    CHECK(s == 0 && t.dim == 2 && t.nrec == 6 && t.nframes == 3, "tracks: header with columns reordered, 6 records, 3 frames");
    CHECK(t.frames[1] == 1 && tsim_tracks_count(&t, 1) == 3, "tracks: frame 1 holds 3 cells");
    double ref[6], cur[6];
    long long ids[3];
    size_t m;
    s = tsim_tracks_pair(&t, 0, 1, ref, cur, ids, &m, &e);
    CHECK(s == 0 && m == 2 && ids[0] == 1 && ids[1] == 2, "tracks pair: cells 1, 2 in both frames 0 and 1");
    CHECK(ref[0] == 1.0 && ref[1] == 2.0 && cur[2] == 3.5 && cur[3] == 4.5, "tracks pair: positions matched by id");
    s = tsim_tracks_pair(&t, 0, 5, ref, cur, ids, &m, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "frame 5"), "tracks pair error: missing frame");
    tsim_tracks_free(&t);
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n1,1,1,2,x3\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "line 2") && strstr(e.msg, "'z'"), "tracks error: bad number names line and field");
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n1,0,1,2,4\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "twice"), "tracks error: duplicate id in a frame");
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n2,0,1,2,4\n3,1,0,0,0\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == 0 && t.dim == 3 && t.nframes == 2 && t.pos[3 * 1 + 2] == 4, "tracks: headerless 3D");
    tsim_tracks_free(&t);
    s = tsim_tracks_read("/nonexistent/x.csv", &t, &e);
    CHECK(s == TSIM_EIO && strstr(e.msg, "cannot open"), "tracks error: missing file");
    remove(path);
}

int main(void)
{
    test_tracks();
    CHECK_DONE();
}
