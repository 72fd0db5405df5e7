/* Gait request validation (rspd_request.h). */
#include "rspd_request.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *rspd_gait_name(int gait)
{
    switch (gait) {
    case RSP_GAIT_REQUEST_T_GAIT_CRAWL: return "crawl";
    case RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME: return "two-at-a-time";
    case RSP_GAIT_REQUEST_T_GAIT_AUTO: return "auto";
    case RSP_GAIT_REQUEST_T_GAIT_STOP: return "stop";
    case RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT: return "reset-robot";
    default: return "?";
    }
}

/* lcm-gen's string decoder (lcm_coretypes.h) trusts the length field: a
 * negative one makes it copy to a failed malloc, zero or one whose last byte
 * is not NUL leaves the string unterminated. The sender is gait_request_t's
 * only string, at a fixed place (after the 8-byte fingerprint and the int64
 * utime: a big-endian int32 length counting the NUL, then the bytes), so its
 * frame is checked here first. */
#define SENDER_LEN_AT 16

static int sender_frame_ok(const uint8_t *b, size_t len)
{
    if (len < SENDER_LEN_AT + 4)
        return 0;
    const uint32_t n = (uint32_t)b[SENDER_LEN_AT] << 24 | (uint32_t)b[SENDER_LEN_AT + 1] << 16 |
                       (uint32_t)b[SENDER_LEN_AT + 2] << 8 | b[SENDER_LEN_AT + 3];
    return n >= 1 && n <= len - (SENDER_LEN_AT + 4) && b[SENDER_LEN_AT + 4 + n - 1] == 0;
}

int rspd_request_decode(const void *buf, size_t len, rsp_gait_request_t *m)
{
    memset(m, 0, sizeof *m);
    if (len > INT_MAX || !sender_frame_ok(buf, len) || rsp_gait_request_t_decode(buf, 0, (int)len, m) < 0) {
        rsp_gait_request_t_decode_cleanup(m); /* frees what a partial decode allocated */
        memset(m, 0, sizeof *m);
        return -1;
    }
    return 0;
}

static int no(char *reason, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int no(char *reason, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, n, fmt, ap);
    va_end(ap);
    return -1;
}

/* amax: 0 takes the configured limit; anything else must lie within
 * [RSPD_AMAX_MIN, limit], never clamped: an operator who asks for more than
 * the robot allows learns it, instead of walking at a limit not asked for. */
static int check_amax(double amax, double limit, double *out, char *reason, size_t n)
{
    if (!isfinite(amax) || amax < 0.0 || (amax != 0.0 && amax < RSPD_AMAX_MIN))
        return no(reason, n, "amax must be 0 (the daemon's limit, %g rad/s^2) or in [%g, %g] rad/s^2, got %g", limit,
                  RSPD_AMAX_MIN, limit, amax);
    if (amax > limit)
        return no(reason, n,
                  "amax %g rad/s^2 is above the robot's joint-acceleration limit %g rad/s^2 (rspd --max-joint-accel)",
                  amax, limit);
    *out = amax == 0.0 ? limit : amax;
    return 0;
}

