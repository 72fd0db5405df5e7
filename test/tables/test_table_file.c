/* Table container: header building, round trip, determinism, and one
 * corrupted file per loader check (right code, message names the file).
 * Byte offsets below are the documented ones (tables/FORMAT.md, "Container
 * layout"), so this test also pins the on-disk layout. */
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rsp/rsp_sha256.h"
#include "rsp/rsp_table_file.h"
#include "rsp_test.h"
#include "support/read_file.h"

/* Documented offsets (FORMAT.md). */
enum {
    O_MAGIC = 0, O_VERSION = 8, O_KIND = 12, O_MODEL = 16, O_RECSIZE = 48, O_NDIM = 52,
    O_NPARAMS = 56, O_RES0 = 60, O_RECCOUNT = 64, O_PAYOFF = 72, O_PAYSIZE = 80,
    O_RES1 = 88, O_PAYSHA = 96, O_HDRSHA = 128, O_DIMS = 160, DIMSZ = 48, D_MIN = 16,
    D_STEP = 24, D_COUNT = 32, D_PERIODIC = 36, D_PAD = 40, O_PARAMS = 448, PARSZ = 24,
    P_VALUE = 16, O_TAIL = 1600, HDR = 2048
};

static char g_dir[64];
static char g_path[128];    /* the good table */
static char g_bad[128];     /* scratch for corrupted copies */
static uint8_t g_model[32];
static uint8_t g_payload[40 * 8];
static uint8_t *g_file;     /* bytes of the good table */
static size_t g_size;

