/* Test helper for the loopback tests: a flood of bad gait requests (crawl,
 * 1 cycle, vmax 0: every one is REJECTED by the daemon's validation), N of
 * them with ids 1..N from one sender at --rate per second, then the
 * unanswered ones resent (2,000/s at most) until each has a REJECTED status or
 * --timeout passes. Prints one JSON line {"sent", "resent", "answered",
 * "rejected", "other", "seconds"} and exits 0 when every id was answered
 * REJECTED, 3 otherwise.
 *   rsp_test_send_flood [--url URL] [--count N] [--rate HZ] [--timeout SEC] [--sender NAME] */
#include "rsp_gait_request_t.h"
#include "rsp_plan_status_t.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define FLOOD_MAX 1000000
/* Resends per round at most, a round every RESEND_PERIOD_S: within the
 * daemon's request queue (100 messages). */
#define RESEND_BATCH 100
#define RESEND_PERIOD_S 0.05

static unsigned char *answered; /* per id: 0 none, 1 rejected, 2 another state */
static long long n_answered, n_rejected, n_other;
static int count;

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const rsp_plan_status_t *m, void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    if (m->request_id < 1 || m->request_id > count || answered[m->request_id - 1])
        return;
    const int rej = m->state == RSP_PLAN_STATUS_T_STATE_REJECTED;
    answered[m->request_id - 1] = rej ? 1 : 2;
    n_answered++;
    if (rej)
        n_rejected++;
    else
        n_other++;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int send_one(lcm_t *l, rsp_gait_request_t *r, int64_t id)
{
    struct timespec wall;
    clock_gettime(CLOCK_REALTIME, &wall);
    r->request_id = id;
    r->utime = (int64_t)wall.tv_sec * 1000000 + wall.tv_nsec / 1000;
    return rsp_gait_request_t_publish(l, "RSP_GAIT_REQUEST", r);
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    double rate = 12500.0, timeout = 60.0;
    char sender[64];
    snprintf(sender, sizeof sender, "flood@%d", (int)getpid());
    count = 20000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) {
            fprintf(stderr, "send_flood: %s needs a value\n", a);
            return 2;
        }
        if (!strcmp(a, "--url"))
            url = v;
        else if (!strcmp(a, "--count"))
            count = atoi(v);
        else if (!strcmp(a, "--rate"))
            rate = strtod(v, NULL);
        else if (!strcmp(a, "--timeout"))
            timeout = strtod(v, NULL);
        else if (!strcmp(a, "--sender"))
            snprintf(sender, sizeof sender, "%s", v);
        else {
            fprintf(stderr, "send_flood: unknown option '%s'\n", a);
            return 2;
        }
        i++;
    }
    if (count < 1 || count > FLOOD_MAX || !(rate > 0.0) || !(timeout > 0.0)) {
        fprintf(stderr, "send_flood: --count 1..%d, --rate and --timeout > 0\n", FLOOD_MAX);
        return 2;
    }
    answered = calloc((size_t)count, 1);
    lcm_t *l = lcm_create(url);
    if (!answered || !l) {
        fprintf(stderr, "send_flood: out of memory or lcm_create failed\n");
        return 1;
    }
    rsp_plan_status_t_subscription_t *sub = rsp_plan_status_t_subscribe(l, "RSP_PLAN_STATUS", on_status, NULL);
    rsp_plan_status_t_subscription_set_queue_capacity(sub, 100000);
    rsp_gait_request_t r;
    memset(&r, 0, sizeof r);
    r.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    r.cycles = 1;
    r.vmax = 0.0;
    r.sender = sender;
    const double t0 = now(), end = t0 + timeout;
    double next_resend = 0.0;
    long long sent = 0, resent = 0;
    int cursor = 0, failed = 0;
    while (n_answered < count && now() < end) {
        const double t = now();
        while (sent < count && t >= t0 + (double)sent / rate)
            failed |= send_one(l, &r, ++sent) != 0;
        if (sent == count && t >= next_resend) {
            /* the unanswered ones, a batch per round, cycling through the ids */
            for (int k = 0, batch = 0; k < count && batch < RESEND_BATCH; k++, cursor = (cursor + 1) % count)
                if (!answered[cursor]) {
                    failed |= send_one(l, &r, cursor + 1) != 0;
                    resent++;
                    batch++;
                }
            next_resend = t + RESEND_PERIOD_S;
        }
        lcm_handle_timeout(l, sent < count ? 0 : 20);
    }
    while (lcm_handle_timeout(l, 100) > 0) /* statuses still on their way */
        ;
    printf("{\"sent\": %lld, \"resent\": %lld, \"answered\": %lld, \"rejected\": %lld, \"other\": %lld, "
           "\"publish_failed\": %s, \"seconds\": %.3f}\n",
           sent, resent, n_answered, n_rejected, n_other, failed ? "true" : "false", now() - t0);
    rsp_plan_status_t_unsubscribe(l, sub);
    lcm_destroy(l);
    free(answered);
    return n_rejected == count && !failed ? 0 : 3;
}
