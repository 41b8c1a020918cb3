/* test_h5md — the H5MD writer and reader, the `complete` marker, crash durability, and
 * the XYZ / LAMMPS-dump export.  Files go to a fresh folder under $TMPDIR (or /tmp). */
#include "check.h"
#include "io/h5md.h"
#include "io/xyz.h"
#include "io/h5md_impl.h" /* h5i_unit_canon */
#include <math.h>

#include <hdf5.h>

#include <signal.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char dir[256];

static const char *tmp(const char *name)
{
    static char buf[4][512];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static int same_bits(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

/* Test data: N cells, two frames. */
enum { N = 5 };
static double pos0[N * 3], pos1[N * 3], rad[N];
static int img0[N * 3], img1[N * 3], spe[N];
static const char *const names2[2] = {"normal", "stiff"};

static void make_data(void)
{
    for (int i = 0; i < N; i++) {
        spe[i] = i % 2;
        rad[i] = 4.5 + 0.1 * i + 1e-13 * i; /* not short decimals: bitwise check */
        for (int c = 0; c < 3; c++) {
            pos0[3 * i + c] = 79.1 * (0.137 * i + 0.071 * c + 0.01) / 1.7;
            pos1[3 * i + c] = pos0[3 * i + c] + 1.0 / 3.0 + 1e-9 * c;
            img0[3 * i + c] = 0;
            img1[3 * i + c] = (i == 2 && c == 1) ? -1 : (i == 3 && c == 0 ? 2 : 0);
        }
    }
}

static int copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    if (!a || !b) {
        if (a) fclose(a);
        if (b) fclose(b);
        return -1;
    }
    char buf[8192];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, a)) > 0) fwrite(buf, 1, k, b);
    fclose(a);
    return fclose(b);
}

static int file_contains(const char *path, const char *s)
{
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    static char buf[1 << 16];
    size_t k = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[k] = '\0';
    return strstr(buf, s) != NULL;
}

static int have_cmd(const char *cmd)
{
    char line[256];
    snprintf(line, sizeof line, "command -v %s >/dev/null 2>&1", cmd);
    return system(line) == 0;
}