static void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static void put64(uint8_t *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static void putf(uint8_t *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put64(p, v);
}

static int write_bytes(const char *path, const uint8_t *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t w = fwrite(data, 1, n, f);
    return (fclose(f) == 0 && w == n) ? 0 : -1;
}

/* The standard good header: 2 dims (5 x 8 = 40 records of 8 bytes), 2 params. */
static void good_header(rsp_table_header_t *h)
{
    rsp_err_t err;
    rsp_table_header_init(h, RSP_TABLE_KIND_IK, g_model, 8);
    CHECK_EQ_INT(rsp_table_header_add_dim(h, "x", -1.0, 0.5, 5, 0, &err), RSP_OK);
    CHECK_EQ_INT(rsp_table_header_add_dim(h, "yaw", 0.0, M_PI / 4, 8, 1, &err), RSP_OK);
    CHECK_EQ_INT(rsp_table_header_add_param(h, "l1", 0.2, &err), RSP_OK);
    CHECK_EQ_INT(rsp_table_header_add_param(h, "tol", 1e-9, &err), RSP_OK);
}

/* Recompute the header checksum (and optionally the payload one) of a patched
 * copy so the loader gets past those checks to the one under test. */
static void reseal(uint8_t *buf, size_t size, int payload_too)
{
    if (payload_too && size >= HDR)
        rsp_sha256(buf + HDR, size - HDR, buf + O_PAYSHA);
    memset(buf + O_HDRSHA, 0, 32);
    uint8_t d[32];
    rsp_sha256(buf, HDR, d);
    memcpy(buf + O_HDRSHA, d, 32);
}

/* Write buf as a file and open it both from disk and from memory; both must
 * fail with `code`, and the messages must name the file and contain `what`. */
static void expect_fail_ex(const uint8_t *buf, size_t size, uint32_t kind,
                           const uint8_t *model, int code, const char *what, int line)
{
    rsp_err_t err;
    rsp_table_t *t = (rsp_table_t *)&err; /* must be reset to NULL on failure */
    CHECK(write_bytes(g_bad, buf, size) == 0);
    int rc = rsp_table_open(g_bad, kind, model, &t, &err);
    CHECK_MSG(rc == code, "line %d: open -> %d (%s), want %d", line, rc, err.message, code);
    CHECK_MSG((rc == RSP_OK) == (t != NULL), "line %d", line);
    CHECK_MSG(rc == RSP_OK || strstr(err.message, g_bad) != NULL, "line %d: '%s'", line,
              err.message);
    CHECK_MSG(rc == RSP_OK || strstr(err.message, what) != NULL,
              "line %d: '%s' lacks '%s'", line, err.message, what);
    if (rc == RSP_OK)
        rsp_table_close(t);

    t = (rsp_table_t *)&err;
    rc = rsp_table_open_mem(size ? buf : NULL, size, "memtable", kind, model, &t, &err);
    CHECK_MSG(rc == code, "line %d: open_mem -> %d (%s), want %d", line, rc, err.message,
              code);
    CHECK_MSG((rc == RSP_OK) == (t != NULL), "line %d", line);
    CHECK_MSG(rc == RSP_OK || strstr(err.message, "memtable") != NULL, "line %d: '%s'",
              line, err.message);
    if (rc == RSP_OK)
        rsp_table_close(t);
}
#define expect_fail(buf, size, code, what) \
    expect_fail_ex(buf, size, 0, NULL, code, what, __LINE__)

/* Patch a copy of the good file at offset, reseal, expect a format error. */
static void patch_fail_ex(size_t off, const void *bytes, size_t n, int code, const char *what,
                          int line)
{
    uint8_t *buf = malloc(g_size);
    memcpy(buf, g_file, g_size);
    memcpy(buf + off, bytes, n);
    reseal(buf, g_size, 0);
    expect_fail_ex(buf, g_size, 0, NULL, code, what, line);
    free(buf);
}
#define patch_fail(off, bytes, n, what) patch_fail_ex(off, bytes, n, RSP_EFORMAT, what, __LINE__)

static void patch_u32(size_t off, uint32_t v, const char *what, int line)
{
    uint8_t b[4];
    put32(b, v);
    patch_fail_ex(off, b, 4, RSP_EFORMAT, what, line);
}
static void patch_u64(size_t off, uint64_t v, const char *what, int line)
{
    uint8_t b[8];
    put64(b, v);
    patch_fail_ex(off, b, 8, RSP_EFORMAT, what, line);
}
static void patch_f64(size_t off, double v, const char *what, int line)
{
    uint8_t b[8];
    putf(b, v);
    patch_fail_ex(off, b, 8, RSP_EFORMAT, what, line);
}

static void test_builder(void)
{
    rsp_table_header_t h;
    rsp_err_t err;
    rsp_table_header_init(&h, RSP_TABLE_KIND_IK, g_model, 8);
    CHECK_EQ_INT(h.format_version, RSP_TABLE_FORMAT_VERSION);
    CHECK_EQ_INT(h.kind, RSP_TABLE_KIND_IK);
    CHECK_EQ_INT(h.record_size, 8);
    CHECK(memcmp(h.model_hash, g_model, 32) == 0);

    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "", 0, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, NULL, 0, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "sixteen_chars_xx", 0, 1, 1, 0, &err),
                 RSP_EINVAL);
    CHECK(strstr(err.message, "longer") != NULL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "has space", 0, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", NAN, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", INFINITY, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 0, 0, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 0, -1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 0, NAN, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 0, INFINITY, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 0, 1, 0, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "a", 1e308, 1e308, 3, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(h.ndim, 0); /* nothing was added by the rejected calls */
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "fifteen_chars_x", 0, 1, 1, 7, &err), RSP_OK);
    CHECK_EQ_INT(h.dims[0].periodic, 1); /* any non-zero int means periodic */
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "fifteen_chars_x", 0, 1, 1, 0, &err),
                 RSP_EINVAL);
    CHECK(strstr(err.message, "repeated") != NULL);
    const char *names[] = {"b", "c", "d", "e", "f"};
    for (int i = 0; i < 5; i++)
        CHECK_EQ_INT(rsp_table_header_add_dim(&h, names[i], 0, 1, 1, 0, &err), RSP_OK);
    CHECK_EQ_INT(rsp_table_header_add_dim(&h, "g", 0, 1, 1, 0, &err), RSP_EINVAL);
    CHECK_EQ_INT(h.ndim, RSP_TABLE_MAX_DIMS);

    CHECK_EQ_INT(rsp_table_header_add_param(&h, "", 1, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, NULL, 1, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "way_too_long_name", 1, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "p", NAN, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "p", -INFINITY, &err), RSP_EINVAL);
    CHECK_EQ_INT(h.nparams, 0);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "p", 1, &err), RSP_OK);
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "p", 2, &err), RSP_EINVAL);
    for (int i = 1; i < RSP_TABLE_MAX_PARAMS; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "p%d", i);
        CHECK_EQ_INT(rsp_table_header_add_param(&h, nm, i, &err), RSP_OK);
    }
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "one_more", 1, &err), RSP_EINVAL);
    CHECK_EQ_INT(h.nparams, RSP_TABLE_MAX_PARAMS);
    /* err may be NULL everywhere. */
    CHECK_EQ_INT(rsp_table_header_add_param(&h, "x", 1, NULL), RSP_EINVAL);
}

