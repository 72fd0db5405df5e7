/* The rsp table container: deterministic writer, validating loader.
 * The byte layout implemented here is specified in tables/FORMAT.md
 * ("Container layout"); keep the two in step. */
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rsp/rsp_sha256.h"

/* Header fields are serialised byte by byte, so the header is host-order
 * independent; doubles go through their binary64 bit pattern. Payload records
 * are written by their producers in host order, and the format says little
 * endian, so a big-endian host would silently produce foreign tables. */
_Static_assert(sizeof(double) == 8 && DBL_MANT_DIG == 53 && DBL_MAX_EXP == 1024 &&
                   FLT_RADIX == 2,
               "rsp tables need IEEE-754 binary64 doubles");
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
               "rsp table payloads are little endian; this host is not");
#define HOST_IS_LE() 1
#else
static int host_is_le(void)
{
    const uint16_t one = 1;
    uint8_t b;
    memcpy(&b, &one, 1);
    return b == 1;
}
#define HOST_IS_LE() host_is_le()
#endif

/* ---- byte layout (tables/FORMAT.md, "Container layout") ----------------- */
enum {
    OFF_MAGIC = 0,            /* 8  "RSPTABLE" */
    OFF_VERSION = 8,          /* u32 */
    OFF_KIND = 12,            /* u32 */
    OFF_MODEL_HASH = 16,      /* 32 bytes */
    OFF_RECORD_SIZE = 48,     /* u32 */
    OFF_NDIM = 52,            /* u32 */
    OFF_NPARAMS = 56,         /* u32 */
    /* 60..63 reserved, zero */
    OFF_RECORD_COUNT = 64,    /* u64 */
    OFF_PAYLOAD_OFFSET = 72,  /* u64 */
    OFF_PAYLOAD_SIZE = 80,    /* u64 */
    /* 88..95 reserved, zero */
    OFF_PAYLOAD_SHA = 96,     /* 32 bytes */
    OFF_HEADER_SHA = 128,     /* 32 bytes */
    OFF_DIMS = 160,           /* RSP_TABLE_MAX_DIMS x DIM_SIZE */
    DIM_SIZE = 48,            /* name[16] min f64 step f64 count u32 periodic u32 pad[8] */
    DIM_NAME = 0,
    DIM_MIN = 16,
    DIM_STEP = 24,
    DIM_COUNT = 32,
    DIM_PERIODIC = 36,
    OFF_PARAMS = OFF_DIMS + RSP_TABLE_MAX_DIMS * DIM_SIZE, /* 448 */
    PARAM_SIZE = 24,          /* name[16] value f64 */
    PARAM_NAME = 0,
    PARAM_VALUE = 16,
    OFF_HEADER_END = OFF_PARAMS + RSP_TABLE_MAX_PARAMS * PARAM_SIZE /* 1600; rest zero */
};
_Static_assert(OFF_PARAMS == 448 && OFF_HEADER_END == 1600, "layout drifted from FORMAT.md");
_Static_assert(OFF_HEADER_END <= RSP_TABLE_HEADER_SIZE, "header overflow");
_Static_assert(RSP_TABLE_HEADER_SIZE % 64 == 0, "payload must stay 64-byte aligned");

struct rsp_table {
    rsp_table_header_t hdr; /* parsed copy: cheap rsp_table_header() */
    const uint8_t *data;    /* whole file (private copy or caller buffer) */
    size_t size;
    void *owned;            /* rsp_table_open's private copy (anonymous pages), else NULL */
    size_t owned_size;
};

/* Unaligned-safe little-endian accessors (memcpy-free byte shifts). */
static void put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static void put_u64(uint8_t *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static void put_f64(uint8_t *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put_u64(p, v);
}
static uint32_t get_u32(const uint8_t *p)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)p[i] << (8 * i);
    return v;
}
static uint64_t get_u64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v |= (uint64_t)p[i] << (8 * i);
    return v;
}
static double get_f64(const uint8_t *p)
{
    uint64_t v = get_u64(p);
    double d;
    memcpy(&d, &v, 8);
    return d;
}

static const char *kind_name(uint32_t kind)
{
    switch (kind) {
    case RSP_TABLE_KIND_IK: return "ik";
    case RSP_TABLE_KIND_VI_VALUE: return "vi-value";
    case RSP_TABLE_KIND_VI_POLICY: return "vi-policy";
    case RSP_TABLE_KIND_ZMP_SHAPES: return "zmp-shapes";
    default: return "unknown";
    }
}