static void test_roundtrip(void)
{
    tsim_err e;
    const char *path = tmp("run.h5");
    tsim_h5 *h = tsim_h5_create(path, 0, "9.9.9-test", &e);
    CHECK(h != NULL, "create a new file");
    if (!h) {
        printf("# %s\n", e.msg);
        return;
    }
    CHECK(tsim_h5_param_num(h, "phi", 0.77, NULL, NULL) == TSIM_OK, "param_num phi");
    CHECK(tsim_h5_param_num(h, "types/A/E", 1e-3 / 3, "MPa", NULL) == TSIM_OK, "param_num nested key");
    CHECK(tsim_h5_param_int(h, "seed", 1234567890123LL, NULL, NULL) == TSIM_OK, "param_int seed");
    CHECK(tsim_h5_param_str(h, "integrator", "euler", NULL) == TSIM_OK, "param_str");
    CHECK(tsim_h5_param_num(h, "phi", 0.78, NULL, NULL) == TSIM_OK, "param_num replaces a key");
    CHECK(tsim_h5_param_num(h, "types/A", 1.0, NULL, NULL) == TSIM_EINVAL, "a parameter group cannot become a value");
    CHECK(tsim_h5_param_num(h, "types/A/E/x", 1.0, NULL, NULL) == TSIM_EINVAL, "a value cannot become a group");
    CHECK(tsim_h5_param_num(h, "bad key", 1.0, NULL, NULL) == TSIM_EINVAL, "key with a space rejected");
    CHECK(tsim_h5_param_num(h, "../x", 1.0, NULL, NULL) == TSIM_EINVAL, "key with .. rejected");
    CHECK(tsim_h5_param_num(h, "x", 1.0, "µm", NULL) == TSIM_EINVAL, "non-ASCII unit rejected");
    CHECK(strstr(tsim_h5_error(h)->msg, "\"um\"") != NULL, "unit message says how to write µm");

    CHECK(tsim_h5_particles(h, N, spe, rad, 79.0, 2, names2, NULL) == TSIM_OK, "particles");
    CHECK(tsim_h5_particles(h, N, spe, rad, 79.0, 2, names2, NULL) == TSIM_EINVAL, "particles only once");
    CHECK(tsim_h5_frame(h, 0, 0.0, N, pos0, img0, 79.0, 0.0, 0.0, NULL) == TSIM_OK, "frame 0");
    CHECK(tsim_h5_frame(h, 10, 100.0, N, pos1, img1, 79.0, 79.0 * 1e-3 / 3, 1e-3 / 3, NULL) == TSIM_OK, "frame 1");
    CHECK(tsim_h5_frame(h, 20, 200.0, N - 1, pos1, img1, 79.0, 0, 0, NULL) == TSIM_EINVAL, "frame with another n rejected");
    CHECK(tsim_h5_frame(h, 20, 200.0, N, pos1, NULL, 79.0, 0, 0, NULL) == TSIM_EINVAL, "frame without image after frames with image rejected");
    CHECK(tsim_h5_frame(h, 20, 200.0, N, pos1, img1, -1.0, 0, 0, NULL) == TSIM_EINVAL, "negative box rejected");
    CHECK(tsim_h5_frame(h, 20, NAN, N, pos1, img1, 79.0, 0, 0, NULL) == TSIM_EINVAL, "NaN time rejected");
    CHECK(tsim_h5_nframes(h) == 2, "two frames counted");

    double s0 = -1.0 / 7, s1 = 2.0 / 7, v3[3] = {1.0 / 3, -2e5 / 3, 3e-7 / 7};
    CHECK(tsim_h5_series(h, "shear_stress", "Pa", 0, 0.0, &s0, 1, NULL) == TSIM_OK, "series sample 1");
    CHECK(tsim_h5_series(h, "shear_stress", "Pa", 10, 100.0, &s1, 1, NULL) == TSIM_OK, "series sample 2");
    CHECK(tsim_h5_series(h, "stress", "Pa", 10, 100.0, v3, 3, NULL) == TSIM_OK, "vector series");
    CHECK(tsim_h5_series(h, "stress", "Pa", 20, 200.0, v3, 2, NULL) == TSIM_EINVAL, "series ncomp mismatch rejected");
    CHECK(tsim_h5_series(h, "stress", "MPa", 20, 200.0, v3, 3, NULL) == TSIM_EINVAL, "series unit mismatch rejected");
    CHECK(tsim_h5_series(h, "a/b", "Pa", 20, 200.0, v3, 1, NULL) == TSIM_EINVAL, "series name with '/' rejected");

    double d2[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    long dims2[2] = {2, 3}, dims1[1] = {6};
    CHECK(tsim_h5_dataset(h, "/tsim/analysis/d2min", "um^2", d2, 2, dims2, NULL) == TSIM_OK, "dataset rank 2");
    CHECK(tsim_h5_dataset(h, "/tsim/analysis/d2min", "um^2", d2, 1, dims1, NULL) == TSIM_OK, "dataset replaced");
    CHECK(tsim_h5_dataset(h, "/particles/x", "um", d2, 1, dims1, NULL) == TSIM_EINVAL, "dataset outside /tsim rejected");
    CHECK(tsim_h5_flush(h, NULL) == TSIM_OK, "flush");

    /* the bytes on disk while the writer is open say incomplete */
    const char *snap = tmp("snapshot.h5");
    CHECK(copy_file(path, snap) == 0, "copy the open file");
    tsim_h5r *r = tsim_h5_open_read(snap, &e);
    CHECK(r != NULL, "open the copy of an open file");
    if (r) {
        tsim_h5r_info in;
        tsim_h5r_info_get(r, &in);
        CHECK(in.complete == 0, "complete = 0 before close");
        CHECK(in.nframes == 2, "flushed frames visible before close");
        tsim_h5r_close(r);
    } else {
        printf("# %s\n", e.msg);
    }
    CHECK(tsim_h5_close_e(h, 1, &e) == TSIM_OK, "close complete");

    r = tsim_h5_open_read(path, &e);
    CHECK(r != NULL, "open for reading");
    if (!r) {
        printf("# %s\n", e.msg);
        return;
    }
    tsim_h5r_info in;
    tsim_h5r_info_get(r, &in);
    CHECK(in.complete == 1, "complete = 1 after close(complete=1)");
    CHECK(in.nframes == 2 && in.n == N, "two frames of N cells");
    CHECK(in.has_image && in.has_particles && in.has_radius, "image, species, radius present");
    CHECK(strcmp(in.version, "9.9.9-test") == 0, "tsim version stored");
    CHECK(in.box_edge == 79.0, "box edge from particles()");

    double p[N * 3], L = 0, off = -1, g = -1, t = -1;
    int im[N * 3], sp[N];
    double rr[N];
    long st = -1;
    CHECK(tsim_h5r_frame(r, 0, p, im, &st, &t, &L, &off, &g, &e) == TSIM_OK, "read frame 0");
    CHECK(same_bits(p, pos0, sizeof p) && same_bits(im, img0, sizeof im) && st == 0 && t == 0 &&
              L == 79.0 && off == 0 && g == 0,
          "frame 0 bitwise equal");
    CHECK(tsim_h5r_frame(r, 1, p, im, &st, &t, &L, &off, &g, &e) == TSIM_OK, "read frame 1");
    double off1 = 79.0 * 1e-3 / 3, g1 = 1e-3 / 3;
    CHECK(same_bits(p, pos1, sizeof p) && same_bits(im, img1, sizeof im) && st == 10 && t == 100.0 &&
              L == 79.0 && same_bits(&off, &off1, 8) && same_bits(&g, &g1, 8),
          "frame 1 bitwise equal (positions, images, offset, strain)");
    CHECK(tsim_h5r_frame(r, 2, p, im, &st, &t, &L, &off, &g, &e) == TSIM_EINVAL, "frame 2 out of range");
    CHECK(tsim_h5r_particles(r, sp, rr, &e) == TSIM_OK && same_bits(sp, spe, sizeof sp) &&
              same_bits(rr, rad, sizeof rr),
          "species and radius bitwise equal");

    long ns = 0;
    int nc = 0;
    char unit[64];
    CHECK(tsim_h5r_series_info(r, "shear_stress", &ns, &nc, unit, sizeof unit, &e) == TSIM_OK && ns == 2 &&
              nc == 1 && strcmp(unit, "Pa") == 0,
          "series info: 2 samples, 1 component, Pa");
    long ss[2];
    double ts[2], vs[2];
    CHECK(tsim_h5r_series(r, "shear_stress", ss, ts, vs, &e) == TSIM_OK && ss[0] == 0 && ss[1] == 10 &&
              ts[1] == 100.0 && same_bits(&vs[0], &s0, 8) && same_bits(&vs[1], &s1, 8),
          "series values bitwise equal");
    double w3[3];
    CHECK(tsim_h5r_series_info(r, "stress", &ns, &nc, NULL, 0, &e) == TSIM_OK && ns == 1 && nc == 3 &&
              tsim_h5r_series(r, "stress", NULL, NULL, w3, &e) == TSIM_OK && same_bits(w3, v3, sizeof w3),
          "vector series bitwise equal");
    CHECK(tsim_h5r_series_info(r, "nope", &ns, &nc, NULL, 0, &e) == TSIM_EINVAL, "missing series reported");

    double v = 0, eA = 1e-3 / 3;
    CHECK(tsim_h5r_param_num(r, "phi", &v, unit, sizeof unit, &e) == TSIM_OK && v == 0.78 &&
              strcmp(unit, "1") == 0,
          "param phi replaced, dimensionless unit \"1\"");
    CHECK(tsim_h5r_param_num(r, "types/A/E", &v, unit, sizeof unit, &e) == TSIM_OK && same_bits(&v, &eA, 8) &&
              strcmp(unit, "MPa") == 0,
          "nested param with unit MPa");
    CHECK(tsim_h5r_param_num(r, "seed", &v, NULL, 0, &e) == TSIM_OK && v == 1234567890123.0, "int param");
    char sbuf[32];
    CHECK(tsim_h5r_param_str(r, "integrator", sbuf, sizeof sbuf, &e) == TSIM_OK && strcmp(sbuf, "euler") == 0,
          "string param");
    CHECK(tsim_h5r_param_str(r, "phi", sbuf, sizeof sbuf, &e) == TSIM_EINVAL, "number read as string rejected");
    tsim_h5r_close(r);

    /* the seed is stored exactly as an integer, the dataset replaced with rank 1 */
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    long long seed = 0;
    hid_t d = H5Dopen2(f, "/parameters/seed", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &seed);
    H5Dclose(d);
    CHECK(seed == 1234567890123LL, "int64 param exact");
    d = H5Dopen2(f, "/tsim/analysis/d2min", H5P_DEFAULT);
    hid_t s = H5Dget_space(d);
    hsize_t dd[2] = {0, 0};
    int rk = H5Sget_simple_extent_dims(s, dd, NULL);
    H5Sclose(s);
    H5Dclose(d);
    H5Fclose(f);
    CHECK(rk == 1 && dd[0] == 6, "replaced dataset has the new shape");

    if (have_cmd("h5dump")) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "h5dump -H '%s' >/dev/null 2>&1", path);
        CHECK(system(cmd) == 0, "h5dump -H reads the file");
    } else {
        printf("ok - h5dump -H reads the file # SKIP (required) no h5dump (hdf5-tools)\n");
    }
    if (access("scripts/check_h5md.py", R_OK) == 0 &&
        system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "/usr/bin/python3 scripts/check_h5md.py '%s'", path);
        CHECK(system(cmd) == 0, "scripts/check_h5md.py accepts the file");
        snprintf(cmd, sizeof cmd, "/usr/bin/python3 scripts/check_h5md.py '%s' >/dev/null", snap);
        CHECK(system(cmd) != 0, "scripts/check_h5md.py rejects the incomplete snapshot");
    } else {
        printf("ok - scripts/check_h5md.py accepts the file # skip no h5py or not run from the repo\n");
    }
}