static void test_write_rejects(void)
{
    rsp_table_header_t h;
    rsp_err_t err;
    good_header(&h);
    CHECK_EQ_INT(rsp_table_write(g_bad, &h, g_payload, sizeof g_payload - 8, &err), RSP_EINVAL);
    CHECK(strstr(err.message, g_bad) != NULL);
    CHECK_EQ_INT(rsp_table_write(g_bad, &h, NULL, sizeof g_payload, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_write(NULL, &h, g_payload, sizeof g_payload, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_write(g_bad, NULL, g_payload, sizeof g_payload, &err), RSP_EINVAL);

    rsp_table_header_t b = h;
    b.record_size = 6;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, 40 * 6, &err), RSP_EINVAL);
    b = h;
    b.record_size = 0;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, 0, &err), RSP_EINVAL);
    b = h;
    b.ndim = 0;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, 8, &err), RSP_EINVAL);
    b = h;
    b.kind = 0;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, sizeof g_payload, &err), RSP_EINVAL);
    b = h;
    b.format_version = 2;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, sizeof g_payload, &err), RSP_EINVAL);
    b = h;
    b.dims[1].step = NAN; /* struct edited by hand, bypassing add_dim */
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, sizeof g_payload, &err), RSP_EINVAL);
    b = h;
    b.params[0] = INFINITY;
    CHECK_EQ_INT(rsp_table_write(g_bad, &b, g_payload, sizeof g_payload, &err), RSP_EINVAL);
    CHECK(access(g_bad, F_OK) != 0); /* nothing written on rejection */

    char nodir[192];
    snprintf(nodir, sizeof nodir, "%s/no/such/dir/t.rspt", g_dir);
    CHECK_EQ_INT(rsp_table_write(nodir, &h, g_payload, sizeof g_payload, &err), RSP_EIO);
    CHECK(strstr(err.message, nodir) != NULL);
}

