/* libFuzzer target for rspd's request path: bytes -> rspd_request_decode
 * -> the freshness/replay guard (rspd_senders_check) -> the request contract
 * (rspd_request_validate), in the order of rspd_main.c's on_request.
 *
 * An input is a sequence of framed messages (fuzz_util.h); each record's
 * control byte advances the daemon's clock by control * 250 ms, so senders
 * go idle past the 10 s utime tolerance within one input. A message whose
 * fingerprint is wrong is also tried with the right one, or almost every
 * mutation would stop at the decoder's hash check. The first record's
 * control byte also picks which tables the stub table set holds.
 *
 * Messages are decoded by rspd_request_decode, as rspd decodes them.
 *
 * Invariants checked on every verdict:
 * - a failed decode holds no memory (LeakSanitizer checks the rest);
 * - an accepted request is within every documented range (gait_request_t.lcm,
 *   rspd_request.h): vmax <= the robot's limit, amax in [AMAX_MIN, limit],
 *   exactly one of cycles/distance, families the gait runs on, and the
 *   tables it needs are loaded;
 * - a rejection carries a reason;
 * - the guard never lets a non-STOP request through as NEW unless its utime
 *   is within the tolerance of the clock and its sender is 1..SENDER_MAX
 *   characters; a (sender, id) NEW twice only after the sender was idle past
 *   the tolerance; a NEW id of a sender never below one accepted within the
 *   tolerance; a RESEND repeats the payload of the last NEW of that sender. */
#include "fuzz_util.h"
#include "rspd_guard.h"
#include "rspd_request.h"

#include <math.h>

#define T0_US 1700000000000000LL /* the daemon's clock at the start of each input */
#define CLOCK_STEP_US 250000LL
#define MAX_MESSAGES 256

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint8_t g_fingerprint[8];

/* What the fuzzer remembers of each NEW verdict, to check replays. */
typedef struct seen {
    char sender[RSP_GAIT_REQUEST_T_SENDER_MAX + 1];
    int64_t id, utime, now;
    uint64_t digest;
} seen_t;

static size_t encode(const rsp_gait_request_t *m, uint8_t *buf, size_t cap)
{
    const int n = rsp_gait_request_t_encode(buf, 0, (int)cap, m);
    if (n <= 0)
        abort();
    return (size_t)n;
}

static rsp_gait_request_t base_request(const char *sender, int64_t id, int64_t utime)
{
    rsp_gait_request_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.sender = (char *)sender;
    m.request_id = id;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    m.cycles = 2;
    m.vmax = 0.5;
    return m;
}

static void record(fuzz_buf_t *b, uint8_t control, const rsp_gait_request_t *m)
{
    uint8_t buf[512];
    fuzz_buf_record(b, control, buf, encode(m, buf, sizeof buf));
}

