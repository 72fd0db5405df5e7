/* libFuzzer target for rspd's robot-state path: bytes ->
 * rsp_robot_state_t_decode -> the robot guard (rspd_robot_guard_check), as
 * rspd_main.c's on_robot_state calls it, against a simulated setpoint
 * stream.
 *
 * An input is a sequence of framed messages (fuzz_util.h). Each record's
 * control byte drives the stream and the operator: bit 0 toggles streaming
 * (a new stream starts after the last seq sent), bit 1 is an operator's
 * reset before the message, bits 2..7 advance the last seq sent while
 * streaming. The first record's bit 7 picks the echo window: the daemon's
 * default (500 Hz x 500 ms + 1) or 8, so that both settled and unsettled
 * streams are reached. A wrong fingerprint is also tried fixed.
 *
 * Invariants checked on every verdict:
 * - LIVE only for a plausible state: robot_id nonzero, every q and qd finite,
 *   q within the model's limits +- RSPD_STATE_LIMIT_TOL, body finite and
 *   within 1e4; of the latched robot (the guard latches the first LIVE robot
 *   and changes it only after a reset); echoing no setpoint ahead of the
 *   last one sent and, once settled, none more than the window behind;
 * - a refusal or an alarm carries a reason, and the guard's counters add up
 *   (refused + alarms + live = messages; the kinds sum to the non-LIVE). */
#include "fuzz_util.h"
#include "rspd_guard.h"

#include <math.h>

#define MAX_MESSAGES 256

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static rsp_model_t *g_model;
static uint8_t g_fingerprint[8];

static size_t encode(const rsp_robot_state_t *m, uint8_t *buf, size_t cap)
{
    const int n = rsp_robot_state_t_encode(buf, 0, (int)cap, m);
    if (n <= 0)
        abort();
    return (size_t)n;
}

/* A state at the middle of every joint range. */
static rsp_robot_state_t nominal(int64_t robot_id, int64_t setpoint_seq)
{
    const rsp_model_params_t *p = rsp_model_get_params(g_model);
    rsp_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = 1000;
    m.robot_id = robot_id;
    m.setpoint_seq = setpoint_seq;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        m.q[j] = 0.5 * (p->q_min[j % RSP_LIMB_JOINTS] + p->q_max[j % RSP_LIMB_JOINTS]);
    m.body[2] = 0.8;
    m.stance_mask = 15;
    return m;
}

static void record(fuzz_buf_t *b, uint8_t control, const rsp_robot_state_t *m)
{
    uint8_t buf[1024];
    fuzz_buf_record(b, control, buf, encode(m, buf, sizeof buf));
}

static void write_seeds(const char *dir)
{
    const rsp_model_params_t *p = rsp_model_get_params(g_model);
    char name[64];
    int k = 0;
    fuzz_buf_t b = {0};
    /* one robot, then a stream it echoes */
    rsp_robot_state_t m = nominal(42, 0);
    record(&b, 0, &m);
    record(&b, 1 | 10 << 2, &m);
    m.setpoint_seq = 5;
    record(&b, 10 << 2, &m);
    m.setpoint_seq = 20;
    record(&b, 0, &m);
    snprintf(name, sizeof name, "seed-%02d", k++);
    fuzz_write_seed(dir, name, b.p, b.n);
    /* a second robot, a reset, then the second latches */
    b.n = 0;
    m = nominal(42, 0);
    record(&b, 0, &m);
    m.robot_id = 43;
    record(&b, 0, &m);
    record(&b, 2, &m);
    m.robot_id = 42;
    record(&b, 0, &m);
    snprintf(name, sizeof name, "seed-%02d", k++);
    fuzz_write_seed(dir, name, b.p, b.n);
    /* implausible states: q far out, at the tolerance, NaN, no id, body */
    b.n = 0;
    m = nominal(7, 0);
    m.q[3] = 10.0;
    record(&b, 0, &m);
    m = nominal(7, 0);
    m.q[0] = p->q_max[0] + RSPD_STATE_LIMIT_TOL;
    m.q[8] = p->q_min[1] - RSPD_STATE_LIMIT_TOL;
    record(&b, 0, &m);
    m.qd[27] = NAN;
    record(&b, 0, &m);
    m = nominal(0, 0);
    record(&b, 0, &m);
    m = nominal(7, 0);
    m.body[3] = INFINITY;
    record(&b, 0, &m);
    m.body[3] = 2e4;
    record(&b, 0, &m);
    snprintf(name, sizeof name, "seed-%02d", k++);
    fuzz_write_seed(dir, name, b.p, b.n);
    /* stale and ahead echoes on a settled stream (window 8) */
    b.n = 0;
    m = nominal(9, 0);
    record(&b, 0x80 | 1, &m);
    for (int i = 0; i < 4; i++) {
        m.setpoint_seq += 3;
        record(&b, 3 << 2, &m);
    }
    m.setpoint_seq = 1;
    record(&b, 1 << 2, &m);
    m.setpoint_seq = 1000;
    record(&b, 0, &m);
    m.setpoint_seq = INT64_MIN;
    record(&b, 63 << 2, &m);
    snprintf(name, sizeof name, "seed-%02d", k++);
    fuzz_write_seed(dir, name, b.p, b.n);
    free(b.p);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    g_model = fuzz_model("fuzz_robot_state");
    uint8_t buf[1024];
    rsp_robot_state_t m = nominal(1, 0);
    encode(&m, buf, sizeof buf);
    memcpy(g_fingerprint, buf, 8);
    const char *dir = fuzz_seed_dir();
    if (dir) {
        write_seeds(dir);
        exit(0);
    }
    return 0;
}