static void test_round_trip(void)
{
    rsp_table_header_t h;
    rsp_err_t err;
    good_header(&h);
    h.record_count = 12345; /* derived fields are the writer's job */
    h.payload_size = 1;
    CHECK_EQ_INT(rsp_table_write(g_path, &h, g_payload, sizeof g_payload, &err), RSP_OK);
    struct stat st;
    CHECK(stat(g_path, &st) == 0 && st.st_size == HDR + (off_t)sizeof g_payload);
    CHECK((st.st_mode & 0777) == 0644);

    rsp_table_t *t = NULL;
    CHECK_EQ_INT(rsp_table_open(g_path, RSP_TABLE_KIND_IK, g_model, &t, &err), RSP_OK);
    if (!t) {
        fprintf(stderr, "open failed: %s\n", err.message);
        return;
    }
    const rsp_table_header_t *r = rsp_table_header(t);
    CHECK_EQ_INT(r->format_version, RSP_TABLE_FORMAT_VERSION);
    CHECK_EQ_INT(r->kind, RSP_TABLE_KIND_IK);
    CHECK(memcmp(r->model_hash, g_model, 32) == 0);
    CHECK_EQ_INT(r->record_size, 8);
    CHECK_EQ_INT(r->ndim, 2);
    CHECK(strcmp(r->dims[0].name, "x") == 0);
    CHECK(r->dims[0].min == -1.0 && r->dims[0].step == 0.5);
    CHECK_EQ_INT(r->dims[0].count, 5);
    CHECK_EQ_INT(r->dims[0].periodic, 0);
    CHECK(strcmp(r->dims[1].name, "yaw") == 0);
    CHECK(r->dims[1].min == 0.0 && r->dims[1].step == M_PI / 4);
    CHECK_EQ_INT(r->dims[1].count, 8);
    CHECK_EQ_INT(r->dims[1].periodic, 1);
    CHECK_EQ_INT(r->nparams, 2);
    CHECK(strcmp(r->param_names[0], "l1") == 0 && r->params[0] == 0.2);
    CHECK(strcmp(r->param_names[1], "tol") == 0 && r->params[1] == 1e-9);
    CHECK_EQ_INT(r->record_count, 40);
    CHECK_EQ_INT(r->payload_offset, HDR);
    CHECK_EQ_INT(r->payload_size, sizeof g_payload);
    uint8_t d[32];
    rsp_sha256(g_payload, sizeof g_payload, d);
    CHECK(memcmp(r->payload_sha256, d, 32) == 0);

    const uint8_t *p = rsp_table_payload(t);
    CHECK(memcmp(p, g_payload, sizeof g_payload) == 0);
    CHECK((uintptr_t)p % 64 == 0);
    CHECK(rsp_table_record(t, 0) == p);
    CHECK(rsp_table_record(t, 39) == p + 39 * 8);
    CHECK(rsp_table_record(t, 40) == NULL);
    CHECK(rsp_table_record(t, UINT64_MAX) == NULL);
    double v = 0;
    CHECK_EQ_INT(rsp_table_param(t, "tol", &v), RSP_OK);
    CHECK(v == 1e-9);
    CHECK_EQ_INT(rsp_table_param(t, "nope", &v), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_param(t, NULL, &v), RSP_EINVAL);

    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    CHECK(mem != NULL);
    if (mem) {
        rsp_table_print_header(t, g_path, mem);
        fclose(mem);
        char hex[65];
        rsp_hex(g_model, 32, hex);
        CHECK(strstr(text, g_path) != NULL);
        CHECK(strstr(text, hex) != NULL);
        CHECK(strstr(text, "kind: 1 (ik)") != NULL);
        CHECK(strstr(text, "record count: 40") != NULL);
        CHECK(strstr(text, "max=1 ") != NULL); /* -1 + 4 * 0.5 */
        CHECK(strstr(text, "periodic=yes") != NULL);
        CHECK(strstr(text, "tol=1.0000000000000001e-09") != NULL);
        rsp_hex(d, 32, hex);
        CHECK(strstr(text, hex) != NULL);
        free(text);
    }
    rsp_table_close(t);
    rsp_table_close(NULL);

    /* The same bytes through open_mem, with the expectations left out. */
    CHECK_EQ_INT(rsp_table_open_mem(g_file, g_size, "mem", 0, NULL, &t, &err), RSP_OK);
    if (t) {
        CHECK(rsp_table_payload(t) == g_file + HDR);
        CHECK_EQ_INT(rsp_table_header(t)->record_count, 40);
        rsp_table_close(t);
    }
}

