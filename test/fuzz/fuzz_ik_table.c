/* libFuzzer target for the IK table loader's semantic checks
 * (rsp_ik_table_open: layout, record size, parameters, flag counts, yaw
 * law) and the lookups of a table it accepts. Each input is made a
 * canonical IK container for the default model (fuzz_tables.h), so every
 * mutation of the header's dimensions and parameters or of the records gets
 * past the container's checksums; the container itself is fuzz_table_loader's.
 *
 * Invariants of an accepted table: family 1..8; 4 or 5 dimensions named x,
 * y, z, yaw[, pitch], at least 2 points each, only yaw periodic; the valid
 * count equals the records flagged VALID; the yaw law valid flag 0 or 1.
 * Lookups at a few poses inside the grid return 0, RSP_ERANGE or
 * RSP_EUNREACHABLE (an error always with a message), and a successful one
 * gives finite joints of the table's family whose J7 is the pose's.
 * A rejected table leaves *out NULL and a message naming the file.
 *
 * Seed mode (fuzz_util.h): two small tables built by rsp_ik_table_build
 * (4-D and 5-D grids around the nominal stance, 32 and 64 points). */
#include "fuzz_tables.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_ik_table.h"

#include <math.h>

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static rsp_model_t *g_model;
static int g_verbose; /* RSP_FUZZ_VERBOSE=1: the loader's verdict on each input */
static uint8_t g_hash[32];
static ft_memfile_t g_file;
static fuzz_buf_t g_buf;

static void build_seed(const char *path, int pitch, int family)
{
    rsp_ik_build_params_t p;
    rsp_ik_build_params_default(&p);
    p.family = family;
    /* 2 x 2 x 2 x 4 (x 2) points: every open checks every record, and the
     * fewer there are, the more mutations land in the header */
    p.x = (rsp_ik_axis_t){0.56, 0.04, 2, 0};
    p.y = (rsp_ik_axis_t){-0.52, 0.035, 2, 0};
    p.z = (rsp_ik_axis_t){-0.625, 0.025, 2, 0};
    p.yaw = (rsp_ik_axis_t){-M_PI, 2.0 * M_PI / 4, 4, 1};
    p.has_pitch = pitch;
    p.pitch = (rsp_ik_axis_t){-0.1, 0.1, 2, 0};
    const double region[6] = {0.5, 0.7, -0.6, -0.4, -0.7, -0.5};
    memcpy(p.yaw_region, region, sizeof region);
    p.smooth_dq = 10.0; /* the coarse grid's neighbours are far apart: keep its cells VALID */
    p.threads = 1;
    p.progress = NULL;
    rsp_err_t err;
    if (rsp_ik_table_build(g_model, &p, path, NULL, &err)) {
        fprintf(stderr, "fuzz_ik_table: seed %s: %s\n", path, err.message);
        exit(1);
    }
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    g_model = fuzz_model("fuzz_ik_table");
    rsp_model_hash(g_model, g_hash);
    g_verbose = getenv("RSP_FUZZ_VERBOSE") != NULL;
    const char *dir = fuzz_seed_dir();
    if (dir) {
        char path[4096];
        snprintf(path, sizeof path, "%s/seed-00", dir);
        build_seed(path, 0, 6);
        snprintf(path, sizeof path, "%s/seed-01", dir);
        build_seed(path, 1, 3);
        exit(0);
    }
    ft_memfile_init(&g_file, "ik.rspt");
    return 0;
}