static void test_exists_and_io(void)
{
    tsim_err e;
    const char *path = tmp("exists.h5");
    tsim_h5 *h = tsim_h5_create(path, 0, NULL, &e);
    CHECK(h != NULL, "create exists.h5");
    tsim_h5_close(h, 1);
    h = tsim_h5_create(path, 0, NULL, &e);
    CHECK(h == NULL && e.code == TSIM_EEXIST, "existing file without overwrite -> TSIM_EEXIST");
    CHECK(strstr(e.msg, path) && strstr(e.msg, "overwrite = true"), "EEXIST message names the path and overwrite = true");
    h = tsim_h5_create(path, 1, NULL, &e);
    CHECK(h != NULL, "overwrite = 1 replaces it");
    CHECK(tsim_h5_close(h, 0) == TSIM_OK, "close incomplete");
    tsim_h5r *r = tsim_h5_open_read(path, &e);
    tsim_h5r_info in = {0};
    tsim_h5r_info_get(r, &in);
    CHECK(r && in.complete == 0 && in.nframes == 0, "close(complete=0) leaves complete = 0");
    tsim_h5r_close(r);
    CHECK(tsim_h5_close(NULL, 1) == TSIM_OK, "close(NULL) is harmless");

    h = tsim_h5_create("/nonexistent-tsim-dir/x/run.h5", 1, NULL, &e);
    CHECK(h == NULL && e.code == TSIM_EIO, "unwritable path -> TSIM_EIO");
    CHECK(strstr(e.msg, "/nonexistent-tsim-dir/x/run.h5") != NULL, "EIO message names the path");
    printf("# %s\n", e.msg);
    h = tsim_h5_create(dir, 1, NULL, &e);
    CHECK(h == NULL && e.code == TSIM_EIO && strstr(e.msg, "directory"), "a directory -> TSIM_EIO");

    r = tsim_h5_open_read(tmp("missing.h5"), &e);
    CHECK(r == NULL && e.code == TSIM_EIO && strstr(e.msg, "missing.h5"), "reading a missing file -> TSIM_EIO");
    const char *txt = tmp("not.h5");
    FILE *f = fopen(txt, "w");
    fputs("hello\n", f);
    fclose(f);
    r = tsim_h5_open_read(txt, &e);
    CHECK(r == NULL && e.code == TSIM_EIO, "reading a non-HDF5 file -> TSIM_EIO");
    hid_t hf = H5Fcreate(tmp("plain.h5"), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(hf);
    r = tsim_h5_open_read(tmp("plain.h5"), &e);
    CHECK(r == NULL && e.code == TSIM_EIO && strstr(e.msg, "not a tsim file"), "an HDF5 file without /tsim is not a tsim file");
}

/* A writer killed after a flush: readable up to the flush, reported incomplete. */
static void test_killed_writer(void)
{
    const char *path = tmp("killed.h5");
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        tsim_err e;
        tsim_h5 *h = tsim_h5_create(path, 0, NULL, &e);
        if (!h) _exit(2);
        if (tsim_h5_particles(h, N, spe, rad, 79.0, 2, names2, NULL) || tsim_h5_frame(h, 0, 0, N, pos0, NULL, 79, 0, 0, NULL) ||
            tsim_h5_frame(h, 10, 100, N, pos1, NULL, 79, 0.5, 0.25, NULL))
            _exit(3);
        double s = 1.5;
        if (tsim_h5_series(h, "shear_stress", "Pa", 10, 100, &s, 1, NULL) || tsim_h5_flush(h, NULL)) _exit(4);
        /* more work after the flush, then die without closing */
        tsim_h5_frame(h, 20, 200, N, pos0, NULL, 79, 1.0, 0.5, NULL);
        _exit(0);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "child wrote and exited without closing");
    tsim_err e;
    tsim_h5r *r = tsim_h5_open_read(path, &e);
    CHECK(r != NULL, "file of a killed writer opens");
    if (!r) {
        printf("# %s\n", e.msg);
        return;
    }
    tsim_h5r_info in;
    tsim_h5r_info_get(r, &in);
    CHECK(in.complete == 0, "killed writer's file reported incomplete");
    CHECK(in.nframes >= 2, "frames up to the last flush readable");
    double p[N * 3], off = 0, g = 0;
    long st = -1;
    CHECK(tsim_h5r_frame(r, 1, p, NULL, &st, NULL, NULL, &off, &g, &e) == TSIM_OK && same_bits(p, pos1, sizeof p) &&
              st == 10 && off == 0.5 && g == 0.25,
          "flushed frame 1 bitwise equal");
    long ns = 0;
    double v = 0;
    CHECK(tsim_h5r_series_info(r, "shear_stress", &ns, NULL, NULL, 0, &e) == TSIM_OK && ns == 1 &&
              tsim_h5r_series(r, "shear_stress", NULL, NULL, &v, &e) == TSIM_OK && v == 1.5,
          "flushed series sample readable");
    tsim_h5r_close(r);
    if (access("scripts/check_h5md.py", R_OK) == 0 &&
        system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "/usr/bin/python3 scripts/check_h5md.py '%s' 2>&1 | grep -q incomplete", path);
        CHECK(system(cmd) == 0, "check_h5md.py reports the killed writer's file incomplete");
        snprintf(cmd, sizeof cmd, "/usr/bin/python3 scripts/check_h5md.py --allow-incomplete '%s' >/dev/null 2>&1", path);
        CHECK(system(cmd) == 0, "check_h5md.py --allow-incomplete accepts its structure");
    }
}