static void test_determinism(void)
{
    rsp_table_header_t h;
    rsp_err_t err;
    char p2[160];
    snprintf(p2, sizeof p2, "%s/again.rspt", g_dir);
    /* Junk after the names' NULs, in unused slots and in derived fields must
     * not reach the file. */
    good_header(&h);
    memset(h.dims[0].name + 2, 0x55, RSP_TABLE_NAME_LEN - 2);
    memset(&h.dims[3], 0x77, sizeof h.dims[3]);
    memset(h.param_names[5], 'z', RSP_TABLE_NAME_LEN);
    h.params[9] = NAN;
    memset(h.header_sha256, 0xee, 32);
    memset(h.payload_sha256, 0xdd, 32);
    CHECK_EQ_INT(rsp_table_write(p2, &h, g_payload, sizeof g_payload, &err), RSP_OK);
    size_t n2 = 0;
    uint8_t *b2 = test_read_file(p2, &n2);
    CHECK(b2 && n2 == g_size && memcmp(b2, g_file, g_size) == 0);
    free(b2);
    /* Write the clean header twice more over the same path: still identical. */
    good_header(&h);
    CHECK_EQ_INT(rsp_table_write(p2, &h, g_payload, sizeof g_payload, &err), RSP_OK);
    b2 = test_read_file(p2, &n2);
    CHECK(b2 && n2 == g_size && memcmp(b2, g_file, g_size) == 0);
    free(b2);
    /* Every byte in the reserved/unused regions of the header is zero. */
    int zero = 1;
    for (size_t i = O_TAIL; i < HDR; i++)
        zero &= g_file[i] == 0;
    for (size_t i = O_DIMS + 2 * DIMSZ; i < O_PARAMS; i++)
        zero &= g_file[i] == 0;
    for (size_t i = O_PARAMS + 2 * PARSZ; i < O_TAIL; i++)
        zero &= g_file[i] == 0;
    CHECK(zero);
    CHECK(memcmp(g_file, "RSPTABLE", 8) == 0);
    CHECK(g_file[O_NDIM] == 2 && g_file[O_RECCOUNT] == 40 && g_file[O_PAYOFF + 1] == 8);
    unlink(p2);
}

