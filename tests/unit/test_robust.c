/* Robustness of state files and random streams: a checkpoint that cannot be
 * written (disk full, simulated with RLIMIT_FSIZE) leaves the previous checkpoint
 * intact; truncated or corrupt checkpoints are refused; streams of different seeds,
 * cells and steps are uncorrelated. */
#include <dirent.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "core/rng.h"
#include "core/tsim.h"

static tsim_tissue *small_tissue(void)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = 500;
    p.phi = 0.7;
    tsim_err e;
    return tsim_tissue_new(&p, &e);
}

/* any file "<base>.tmp*" beside path (the writer's temporary names carry its pid) */
static int leftover_tmp(const char *path)
{
    const char *base = strrchr(path, '/') + 1;
    char prefix[256];
    snprintf(prefix, sizeof prefix, "%s.tmp", base);
    DIR *d = opendir("/tmp");
    int found = 0;
    for (struct dirent *de; d && (de = readdir(d));)
        if (strncmp(de->d_name, prefix, strlen(prefix)) == 0) found = 1;
    if (d) closedir(d);
    return found;
}

static void test_full_disk(void)
{
    char path[] = "/tmp/tsim_ckpt_XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    tsim_tissue *t = small_tissue();
    tsim_err e;
    CHECK(tsim_checkpoint_write(t, path, &e) == TSIM_OK, "checkpoint written");
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {4096, 4096}; /* the checkpoint is ~60 kB */
        setrlimit(RLIMIT_FSIZE, &rl);
        tsim_run_params rp;
        tsim_run_params_default(&rp);
        rp.steps = 5;
        tsim_advance(t, &rp, NULL, &e);
        int st = tsim_checkpoint_write(t, path, &e);
        _exit(st == TSIM_EIO && strstr(e.msg, "tmp") ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "a checkpoint that hits the size limit fails with TSIM_EIO naming the file");
    tsim_tissue *r = tsim_checkpoint_read(path, &e);
    CHECK(r != NULL, "the previous checkpoint survives a failed write");
    if (r) {
        int n = tsim_tissue_n(t);
        double *a = malloc(3 * (size_t)n * sizeof(double)), *b = malloc(3 * (size_t)n * sizeof(double));
        tsim_tissue_positions(t, a);
        tsim_tissue_positions(r, b);
        CHECK(memcmp(a, b, 3 * (size_t)n * sizeof(double)) == 0 && tsim_tissue_step(r) == 0,
              "the surviving checkpoint holds the earlier state");
        free(a);
        free(b);
        tsim_tissue_free(r);
    }
    CHECK(!leftover_tmp(path), "no half-written temporary file is left behind");
    /* truncate: refused */
    FILE *f = fopen(path, "rb");
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fclose(f);
    CHECK(truncate(path, size - 9) == 0, "truncate the checkpoint");
    r = tsim_checkpoint_read(path, &e);
    CHECK(r == NULL && strstr(e.msg, "truncated or corrupt"), "a truncated checkpoint is refused");
    tsim_tissue_free(r);
    /* flip one byte in the middle: refused by the checksum */
    tsim_checkpoint_write(t, path, &e);
    f = fopen(path, "r+b");
    fseek(f, size / 2, SEEK_SET);
    int c = fgetc(f);
    fseek(f, size / 2, SEEK_SET);
    fputc(c ^ 0x10, f);
    fclose(f);
    r = tsim_checkpoint_read(path, &e);
    CHECK(r == NULL && strstr(e.msg, "checksum"), "a corrupted checkpoint is refused by its checksum");
    tsim_tissue_free(r);
    /* bytes appended after the checksum (1 and 4096): refused, naming the length */
    for (int extra = 1; extra <= 4096; extra *= 4096) {
        tsim_checkpoint_write(t, path, &e);
        r = tsim_checkpoint_read(path, &e);
        CHECK(r != NULL, "a fresh checkpoint restores (before appending)");
        tsim_tissue_free(r);
        f = fopen(path, "ab");
        for (int k = 0; k < extra; k++) fputc(k & 0xff, f);
        fclose(f);
        r = tsim_checkpoint_read(path, &e);
        char want[64];
        snprintf(want, sizeof want, "%d trailing bytes", extra);
        printf("# %s\n", e.msg);
        CHECK(r == NULL && strstr(e.msg, "length mismatch") && strstr(e.msg, want) && strstr(e.msg, path),
              extra == 1 ? "a checkpoint with 1 junk byte appended is refused" : "a checkpoint with 4096 junk bytes appended is refused");
        tsim_tissue_free(r);
    }
    remove(path);
    tsim_tissue_free(t);
}