/* A write that fails (file size limit, like a full disk): met at the write that needs
 * the space, TSIM_EIO with the OS reason naming the file; later writes refused;
 * close(complete=1) refuses to mark the file complete; the process then exits
 * normally (HDF5's own exit handler once crashed on the file a failed close left
 * open); the file opens with every frame written before the failure. */
static void test_write_failure(void)
{
    const char *path = tmp("full.h5");
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        tsim_err e;
        tsim_h5 *h = tsim_h5_create(path, 0, NULL, &e);
        if (!h) _exit(10);
        struct rlimit rl = {600000, 600000};
        setrlimit(RLIMIT_FSIZE, &rl);
        enum { M = 4000 };
        static double big[M * 3];
        int rc = TSIM_OK, k = 0;
        for (; k < 100 && rc == TSIM_OK; k++) {
            rc = tsim_h5_frame(h, k, k, M, big, NULL, 79, 0, 0, NULL);
            if (rc == TSIM_OK) rc = tsim_h5_flush(h, NULL);
        }
        if (rc != TSIM_EIO) _exit(11);
        const char *msg = tsim_h5_error(h)->msg;
        if (!strstr(msg, path) || !strstr(msg, strerror(EFBIG)) || !strstr(msg, "tsim_h5_frame")) _exit(12);
        printf("# failed at frame %d: %s\n", k - 1, msg);
        fflush(stdout);
        if (tsim_h5_frame(h, k, k, M, big, NULL, 79, 0, 0, NULL) != TSIM_EIO) _exit(14);
        rc = tsim_h5_close_e(h, 1, &e);
        if (rc != TSIM_EIO) _exit(13);
        exit(0); /* through the exit handlers, HDF5's among them */
    }
    int status = 0;
    waitpid(pid, &status, 0);
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : 100 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    CHECK(code == 0, "write beyond the file size limit -> TSIM_EIO at that frame naming the file and the OS reason; "
                     "later writes refused; close(1) -> TSIM_EIO; a normal exit");
    if (code) printf("# child exit code %d\n", code);
    tsim_err e;
    tsim_h5r *r = tsim_h5_open_read(path, &e);
    CHECK(r != NULL, "the file of a failed write opens");
    if (r) {
        tsim_h5r_info in;
        tsim_h5r_info_get(r, &in);
        CHECK(in.complete == 0, "failed file is not marked complete");
        static double p[4000 * 3];
        long step = -1;
        int ok = in.nframes >= 2 && in.n == 4000 &&
                 tsim_h5r_frame(r, in.nframes - 1, p, NULL, &step, NULL, NULL, NULL, NULL, &e) == TSIM_OK;
        printf("# %ld frames kept (frames of 96 kB beside the series' 64 kB chunks under a 600 kB limit)\n", in.nframes);
        CHECK(ok && step == in.nframes - 1, "the frames written before the failure are kept and readable");
        tsim_h5r_close(r);
    }
}