static void test_corruption(void)
{
    uint8_t other_model[32];
    memcpy(other_model, g_model, 32);
    other_model[31] ^= 1;
    uint8_t *buf = malloc(g_size + 16);
    rsp_err_t err;
    rsp_table_t *t = NULL;

    /* Missing file. */
    char missing[160];
    snprintf(missing, sizeof missing, "%s/missing.rspt", g_dir);
    CHECK_EQ_INT(rsp_table_open(missing, 0, NULL, &t, &err), RSP_EIO);
    CHECK(t == NULL && strstr(err.message, missing) != NULL);
    /* A directory is not a table. */
    CHECK_EQ_INT(rsp_table_open(g_dir, 0, NULL, &t, &err), RSP_EIO);
    CHECK(strstr(err.message, g_dir) != NULL);

    /* Sanity: the unmodified copy opens through the same helper path. */
    memcpy(buf, g_file, g_size);
    expect_fail(buf, g_size, RSP_OK, "");

    /* Shorter than the header (including empty). */
    expect_fail(g_file, 0, RSP_EFORMAT, "truncated");
    expect_fail(g_file, 100, RSP_EFORMAT, "truncated");
    expect_fail(g_file, HDR - 1, RSP_EFORMAT, "truncated");
    /* Magic. */
    memcpy(buf, g_file, g_size);
    buf[3] ^= 0x20;
    expect_fail(buf, g_size, RSP_EFORMAT, "magic");
    /* Version (checked before the checksum: a future format may hash differently). */
    memcpy(buf, g_file, g_size);
    put32(buf + O_VERSION, 2);
    expect_fail(buf, g_size, RSP_EVERSION, "version 2");
    /* Header checksum: flip a parameter byte without resealing, and the checksum itself. */
    memcpy(buf, g_file, g_size);
    buf[O_PARAMS + P_VALUE + 3] ^= 1;
    expect_fail(buf, g_size, RSP_ECHECKSUM, "header checksum");
    memcpy(buf, g_file, g_size);
    buf[O_HDRSHA + 7] ^= 0x80;
    expect_fail(buf, g_size, RSP_ECHECKSUM, "header checksum");
    memcpy(buf, g_file, g_size);
    buf[HDR - 1] = 1; /* reserved tail is covered too */
    expect_fail(buf, g_size, RSP_ECHECKSUM, "header checksum");

    /* Kind / model expectations. */
    expect_fail_ex(g_file, g_size, RSP_TABLE_KIND_VI_POLICY, NULL, RSP_EFORMAT,
                   "kind 1 (ik), expected 3 (vi-policy)", __LINE__);
    expect_fail_ex(g_file, g_size, RSP_TABLE_KIND_IK, other_model, RSP_EMODEL, "model",
                   __LINE__);
    {
        char a[65], b[65], a16[17], b16[17];
        rsp_hex(g_model, 32, a);
        rsp_hex(other_model, 32, b);
        memcpy(a16, a, 16);
        a16[16] = 0;
        memcpy(b16, b, 16);
        b16[16] = 0;
        CHECK_EQ_INT(rsp_table_open(g_path, 0, other_model, &t, &err), RSP_EMODEL);
        CHECK(strstr(err.message, a16) != NULL && strstr(err.message, b16) != NULL);
        /* These differ only in the last byte, so the prefixes are equal; use a
         * hash that differs early to see both are printed distinctly. */
        other_model[0] ^= 0xff;
        rsp_hex(other_model, 32, b);
        memcpy(b16, b, 16);
        CHECK_EQ_INT(rsp_table_open(g_path, 0, other_model, &t, &err), RSP_EMODEL);
        CHECK(strstr(err.message, a16) != NULL && strstr(err.message, b16) != NULL);
        CHECK(strstr(err.message, g_path) != NULL);
        other_model[0] ^= 0xff;
    }
    /* Kind 0 in the file. */
    patch_u32(O_KIND, 0, "kind 0", __LINE__);

    /* Grid. */
    patch_u32(O_NDIM, 0, "dimensions", __LINE__);
    patch_u32(O_NDIM, 7, "dimensions", __LINE__);
    patch_u32(O_NDIM, 0xffffffffu, "dimensions", __LINE__);
    patch_u32(O_DIMS + D_COUNT, 0, "count 0", __LINE__);
    patch_f64(O_DIMS + D_STEP, 0.0, "step", __LINE__);
    patch_f64(O_DIMS + D_STEP, -0.5, "step", __LINE__);
    patch_f64(O_DIMS + D_STEP, NAN, "step", __LINE__);
    patch_f64(O_DIMS + D_STEP, INFINITY, "step", __LINE__);
    patch_f64(O_DIMS + DIMSZ + D_MIN, NAN, "min", __LINE__);
    patch_f64(O_DIMS + DIMSZ + D_MIN, -INFINITY, "min", __LINE__);
    patch_f64(O_DIMS + D_STEP, 1e308, "max overflows", __LINE__);
    patch_u32(O_DIMS + D_PERIODIC, 2, "periodic", __LINE__);
    patch_fail(O_DIMS, "\0", 1, "empty");
    patch_fail(O_DIMS, "0123456789abcdef", 16, "NUL-terminated");
    patch_fail(O_DIMS + DIMSZ, "x\0\0", 3, "repeated");
    patch_fail(O_DIMS, "\x01", 1, "non-printable");
    /* Parameters. */
    patch_u32(O_NPARAMS, 49, "parameters", __LINE__);
    patch_u32(O_NPARAMS, 0x80000000u, "parameters", __LINE__);
    patch_fail(O_PARAMS + PARSZ, "\0", 1, "empty");
    patch_fail(O_PARAMS + PARSZ, "0123456789abcdef", 16, "NUL-terminated");
    patch_fail(O_PARAMS + PARSZ, "l1\0", 3, "repeated");
    patch_f64(O_PARAMS + P_VALUE, NAN, "not finite", __LINE__);
    patch_f64(O_PARAMS + PARSZ + P_VALUE, INFINITY, "not finite", __LINE__);
    /* Sizes. */
    patch_u32(O_RECSIZE, 0, "record size", __LINE__);
    patch_u32(O_RECSIZE, 6, "record size", __LINE__);
    patch_u32(O_RECSIZE, 4, "payload size", __LINE__); /* 40 x 4 != 320 */
    patch_u64(O_RECCOUNT, 41, "record count", __LINE__);
    patch_u64(O_RECCOUNT, 0, "record count", __LINE__);
    patch_u64(O_PAYSIZE, 328, "payload size", __LINE__);
    patch_u64(O_PAYSIZE, UINT64_MAX, "payload size", __LINE__);
    patch_u64(O_PAYOFF, 4096, "payload offset", __LINE__);
    patch_u64(O_PAYOFF, 0, "payload offset", __LINE__);
    {
        /* Product of counts overflowing 64 bits: three dims of 2^32-1. */
        memcpy(buf, g_file, g_size);
        put32(buf + O_NDIM, 3);
        for (int i = 0; i < 3; i++)
            put32(buf + O_DIMS + i * DIMSZ + D_COUNT, 0xffffffffu);
        memcpy(buf + O_DIMS + 2 * DIMSZ, "z", 1);
        putf(buf + O_DIMS + 2 * DIMSZ + D_STEP, 1.0);
        reseal(buf, g_size, 0);
        expect_fail(buf, g_size, RSP_EFORMAT, "record count overflows");
        /* Count fits, count x record size does not. */
        memcpy(buf, g_file, g_size);
        put32(buf + O_DIMS + D_COUNT, 0xffffffffu);
        put32(buf + O_DIMS + DIMSZ + D_COUNT, 0xffffffffu);
        put64(buf + O_RECCOUNT, 0xffffffffull * 0xffffffffull);
        putf(buf + O_DIMS + D_STEP, 1e-300);
        putf(buf + O_DIMS + DIMSZ + D_STEP, 1e-300);
        reseal(buf, g_size, 0);
        expect_fail(buf, g_size, RSP_EFORMAT, "payload size overflows");
    }
    /* Non-zero reserved / unused bytes (resealed, so only canonicality catches them). */
    patch_fail(O_RES0, "\1", 1, "byte 60");
    patch_fail(O_RES1 + 7, "\1", 1, "byte 95");
    patch_fail(O_DIMS + D_PAD, "\1", 1, "byte 200");
    patch_fail(O_DIMS + 5, "\1", 1, "byte 165");               /* after "x\0" */
    patch_fail(O_DIMS + 2 * DIMSZ + D_COUNT, "\1", 1, "byte"); /* unused dim slot */
    patch_fail(O_PARAMS + 2 * PARSZ, "a", 1, "byte");          /* unused param slot */
    patch_fail(HDR - 1, "\1", 1, "byte 2047");

    /* File size vs payload size. */
    expect_fail(g_file, g_size - 1, RSP_EFORMAT, "truncated");
    expect_fail(g_file, HDR, RSP_EFORMAT, "truncated");
    memcpy(buf, g_file, g_size);
    buf[g_size] = 0;
    expect_fail(buf, g_size + 1, RSP_EFORMAT, "trailing bytes");
    memset(buf + g_size, 0, 16);
    expect_fail(buf, g_size + 16, RSP_EFORMAT, "16 trailing bytes");
    /* Payload checksum. */
    memcpy(buf, g_file, g_size);
    buf[g_size - 1] ^= 1;
    expect_fail(buf, g_size, RSP_ECHECKSUM, "payload checksum mismatch");
    memcpy(buf, g_file, g_size);
    buf[O_PAYSHA] ^= 1;
    reseal(buf, g_size, 0);
    expect_fail(buf, g_size, RSP_ECHECKSUM, "payload checksum mismatch");
    /* A patched payload with both checksums recomputed is, by design, valid. */
    memcpy(buf, g_file, g_size);
    buf[HDR + 5] ^= 1;
    reseal(buf, g_size, 1);
    expect_fail(buf, g_size, RSP_OK, "");

    /* Argument checks. */
    CHECK_EQ_INT(rsp_table_open_mem(NULL, 10, "n", 0, NULL, &t, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_open_mem(g_file, g_size, "n", 0, NULL, NULL, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_open(NULL, 0, NULL, &t, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_table_open_mem(g_file, 10, NULL, 0, NULL, &t, NULL), RSP_EFORMAT);
    free(buf);
    unlink(g_bad);
}

/* What was validated at open is what the table returns: the file rewritten
 * in place (same size, garbage payload and header), then truncated to 0
 * bytes and removed, leaves the loaded table's bytes as they were (a file
 * mapping would show the new bytes, then fault with SIGBUS). */
static void test_changed_after_open(void)
{
    char path[160];
    snprintf(path, sizeof path, "%s/changing.rspt", g_dir);
    CHECK_EQ_INT(write_bytes(path, g_file, g_size), 0);
    rsp_table_t *t = NULL;
    rsp_err_t err;
    CHECK_EQ_INT(rsp_table_open(path, RSP_TABLE_KIND_IK, g_model, &t, &err), RSP_OK);
    if (!t)
        return;
    uint8_t *garbage = malloc(g_size);
    CHECK(garbage != NULL);
    if (!garbage) {
        rsp_table_close(t);
        return;
    }
    for (size_t i = 0; i < g_size; i++)
        garbage[i] = (uint8_t)(0x5a ^ (i * 13));
    FILE *f = fopen(path, "r+b"); /* in place: same inode, no truncation */
    CHECK(f != NULL);
    if (f) {
        CHECK(fwrite(garbage, 1, g_size, f) == g_size);
        CHECK(fclose(f) == 0);
    }
    CHECK(memcmp(rsp_table_payload(t), g_payload, sizeof g_payload) == 0);
    CHECK(memcmp(rsp_table_record(t, 39), g_payload + 39 * 8, 8) == 0);
    CHECK_EQ_INT(rsp_table_header(t)->record_count, 40);
    CHECK(truncate(path, 0) == 0);
    CHECK(memcmp(rsp_table_payload(t), g_payload, sizeof g_payload) == 0);
    CHECK(unlink(path) == 0);
    CHECK(memcmp(rsp_table_record(t, 0), g_payload, 8) == 0);
    double v = 0;
    CHECK_EQ_INT(rsp_table_param(t, "l1", &v), RSP_OK);
    CHECK(v == 0.2);
    rsp_table_close(t);
    /* Opened again, the rewritten file is refused with its reason. */
    CHECK_EQ_INT(write_bytes(path, garbage, g_size), 0);
    CHECK_EQ_INT(rsp_table_open(path, RSP_TABLE_KIND_IK, g_model, &t, &err), RSP_EFORMAT);
    CHECK(t == NULL && strstr(err.message, "bad magic") && strstr(err.message, path));
    CHECK(unlink(path) == 0);
    free(garbage);
}

/* No temporary files may be left behind by the writer. */
static void test_no_leftovers(void)
{
    DIR *d = opendir(g_dir);
    CHECK(d != NULL);
    if (!d)
        return;
    struct dirent *e;
    int others = 0;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
            strcmp(e->d_name, "good.rspt")) {
            fprintf(stderr, "leftover: %s\n", e->d_name);
            others++;
        }
    }
    closedir(d);
    CHECK_EQ_INT(others, 0);
}

static void remove_dir(void)
{
    DIR *d = opendir(g_dir);
    if (d) {
        struct dirent *e;
        char p[512];
        while ((e = readdir(d)) != NULL) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            snprintf(p, sizeof p, "%s/%s", g_dir, e->d_name);
            unlink(p);
        }
        closedir(d);
    }
    CHECK(rmdir(g_dir) == 0);
}