/* Name rule: 1..15 printable ASCII characters other than space, NUL-terminated
 * within RSP_TABLE_NAME_LEN bytes. NULL if fine, else what is wrong. */
static const char *name_problem(const char *s)
{
    size_t n = 0;
    while (n < RSP_TABLE_NAME_LEN && s[n] != '\0')
        n++;
    if (n == RSP_TABLE_NAME_LEN)
        return "is not NUL-terminated within 16 bytes";
    if (n == 0)
        return "is empty";
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)s[i] < 0x21 || (unsigned char)s[i] > 0x7e)
            return "contains a space or non-printable character";
    return NULL;
}

/* Bounded copy of a (possibly unterminated) name for messages. */
static void name_for_msg(const char *s, char out[RSP_TABLE_NAME_LEN * 4 + 1])
{
    size_t o = 0;
    for (size_t i = 0; i < RSP_TABLE_NAME_LEN && s[i] != '\0'; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c >= 0x20 && c <= 0x7e && c != '\\') {
            out[o++] = (char)c;
        } else {
            static const char hx[] = "0123456789abcdef";
            out[o++] = '\\';
            out[o++] = 'x';
            out[o++] = hx[c >> 4];
            out[o++] = hx[c & 15];
        }
    }
    out[o] = '\0';
}

/* Semantic checks shared by the writer (code RSP_EINVAL: the caller's header)
 * and the loader (RSP_EFORMAT: the file's header). Also verifies the derived
 * fields record_count, payload_offset, payload_size. */
static int validate_header(const rsp_table_header_t *h, const char *name, int code,
                           rsp_err_t *err)
{
    char nm[RSP_TABLE_NAME_LEN * 4 + 1];
    if (h->kind == 0)
        return rsp_err_set(err, code, "%s: table kind 0 is invalid", name);
    if (h->record_size == 0 || h->record_size % 4 != 0)
        return rsp_err_set(err, code,
                           "%s: record size %u is not a positive multiple of 4", name,
                           h->record_size);
    if (h->ndim < 1 || h->ndim > RSP_TABLE_MAX_DIMS)
        return rsp_err_set(err, code, "%s: %u dimensions, must be 1..%d", name, h->ndim,
                           RSP_TABLE_MAX_DIMS);
    uint64_t count = 1;
    for (uint32_t i = 0; i < h->ndim; i++) {
        const rsp_table_dim_t *d = &h->dims[i];
        const char *why = name_problem(d->name);
        if (why)
            return rsp_err_set(err, code, "%s: dimension %u name %s", name, i, why);
        name_for_msg(d->name, nm);
        for (uint32_t j = 0; j < i; j++)
            if (strcmp(h->dims[j].name, d->name) == 0)
                return rsp_err_set(err, code, "%s: dimension name '%s' repeated", name, nm);
        if (d->count < 1)
            return rsp_err_set(err, code, "%s: dimension '%s' has count 0", name, nm);
        if (!isfinite(d->step) || !(d->step > 0))
            return rsp_err_set(err, code, "%s: dimension '%s' step %g is not finite and > 0",
                               name, nm, d->step);
        if (!isfinite(d->min))
            return rsp_err_set(err, code, "%s: dimension '%s' min %g is not finite", name,
                               nm, d->min);
        if (!isfinite(d->min + (double)(d->count - 1) * d->step))
            return rsp_err_set(err, code, "%s: dimension '%s' max overflows", name, nm);
        if (d->periodic > 1)
            return rsp_err_set(err, code, "%s: dimension '%s' periodic flag %u is not 0 or 1",
                               name, nm, d->periodic);
        if (count > UINT64_MAX / d->count)
            return rsp_err_set(err, code, "%s: record count overflows 64 bits", name);
        count *= d->count;
    }
    if (h->nparams > RSP_TABLE_MAX_PARAMS)
        return rsp_err_set(err, code, "%s: %u parameters, at most %d", name, h->nparams,
                           RSP_TABLE_MAX_PARAMS);
    for (uint32_t i = 0; i < h->nparams; i++) {
        const char *why = name_problem(h->param_names[i]);
        if (why)
            return rsp_err_set(err, code, "%s: parameter %u name %s", name, i, why);
        name_for_msg(h->param_names[i], nm);
        for (uint32_t j = 0; j < i; j++)
            if (strcmp(h->param_names[j], h->param_names[i]) == 0)
                return rsp_err_set(err, code, "%s: parameter name '%s' repeated", name, nm);
        if (!isfinite(h->params[i]))
            return rsp_err_set(err, code, "%s: parameter '%s' value is not finite", name, nm);
    }
    if (h->record_count != count)
        return rsp_err_set(err, code,
                           "%s: record count %llu != product of dimension counts %llu", name,
                           (unsigned long long)h->record_count, (unsigned long long)count);
    if (count > (UINT64_MAX - RSP_TABLE_HEADER_SIZE) / h->record_size)
        return rsp_err_set(err, code, "%s: payload size overflows 64 bits", name);
    uint64_t psize = count * h->record_size;
    if (h->payload_size != psize)
        return rsp_err_set(err, code,
                           "%s: payload size %llu != record count %llu x record size %u", name,
                           (unsigned long long)h->payload_size, (unsigned long long)count,
                           h->record_size);
    if (h->payload_offset != RSP_TABLE_HEADER_SIZE)
        return rsp_err_set(err, code, "%s: payload offset %llu, must be %u", name,
                           (unsigned long long)h->payload_offset, RSP_TABLE_HEADER_SIZE);
    return RSP_OK;
}