static void test_frames_export(void)
{
    tsim_err e;
    const char *x = tmp("f.xyz"), *d = tmp("f.dump");
    double L = 10.0, off = 7.0; /* tilt wraps to -3 */
    CHECK(tsim_write_xyz(x, 0, 5, 50.0, N, pos0, spe, rad, names2, 2, L, off, NULL, &e) == TSIM_OK, "write xyz");
    CHECK(tsim_write_xyz(x, 1, 6, 60.0, N, pos1, spe, rad, names2, 2, L, off, "prep \"a\"\nb", &e) == TSIM_OK, "append xyz");
    CHECK(file_contains(x, " tsim_info=\"prep 'a' b\"\n"), "xyz info key, quotes and newlines made safe");
    CHECK(file_contains(x, "Lattice=\"10 0 0 -3 10 0 0 0 10\""), "xyz Lattice with wrapped tilt");
    CHECK(file_contains(x, "Properties=type:S:1:pos:R:3:radius:R:1:type_id:I:1"), "xyz Properties");
    CHECK(file_contains(x, "\nnormal ") && file_contains(x, "\nstiff ") && file_contains(x, " 1\n"),
          "xyz type column holds the names, type_id the 0-based species");
    CHECK(file_contains(x, "Step=6"), "xyz second frame appended");
    FILE *f = fopen(x, "r");
    int lines = 0, c;
    while (f && (c = fgetc(f)) != EOF) lines += c == '\n';
    if (f) fclose(f);
    CHECK(lines == 2 * (N + 2), "xyz has two frames of N + 2 lines");
    CHECK(tsim_write_dump(d, 0, 5, 50.0, N, pos0, spe, rad, names2, 2, L, 2.0, NULL, &e) == TSIM_OK, "write dump");
    CHECK(file_contains(d, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 12 2\n0 10 0\n0 10 0\n"), "dump triclinic bounds");
    CHECK(file_contains(d, "ITEM: ATOMS id type x y z radius\n1 1 "), "dump atoms header, type = species + 1");
    CHECK(file_contains(d, "ITEM: UNITS\nlength:um time:s\nITEM: TIME\n50\nITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n"),
          "dump header as LAMMPS writes it: UNITS, TIME, then TIMESTEP with the step alone");
    CHECK(tsim_write_dump(d, 1, 6, 60.0, N, pos0, spe, rad, names2, 2, L, 2.0, NULL, &e) == TSIM_OK &&
              file_contains(d, "\nITEM: TIME\n60\nITEM: TIMESTEP\n6\n") && !file_contains(d, "\nITEM: UNITS"),
          "dump: ITEM: UNITS on the first frame only, ITEM: TIME on each");
    {
        /* (0.5, 9, 1) in L = 10 with tilt 2: x - 2*9/10 = -1.3 < 0, so the cell's copy is x + L */
        const double p1[3] = {0.5, 9.0, 1.0};
        CHECK(tsim_write_dump_ex(d, 0, 1, 1.0, 1, p1, NULL, NULL, NULL, 0, L, 2.0, NULL, 0, &e) == TSIM_OK &&
                  file_contains(d, "\n1 1 10.5 9 1\n"),
              "dump: a position left of the sheared cell is written shifted by L (inside the cell)");
        CHECK(tsim_write_dump_ex(d, 0, 1, 1.0, 1, p1, NULL, NULL, NULL, 0, L, 2.0, NULL,
                                 TSIM_TEXT_WRAP_BOX | TSIM_DUMP_PLAIN, &e) == TSIM_OK &&
                  file_contains(d, "\n1 1 0.5 9 1\n") && !file_contains(d, "ITEM: TIME\n") &&
                  file_contains(d, "ITEM: TIMESTEP\n1\n"),
              "dump: TSIM_TEXT_WRAP_BOX keeps the position, TSIM_DUMP_PLAIN has no UNITS/TIME");
        CHECK(tsim_write_xyz_ex(x, 0, 1, 1.0, 1, p1, NULL, NULL, NULL, 0, L, 2.0, NULL, 0, &e) == TSIM_OK &&
                  file_contains(x, "\ntype0 10.5 9 1 0\n"),
              "xyz: the same wrap into the sheared cell");
    }
    CHECK(tsim_write_dump(d, 0, 5, 50.0, N, pos0, NULL, NULL, NULL, 0, L, -2.0, NULL, &e) == TSIM_OK &&
              file_contains(d, "\n-2 10 -2\n") && file_contains(d, "ITEM: ATOMS id type x y z\n"),
          "dump negative tilt, no radius column");
    CHECK(tsim_write_xyz("/nonexistent-tsim-dir/f.xyz", 0, 0, 0, N, pos0, spe, rad, names2, 2, L, 0, NULL, &e) == TSIM_EIO &&
              strstr(e.msg, "/nonexistent-tsim-dir/f.xyz"),
          "xyz to an unwritable path -> TSIM_EIO naming it");
    CHECK(tsim_write_xyz(x, 0, 0, 0, N, pos0, spe, rad, names2, 2, 0.0, 0, NULL, &e) == TSIM_EINVAL, "xyz with box 0 rejected");
}

/* Layout 2: the sheared lattice as box/edges, images against it, shared step/time,
 * units module, ASCII attributes, species enumeration, author, XDMF sidecar. */
static void test_layout2(void)
{
    tsim_err e;
    const char *path = tmp("layout2.h5");
    tsim_h5 *h = tsim_h5_create(path, 0, "9.9.9-test", &e);
    CHECK(h != NULL, "layout 2: create");
    if (!h) return;
    CHECK(tsim_h5_author(h, "A. Author", "a@example.org", NULL) == TSIM_OK, "author set");
    const double L = 79.0, g = 1.7; /* offset = 0.7 L, tilt = -0.3 L, m = 2 */
    double off = fmod(g * L, L);
    CHECK(tsim_h5_particles(h, N, spe, rad, L, 2, names2, NULL) == TSIM_OK, "particles with names");
    CHECK(tsim_h5_frame(h, 7, 70.0, N, pos1, img1, L, off, g, NULL) == TSIM_OK, "frame at strain 1.7");
    CHECK(tsim_h5_param_num(h, "rate", 1e-4, "1/s", NULL) == TSIM_OK && tsim_h5_param_num(h, "mu", 0.045, "um/s^0.5", NULL) == TSIM_OK,
          "params with units to translate");
    CHECK(tsim_h5_close_e(h, 1, &e) == TSIM_OK, "close");

    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(f >= 0, "open with HDF5");
    if (f < 0) return;
    double ed[9], tilt = off - L;
    hid_t d = H5Dopen2(f, "/particles/cells/box/edges/value", H5P_DEFAULT);
    CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ed) >= 0, "read box/edges");
    H5Dclose(d);
    CHECK(ed[0] == L && ed[1] == 0 && ed[2] == 0 && ed[3] == tilt && ed[4] == L && ed[5] == 0 && ed[6] == 0 &&
              ed[7] == 0 && ed[8] == L,
          "box/edges = rows (L,0,0), (offset - L, L, 0), (0,0,L)");
    int im[N * 3];
    d = H5Dopen2(f, "/particles/cells/image/value", H5P_DEFAULT);
    CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, im) >= 0, "read image");
    H5Dclose(d);
    /* R = r + image.edges must be the engine's unwrapping x + n_x L + n_y g L, y + n_y L, z + n_z L */
    double worst = 0;
    for (int i = 0; i < N; i++) {
        const double *r = pos1 + 3 * i;
        const int *n = img1 + 3 * i, *s = im + 3 * i;
        double want[3] = {r[0] + n[0] * L + n[1] * g * L, r[1] + n[1] * L, r[2] + n[2] * L};
        for (int c = 0; c < 3; c++) {
            double got = r[c] + s[0] * ed[c] + s[1] * ed[3 + c] + s[2] * ed[6 + c];
            if (fabs(got - want[c]) > worst) worst = fabs(got - want[c]);
        }
    }
    CHECK(worst < 1e-12 * L, "H5MD unwrapping R = r + image.edges equals the engine's (strain 1.7)");
    CHECK(im[3 * 2] == img1[3 * 2] + 2 * img1[3 * 2 + 1], "stored x-image = n_x + m n_y with m = 2");
    H5O_info_t oi;