static void write_seeds(const char *dir)
{
    char name[64];
    int k = 0;
    fuzz_buf_t b = {0};
    /* single valid requests of each gait, at the edges of the contract */
    const int8_t gaits[] = {1, 2, 3, 4, 5};
    for (size_t i = 0; i < sizeof gaits; i++) {
        rsp_gait_request_t m = base_request("rsp-send@host:1", 1, T0_US);
        m.gait = gaits[i];
        if (m.gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME)
            m.cycles = 0, m.distance = 1.5, m.step_height = RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX;
        if (m.gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL)
            m.step_height = 0.1, m.ik_family = 3, m.polish = 1, m.snapshots = 2, m.amax = RSPD_AMAX_MIN;
        b.n = 0;
        record(&b, 3, &m);
        snprintf(name, sizeof name, "seed-%02d", k++);
        fuzz_write_seed(dir, name, b.p, b.n);
    }
    /* a sender's history: new, resend, next, replay, id reused, stale utime */
    {
        b.n = 0;
        rsp_gait_request_t m = base_request("op", 5, T0_US);
        record(&b, 0, &m);
        record(&b, 1, &m);
        m.request_id = 6, m.utime += 1000;
        record(&b, 1, &m);
        m.request_id = 5;
        record(&b, 0, &m);
        m.request_id = 6, m.vmax = 0.7;
        record(&b, 0, &m);
        m.request_id = 7, m.utime -= 5000;
        record(&b, 0, &m);
        m.request_id = 7, m.utime = T0_US + 60 * 1000000LL, m.gait = RSP_GAIT_REQUEST_T_GAIT_STOP;
        record(&b, 240, &m);
        snprintf(name, sizeof name, "seed-%02d", k++);
        fuzz_write_seed(dir, name, b.p, b.n);
    }
    /* out-of-range fields and clocks (each must be rejected) */
    {
        b.n = 0;
        const double bad[] = {NAN, INFINITY, -1.0, 0.0, 1e300, RSP_GAIT_REQUEST_T_VMAX_MAX};
        for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            rsp_gait_request_t m = base_request("edge", (int64_t)i + 1, T0_US);
            m.vmax = bad[i];
            record(&b, 0, &m);
            m.vmax = 0.5, m.amax = bad[i], m.request_id += 100;
            record(&b, 0, &m);
            m.amax = 0, m.step_length = bad[i], m.request_id += 100;
            record(&b, 0, &m);
        }
        const int64_t utimes[] = {1, -1, 0, INT64_MAX, INT64_MIN, T0_US + RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US + 1};
        for (size_t i = 0; i < sizeof utimes / sizeof utimes[0]; i++) {
            rsp_gait_request_t m = base_request("clock", 1000 + (int64_t)i, utimes[i]);
            record(&b, 0, &m);
        }
        char longname[RSP_GAIT_REQUEST_T_SENDER_MAX + 2];
        memset(longname, 'x', sizeof longname - 1);
        longname[sizeof longname - 1] = 0;
        rsp_gait_request_t m = base_request(longname, 1, T0_US);
        record(&b, 0, &m);
        longname[RSP_GAIT_REQUEST_T_SENDER_MAX] = 0;
        record(&b, 0, &m);
        m.sender = "";
        record(&b, 0, &m);
        snprintf(name, sizeof name, "seed-%02d", k++);
        fuzz_write_seed(dir, name, b.p, b.n);
    }
    /* a flood of senders: more than the store holds, then idle and again */
    {
        b.n = 0;
        char s[16];
        for (int i = 0; i < RSPD_SENDERS + 2; i++) {
            snprintf(s, sizeof s, "s%d", i);
            rsp_gait_request_t m = base_request(s, 1, T0_US + i);
            record(&b, 0, &m);
        }
        rsp_gait_request_t m = base_request("s0", 1, T0_US + 45 * 1000000LL);
        record(&b, 180, &m);
        snprintf(name, sizeof name, "seed-%02d", k++);
        fuzz_write_seed(dir, name, b.p, b.n);
    }
    free(b.p);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    uint8_t buf[512];
    rsp_gait_request_t m = base_request("x", 1, 1);
    encode(&m, buf, sizeof buf);
    memcpy(g_fingerprint, buf, 8);
    const char *dir = fuzz_seed_dir();
    if (dir) {
        write_seeds(dir);
        exit(0);
    }
    return 0;
}

static void check_accepted(const rsp_gait_request_t *m, const rspd_request_t *r, const rspd_tables_t *t,
                           const rspd_limits_t *lim)
{
    FUZZ_ASSERT(r->id == m->request_id && r->id > 0);
    FUZZ_ASSERT(r->gait == m->gait && r->gait >= RSP_GAIT_REQUEST_T_GAIT_CRAWL &&
                r->gait <= RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT);
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_STOP)
        return; /* honoured whatever else it carries */
    /* only a reset names a robot, never a negative id */
    FUZZ_ASSERT(r->robot_id == m->robot_id && r->robot_id >= 0);
    FUZZ_ASSERT(r->robot_id == 0 || r->gait == RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT);
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT)
        return;
    FUZZ_ASSERT(isfinite(r->vmax) && r->vmax >= RSPD_VMAX_MIN && r->vmax <= lim->vmax && r->vmax == m->vmax);
    FUZZ_ASSERT(isfinite(r->amax) && r->amax >= RSPD_AMAX_MIN && r->amax <= lim->amax);
    FUZZ_ASSERT(m->amax == 0.0 ? r->amax == lim->amax : r->amax == m->amax);
    FUZZ_ASSERT(r->cycles >= 0 && r->cycles <= RSP_GAIT_REQUEST_T_CYCLES_MAX);
    FUZZ_ASSERT(isfinite(r->distance) && r->distance >= 0.0 && r->distance <= RSP_GAIT_REQUEST_T_DISTANCE_MAX);
    FUZZ_ASSERT((r->cycles == 0) != (r->distance == 0.0));
    FUZZ_ASSERT(r->step_height >= RSP_GAIT_REQUEST_T_STEP_HEIGHT_MIN &&
                r->step_height <= RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX);
    FUZZ_ASSERT(isnan(r->step_length) || (r->step_length > 0.0 && r->step_length <= RSP_GAIT_REQUEST_T_STEP_LENGTH_MAX));
    FUZZ_ASSERT(r->family >= 0 && r->family <= 8 && r->family == m->ik_family);
    FUZZ_ASSERT(r->polish == 0 || r->polish == 1);
    FUZZ_ASSERT(r->snapshots >= RSP_GAIT_REQUEST_T_SNAPSHOT_NONE && r->snapshots <= RSP_GAIT_REQUEST_T_SNAPSHOT_PHASES);
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL)
        FUZZ_ASSERT(rspd_tables_has_vi(t, r->family ? r->family : RSPD_CRAWL_FAMILY, r->step_height));
    if (r->gait != RSP_GAIT_REQUEST_T_GAIT_CRAWL)
        FUZZ_ASSERT(t->has_ik[RSPD_TWO_AT_A_TIME_FAMILY]);
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME)
        FUZZ_ASSERT(r->family == 0 || r->family == RSPD_TWO_AT_A_TIME_FAMILY);
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_AUTO)
        FUZZ_ASSERT(r->family == 0);
}