static void put_name(uint8_t *p, const char *s)
{
    /* Only up to the NUL: bytes after it in the caller's struct may be junk. */
    for (size_t i = 0; i < RSP_TABLE_NAME_LEN && s[i] != '\0'; i++)
        p[i] = (uint8_t)s[i];
}

/* Canonical serialisation of a validated header (ndim/nparams in range).
 * Every byte not written below stays zero, unused slots included. */
static void encode_header(const rsp_table_header_t *h, uint8_t out[RSP_TABLE_HEADER_SIZE])
{
    memset(out, 0, RSP_TABLE_HEADER_SIZE);
    memcpy(out + OFF_MAGIC, RSP_TABLE_MAGIC, 8);
    put_u32(out + OFF_VERSION, h->format_version);
    put_u32(out + OFF_KIND, h->kind);
    memcpy(out + OFF_MODEL_HASH, h->model_hash, 32);
    put_u32(out + OFF_RECORD_SIZE, h->record_size);
    put_u32(out + OFF_NDIM, h->ndim);
    put_u32(out + OFF_NPARAMS, h->nparams);
    put_u64(out + OFF_RECORD_COUNT, h->record_count);
    put_u64(out + OFF_PAYLOAD_OFFSET, h->payload_offset);
    put_u64(out + OFF_PAYLOAD_SIZE, h->payload_size);
    memcpy(out + OFF_PAYLOAD_SHA, h->payload_sha256, 32);
    memcpy(out + OFF_HEADER_SHA, h->header_sha256, 32);
    for (uint32_t i = 0; i < h->ndim; i++) {
        uint8_t *p = out + OFF_DIMS + i * DIM_SIZE;
        put_name(p + DIM_NAME, h->dims[i].name);
        put_f64(p + DIM_MIN, h->dims[i].min);
        put_f64(p + DIM_STEP, h->dims[i].step);
        put_u32(p + DIM_COUNT, h->dims[i].count);
        put_u32(p + DIM_PERIODIC, h->dims[i].periodic);
    }
    for (uint32_t i = 0; i < h->nparams; i++) {
        uint8_t *p = out + OFF_PARAMS + i * PARAM_SIZE;
        put_name(p + PARAM_NAME, h->param_names[i]);
        put_f64(p + PARAM_VALUE, h->params[i]);
    }
}

