/* h5md_common — helpers shared by the H5MD writer (h5md_write.c) and reader
 * (h5md_read.c): HDF5 error capture, the one file-open routine, disk space reservation,
 * links, names, strings.
 * Declarations in h5md_impl.h. */
#define _GNU_SOURCE /* fallocate, FALLOC_FL_KEEP_SIZE (Linux) */
#include "h5md_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>

/* ------------------------------------------------------------------------------ */
/* HDF5 error helpers                                                               */


static herr_t walk_cb(unsigned n, const H5E_error2_t *d, void *data)
{
    char *buf = (char *)data;
    if (n == 0 && d && d->desc) { /* upward walk: n = 0 is the innermost error */
        const char *s = d->desc, *m = strstr(s, "error message = '");
        if (m) {
            m += strlen("error message = '");
            const char *q = strchr(m, '\'');
            size_t len = q ? (size_t)(q - m) : strlen(m);
            if (len > 255) len = 255;
            memcpy(buf, m, len);
            buf[len] = '\0';
        } else {
            snprintf(buf, 256, "%s", s);
        }
    }
    return 0;
}

/* The innermost message of the current HDF5 error stack ("" if none). buf: 256 chars. */
void h5i_reason(char *buf)
{
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_cb, buf);
    H5Eclear2(H5E_DEFAULT);
}

/* Every HDF5 API call clears the error stack, so helpers that clean up after a failure
 * save its reason first; h5fail uses it when the stack is empty by then. */
static _Thread_local char saved_reason[256];
void h5i_save_reason(void)
{
    char b[256];
    h5i_reason(b);
    if (b[0]) memcpy(saved_reason, b, sizeof b);
}
/* At every entry point: no automatic error printing, no stale saved reason. */
void h5i_quiet(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    saved_reason[0] = '\0';
}

void h5i_take_reason(char *buf)
{
    h5i_reason(buf);
    if (!buf[0] && saved_reason[0]) memcpy(buf, saved_reason, sizeof saved_reason);
    saved_reason[0] = '\0';
}


/* ------------------------------------------------------------------------------ */
/* types, links, names                                                              */

hid_t h5i_vlen_str_type(void)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0) return t;
    if (H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
        H5Tclose(t);
        return -1;
    }
    return t;
}

/* Does every component of the absolute path exist?  1 yes, 0 no. */
int h5i_path_exists(hid_t file, const char *path)
{
    char buf[512];
    size_t len = strlen(path);
    if (len >= sizeof buf) return 0;
    memcpy(buf, path, len + 1);
    for (size_t i = 1; i <= len; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            htri_t ex = H5Lexists(file, buf, H5P_DEFAULT);
            buf[i] = c;
            if (ex <= 0) {
                H5Eclear2(H5E_DEFAULT);
                return 0;
            }
        }
    }
    return 1;
}

/* Is the object at path (which exists) a group? */
int h5i_is_group(hid_t file, const char *path)
{
    H5O_info_t info;
#if H5_VERSION_GE(1, 12, 0)
    if (H5Oget_info_by_name3(file, path, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
#else
    if (H5Oget_info_by_name2(file, path, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
#endif
        H5Eclear2(H5E_DEFAULT);
        return 0;
    }
    return info.type == H5O_TYPE_GROUP;
}


/* ------------------------------------------------------------------------------ */
/* names and units                                                                  */

static int name_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '-' || c == '+';
}

/* A name of [A-Za-z0-9_.+-]+ components separated by single '/' (allow_slash), no
 * component "." or "..".  1 valid. */
int h5i_valid_key(const char *k, int allow_slash)
{
    if (!k || !*k || strlen(k) > 200) return 0;
    const char *c = k;
    while (*c) {
        const char *start = c;
        while (*c && *c != '/') {
            if (!name_char(*c)) return 0;
            c++;
        }
        size_t len = (size_t)(c - start);
        if (len == 0) return 0;
        if ((len == 1 && start[0] == '.') || (len == 2 && start[0] == '.' && start[1] == '.')) return 0;
        if (*c == '/') {
            if (!allow_slash) return 0;
            c++;
            if (!*c) return 0;
        }
    }
    return 1;
}


/* ------------------------------------------------------------------------------ */
/* opening a file                                                                   */

hid_t h5i_open_file(const char *path, int mode, char *why, int *err_no)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0) H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    hid_t pl = fapl >= 0 ? fapl : H5P_DEFAULT;
    errno = 0;
    hid_t f = mode == H5I_READ ? H5Fopen(path, H5F_ACC_RDONLY, pl)
                               : H5Fcreate(path, mode == H5I_CREATE_TRUNC ? H5F_ACC_TRUNC : H5F_ACC_EXCL,
                                           H5P_DEFAULT, pl);
    if (err_no) *err_no = errno;
    why[0] = '\0';
    if (f < 0) h5i_reason(why); /* before any other HDF5 call clears the stack */
    if (fapl >= 0) H5Pclose(fapl);
    return f;
}

/* ------------------------------------------------------------------------------ */
/* strings                                                                          */