static void check_live(const rsp_robot_state_t *m, int64_t latched, rspd_stream_seq_t st, int64_t window)
{
    const rsp_model_params_t *p = rsp_model_get_params(g_model);
    FUZZ_ASSERT(m->robot_id != 0);
    FUZZ_ASSERT(latched == 0 || m->robot_id == latched);
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const int k = j % RSP_LIMB_JOINTS;
        FUZZ_ASSERT(isfinite(m->q[j]) && isfinite(m->qd[j]));
        FUZZ_ASSERT(m->q[j] >= p->q_min[k] - RSPD_STATE_LIMIT_TOL && m->q[j] <= p->q_max[k] + RSPD_STATE_LIMIT_TOL);
    }
    for (int i = 0; i < 4; i++)
        FUZZ_ASSERT(isfinite(m->body[i]) && fabs(m->body[i]) <= 1e4);
    if (st.start >= 0) {
        FUZZ_ASSERT(m->setpoint_seq <= st.last);
        if (st.last - st.start >= window)
            FUZZ_ASSERT(m->setpoint_seq >= st.last - window);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rspd_robot_guard_t g;
    memset(&g, 0, sizeof g);
    const int64_t window = size && (data[0] & 0x80) ? 8 : 251;
    rspd_stream_seq_t st = {.last = 0, .start = -1};
    int64_t latched = 0;
    long long live = 0, total = 0;
    size_t pos = 0, n;
    uint8_t control;
    const uint8_t *msg;
    uint8_t fixed[65536];
    for (int count = 0; count < MAX_MESSAGES && fuzz_next_record(data, size, &pos, &control, &msg, &n); count++) {
        if (control & 1)
            st.start = st.start >= 0 ? -1 : st.last + 1;
        if (st.start >= 0) {
            st.last += control >> 2;
            if (st.last < st.start)
                st.last = st.start; /* a stream sends its first seq at once */
        }
        if (control & 2) {
            rspd_robot_guard_reset(&g, 0);
            latched = 0;
        }
        rsp_robot_state_t m;
        int rc = rsp_robot_state_t_decode(msg, 0, (int)n, &m);
        if (rc < 0 && n >= 8) {
            memcpy(fixed, msg, n);
            memcpy(fixed, g_fingerprint, 8);
            rc = rsp_robot_state_t_decode(fixed, 0, (int)n, &m);
        }
        if (rc < 0)
            continue;
        FUZZ_ASSERT((size_t)rc <= n);
        char why[200] = "";
        const int v = rspd_robot_guard_check(&g, g_model, &m, st, window, why, sizeof why);
        total++;
        FUZZ_ASSERT(v == RSPD_STATE_LIVE || v == RSPD_STATE_REFUSED || v == RSPD_STATE_ALARM);
        if (v == RSPD_STATE_LIVE) {
            check_live(&m, latched, st, window);
            latched = m.robot_id;
            live++;
        } else {
            FUZZ_ASSERT(why[0] != 0);
            FUZZ_ASSERT(g.last_kind >= 0 && g.last_kind < RSPD_KINDS);
        }
        FUZZ_ASSERT(g.robot_id == latched);
        FUZZ_ASSERT(g.refused + g.alarms + live == total);
        FUZZ_ASSERT(g.by_kind[RSPD_KIND_IMPLAUSIBLE] == g.refused);
        FUZZ_ASSERT(g.by_kind[RSPD_KIND_SECOND_ROBOT] + g.by_kind[RSPD_KIND_STALE_ECHO] == g.alarms);
        rsp_robot_state_t_decode_cleanup(&m);
    }
    return 0;
}