/* Inverse of encode_header for all slots (fixed offsets, so always in bounds). */
static void decode_header(const uint8_t in[RSP_TABLE_HEADER_SIZE], rsp_table_header_t *h)
{
    memset(h, 0, sizeof *h);
    h->format_version = get_u32(in + OFF_VERSION);
    h->kind = get_u32(in + OFF_KIND);
    memcpy(h->model_hash, in + OFF_MODEL_HASH, 32);
    h->record_size = get_u32(in + OFF_RECORD_SIZE);
    h->ndim = get_u32(in + OFF_NDIM);
    h->nparams = get_u32(in + OFF_NPARAMS);
    h->record_count = get_u64(in + OFF_RECORD_COUNT);
    h->payload_offset = get_u64(in + OFF_PAYLOAD_OFFSET);
    h->payload_size = get_u64(in + OFF_PAYLOAD_SIZE);
    memcpy(h->payload_sha256, in + OFF_PAYLOAD_SHA, 32);
    memcpy(h->header_sha256, in + OFF_HEADER_SHA, 32);
    for (int i = 0; i < RSP_TABLE_MAX_DIMS; i++) {
        const uint8_t *p = in + OFF_DIMS + i * DIM_SIZE;
        memcpy(h->dims[i].name, p + DIM_NAME, RSP_TABLE_NAME_LEN);
        h->dims[i].min = get_f64(p + DIM_MIN);
        h->dims[i].step = get_f64(p + DIM_STEP);
        h->dims[i].count = get_u32(p + DIM_COUNT);
        h->dims[i].periodic = get_u32(p + DIM_PERIODIC);
    }
    for (int i = 0; i < RSP_TABLE_MAX_PARAMS; i++) {
        const uint8_t *p = in + OFF_PARAMS + i * PARAM_SIZE;
        memcpy(h->param_names[i], p + PARAM_NAME, RSP_TABLE_NAME_LEN);
        h->params[i] = get_f64(p + PARAM_VALUE);
    }
}

/* SHA-256 of the header bytes with the header_sha256 field taken as zero. */
static void header_digest(const uint8_t hdr[RSP_TABLE_HEADER_SIZE], uint8_t digest[32])
{
    static const uint8_t zero[32];
    rsp_sha256_t ctx;
    rsp_sha256_init(&ctx);
    rsp_sha256_update(&ctx, hdr, OFF_HEADER_SHA);
    rsp_sha256_update(&ctx, zero, 32);
    rsp_sha256_update(&ctx, hdr + OFF_HEADER_SHA + 32,
                      RSP_TABLE_HEADER_SIZE - OFF_HEADER_SHA - 32);
    rsp_sha256_final(&ctx, digest);
}

/* ---- header building ---------------------------------------------------- */

void rsp_table_header_init(rsp_table_header_t *hdr, uint32_t kind,
                           const uint8_t model_hash[32], uint32_t record_size)
{
    memset(hdr, 0, sizeof *hdr);
    hdr->format_version = RSP_TABLE_FORMAT_VERSION;
    hdr->kind = kind;
    if (model_hash)
        memcpy(hdr->model_hash, model_hash, 32);
    hdr->record_size = record_size;
    hdr->payload_offset = RSP_TABLE_HEADER_SIZE;
}

/* Copy a caller's C string name into a 16-byte slot, or say why it can't be. */
static int set_name(char slot[RSP_TABLE_NAME_LEN], const char *what, const char *s,
                    rsp_err_t *err)
{
    if (!s)
        return rsp_err_set(err, RSP_EINVAL, "%s name is NULL", what);
    size_t n = 0;
    while (n < RSP_TABLE_NAME_LEN && s[n] != '\0')
        n++;
    if (n == RSP_TABLE_NAME_LEN)
        return rsp_err_set(err, RSP_EINVAL, "%s name '%.16s...' is longer than %d characters",
                           what, s, RSP_TABLE_NAME_LEN - 1);
    char tmp[RSP_TABLE_NAME_LEN] = {0};
    memcpy(tmp, s, n);
    const char *why = name_problem(tmp);
    if (why) {
        char nm[RSP_TABLE_NAME_LEN * 4 + 1];
        name_for_msg(tmp, nm);
        return rsp_err_set(err, RSP_EINVAL, "%s name '%s' %s", what, nm, why);
    }
    memcpy(slot, tmp, RSP_TABLE_NAME_LEN);
    return RSP_OK;
}