static void check_lookups(const rsp_ik_table_t *T)
{
    const rsp_table_header_t *h = rsp_table_header(rsp_ik_table_container(T));
    static const double fr[] = {0.0, 0.25, 0.3, 0.5, 1.0};
    for (size_t i = 0; i < sizeof fr / sizeof fr[0]; i++) {
        double c[5] = {0, 0, 0, 0, 0};
        for (uint32_t d = 0; d < h->ndim; d++) {
            const rsp_table_dim_t *D = &h->dims[d];
            c[d] = D->min + fr[i] * D->step * (double)(D->periodic ? D->count : D->count - 1);
        }
        const rsp_foot_pose_t pose = {{c[0], c[1], c[2]}, c[3], h->ndim == 5 ? c[4] : 0.0, 0.0};
        double q[RSP_LIMB_JOINTS];
        rsp_err_t err;
        err.message[0] = 0;
        const int rc = rsp_ik_table_lookup(T, RSP_LIMB_FR, &pose, NAN, q, &err);
        if (g_verbose)
            fprintf(stderr, "lookup %zu: %s\n", i, rc ? err.message : "ok");
        FUZZ_ASSERT(rc == 0 || rc == RSP_ERANGE || rc == RSP_EUNREACHABLE || rc == RSP_EINVAL);
        if (rc) {
            FUZZ_ASSERT(err.message[0] != 0);
            continue;
        }
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            FUZZ_ASSERT(isfinite(q[j]));
        rsp_foot_pose_t got;
        double foot_yaw;
        rsp_limb_fk_pose(g_model, RSP_LIMB_FR, q, &got, &foot_yaw);
        for (int k = 0; k < 3; k++)
            FUZZ_ASSERT(fabs(got.j7[k] - pose.j7[k]) < 1e-6);
        FUZZ_ASSERT(rsp_ik_family(g_model, RSP_LIMB_FR, q) == rsp_ik_table_family(T));
    }
}

static void check_accepted(const rsp_ik_table_t *T)
{
    static const char *const names[] = {"x", "y", "z", "yaw", "pitch"};
    const rsp_table_header_t *h = rsp_table_header(rsp_ik_table_container(T));
    const int fam = rsp_ik_table_family(T);
    FUZZ_ASSERT(fam >= 1 && fam <= 8);
    FUZZ_ASSERT(h->kind == RSP_TABLE_KIND_IK && h->record_size == RSP_IK_TABLE_RECORD_SIZE);
    FUZZ_ASSERT(h->ndim == 4 || h->ndim == 5);
    for (uint32_t d = 0; d < h->ndim; d++) {
        FUZZ_ASSERT(!strcmp(h->dims[d].name, names[d]) && h->dims[d].count >= 2);
        FUZZ_ASSERT(!h->dims[d].periodic || d == 3);
        if (h->dims[d].periodic)
            FUZZ_ASSERT(fabs(h->dims[d].step * h->dims[d].count - 2.0 * M_PI) < 1e-6);
    }
    const uint8_t *p = rsp_table_payload(rsp_ik_table_container(T));
    uint64_t valid = 0;
    for (uint64_t i = 0; i < h->record_count; i++) {
        uint32_t fl;
        memcpy(&fl, p + i * RSP_IK_TABLE_RECORD_SIZE + 32, 4);
        valid += (fl & RSP_IKT_VALID) == RSP_IKT_VALID;
    }
    FUZZ_ASSERT(valid == rsp_ik_table_valid_count(T));
    const rsp_yaw_law_t *law = rsp_ik_table_yaw_law(T);
    FUZZ_ASSERT(law && (law->valid == 0 || law->valid == 1));
    check_lookups(T);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (ft_make_container(data, size, RSP_TABLE_KIND_IK, g_hash, &g_buf))
        return 0;
    ft_memfile_set(&g_file, g_buf.p, g_buf.n);
    rsp_ik_table_t *T = (rsp_ik_table_t *)(uintptr_t)1;
    rsp_err_t err;
    err.message[0] = 0;
    const int rc = rsp_ik_table_open(g_model, g_file.path, &T, &err);
    if (g_verbose)
        fprintf(stderr, "%s\n", rc ? err.message : "accepted");
    if (rc) {
        FUZZ_ASSERT(T == NULL && err.code == rc && strstr(err.message, g_file.path) != NULL);
        return 0;
    }
    check_accepted(T);
    rsp_ik_table_close(T);
    return 0;
}