/* The guard's verdict against what it said before in this input. */
static void check_fresh(int v, const rsp_gait_request_t *m, int64_t now, const char *reason, seen_t *seen, int *nseen)
{
    const int64_t tol = RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US;
    FUZZ_ASSERT(v == RSPD_REQ_NEW || v == RSPD_REQ_RESEND || v == RSPD_REQ_REJECT);
    if (v == RSPD_REQ_REJECT) {
        FUZZ_ASSERT(reason[0] != 0);
        return;
    }
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_STOP)
        return; /* always honoured, whatever its sender and clock */
    const size_t len = m->sender ? strlen(m->sender) : 0;
    FUZZ_ASSERT(len >= 1 && len <= RSP_GAIT_REQUEST_T_SENDER_MAX);
    FUZZ_ASSERT(m->utime > 0 && (double)llabs(m->utime - now) <= (double)tol);
    /* the sender's last NEW, and its highest utime since (a resend refreshes it) */
    seen_t *last = NULL;
    int64_t last_utime = INT64_MIN;
    for (int i = 0; i < *nseen; i++)
        if (!strcmp(seen[i].sender, m->sender)) {
            last = &seen[i];
            if (seen[i].utime > last_utime)
                last_utime = seen[i].utime;
        }
    const int idle = !last || now - last_utime > tol;
    const uint64_t digest = rspd_request_digest(m);
    if (v == RSPD_REQ_RESEND) {
        FUZZ_ASSERT(last && !idle && last->id == m->request_id && last->digest == digest);
        if (m->utime > last->utime && *nseen < MAX_MESSAGES) {
            seen[*nseen] = *last;
            seen[(*nseen)++].utime = m->utime;
        }
        return;
    }
    if (!idle)
        FUZZ_ASSERT(m->request_id > last->id && m->utime >= last_utime);
    if (*nseen < MAX_MESSAGES) {
        seen_t *s = &seen[(*nseen)++];
        snprintf(s->sender, sizeof s->sender, "%s", m->sender);
        s->id = m->request_id;
        s->utime = m->utime;
        s->now = now;
        s->digest = digest;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static rspd_senders_t senders;
    static seen_t seen[MAX_MESSAGES];
    memset(&senders, 0, sizeof senders);
    int nseen = 0;
    /* the stub table set: what rspd keeps of validated tables (rspd_tables_drop_data) */
    rspd_tables_t t;
    memset(&t, 0, sizeof t);
    const uint8_t pick = size ? data[0] : 0;
    if (!(pick & 1))
        t.has_ik[RSPD_TWO_AT_A_TIME_FAMILY] = 1;
    if (!(pick & 2)) {
        t.n_vi = 2;
        t.vi_family[0] = t.vi_family[1] = RSPD_CRAWL_FAMILY;
        t.vi_step_height[0] = 0.06, t.vi_step_height[1] = 0.10;
    }
    const rspd_limits_t lim = {.vmax = 1.0, .amax = RSPD_AMAX_DEFAULT};
    int64_t now = T0_US;
    size_t pos = 0, n;
    uint8_t control;
    const uint8_t *msg;
    uint8_t fixed[65536];
    for (int count = 0; count < MAX_MESSAGES && fuzz_next_record(data, size, &pos, &control, &msg, &n); count++) {
        now += (int64_t)control * CLOCK_STEP_US;
        rsp_gait_request_t m;
        int rc = rspd_request_decode(msg, n, &m);
        if (rc < 0 && n >= 8) {
            memcpy(fixed, msg, n);
            memcpy(fixed, g_fingerprint, 8);
            rc = rspd_request_decode(fixed, n, &m);
        }
        if (rc < 0) {
            /* nothing is held after a failed decode (LeakSanitizer sees the rest) */
            FUZZ_ASSERT(m.sender == NULL);
            continue;
        }
        char why[256] = "", reason[256] = "";
        const int v = rspd_senders_check(&senders, &m, now, why, sizeof why);
        check_fresh(v, &m, now, why, seen, &nseen);
        if (v == RSPD_REQ_NEW) {
            rspd_request_t r;
            if (rspd_request_validate(&m, &t, &lim, &r, reason, sizeof reason) == 0)
                check_accepted(&m, &r, &t, &lim);
            else
                FUZZ_ASSERT(reason[0] != 0);
        }
        rsp_gait_request_t_decode_cleanup(&m);
    }
    return 0;
}
