/* Helpers of the table fuzzers (fuzz_ik_table, fuzz_vi_table): turn fuzz
 * bytes into a container that passes every check of tables/FORMAT.md
 * ("Loader checks"), so that mutations reach the IK and VI loaders' own
 * semantic checks instead of stopping at a checksum; and hand it to the
 * path-based loaders through an in-memory file (memfd, /proc/self/fd).
 *
 * Byte offsets follow tables/FORMAT.md, "Container layout". */
#ifndef RSP_FUZZ_TABLES_H
#define RSP_FUZZ_TABLES_H

#define _GNU_SOURCE
#include "fuzz_util.h"
#include "rsp/rsp_sha256.h"
#include "rsp/rsp_table_file.h"

#include <sys/mman.h>
#include <unistd.h>

#define FT_OFF_KIND 12
#define FT_OFF_MODEL 16
#define FT_OFF_RECORD_SIZE 48
#define FT_OFF_NDIM 52
#define FT_OFF_NPARAMS 56
#define FT_OFF_RECORD_COUNT 64
#define FT_OFF_PAYLOAD_OFFSET 72
#define FT_OFF_PAYLOAD_SIZE 80
#define FT_OFF_PAYLOAD_SHA 96
#define FT_OFF_HEADER_SHA 128
#define FT_OFF_DIMS 160
#define FT_DIM_SIZE 48
#define FT_OFF_PARAMS 448
#define FT_PARAM_SIZE 24
#define FT_OFF_RESERVED_TAIL 1600
/* Larger payloads are not built: the loaders' checks are per record, and
 * a grid mutated to a large count would have its zero padding hashed twice
 * per run (at 1 MiB, hashing took a quarter of fuzz_ik_table's time). */
#define FT_MAX_PAYLOAD (1u << 16)

static inline uint32_t ft_get32(const uint8_t *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return v;
}
static inline void ft_put32(uint8_t *p, uint32_t v) { memcpy(p, &v, 4); }
static inline void ft_put64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }

/* A canonical container of the given kind and model hash from in[0..size):
 * the first 2048 bytes (zero-padded) are the header, whose dimensions and
 * parameters are kept, ndim and nparams brought into range, reserved bytes
 * and unused slots zeroed, record count and sizes recomputed; the rest of
 * the input is the payload, cut or zero-padded to the size the header
 * implies. Returns 0 and out filled (out->n bytes), or -1 when the payload
 * would exceed FT_MAX_PAYLOAD. */
static inline int ft_make_container(const uint8_t *in, size_t size, uint32_t kind, const uint8_t model[32],
                                    fuzz_buf_t *out)
{
    uint8_t h[RSP_TABLE_HEADER_SIZE];
    memset(h, 0, sizeof h);
    memcpy(h, in, size < sizeof h ? size : sizeof h);
    memcpy(h, RSP_TABLE_MAGIC, 8);
    ft_put32(h + 8, RSP_TABLE_FORMAT_VERSION);
    ft_put32(h + FT_OFF_KIND, kind);
    memcpy(h + FT_OFF_MODEL, model, 32);
    uint32_t ndim = ft_get32(h + FT_OFF_NDIM), np = ft_get32(h + FT_OFF_NPARAMS);
    if (ndim < 1 || ndim > RSP_TABLE_MAX_DIMS)
        ndim = 1 + ndim % RSP_TABLE_MAX_DIMS;
    if (np > RSP_TABLE_MAX_PARAMS)
        np %= RSP_TABLE_MAX_PARAMS + 1;
    ft_put32(h + FT_OFF_NDIM, ndim);
    ft_put32(h + FT_OFF_NPARAMS, np);
    memset(h + 60, 0, 4);
    memset(h + 88, 0, 8);
    memset(h + FT_OFF_PAYLOAD_SHA, 0, 64);
    uint64_t count = 1;
    for (uint32_t d = 0; d < RSP_TABLE_MAX_DIMS; d++) {
        uint8_t *s = h + FT_OFF_DIMS + d * FT_DIM_SIZE;
        if (d >= ndim) {
            memset(s, 0, FT_DIM_SIZE);
            continue;
        }
        memset(s + 40, 0, 8);
        const uint32_t c = ft_get32(s + 32);
        if (c > FT_MAX_PAYLOAD || count * c > FT_MAX_PAYLOAD)
            return -1;
        count *= c;
    }
    for (uint32_t i = np; i < RSP_TABLE_MAX_PARAMS; i++)
        memset(h + FT_OFF_PARAMS + i * FT_PARAM_SIZE, 0, FT_PARAM_SIZE);
    memset(h + FT_OFF_RESERVED_TAIL, 0, RSP_TABLE_HEADER_SIZE - FT_OFF_RESERVED_TAIL);
    const uint64_t rs = ft_get32(h + FT_OFF_RECORD_SIZE);
    if (rs > FT_MAX_PAYLOAD || count * rs > FT_MAX_PAYLOAD)
        return -1;
    const uint64_t psize = count * rs;
    ft_put64(h + FT_OFF_RECORD_COUNT, count);
    ft_put64(h + FT_OFF_PAYLOAD_OFFSET, RSP_TABLE_HEADER_SIZE);
    ft_put64(h + FT_OFF_PAYLOAD_SIZE, psize);
    out->n = 0;
    fuzz_buf_put(out, h, sizeof h);
    const size_t have = size > sizeof h ? size - sizeof h : 0, take = have < psize ? have : (size_t)psize;
    fuzz_buf_put(out, in + sizeof h, take);
    static const uint8_t zero[4096];
    for (size_t left = (size_t)psize - take; left > 0;) {
        const size_t k = left < sizeof zero ? left : sizeof zero;
        fuzz_buf_put(out, zero, k);
        left -= k;
    }
    rsp_sha256(out->p + sizeof h, (size_t)psize, out->p + FT_OFF_PAYLOAD_SHA);
    uint8_t d[32];
    rsp_sha256(out->p, sizeof h, d);
    memcpy(out->p + FT_OFF_HEADER_SHA, d, 32);
    return 0;
}

/* An in-memory file and the path that opens it. */
typedef struct ft_memfile {
    int fd;
    char path[64];
} ft_memfile_t;

static inline void ft_memfile_init(ft_memfile_t *f, const char *name)
{
    f->fd = memfd_create(name, MFD_CLOEXEC);
    if (f->fd < 0) {
        perror("fuzz: memfd_create");
        exit(1);
    }
    snprintf(f->path, sizeof f->path, "/proc/self/fd/%d", f->fd);
}

static inline void ft_memfile_set(ft_memfile_t *f, const void *data, size_t n)
{
    if (ftruncate(f->fd, 0) != 0 || pwrite(f->fd, data, n, 0) != (ssize_t)n)
        abort();
}

/* The bytes of a file (seed mode). */
static inline void ft_read_file(const char *path, fuzz_buf_t *out)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fuzz: cannot read %s\n", path);
        exit(1);
    }
    uint8_t buf[65536];
    size_t k;
    out->n = 0;
    while ((k = fread(buf, 1, sizeof buf, f)) > 0)
        fuzz_buf_put(out, buf, k);
    fclose(f);
}

#endif