#if H5_VERSION_GE(1, 12, 0)
    herr_t st = H5Oget_info_by_name3(f, "/particles/cells/position/step", &oi, H5O_INFO_BASIC, H5P_DEFAULT);
#else
    herr_t st = H5Oget_info_by_name2(f, "/particles/cells/position/step", &oi, H5O_INFO_BASIC, H5P_DEFAULT);
#endif
    CHECK(st >= 0 && oi.rc == 3, "step: one dataset, three hard links (box/edges, position, image)");
    hid_t a = H5Aopen_by_name(f, "/h5md/modules/units", "system", H5P_DEFAULT, H5P_DEFAULT);
    hid_t at = a >= 0 ? H5Aget_type(a) : -1;
    CHECK(at >= 0 && H5Tis_variable_str(at) == 0 && H5Tget_cset(at) == H5T_CSET_ASCII,
          "units module present; its attribute a fixed-length ASCII string");
    if (at >= 0) H5Tclose(at);
    if (a >= 0) H5Aclose(a);
    d = H5Dopen2(f, "/particles/cells/species", H5P_DEFAULT);
    hid_t dt = H5Dget_type(d);
    char nm[32] = "";
    int v1 = 1;
    CHECK(H5Tget_class(dt) == H5T_ENUM && H5Tget_nmembers(dt) == 2 && H5Tenum_nameof(dt, &v1, nm, sizeof nm) >= 0 &&
              strcmp(nm, "stiff") == 0,
          "species is an enumeration carrying the names");
    H5Tclose(dt);
    H5Dclose(d);
    H5Fclose(f);

    tsim_h5r *r = tsim_h5_open_read(path, &e);
    CHECK(r != NULL, "reader opens layout 2");
    if (r) {
        tsim_h5r_info in;
        tsim_h5r_info_get(r, &in);
        double Lr, offr, gr;
        int back[N * 3];
        char name[32];
        CHECK(in.layout == 2 && in.ntypes == 2, "info: layout 2, 2 types");
        CHECK(tsim_h5r_frame(r, 0, NULL, back, NULL, NULL, &Lr, &offr, &gr, &e) == TSIM_OK &&
                  same_bits(back, img1, sizeof back) && Lr == L && offr == off && gr == g,
              "reader gives back the engine's images, L, offset, strain");
        CHECK(tsim_h5r_type_name(r, 1, name, sizeof name, &e) == TSIM_OK && strcmp(name, "stiff") == 0,
              "type name of species 1");
        char u[64];
        double v;
        CHECK(tsim_h5r_param_num(r, "rate", &v, u, sizeof u, &e) == TSIM_OK && strcmp(u, "s-1") == 0,
              "unit 1/s written as s-1");
        CHECK(tsim_h5r_param_num(r, "mu", &v, u, sizeof u, &e) == TSIM_OK && strcmp(u, "um/s^0.5") == 0,
              "a fractional power kept as tsim_unit");
        tsim_h5r_close(r);
    }
    char x[600];
    snprintf(x, sizeof x, "%s/layout2.xdmf", dir);
    CHECK(file_contains(x, "<DataItem Dimensions=\"5 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">layout2.h5:/tsim/xdmf/position/0</DataItem>") &&
              file_contains(x, "<Time Value=\"70\"/>"),
          "XDMF sidecar beside the file, relative path, the frame's time");

    /* tsim's reader on a file of layout 1 (written by the engine before layout 2) */
    r = tsim_h5_open_read("tests/fixtures/layout1.h5", &e);
    CHECK(r != NULL, "reader opens the layout-1 fixture");
    if (r) {
        tsim_h5r_info in;
        tsim_h5r_info_get(r, &in);
        int img[40 * 3];
        double Lr;
        char name[32];
        CHECK(in.layout == 1 && in.nframes == 4 && in.n == 40 && in.ntypes == 0, "layout-1: 4 frames, 40 cells");
        CHECK(tsim_h5r_frame(r, 3, NULL, img, NULL, NULL, &Lr, NULL, NULL, &e) == TSIM_OK && fabs(Lr - 28.0577656) < 1e-6,
              "layout-1 frame: L from the edges vector");
        /* h5dump -d /particles/cells/image/value -s "3,0,0" -c "1,4,3" tests/fixtures/layout1.h5 */
        static const int raw[12] = {0, 0, 0, 0, 0, -1, 1, 0, 0, 0, 1, 0};
        CHECK(same_bits(img, raw, sizeof raw), "layout-1 images as stored (engine counts)");
        CHECK(tsim_h5r_type_name(r, 1, name, sizeof name, &e) == TSIM_OK && strcmp(name, "stiff") == 0,
              "layout-1 type name from /parameters/types/2/name");
        tsim_h5r_close(r);
    }
}

