/* libFuzzer target for the crawl VI table loader's semantic checks
 * (rsp_vi_table_open: the two headers agree, the axes and parameters, every
 * policy record, one start and one goal per slice, a policy descending to
 * the goal) and the swing paths of a table it accepts.
 *
 * An input is one 2048-byte header followed by the value payload and then
 * the policy payload; both files are made canonical containers for the
 * default model from that header (fuzz_tables.h: value kind, then the same
 * header with the policy kind), so mutations reach the VI checks.
 *
 * Invariants of an accepted table (rsp_vi_table.h): family 1..8, step height
 * in (0, 0.5], v_max > 0, 1..RSP_CRAWL_VI_MAX_LENGTHS lengths, each found
 * again by rsp_vi_table_find_length; a slice without a path gives
 * RSP_EUNREACHABLE; a slice with one gives a swing path (the contract allows
 * no other error for a valid slice and v_max) of 2..RSP_SWING_MAX_WAYPOINTS
 * finite waypoints that starts and ends on the standoff plane z = ground_z
 * + H, and a finite, non-negative start value that scales as 1 / v_max.
 *
 * Seed mode (fuzz_util.h): a small hand-made pair, one slice with a path of
 * four states and one without. */
#include "fuzz_tables.h"
#include "rsp/rsp_vi_table.h"

#include <math.h>

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static rsp_model_t *g_model;
static int g_verbose; /* RSP_FUZZ_VERBOSE=1: the loader's verdict on each input */
static uint8_t g_hash[32];
static ft_memfile_t g_value, g_policy;
static fuzz_buf_t g_vbuf, g_pbuf, g_tmp;

#define SEED_GROUND_Z -0.7
#define SEED_H 0.06

/* The seed pair: L x y z yaw = 2 x 2 x 2 x 2 x 4, slice 0 with the path
 * (x0 z0) -> (x0 z1) -> (x1 z1) -> (x1 z0) at yaw index 0. */
static void write_seeds(const char *dir)
{
    enum { SLICE = 32, N = 2 * SLICE };
    double val[N];
    struct {
        int32_t next;
        uint32_t flags;
    } pol[N];
    for (int s = 0; s < N; s++) {
        val[s] = INFINITY;
        pol[s].next = -1;
        pol[s].flags = RSP_VIT_VALID;
    }
    const int path[4] = {0, 4, 20, 16};
    for (int i = 0; i < 4; i++) {
        val[path[i]] = 3.0 - i;
        pol[path[i]].next = i < 3 ? path[i + 1] : -1;
    }
    pol[0].flags |= RSP_VIT_START;
    pol[16].flags |= RSP_VIT_GOAL;
    fuzz_buf_t out = {0}, pb = {0};
    for (int kind = RSP_TABLE_KIND_VI_VALUE; kind <= RSP_TABLE_KIND_VI_POLICY; kind++) {
        rsp_table_header_t h;
        rsp_err_t err;
        rsp_table_header_init(&h, (uint32_t)kind, g_hash, 8);
        char path_name[4096];
        snprintf(path_name, sizeof path_name, "%s/tmp-%d.rspt", dir, kind);
        if (rsp_table_header_add_dim(&h, "L", 0.1, 0.1, 2, 0, &err) ||
            rsp_table_header_add_dim(&h, "x", 0.5, 0.1, 2, 0, &err) ||
            rsp_table_header_add_dim(&h, "y", -0.55, 0.1, 2, 0, &err) ||
            rsp_table_header_add_dim(&h, "z", SEED_GROUND_Z + SEED_H, 0.05, 2, 0, &err) ||
            rsp_table_header_add_dim(&h, "yaw", -M_PI, M_PI / 2, 4, 1, &err) ||
            rsp_table_header_add_param(&h, "family", 3, &err) ||
            rsp_table_header_add_param(&h, "step_height", SEED_H, &err) ||
            rsp_table_header_add_param(&h, "ground_z", SEED_GROUND_Z, &err) ||
            rsp_table_header_add_param(&h, "v_max", 1.0, &err) ||
            rsp_table_write(path_name, &h, kind == RSP_TABLE_KIND_VI_VALUE ? (const void *)val : (const void *)pol,
                            sizeof val, &err)) {
            fprintf(stderr, "fuzz_vi_table: seed: %s\n", err.message);
            exit(1);
        }
        ft_read_file(path_name, &pb);
        remove(path_name);
        /* the input: the value file whole, then the policy payload */
        fuzz_buf_put(&out, kind == RSP_TABLE_KIND_VI_VALUE ? pb.p : pb.p + RSP_TABLE_HEADER_SIZE,
                     kind == RSP_TABLE_KIND_VI_VALUE ? pb.n : pb.n - RSP_TABLE_HEADER_SIZE);
    }
    fuzz_write_seed(dir, "seed-00", out.p, out.n);
    free(out.p);
    free(pb.p);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    g_model = fuzz_model("fuzz_vi_table");
    rsp_model_hash(g_model, g_hash);
    g_verbose = getenv("RSP_FUZZ_VERBOSE") != NULL;
    const char *dir = fuzz_seed_dir();
    if (dir) {
        write_seeds(dir);
        exit(0);
    }
    ft_memfile_init(&g_value, "vi.value.rspt");
    ft_memfile_init(&g_policy, "vi.policy.rspt");
    return 0;
}