int h5i_read_str(hid_t obj, int is_attr, char *buf, size_t len)
{
    if (buf && len) buf[0] = '\0';
    hid_t ft = is_attr ? H5Aget_type(obj) : H5Dget_type(obj);
    int rc = -1;
    if (ft < 0 || H5Tget_class(ft) != H5T_STRING) goto out;
    if (H5Tis_variable_str(ft) > 0) {
        hid_t mt = H5Tcopy(ft); /* same character set as the file: no conversion */
        char *s = NULL;
        herr_t r = mt < 0 ? -1 : is_attr ? H5Aread(obj, mt, &s) : H5Dread(obj, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &s);
        if (r >= 0 && s) {
            if (buf && len) snprintf(buf, len, "%s", s);
            H5free_memory(s);
            rc = 0;
        }
        if (mt >= 0) H5Tclose(mt);
    } else {
        size_t sz = H5Tget_size(ft);
        char *s = calloc(1, sz + 1);
        if (!s) { rc = H5I_NOMEM; goto out; }
        hid_t mt = H5Tcopy(ft);
        if (s && mt >= 0 && H5Tset_size(mt, sz + 1) >= 0 && H5Tset_strpad(mt, H5T_STR_NULLTERM) >= 0 &&
            (is_attr ? H5Aread(obj, mt, s) : H5Dread(obj, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s)) >= 0) {
            if (buf && len) snprintf(buf, len, "%s", s);
            rc = 0;
        }
        if (mt >= 0) H5Tclose(mt);
        free(s);
    }
out:
    if (ft >= 0) H5Tclose(ft);
    return rc;
}

/* ------------------------------------------------------------------------------ */
/* unit strings                                                                     */

/* One unit factor "sym", "sym^p", "sym+p", "sym-p" (p an integer), or a number. */
typedef struct { char sym[24]; int pow; } ufac;

int h5i_unit_canon(const char *in, char *out, size_t len)
{
    ufac f[16];
    int nf = 0, denom = 0;
    char num[32] = "";
    const char *c = in;
    if (!in || !*in || !out || len < 2) return -1;
    while (*c) {
        if (*c == ' ' || *c == '*' || *c == '.') { c++; continue; }
        if (*c == '/') {
            if (denom) return -1; /* a/b/c: ambiguous */
            denom = 1;
            c++;
            continue;
        }
        if ((*c >= '0' && *c <= '9')) { /* a numeric factor: only first, only in the numerator */
            const char *s = c;
            while ((*c >= '0' && *c <= '9') || *c == '.') c++;
            if (nf || num[0] || denom || (size_t)(c - s) >= sizeof num) return -1;
            memcpy(num, s, (size_t)(c - s));
            num[c - s] = '\0';
            continue;
        }
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z'))) return -1;
        const char *s = c;
        while ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z')) c++;
        size_t sl = (size_t)(c - s);
        if (sl >= sizeof f[0].sym) return -1;
        long p = 1;
        if (*c == '^' || *c == '+' || *c == '-') {
            if (*c == '^') c++;
            int neg = 0;
            if (*c == '+' || *c == '-') neg = *c++ == '-';
            if (!(*c >= '0' && *c <= '9')) return -1;
            p = 0;
            while (*c >= '0' && *c <= '9') { p = 10 * p + (*c - '0'); if (p > 99) return -1; c++; }
            if (*c == '.') return -1; /* fractional power: not in the grammar */
            if (neg) p = -p;
        }
        if (*c && *c != ' ' && *c != '*' && *c != '/' && *c != '.') return -1;
        if (denom) p = -p;
        int k;
        for (k = 0; k < nf; k++)
            if (strlen(f[k].sym) == sl && memcmp(f[k].sym, s, sl) == 0) break;
        if (k == nf) {
            if (nf == 16) return -1;
            memcpy(f[nf].sym, s, sl);
            f[nf].sym[sl] = '\0';
            f[nf++].pow = 0;
        }
        f[k].pow += (int)p;
    }
    size_t o = 0;
    out[0] = '\0';
    if (num[0] && !(strcmp(num, "1") == 0)) o += (size_t)snprintf(out + o, len - o, "%s", num);
    for (int k = 0; k < nf && o < len; k++) {
        if (f[k].pow == 0) continue;
        const char *sep = o ? " " : "";
        if (f[k].pow == 1) o += (size_t)snprintf(out + o, len - o, "%s%s", sep, f[k].sym);
        else o += (size_t)snprintf(out + o, len - o, "%s%s%+d", sep, f[k].sym, f[k].pow);
    }
    if (o >= len) return -1;
    if (!o) snprintf(out, len, "1");
    return 0;
}

/* ------------------------------------------------------------------------------ */
/* disk space                                                                       */

int h5i_reserve(int fd, long long from, long long to)
{
    struct rlimit rl; /* a file size limit (ulimit -f) is met like a full disk */
    if (getrlimit(RLIMIT_FSIZE, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && (unsigned long long)to > rl.rlim_cur)
        return EFBIG;
    if (fd < 0 || to <= from) return 0;
#if defined(__linux__) && defined(FALLOC_FL_KEEP_SIZE)
    if (fallocate(fd, FALLOC_FL_KEEP_SIZE, (off_t)from, (off_t)(to - from)) == 0) return 0;
    return errno ? errno : EIO;
#else
    return EOPNOTSUPP;
#endif
}

void h5i_release(int fd, long long to)
{
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0 || to <= (long long)st.st_size) return;
#if defined(__linux__) && defined(FALLOC_FL_PUNCH_HOLE)
    (void)!fallocate(fd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, st.st_size, (off_t)(to - st.st_size));
#endif
}