int rsp_table_header_add_dim(rsp_table_header_t *hdr, const char *name, double min,
                             double step, uint32_t count, int periodic, rsp_err_t *err)
{
    if (!hdr)
        return rsp_err_set(err, RSP_EINVAL, "table header is NULL");
    if (hdr->ndim >= RSP_TABLE_MAX_DIMS)
        return rsp_err_set(err, RSP_EINVAL, "table already has %d dimensions (the maximum)",
                           RSP_TABLE_MAX_DIMS);
    rsp_table_dim_t d;
    memset(&d, 0, sizeof d);
    int rc = set_name(d.name, "dimension", name, err);
    if (rc)
        return rc;
    for (uint32_t j = 0; j < hdr->ndim; j++)
        if (strncmp(hdr->dims[j].name, d.name, RSP_TABLE_NAME_LEN) == 0)
            return rsp_err_set(err, RSP_EINVAL, "dimension name '%s' repeated", d.name);
    if (count < 1)
        return rsp_err_set(err, RSP_EINVAL, "dimension '%s': count must be >= 1", d.name);
    if (!isfinite(step) || !(step > 0))
        return rsp_err_set(err, RSP_EINVAL, "dimension '%s': step %g must be finite and > 0",
                           d.name, step);
    if (!isfinite(min))
        return rsp_err_set(err, RSP_EINVAL, "dimension '%s': min %g must be finite", d.name,
                           min);
    if (!isfinite(min + (double)(count - 1) * step))
        return rsp_err_set(err, RSP_EINVAL, "dimension '%s': max overflows", d.name);
    d.min = min;
    d.step = step;
    d.count = count;
    d.periodic = periodic ? 1u : 0u;
    hdr->dims[hdr->ndim++] = d;
    return RSP_OK;
}

int rsp_table_header_add_param(rsp_table_header_t *hdr, const char *name, double value,
                               rsp_err_t *err)
{
    if (!hdr)
        return rsp_err_set(err, RSP_EINVAL, "table header is NULL");
    if (hdr->nparams >= RSP_TABLE_MAX_PARAMS)
        return rsp_err_set(err, RSP_EINVAL, "table already has %d parameters (the maximum)",
                           RSP_TABLE_MAX_PARAMS);
    char slot[RSP_TABLE_NAME_LEN];
    int rc = set_name(slot, "parameter", name, err);
    if (rc)
        return rc;
    for (uint32_t j = 0; j < hdr->nparams; j++)
        if (strncmp(hdr->param_names[j], slot, RSP_TABLE_NAME_LEN) == 0)
            return rsp_err_set(err, RSP_EINVAL, "parameter name '%s' repeated", slot);
    if (!isfinite(value))
        return rsp_err_set(err, RSP_EINVAL, "parameter '%s': value must be finite", slot);
    memcpy(hdr->param_names[hdr->nparams], slot, RSP_TABLE_NAME_LEN);
    hdr->params[hdr->nparams++] = value;
    return RSP_OK;
}

/* ---- writing ------------------------------------------------------------ */

int rsp_table_write(const char *path, const rsp_table_header_t *hdr,
                    const void *payload, size_t payload_size, rsp_err_t *err)
{
    rsp_err_clear(err);
    if (!path || !*path)
        return rsp_err_set(err, RSP_EINVAL, "table path is NULL or empty");
    if (!hdr)
        return rsp_err_set(err, RSP_EINVAL, "%s: table header is NULL", path);
    if (!HOST_IS_LE())
        return rsp_err_set(err, RSP_EINVAL, "%s: cannot write tables on a big-endian host",
                           path);
    if (hdr->format_version != RSP_TABLE_FORMAT_VERSION)
        return rsp_err_set(err, RSP_EINVAL, "%s: header format version %u, expected %u "
                           "(use rsp_table_header_init)", path, hdr->format_version,
                           RSP_TABLE_FORMAT_VERSION);

    /* Derive the computed fields on a copy; the caller's values are ignored. */
    rsp_table_header_t h = *hdr;
    h.record_count = 1;
    if (h.ndim >= 1 && h.ndim <= RSP_TABLE_MAX_DIMS)
        for (uint32_t i = 0; i < h.ndim; i++) {
            if (h.dims[i].count && h.record_count > UINT64_MAX / h.dims[i].count)
                return rsp_err_set(err, RSP_EINVAL, "%s: record count overflows 64 bits",
                                   path);
            h.record_count *= h.dims[i].count;
        }
    h.payload_offset = RSP_TABLE_HEADER_SIZE;
    h.payload_size = h.record_size && h.record_count <= UINT64_MAX / h.record_size
                         ? h.record_count * h.record_size
                         : 0;
    int rc = validate_header(&h, path, RSP_EINVAL, err);
    if (rc)
        return rc;
    if ((uint64_t)payload_size != h.payload_size)
        return rsp_err_set(err, RSP_EINVAL,
                           "%s: payload is %zu bytes, header implies %llu (%llu records x %u)",
                           path, payload_size, (unsigned long long)h.payload_size,
                           (unsigned long long)h.record_count, h.record_size);
    if (!payload)
        return rsp_err_set(err, RSP_EINVAL, "%s: payload is NULL", path);

    rsp_sha256(payload, payload_size, h.payload_sha256);
    memset(h.header_sha256, 0, 32);
    uint8_t buf[RSP_TABLE_HEADER_SIZE];
    encode_header(&h, buf);
    header_digest(buf, h.header_sha256);
    memcpy(buf + OFF_HEADER_SHA, h.header_sha256, 32);

    rsp_atomic_file_t f;
    if ((rc = rsp_atomic_open(&f, path, err)))
        return rc;
    if ((rc = rsp_atomic_write(&f, buf, sizeof buf, err)) || (rc = rsp_atomic_write(&f, payload, payload_size, err))) {
        rsp_atomic_abort(&f, NULL);
        return rc;
    }
    return rsp_atomic_commit(&f, NULL, err);
}

