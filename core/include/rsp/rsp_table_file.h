/* The rsp table container: one versioned, checksummed file per
 * precomputed table (IK lookup tables, crawl value-iteration tables).
 * The byte layout is specified in tables/FORMAT.md; this is its C API.
 *
 * A table is a dense grid of fixed-size records over up to RSP_TABLE_MAX_DIMS
 * dimensions (last dimension fastest), plus named generation parameters. The
 * header records the robot model hash so a table built for another model is
 * refused. Writing is deterministic: the same header and payload give the
 * same bytes (no timestamps, no padding garbage). */
#ifndef RSP_TABLE_FILE_H
#define RSP_TABLE_FILE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "rsp/rsp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_TABLE_MAGIC "RSPTABLE"   /* 8 bytes, no NUL in the file */
#define RSP_TABLE_FORMAT_VERSION 1u
#define RSP_TABLE_HEADER_SIZE 2048u  /* payload starts here (64-byte aligned) */
#define RSP_TABLE_MAX_DIMS 6
#define RSP_TABLE_MAX_PARAMS 48
#define RSP_TABLE_NAME_LEN 16        /* dimension / parameter names incl. NUL */

/* Kinds of table (the `kind` header field). */
enum {
    RSP_TABLE_KIND_IK = 1,        /* IK lookup table (rsp_ik_table.h) */
    RSP_TABLE_KIND_VI_VALUE = 2,  /* crawl value-iteration values (rsp_vi_table.h) */
    RSP_TABLE_KIND_VI_POLICY = 3, /* crawl value-iteration policy (rsp_vi_table.h) */
    RSP_TABLE_KIND_ZMP_SHAPES = 4 /* fastest two-at-a-time shapes (rsp_zmp_shape_table.h) */
};

typedef struct rsp_table_dim {
    char name[RSP_TABLE_NAME_LEN]; /* e.g. "x", "yaw"; NUL-terminated */
    double min;                    /* coordinate of index 0 (SI units) */
    double step;                   /* spacing, > 0 */
    uint32_t count;                /* number of grid points, >= 1 */
    uint32_t periodic;             /* 1: wraps (count*step is the period) */
} rsp_table_dim_t;

typedef struct rsp_table_header {
    uint32_t format_version;       /* RSP_TABLE_FORMAT_VERSION */
    uint32_t kind;                 /* RSP_TABLE_KIND_* */
    uint8_t model_hash[32];        /* rsp_model_hash() of the generating model */
    uint32_t record_size;          /* bytes per grid point, > 0, multiple of 4 */
    uint32_t ndim;                 /* 1..RSP_TABLE_MAX_DIMS */
    rsp_table_dim_t dims[RSP_TABLE_MAX_DIMS];
    uint32_t nparams;              /* 0..RSP_TABLE_MAX_PARAMS */
    char param_names[RSP_TABLE_MAX_PARAMS][RSP_TABLE_NAME_LEN];
    double params[RSP_TABLE_MAX_PARAMS];
    /* Filled in by the writer / checked by the loader: */
    uint64_t record_count;         /* product of dims[].count */
    uint64_t payload_offset;       /* RSP_TABLE_HEADER_SIZE */
    uint64_t payload_size;         /* record_count * record_size */
    uint8_t payload_sha256[32];
    uint8_t header_sha256[32];     /* over the header bytes with this field zero */
} rsp_table_header_t;

/* Start a header: zeroes everything, sets version, kind, model hash, record size. */
void rsp_table_header_init(rsp_table_header_t *hdr, uint32_t kind,
                           const uint8_t model_hash[32], uint32_t record_size);
/* Append a grid dimension / a named parameter. RSP_EINVAL when full or bad. */
int rsp_table_header_add_dim(rsp_table_header_t *hdr, const char *name, double min,
                             double step, uint32_t count, int periodic, rsp_err_t *err);
int rsp_table_header_add_param(rsp_table_header_t *hdr, const char *name, double value,
                               rsp_err_t *err);

/* Write header + payload to path (via a temporary file and rename, so a crash
 * never leaves a half-written table under the final name). Computes
 * record_count, offsets and both checksums; payload_size must equal
 * record_count * record_size. */
int rsp_table_write(const char *path, const rsp_table_header_t *hdr,
                    const void *payload, size_t payload_size, rsp_err_t *err);

typedef struct rsp_table rsp_table_t; /* opaque, read-only, a private copy */

/* Read a table file into private memory and fully validate that copy:
 * magic, version, header checksum, kind (if expected_kind != 0), model hash
 * (if expected_model_hash != NULL), grid/size consistency, payload checksum.
 * Later changes to the file do not reach the table; a file that changes
 * while it is read is RSP_EIO. Errors name the file and problem. */
int rsp_table_open(const char *path, uint32_t expected_kind,
                   const uint8_t expected_model_hash[32], rsp_table_t **out,
                   rsp_err_t *err);
/* The same checks on a caller-owned buffer (kept referenced, not copied, until
 * close); `name` is used in messages. Used by the fuzzer and tests. */
int rsp_table_open_mem(const void *data, size_t size, const char *name,
                       uint32_t expected_kind, const uint8_t expected_model_hash[32],
                       rsp_table_t **out, rsp_err_t *err);
void rsp_table_close(rsp_table_t *table);

const rsp_table_header_t *rsp_table_header(const rsp_table_t *table);
const void *rsp_table_payload(const rsp_table_t *table);
/* Named parameter; RSP_EINVAL if absent. */
int rsp_table_param(const rsp_table_t *table, const char *name, double *value);
/* Pointer to the record at a flat index (last dim fastest), NULL if out of range. */
const void *rsp_table_record(const rsp_table_t *table, uint64_t flat_index);

/* Human-readable header summary (used by `rsp-precompute verify`). */
void rsp_table_print_header(const rsp_table_t *table, const char *path, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
