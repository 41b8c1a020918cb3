/* h5md_xdmf — the XDMF sidecar of an H5MD file (docs/output.md, "ParaView"): a temporal
 * collection of point sets, one per frame, each reading its frame's positions
 * (/tsim/xdmf/position/<k>, a virtual dataset made by h5md_write.c), the radius and the
 * species from the H5MD file.  Both of ParaView's XDMF readers (the legacy XDMF 2 and
 * Xdmf3) read it.
 *
 * The sidecar grows with the file: after every flush of the H5MD file that added
 * frames, the new frames' grids are written over the closing tags, followed by the
 * closing tags again, in one write at the old tail (so the file on disk is always a
 * whole document: a run killed at any point leaves a sidecar that opens every frame
 * that was flushed).  The first write creates it, exclusively unless overwrite was
 * given (the rule of every tsim output: an existing file is never replaced unasked).
 */
#define _XOPEN_SOURCE 700 /* realpath, fdopen */
#include "h5md_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char tail_text[] = "  </Grid>\n </Domain>\n</Xdmf>\n";

char *h5i_xdmf_path(const char *path)
{
    size_t n = strlen(path);
    char *x = malloc(n + 6);
    if (!x) return NULL;
    memcpy(x, path, n + 1);
    static const char *const ext[] = {".h5", ".hdf5", ".hdf", ".h5md", NULL};
    for (int i = 0; ext[i]; i++) {
        size_t k = strlen(ext[i]);
        if (n > k && strcmp(x + n - k, ext[i]) == 0 && x[n - k - 1] != '/') {
            x[n - k] = '\0';
            break;
        }
    }
    strcat(x, ".xdmf");
    return x;
}

/* XML-escape s into f. */
static void xml_put(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '&') fputs("&amp;", f);
        else if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '"') fputs("&quot;", f);
        else fputc(*s, f);
    }
}

static void put_item(FILE *f, const char *ref, const char *dims, const char *type, int prec, const char *ds)
{
    fprintf(f, "     <DataItem Dimensions=\"%s\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">", dims, type, prec);
    xml_put(f, ref);
    fprintf(f, ":%s</DataItem>\n", ds);
}

/* The grid of frame k. */
static void put_grid(FILE *f, const h5i_xdmf_frames *fr, const char *ref, long k)
{
    char dims[48], ds[64];
    fprintf(f, "   <Grid Name=\"frame%ld\" GridType=\"Uniform\">\n", k);
    fprintf(f, "    <Time Value=\"%.17g\"/>\n", fr->time[k]);
    fprintf(f, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%d\" NodesPerElement=\"1\"/>\n", fr->n);
    fprintf(f, "    <Geometry GeometryType=\"XYZ\">\n");
    snprintf(dims, sizeof dims, "%d 3", fr->n);
    snprintf(ds, sizeof ds, "/tsim/xdmf/position/%ld", k);
    put_item(f, ref, dims, "Float", 8, ds);
    fprintf(f, "    </Geometry>\n");
    snprintf(dims, sizeof dims, "%d", fr->n);
    if (fr->has_radius) {
        fprintf(f, "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n");
        put_item(f, ref, dims, "Float", 8, PARTICLES "/radius");
        fprintf(f, "    </Attribute>\n");
    }
    if (fr->has_species) {
        fprintf(f, "    <Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n");
        put_item(f, ref, dims, "Int", 4, PARTICLES "/species");
        fprintf(f, "    </Attribute>\n");
    }
    fprintf(f, "   </Grid>\n");
}

/* The H5MD file as the sidecar names it: beside it (relative) or absolute. */
static const char *file_ref(const char *path, int mode, char **abs)
{
    *abs = NULL;
    if (mode == TSIM_XDMF_ABSOLUTE) {
        *abs = realpath(path, NULL);
        return *abs ? *abs : path;
    }
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Open the sidecar: created (exclusively unless overwrite) for the first frames,
 * else opened for update at its tail. */
static FILE *open_sidecar(const char *x, const h5i_xdmf *st)
{
    if (st->written > 0) {
        FILE *f = fopen(x, "r+");
        if (f && fseek(f, st->tail, SEEK_SET) != 0) {
            fclose(f);
            return NULL;
        }
        return f;
    }
    int fd = open(x, O_WRONLY | O_CREAT | (st->overwrite ? O_TRUNC : O_EXCL), 0666);
    if (fd < 0) return NULL;
    FILE *f = fdopen(fd, "w");
    if (!f) close(fd);
    return f;
}

/* Frames [st->written, fr->nframes) into the sidecar of path; TSIM_OK or an error
 * (message in e, naming fn). */
int h5i_xdmf_sync(h5i_xdmf *st, const char *path, const h5i_xdmf_frames *fr, const char *fn, tsim_err *e)
{
    if (st->mode == TSIM_XDMF_NONE || fr->nframes <= st->written) return TSIM_OK;
    char *x = h5i_xdmf_path(path);
    if (!x) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    FILE *f = open_sidecar(x, st);
    if (!f) {
        int err_no = errno;
        int rc = err_no == EEXIST
                     ? tsim_err_set(e, TSIM_EEXIST, "%s: the XDMF sidecar '%s' exists (give overwrite = true to replace it)",
                                    fn, x)
                     : tsim_err_set(e, TSIM_EIO, "%s: cannot write the XDMF sidecar '%s': %s", fn, x, strerror(err_no));
        free(x);
        return rc;
    }
    char *abs;
    const char *ref = file_ref(path, st->mode, &abs);
    /* the whole piece in one buffer, so that it reaches the file in one write */
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    int rc = TSIM_OK;
    if (!m) rc = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    if (m) {
        if (st->written == 0) {
            fprintf(m, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<!-- tsim: the frames of ");
            xml_put(m, ref);
            fprintf(m, " (H5MD) for ParaView; positions in um, time in s -->\n<Xdmf Version=\"2.0\">\n <Domain>\n");
            fprintf(m, "  <Grid Name=\"cells\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        }
        for (long k = st->written; k < fr->nframes; k++) put_grid(m, fr, ref, k);
        fputs(tail_text, m);
        fclose(m);
        long at = st->written == 0 ? 0 : st->tail;
        setvbuf(f, NULL, _IONBF, 0); /* one write(2) of the piece */
        int bad = fwrite(buf, 1, len, f) != len;
        int err_no = errno;
        if (fclose(f) != 0 && !bad) {
            bad = 1;
            err_no = errno;
        }
        f = NULL;
        if (bad) rc = tsim_err_set(e, TSIM_EIO, "%s: writing the XDMF sidecar '%s' failed: %s", fn, x, strerror(err_no));
        else {
            st->tail = at + (long)(len - (sizeof tail_text - 1));
            st->written = fr->nframes;
        }
    }
    if (f) fclose(f);
    free(buf);
    free(abs);
    free(x);
    return rc;
}

int h5i_xdmf_drop_stale(const h5i_xdmf *st, const char *path)
{
    if (st->mode == TSIM_XDMF_NONE || st->written > 0 || !st->overwrite) return 0;
    char *x = h5i_xdmf_path(path);
    if (!x) return -1;
    int rc = remove(x) == 0 || errno == ENOENT ? 0 : -1;
    free(x);
    return rc;
}