/* ---- loading ------------------------------------------------------------ */

/* Validate data[0..size) as a table and fill *h. Checks run cheapest-first and
 * nothing in the file is trusted before it is checked. When size is below the
 * header size, data is not read (may be NULL). */
static int parse_table(const uint8_t *data, size_t size, const char *name,
                       uint32_t expected_kind, const uint8_t expected_model_hash[32],
                       rsp_table_header_t *h, rsp_err_t *err)
{
    if (!HOST_IS_LE())
        return rsp_err_set(err, RSP_EFORMAT, "%s: cannot read tables on a big-endian host",
                           name);
    if (size < RSP_TABLE_HEADER_SIZE)
        return rsp_err_set(err, RSP_EFORMAT,
                           "%s: truncated: %zu bytes, shorter than the %u-byte header", name,
                           size, RSP_TABLE_HEADER_SIZE);
    uint8_t raw[RSP_TABLE_HEADER_SIZE];
    memcpy(raw, data, sizeof raw);
    if (memcmp(raw + OFF_MAGIC, RSP_TABLE_MAGIC, 8) != 0)
        return rsp_err_set(err, RSP_EFORMAT, "%s: not an rsp table (bad magic)", name);
    uint32_t version = get_u32(raw + OFF_VERSION);
    if (version != RSP_TABLE_FORMAT_VERSION)
        return rsp_err_set(err, RSP_EVERSION,
                           "%s: table format version %u, this build reads version %u", name,
                           version, RSP_TABLE_FORMAT_VERSION);
    uint8_t digest[32];
    header_digest(raw, digest);
    if (memcmp(digest, raw + OFF_HEADER_SHA, 32) != 0)
        return rsp_err_set(err, RSP_ECHECKSUM, "%s: header checksum mismatch (file corrupted?)",
                           name);
    decode_header(raw, h);
    if (expected_kind != 0 && h->kind != expected_kind)
        return rsp_err_set(err, RSP_EFORMAT, "%s: table kind %u (%s), expected %u (%s)", name,
                           h->kind, kind_name(h->kind), expected_kind,
                           kind_name(expected_kind));
    if (expected_model_hash && memcmp(h->model_hash, expected_model_hash, 32) != 0) {
        char got[65], want[65];
        rsp_hex(h->model_hash, 32, got);
        rsp_hex(expected_model_hash, 32, want);
        return rsp_err_set(err, RSP_EMODEL,
                           "%s: built for robot model %.16s..., expected %.16s... "
                           "(regenerate the table)", name, got, want);
    }
    int rc = validate_header(h, name, RSP_EFORMAT, err);
    if (rc)
        return rc;
    /* Canonical form: re-encoding the parsed header must give the same bytes,
     * i.e. reserved bytes, unused slots and name tails are all zero. */
    uint8_t canon[RSP_TABLE_HEADER_SIZE];
    encode_header(h, canon);
    for (size_t i = 0; i < sizeof canon; i++)
        if (canon[i] != raw[i])
            return rsp_err_set(err, RSP_EFORMAT,
                               "%s: header byte %zu is not zero (reserved or unused field)",
                               name, i);
    uint64_t have = (uint64_t)(size - RSP_TABLE_HEADER_SIZE);
    if (have < h->payload_size)
        return rsp_err_set(err, RSP_EFORMAT,
                           "%s: truncated: payload has %llu of %llu bytes", name,
                           (unsigned long long)have, (unsigned long long)h->payload_size);
    if (have > h->payload_size)
        return rsp_err_set(err, RSP_EFORMAT, "%s: %llu trailing bytes after the payload",
                           name, (unsigned long long)(have - h->payload_size));
    rsp_sha256(data + RSP_TABLE_HEADER_SIZE, (size_t)h->payload_size, digest);
    if (memcmp(digest, h->payload_sha256, 32) != 0)
        return rsp_err_set(err, RSP_ECHECKSUM, "%s: payload checksum mismatch (file corrupted?)",
                           name);
    return RSP_OK;
}