static void check_accepted(const rsp_vi_table_t *T)
{
    const int fam = rsp_vi_table_family(T);
    const double H = rsp_vi_table_step_height(T), vmax = rsp_vi_table_v_max(T), gz = rsp_vi_table_ground_z(T);
    const int nl = rsp_vi_table_length_count(T);
    FUZZ_ASSERT(fam >= 1 && fam <= 8);
    FUZZ_ASSERT(H > 0.0 && H <= 0.5 && isfinite(gz) && vmax > 0.0 && isfinite(vmax));
    FUZZ_ASSERT(nl >= 1 && nl <= RSP_CRAWL_VI_MAX_LENGTHS);
    for (int k = 0; k < nl; k++) {
        const double L = rsp_vi_table_length(T, k);
        FUZZ_ASSERT(isfinite(L) && rsp_vi_table_find_length(T, L) == k);
        rsp_swing_path_t path;
        double value = NAN, value2 = NAN;
        const int rc = rsp_vi_table_swing(T, k, vmax, &path, &value);
        if (!rsp_vi_table_has_path(T, k)) {
            FUZZ_ASSERT(rc == RSP_EUNREACHABLE);
            continue;
        }
        FUZZ_ASSERT(rc == RSP_OK);
        FUZZ_ASSERT(path.n >= 2 && path.n <= RSP_SWING_MAX_WAYPOINTS);
        for (int i = 0; i < path.n; i++)
            for (int d = 0; d < RSP_SWING_DIM; d++)
                FUZZ_ASSERT(isfinite(path.w[i][d]));
        FUZZ_ASSERT(isfinite(path.foot_yaw));
        FUZZ_ASSERT(fabs(path.w[0][2] - (gz + H)) < 1e-9 && fabs(path.w[path.n - 1][2] - (gz + H)) < 1e-9);
        FUZZ_ASSERT(isfinite(value) && value >= 0.0);
        FUZZ_ASSERT(rsp_vi_table_swing(T, k, 2.0 * vmax, &path, &value2) == RSP_OK);
        FUZZ_ASSERT(fabs(value2 - 0.5 * value) <= 1e-12 * value);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (ft_make_container(data, size, RSP_TABLE_KIND_VI_VALUE, g_hash, &g_vbuf))
        return 0;
    const size_t psize = g_vbuf.n - RSP_TABLE_HEADER_SIZE, used = RSP_TABLE_HEADER_SIZE + psize;
    /* the policy input: the same header, then what follows the value payload */
    g_tmp.n = 0;
    fuzz_buf_put(&g_tmp, g_vbuf.p, RSP_TABLE_HEADER_SIZE);
    if (size > used)
        fuzz_buf_put(&g_tmp, data + used, size - used);
    if (ft_make_container(g_tmp.p, g_tmp.n, RSP_TABLE_KIND_VI_POLICY, g_hash, &g_pbuf))
        return 0;
    ft_memfile_set(&g_value, g_vbuf.p, g_vbuf.n);
    ft_memfile_set(&g_policy, g_pbuf.p, g_pbuf.n);
    rsp_vi_table_t *T = (rsp_vi_table_t *)(uintptr_t)1;
    rsp_err_t err;
    err.message[0] = 0;
    const int rc = rsp_vi_table_open(g_model, g_value.path, g_policy.path, &T, &err);
    if (g_verbose)
        fprintf(stderr, "%s\n", rc ? err.message : "accepted");
    if (rc) {
        FUZZ_ASSERT(T == NULL && err.code == rc && err.message[0] != 0);
        return 0;
    }
    check_accepted(T);
    rsp_vi_table_close(T);
    return 0;
}