int main(void)
{
    snprintf(g_dir, sizeof g_dir, "/tmp/rsp_test_XXXXXX");
    if (!mkdtemp(g_dir)) {
        perror("mkdtemp");
        return EXIT_FAILURE;
    }
    snprintf(g_path, sizeof g_path, "%s/good.rspt", g_dir);
    snprintf(g_bad, sizeof g_bad, "%s/bad.rspt", g_dir);
    for (int i = 0; i < 32; i++)
        g_model[i] = (uint8_t)(0xa0 + i);
    for (size_t i = 0; i < sizeof g_payload; i++)
        g_payload[i] = (uint8_t)(i * 7 + 3);

    test_builder();
    test_write_rejects();
    /* Writes the good table; then everything else works from its bytes. */
    {
        rsp_table_header_t h;
        rsp_err_t err;
        good_header(&h);
        CHECK_EQ_INT(rsp_table_write(g_path, &h, g_payload, sizeof g_payload, &err), RSP_OK);
        g_file = test_read_file(g_path, &g_size);
        CHECK(g_file != NULL && g_size == HDR + sizeof g_payload);
        if (!g_file) {
            remove_dir();
            return rsp_test_finish("test_table_file");
        }
    }
    test_round_trip();
    test_determinism();
    test_corruption();
    test_changed_after_open();
    test_no_leftovers();
    free(g_file);
    remove_dir();
    return rsp_test_finish("test_table_file");
}