int rspd_request_validate(const rsp_gait_request_t *m, const rspd_tables_t *t, const rspd_limits_t *limits,
                          rspd_request_t *o, char *reason, size_t n)
{
    memset(o, 0, sizeof *o);
    o->id = m->request_id;
    if (m->request_id <= 0)
        return no(reason, n, "request_id must be positive, got %lld", (long long)m->request_id);
    o->gait = m->gait;
    if (m->gait < RSP_GAIT_REQUEST_T_GAIT_CRAWL || m->gait > RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT)
        return no(reason, n, "unknown gait %d (1 crawl, 2 two-at-a-time, 3 auto, 4 stop, 5 reset-robot)", m->gait);
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_STOP)
        return 0; /* a stop needs nothing else, and is always honoured */
    if (m->robot_id < 0 || (m->robot_id != 0 && m->gait != RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT))
        return no(reason, n, "robot_id %lld: only reset-robot names a robot (> 0), every other request sends 0",
                  (long long)m->robot_id);
    o->robot_id = m->robot_id;
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT)
        return 0; /* a reset needs nothing else */
    if (!isfinite(m->vmax) || m->vmax < RSPD_VMAX_MIN || m->vmax > RSPD_VMAX_MAX)
        return no(reason, n, "vmax must be a joint-velocity limit in [%g, %g] rad/s, got %g", RSPD_VMAX_MIN,
                  RSPD_VMAX_MAX, m->vmax);
    if (m->vmax > limits->vmax)
        return no(reason, n, "vmax %g rad/s is above the robot's joint-speed limit %g rad/s (rspd --max-joint-speed)",
                  m->vmax, limits->vmax);
    o->vmax = m->vmax;
    if (check_amax(m->amax, limits->amax, &o->amax, reason, n))
        return -1;
    if (!isfinite(m->distance) || m->distance < 0.0 || m->distance > RSP_GAIT_REQUEST_T_DISTANCE_MAX)
        return no(reason, n, "distance must be in [0, %g] m (0: use cycles), got %g", RSP_GAIT_REQUEST_T_DISTANCE_MAX,
                  m->distance);
    if (m->cycles < 0 || m->cycles > RSP_GAIT_REQUEST_T_CYCLES_MAX)
        return no(reason, n, "cycles must be in 0..%d (0: use distance), got %d", RSP_GAIT_REQUEST_T_CYCLES_MAX,
                  m->cycles);
    if ((m->cycles == 0) == (m->distance == 0.0))
        return no(reason, n, "give exactly one of cycles (%d) and distance (%g m)", m->cycles, m->distance);
    o->cycles = m->cycles;
    o->distance = m->distance;
    if (!isfinite(m->step_height) ||
        (m->step_height != 0.0 &&
         (m->step_height < RSP_GAIT_REQUEST_T_STEP_HEIGHT_MIN || m->step_height > RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX)))
        return no(reason, n, "step_height must be 0 (default %g m) or in [%g, %g] m, got %g",
                  RSPD_STEP_HEIGHT_DEFAULT, RSP_GAIT_REQUEST_T_STEP_HEIGHT_MIN, RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX,
                  m->step_height);
    o->step_height = m->step_height == 0.0 ? RSPD_STEP_HEIGHT_DEFAULT : m->step_height;
    if (!isfinite(m->step_length) ||
        (m->step_length != 0.0 && (m->step_length <= 0.0 || m->step_length > RSP_GAIT_REQUEST_T_STEP_LENGTH_MAX)))
        return no(reason, n, "step_length must be 0 (the planner chooses) or in (0, %g] m, got %g",
                  RSP_GAIT_REQUEST_T_STEP_LENGTH_MAX, m->step_length);
    o->step_length = m->step_length == 0.0 ? NAN : m->step_length;
    if (m->ik_family < 0 || m->ik_family > 8)
        return no(reason, n, "ik_family must be 0 (default) or 1..8, got %d", m->ik_family);
    o->family = m->ik_family;
    o->polish = m->polish ? 1 : 0;
    if (m->crawl_cycle != RSP_GAIT_REQUEST_T_CRAWL_CYCLE_MOVING && m->crawl_cycle != RSP_GAIT_REQUEST_T_CRAWL_CYCLE_PAPER)
        return no(reason, n, "unknown crawl cycle %d (0 moving, 1 paper)", m->crawl_cycle);
    o->crawl_cycle = m->crawl_cycle;
    if (m->snapshots < RSP_GAIT_REQUEST_T_SNAPSHOT_NONE || m->snapshots > RSP_GAIT_REQUEST_T_SNAPSHOT_PHASES)
        return no(reason, n, "unknown snapshot policy %d (0 none, 1 start, 2 phases)", m->snapshots);
    o->snapshots = m->snapshots;
    /* the tables this gait needs */
    const int crawl = m->gait != RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, trot = m->gait != RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    if (crawl && m->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL) {
        const int f = o->family ? o->family : RSPD_CRAWL_FAMILY;
        if (!rspd_tables_has_vi(t, f, o->step_height))
            return no(reason, n, "no crawl VI table for family %d at step height %.3f m is loaded", f,
                      o->step_height);
    }
    if (trot && m->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME && o->family && o->family != RSPD_TWO_AT_A_TIME_FAMILY)
        /* the gait's footholds are reachable with the stance yaw law of
         * family 6 only (rsp_zmp_gait.h: family 3's law reaches 18 cm of x) */
        return no(reason, n, "the two-at-a-time gait runs on IK family %d (0 for the default), got %d",
                  RSPD_TWO_AT_A_TIME_FAMILY, o->family);
    if (trot && !t->has_ik[RSPD_TWO_AT_A_TIME_FAMILY])
        return no(reason, n, "no IK table for family %d is loaded (the two-at-a-time gait needs it)",
                  RSPD_TWO_AT_A_TIME_FAMILY);
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_AUTO && o->family)
        return no(reason, n, "auto chooses each gait's own family; ik_family must be 0, got %d", o->family);
    return 0;
}