int rsp_table_open_mem(const void *data, size_t size, const char *name,
                       uint32_t expected_kind, const uint8_t expected_model_hash[32],
                       rsp_table_t **out, rsp_err_t *err)
{
    rsp_err_clear(err);
    if (!name)
        name = "(memory)";
    if (!out)
        return rsp_err_set(err, RSP_EINVAL, "%s: output pointer is NULL", name);
    *out = NULL;
    if (!data && size > 0)
        return rsp_err_set(err, RSP_EINVAL, "%s: buffer is NULL", name);
    rsp_table_t *t = calloc(1, sizeof *t);
    if (!t)
        return rsp_err_set(err, RSP_ENOMEM, "%s: out of memory", name);
    int rc = parse_table(data, size, name, expected_kind, expected_model_hash, &t->hdr, err);
    if (rc) {
        free(t);
        return rc;
    }
    t->data = data;
    t->size = size;
    *out = t;
    return RSP_OK;
}

/* Whether the file behind fd still is the one fstat'ed before the read. */
static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
           a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec;
}

/* Read exactly size bytes of fd into buf, then check that the file ends
 * there and did not change while it was read: a table rewritten or
 * truncated under the reader is an error, never a mixed copy. */
static int read_whole(int fd, const char *path, const struct stat *before, uint8_t *buf, size_t size,
                      rsp_err_t *err)
{
    size_t got = 0;
    while (got < size) { /* each pass reads >= 1 byte or ends the loop */
        const ssize_t r = read(fd, buf + got, size - got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0)
            return rsp_err_set(err, RSP_EIO, "%s: read failed after %zu of %zu bytes: %s", path, got, size,
                               strerror(errno));
        if (r == 0)
            return rsp_err_set(err, RSP_EIO, "%s: changed while being read: ended after %zu of %zu bytes", path,
                               got, size);
        got += (size_t)r;
    }
    uint8_t extra;
    ssize_t r;
    do
        r = read(fd, &extra, 1);
    while (r < 0 && errno == EINTR);
    if (r < 0)
        return rsp_err_set(err, RSP_EIO, "%s: read failed at byte %zu: %s", path, size, strerror(errno));
    if (r > 0)
        return rsp_err_set(err, RSP_EIO, "%s: changed while being read: longer than its %zu bytes", path, size);
    struct stat after;
    if (fstat(fd, &after) != 0)
        return rsp_err_set(err, RSP_EIO, "%s: cannot stat: %s", path, strerror(errno));
    if (!same_file(before, &after))
        return rsp_err_set(err, RSP_EIO, "%s: changed while being read (size or modification time)", path);
    return RSP_OK;
}

/* The file is read into private anonymous pages and validated there: what
 * passed the checks is what the caller reads, whatever happens to the file
 * later (a file mapping would follow in-place rewrites and fault on
 * truncation). Anonymous pages, not malloc: page-aligned (so the payload is
 * 64-byte aligned as in the file) and returned to the system on close, so
 * tables opened only to be validated leave no resident memory behind. */