static void test_units(void)
{
    static const char *const in[] = {"um", "1", "1/s", "um/s", "uN s/um^2", "um^2", "um+2 s-1", "Pa", "MPa", "60 s", NULL};
    static const char *const out[] = {"um", "1", "s-1", "um s-1", "uN s um-2", "um+2", "um+2 s-1", "Pa", "MPa", "60 s"};
    int good = 1;
    for (int i = 0; in[i]; i++) {
        char o[64];
        if (h5i_unit_canon(in[i], o, sizeof o) != 0 || strcmp(o, out[i]) != 0) {
            printf("# %s -> %s, want %s\n", in[i], o, out[i]);
            good = 0;
        }
    }
    CHECK(good, "unit strings translated into the units module's grammar");
    char o[64];
    CHECK(h5i_unit_canon("um/s^0.5", o, sizeof o) == -1 && h5i_unit_canon("a/b/c", o, sizeof o) == -1,
          "fractional powers and a/b/c refused");
}

static void rm_rf(const char *d)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", d);
    if (system(cmd) != 0) printf("# could not remove %s\n", d);
}

int main(void)
{
    const char *t = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/tsim_h5md_XXXXXX", t && *t ? t : "/tmp");
    if (!mkdtemp(dir)) {
        printf("not ok - mkdtemp %s\n", dir);
        return 1;
    }
    make_data();
    test_roundtrip();
    test_exists_and_io();
    test_killed_writer();
    test_write_failure();
    test_frames_export();
    test_layout2();
    test_units();
    if (check_failures_ == 0) rm_rf(dir);
    else printf("# files kept in %s\n", dir);
    CHECK_DONE();
}