/* Two processes write the same checkpoint path 200 times each at once (two scripts
 * that share one preparation cache): every write succeeds and the file read
 * afterwards is whole.  With one shared temporary name, one writer's rename took
 * the other's file away and that writer failed. */
static void test_concurrent_writers(void)
{
    char path[] = "/tmp/tsim_ckpt_XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    tsim_tissue *t = small_tissue();
    pid_t kid[2];
    for (int w = 0; w < 2; w++) {
        kid[w] = fork();
        if (kid[w] == 0) {
            tsim_err e;
            for (int i = 0; i < 200; i++)
                if (tsim_checkpoint_write(t, path, &e) != TSIM_OK) _exit(1);
            _exit(0);
        }
    }
    int ok = 1;
    for (int w = 0; w < 2; w++) {
        int status = 0;
        waitpid(kid[w], &status, 0);
        ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    }
    CHECK(ok, "two processes writing one checkpoint path at once both succeed");
    tsim_err e;
    tsim_tissue *r = tsim_checkpoint_read(path, &e);
    CHECK(r != NULL && tsim_tissue_n(r) == tsim_tissue_n(t), "the checkpoint they leave is whole");
    CHECK(!leftover_tmp(path), "and no temporary file is left behind");
    tsim_tissue_free(r);
    tsim_tissue_free(t);
    remove(path);
}

/* Pearson correlation of two streams of standard normals. */
static double corr(const double *a, const double *b, int n)
{
    double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; i++) { sa += a[i]; sb += b[i]; }
    sa /= n; sb /= n;
    for (int i = 0; i < n; i++) {
        sab += (a[i] - sa) * (b[i] - sb);
        saa += (a[i] - sa) * (a[i] - sa);
        sbb += (b[i] - sb) * (b[i] - sb);
    }
    return sab / sqrt(saa * sbb);
}

static void test_streams(void)
{
    const int n = 200000;
    double *g[6];
    for (int k = 0; k < 6; k++) g[k] = malloc((size_t)n * sizeof(double));
    for (int i = 0; i < n; i++) {
        uint32_t cell = (uint32_t)(i % 1000), step = (uint32_t)(i / 1000);
        double x[3];
        tsim_gauss3_(1, cell, step, TSIM_STREAM_NOISE, 0, x);
        g[0][i] = x[0];
        g[3][i] = x[1];
        tsim_gauss3_(2, cell, step, TSIM_STREAM_NOISE, 0, x); /* adjacent seed */
        g[1][i] = x[0];
        tsim_gauss3_(1, cell + 1, step, TSIM_STREAM_NOISE, 0, x); /* next cell */
        g[2][i] = x[0];
        tsim_gauss3_(1, cell, step + 1, TSIM_STREAM_NOISE, 0, x); /* next step */
        g[4][i] = x[0];
        tsim_gauss3_(1, cell, step, TSIM_STREAM_NOISE, 1, x); /* next sub-step */
        g[5][i] = x[0];
    }
    double lim = 4.5 / sqrt((double)n);
    const char *names[6] = {"", "seeds 1 and 2", "cells i and i+1", "components x and y", "steps s and s+1", "sub-steps 0 and 1"};
    for (int k = 1; k < 6; k++) {
        double c = corr(g[0], g[k], n);
        char name[128];
        snprintf(name, sizeof name, "noise of %s uncorrelated (|r| = %.2g < %.2g)", names[k], fabs(c), lim);
        check_report_(fabs(c) < lim, name, "r = %g", c);
    }
    double m = 0, v = 0;
    for (int i = 0; i < n; i++) m += g[1][i];
    m /= n;
    for (int i = 0; i < n; i++) v += (g[1][i] - m) * (g[1][i] - m);
    v /= n - 1;
    CHECK_ABS(m, 0.0, lim, "seed 2 noise has mean 0");
    CHECK_ABS(v, 1.0, 4.5 * sqrt(2.0 / n), "seed 2 noise has variance 1");
    for (int k = 0; k < 6; k++) free(g[k]);
}

int main(void)
{
    test_full_disk();
    test_concurrent_writers();
    test_streams();
    CHECK_DONE();
}
