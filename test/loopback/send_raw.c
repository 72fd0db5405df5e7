/* Test helper for the loopback tests: publishes one gait_request_t exactly
 * as given (no client-side checks, so the daemon's own validation is what is
 * tested), resending every 0.5 s until a plan_status_t for its id arrives,
 * then prints "STATE reason" of the first final answer (rejected, done,
 * aborted; or the first status with --first) and exits 0; 3 on timeout.
 *   rsp_test_send_raw [--url URL] [--timeout SEC] [--first] key=value ...
 * keys: id gait cycles distance vmax amax step_height step_length ik_family
 * polish crawl_cycle snapshots sender utime; values are strtod/strtoll text, so nan and
 * inf work. utime defaults to the wall clock at each send (+ utime_offset
 * seconds, a key too), sender to "send_raw@PID". */
#include "rsp_gait_request_t.h"
#include "rsp_plan_status_t.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int64_t want;
static int got, first_only;
static char line[512];

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const rsp_plan_status_t *m, void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    if (m->request_id != want || got)
        return;
    const int final = m->state == RSP_PLAN_STATUS_T_STATE_REJECTED || m->state == RSP_PLAN_STATUS_T_STATE_DONE ||
                      m->state == RSP_PLAN_STATUS_T_STATE_ABORTED;
    static const char *names[] = {"?", "ACCEPTED", "PLANNING", "EXECUTING", "DONE", "REJECTED", "ABORTED"};
    if (final || first_only) {
        snprintf(line, sizeof line, "%s %s", m->state >= 1 && m->state <= 6 ? names[m->state] : "?", m->reason);
        got = 1;
    }
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    double timeout = 20.0;
    rsp_gait_request_t r;
    memset(&r, 0, sizeof r);
    r.request_id = 1000 + (int64_t)(now() * 1000) % 1000000;
    char sender[64];
    snprintf(sender, sizeof sender, "send_raw@%d", (int)getpid());
    r.sender = sender;
    int64_t fixed_utime = 0;
    double utime_offset = 0.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--url") && i + 1 < argc) {
            url = argv[++i];
            continue;
        }
        if (!strcmp(a, "--timeout") && i + 1 < argc) {
            timeout = strtod(argv[++i], NULL);
            continue;
        }
        if (!strcmp(a, "--first")) {
            first_only = 1;
            continue;
        }
        const char *eq = strchr(a, '=');
        if (!eq) {
            fprintf(stderr, "send_raw: expected key=value, got '%s'\n", a);
            return 2;
        }
        const size_t k = (size_t)(eq - a);
        const char *v = eq + 1;
#define KEY(name) (k == strlen(name) && !strncmp(a, name, k))
        if (KEY("id"))
            r.request_id = strtoll(v, NULL, 10);
        else if (KEY("gait"))
            r.gait = (int8_t)strtol(v, NULL, 10);
        else if (KEY("cycles"))
            r.cycles = (int32_t)strtol(v, NULL, 10);
        else if (KEY("distance"))
            r.distance = strtod(v, NULL);
        else if (KEY("vmax"))
            r.vmax = strtod(v, NULL);
        else if (KEY("amax"))
            r.amax = strtod(v, NULL);
        else if (KEY("step_height"))
            r.step_height = strtod(v, NULL);
        else if (KEY("step_length"))
            r.step_length = strtod(v, NULL);
        else if (KEY("ik_family"))
            r.ik_family = (int8_t)strtol(v, NULL, 10);
        else if (KEY("polish"))
            r.polish = (int8_t)strtol(v, NULL, 10);
        else if (KEY("snapshots"))
            r.snapshots = (int8_t)strtol(v, NULL, 10);
        else if (KEY("crawl_cycle"))
            r.crawl_cycle = (int8_t)strtol(v, NULL, 10);
        else if (KEY("sender"))
            r.sender = (char *)v;
        else if (KEY("utime"))
            fixed_utime = strtoll(v, NULL, 10);
        else if (KEY("utime_offset"))
            utime_offset = strtod(v, NULL);
        else {
            fprintf(stderr, "send_raw: unknown key '%.*s'\n", (int)k, a);
            return 2;
        }
    }
    want = r.request_id;
    lcm_t *l = lcm_create(url);
    if (!l) {
        fprintf(stderr, "send_raw: lcm_create failed\n");
        return 1;
    }
    rsp_plan_status_t_subscribe(l, "RSP_PLAN_STATUS", on_status, NULL);
    const double end = now() + timeout;
    double next = 0.0;
    while (!got && now() < end) {
        if (now() >= next) {
            struct timespec wall;
            clock_gettime(CLOCK_REALTIME, &wall);
            r.utime = fixed_utime ? fixed_utime
                                  : (int64_t)wall.tv_sec * 1000000 + wall.tv_nsec / 1000 + (int64_t)(utime_offset * 1e6);
            rsp_gait_request_t_publish(l, "RSP_GAIT_REQUEST", &r);
            next = now() + 0.5;
        }
        lcm_handle_timeout(l, 50);
    }
    lcm_destroy(l);
    if (!got) {
        fprintf(stderr, "send_raw: no final status for request %lld\n", (long long)want);
        return 3;
    }
    printf("%s\n", line);
    return 0;
}
