/* libFuzzer target for the table loader (rsp_table_open_mem).
 *
 * Each input is tried three ways: as is with no expectations, as is with an
 * expected kind and model hash, and with both checksums recomputed. Without
 * the last, almost every mutation stops at the header checksum and the
 * structural checks behind it would never be fuzzed. Whenever a table opens,
 * every header field and payload byte is read so ASan sees any bad bound.
 *
 * Seed mode (fuzz_util.h): a small valid IK-kind table. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_util.h"
#include "rsp/rsp_sha256.h"
#include "rsp/rsp_table_file.h"

/* Offsets from tables/FORMAT.md, "Container layout". */
#define OFF_PAYLOAD_SHA 96
#define OFF_HEADER_SHA 128

static uint8_t g_model[32];
static FILE *g_null;

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    rsp_sha256("rsp fuzz seed model", 19, g_model);
    g_null = fopen("/dev/null", "w");
    const char *dir = fuzz_seed_dir();
    if (dir) {
        char seed[4096];
        snprintf(seed, sizeof seed, "%s/seed-00", dir);
        rsp_table_header_t h;
        rsp_err_t err;
        uint8_t payload[3 * 4 * 8];
        for (size_t i = 0; i < sizeof payload; i++)
            payload[i] = (uint8_t)(i * 13 + 1);
        rsp_table_header_init(&h, RSP_TABLE_KIND_IK, g_model, 8);
        if (rsp_table_header_add_dim(&h, "x", -0.1, 0.05, 3, 0, &err) ||
            rsp_table_header_add_dim(&h, "yaw", 0.0, 1.5707963267948966, 4, 1, &err) ||
            rsp_table_header_add_param(&h, "l1", 0.2, &err) ||
            rsp_table_header_add_param(&h, "tol", 1e-9, &err) ||
            rsp_table_write(seed, &h, payload, sizeof payload, &err)) {
            fprintf(stderr, "fuzz_table_loader: writing seed %s: %s\n", seed, err.message);
            exit(1);
        }
        exit(0);
    }
    return 0;
}

static void exercise(const uint8_t *data, size_t size, uint32_t kind, const uint8_t *model)
{
    rsp_table_t *t = NULL;
    rsp_err_t err;
    int rc = rsp_table_open_mem(data, size, "fuzz", kind, model, &t, &err);
    if (rc != RSP_OK) {
        /* Failure contract: no table, a message naming the input. */
        if (t != NULL || err.code != rc || strncmp(err.message, "fuzz", 4) != 0)
            __builtin_trap();
        return;
    }
    const rsp_table_header_t *h = rsp_table_header(t);
    /* Success contract: the validated sizes agree with the buffer. */
    if (h->ndim < 1 || h->ndim > RSP_TABLE_MAX_DIMS || h->nparams > RSP_TABLE_MAX_PARAMS ||
        h->payload_offset != RSP_TABLE_HEADER_SIZE ||
        h->payload_size != size - RSP_TABLE_HEADER_SIZE ||
        h->payload_size != h->record_count * h->record_size)
        __builtin_trap();
    volatile uint64_t sink = h->kind + h->record_size + h->model_hash[31];
    for (uint32_t i = 0; i < h->ndim; i++)
        sink += h->dims[i].count + h->dims[i].periodic + (uint64_t)strlen(h->dims[i].name) +
                (uint64_t)(h->dims[i].min < h->dims[i].step);
    for (uint32_t i = 0; i < h->nparams; i++) {
        double v = 0;
        if (rsp_table_param(t, h->param_names[i], &v) != RSP_OK)
            __builtin_trap();
        sink += (uint64_t)(v != 0);
    }
    const uint8_t *p = rsp_table_payload(t);
    for (uint64_t i = 0; i < h->payload_size; i++)
        sink += p[i];
    const uint8_t *last = rsp_table_record(t, h->record_count - 1);
    if (rsp_table_record(t, 0) != p || rsp_table_record(t, h->record_count) != NULL ||
        last != p + h->payload_size - h->record_size)
        __builtin_trap();
    sink += last[h->record_size - 1];
    if (g_null)
        rsp_table_print_header(t, "fuzz", g_null);
    (void)sink;
    rsp_table_close(t);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    exercise(data, size, 0, NULL);
    exercise(data, size, RSP_TABLE_KIND_IK, g_model);
    if (size >= RSP_TABLE_HEADER_SIZE) {
        uint8_t *copy = malloc(size);
        if (!copy)
            return 0;
        memcpy(copy, data, size);
        rsp_sha256(copy + RSP_TABLE_HEADER_SIZE, size - RSP_TABLE_HEADER_SIZE,
                   copy + OFF_PAYLOAD_SHA);
        memset(copy + OFF_HEADER_SHA, 0, 32);
        uint8_t d[32];
        rsp_sha256(copy, RSP_TABLE_HEADER_SIZE, d);
        memcpy(copy + OFF_HEADER_SHA, d, 32);
        exercise(copy, size, 0, NULL);
        free(copy);
    }
    return 0;
}