int rsp_table_open(const char *path, uint32_t expected_kind,
                   const uint8_t expected_model_hash[32], rsp_table_t **out,
                   rsp_err_t *err)
{
    rsp_err_clear(err);
    if (!path)
        return rsp_err_set(err, RSP_EINVAL, "table path is NULL");
    if (!out)
        return rsp_err_set(err, RSP_EINVAL, "%s: output pointer is NULL", path);
    *out = NULL;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return rsp_err_set(err, RSP_EIO, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int rc = rsp_err_set(err, RSP_EIO, "%s: cannot stat: %s", path, strerror(errno));
        close(fd);
        return rc;
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return rsp_err_set(err, RSP_EIO, "%s: not a regular file", path);
    }
    if ((uintmax_t)st.st_size > SIZE_MAX) {
        close(fd);
        return rsp_err_set(err, RSP_EFORMAT, "%s: too large to load", path);
    }
    const size_t size = (size_t)st.st_size;
    rsp_table_t *t = calloc(1, sizeof *t);
    const size_t alloc = size ? size : 1; /* mmap refuses length 0 */
    void *buf = t ? mmap(NULL, alloc, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0) : MAP_FAILED;
    if (buf == MAP_FAILED) {
        free(t);
        close(fd);
        return rsp_err_set(err, RSP_ENOMEM, "%s: out of memory for %zu bytes", path, size);
    }
    int rc = read_whole(fd, path, &st, buf, size, err);
    /* A failed close of a read-only fd loses nothing, but report it rather
     * than ignore it. */
    if (close(fd) != 0 && !rc)
        rc = rsp_err_set(err, RSP_EIO, "%s: close failed: %s", path, strerror(errno));
    if (!rc)
        rc = parse_table(buf, size, path, expected_kind, expected_model_hash, &t->hdr, err);
    if (rc) {
        munmap(buf, alloc);
        free(t);
        return rc;
    }
    /* Read-only from here: a stray write through a cast faults at once
     * instead of corrupting a validated table. */
    if (mprotect(buf, alloc, PROT_READ) != 0) {
        rc = rsp_err_set(err, RSP_EIO, "%s: mprotect failed: %s", path, strerror(errno));
        munmap(buf, alloc);
        free(t);
        return rc;
    }
    t->data = buf;
    t->size = size;
    t->owned = buf;
    t->owned_size = alloc;
    *out = t;
    return RSP_OK;
}

void rsp_table_close(rsp_table_t *table)
{
    if (!table)
        return;
    if (table->owned)
        munmap(table->owned, table->owned_size); /* cannot fail for our own mapping */
    free(table);
}

const rsp_table_header_t *rsp_table_header(const rsp_table_t *table)
{
    return table ? &table->hdr : NULL;
}

const void *rsp_table_payload(const rsp_table_t *table)
{
    return table ? table->data + RSP_TABLE_HEADER_SIZE : NULL;
}

int rsp_table_param(const rsp_table_t *table, const char *name, double *value)
{
    if (!table || !name)
        return RSP_EINVAL;
    for (uint32_t i = 0; i < table->hdr.nparams; i++)
        if (strncmp(table->hdr.param_names[i], name, RSP_TABLE_NAME_LEN) == 0) {
            if (value)
                *value = table->hdr.params[i];
            return RSP_OK;
        }
    return RSP_EINVAL;
}

const void *rsp_table_record(const rsp_table_t *table, uint64_t flat_index)
{
    if (!table || flat_index >= table->hdr.record_count)
        return NULL;
    /* In range: flat_index * record_size < payload_size <= size (validated). */
    return table->data + RSP_TABLE_HEADER_SIZE + (size_t)flat_index * table->hdr.record_size;
}

void rsp_table_print_header(const rsp_table_t *table, const char *path, FILE *out)
{
    if (!table || !out)
        return;
    const rsp_table_header_t *h = &table->hdr;
    char hex[65];
    fprintf(out, "table: %s\n", path ? path : "(memory)");
    fprintf(out, "  format version: %u\n", h->format_version);
    fprintf(out, "  kind: %u (%s)\n", h->kind, kind_name(h->kind));
    rsp_hex(h->model_hash, 32, hex);
    fprintf(out, "  model hash: %s\n", hex);
    fprintf(out, "  record size: %u bytes\n", h->record_size);
    fprintf(out, "  record count: %llu\n", (unsigned long long)h->record_count);
    fprintf(out, "  payload size: %llu bytes at offset %llu\n",
            (unsigned long long)h->payload_size, (unsigned long long)h->payload_offset);
    rsp_hex(h->payload_sha256, 32, hex);
    fprintf(out, "  payload sha256: %s\n", hex);
    fprintf(out, "  dimensions: %u\n", h->ndim);
    for (uint32_t i = 0; i < h->ndim; i++) {
        const rsp_table_dim_t *d = &h->dims[i];
        fprintf(out, "    %-15s min=%.17g step=%.17g count=%u max=%.17g periodic=%s\n",
                d->name, d->min, d->step, d->count,
                d->min + (double)(d->count - 1) * d->step, d->periodic ? "yes" : "no");
    }
    fprintf(out, "  parameters: %u\n", h->nparams);
    for (uint32_t i = 0; i < h->nparams; i++)
        fprintf(out, "    %s=%.17g\n", h->param_names[i], h->params[i]);
}
