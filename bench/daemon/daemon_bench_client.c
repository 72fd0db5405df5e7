/* The client side of the daemon benchmark (scripts/bench-daemon.sh; run
 * inside a private network namespace with rspd and rsp-fake-robot):
 *   latency MODE N [VMAX [AMAX]]
 *                 request-to-first-setpoint: send a crawl request (MODE
 *                 polish or no-polish, or two-at-a-time) at VMAX (default
 *                 crawl 1, two-at-a-time 1.3 rad/s) and AMAX (default 0:
 *                 the daemon's limit) and time the first joint setpoint
 *                 that carries its id; N times. The first run and the
 *                 repeats are reported apart: a repeated two-at-a-time
 *                 request finds its shape search in the daemon's cache.
 *   jitter SEC    setpoint inter-arrival over SEC seconds at the receiver:
 *                 p50 / p99 / max of |dt - period| and the sequence gaps.
 * Waits for rspd's heartbeat first (never a sleep): idle for latency (loaded,
 * its start-up sweep done, nothing planning), executing for jitter (the
 * stream of the gait the script started). Prints one line per figure; exit
 * 0, 1 on failure. */
#include "rsp/rsp_clock.h"
#include "rsp_gait_request_t.h"
#include "rsp_heartbeat_t.h"
#include "rsp_joint_setpoint_t.h"
#include "rsp_plan_status_t.h"

#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int rspd_up, want_state = RSP_HEARTBEAT_T_STATE_IDLE;
static int64_t want_id, last_seq;
static double t_first, t_sent;
static int final_state;
#define MAXS 200000
static double arrive[MAXS];
static int64_t seqs[MAXS];
static int ns, collecting;

static void on_hb(const lcm_recv_buf_t *rb, const char *ch, const rsp_heartbeat_t *m, void *u)
{
    (void)rb, (void)ch, (void)u;
    if (!strcmp(m->process, "rspd") && m->state == want_state)
        rspd_up = 1;
}

static void on_sp(const lcm_recv_buf_t *rb, const char *ch, const rsp_joint_setpoint_t *m, void *u)
{
    (void)rb, (void)ch, (void)u;
    const double t = rsp_clock_s();
    if (want_id && m->request_id == want_id && t_first == 0.0)
        t_first = t;
    if (collecting && ns < MAXS) {
        arrive[ns] = t;
        seqs[ns] = m->seq;
        ns++;
    }
    last_seq = m->seq;
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const rsp_plan_status_t *m, void *u)
{
    (void)rb, (void)ch, (void)u;
    if (m->request_id == want_id && m->state >= RSP_PLAN_STATUS_T_STATE_DONE)
        final_state = m->state;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void spin(lcm_t *l, double sec)
{
    const double end = rsp_clock_s() + sec;
    while (rsp_clock_s() < end)
        lcm_handle_timeout(l, 10);
}

static int request(lcm_t *l, int gait, int polish, double vmax, double amax, int64_t id)
{
    rsp_gait_request_t r;
    memset(&r, 0, sizeof r);
    r.request_id = id;
    r.gait = (int8_t)gait;
    r.cycles = 1;
    r.vmax = vmax > 0.0 ? vmax : gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL ? 1.0 : 1.3;
    r.amax = amax;
    r.polish = (int8_t)polish;
    struct timespec wall;
    clock_gettime(CLOCK_REALTIME, &wall);
    r.utime = (int64_t)wall.tv_sec * 1000000 + wall.tv_nsec / 1000;
    char sender[48];
    snprintf(sender, sizeof sender, "daemon_bench_client@%d", (int)getpid());
    r.sender = sender;
    return rsp_gait_request_t_publish(l, "RSP_GAIT_REQUEST", &r);
}

/* One request; its request-to-first-setpoint time into *lat. Waits for
 * the plan's end, since a new request would preempt it. */
static int timed_request(lcm_t *l, int gait, int polish, double vmax, double amax, int64_t id, double *lat)
{
    want_id = id;
    t_first = 0.0;
    final_state = 0;
    t_sent = rsp_clock_s();
    if (request(l, gait, polish, vmax, amax, want_id))
        return -1;
    while (t_first == 0.0 && !final_state && rsp_clock_s() - t_sent < 60.0)
        lcm_handle_timeout(l, 5);
    if (t_first == 0.0) {
        fprintf(stderr, "daemon_bench_client: no setpoint for request %lld\n", (long long)want_id);
        return -1;
    }
    *lat = t_first - t_sent;
    while (!final_state && rsp_clock_s() - t_sent < 300.0)
        lcm_handle_timeout(l, 20);
    return 0;
}

static int latency(lcm_t *l, int argc, char **argv)
{
    const int crawl = strcmp(argv[2], "two-at-a-time") != 0, polish = !strcmp(argv[2], "polish");
    const int n = argc > 3 ? atoi(argv[3]) : 3;
    const double vmax = argc > 4 ? atof(argv[4]) : 0.0, amax = argc > 5 ? atof(argv[5]) : 0.0;
    double lat[64];
    int k = 0;
    for (int i = 0; i < n && i < 64; i++, k++)
        if (timed_request(l, crawl ? RSP_GAIT_REQUEST_T_GAIT_CRAWL : RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, polish,
                          vmax, amax, 7000000 + 100 * (int64_t)getpid() % 1000000 + i, &lat[k]))
            return 1;
    if (k < 1)
        return 1;
    char limits[64] = "";
    if (vmax > 0.0 || amax > 0.0)
        snprintf(limits, sizeof limits, ", vmax %g, amax %g", vmax, amax);
    printf("request-to-first-setpoint (%s%s, %d runs): first %.1f ms", argv[2], limits, k, 1e3 * lat[0]);
    if (k > 1) {
        qsort(lat + 1, (size_t)(k - 1), sizeof lat[0], cmp);
        printf(", repeats median %.1f ms, min %.1f ms, max %.1f ms", 1e3 * lat[1 + (k - 1) / 2], 1e3 * lat[1],
               1e3 * lat[k - 1]);
    }
    printf("\n");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: daemon_bench_client latency polish|no-polish|two-at-a-time N [VMAX [AMAX]] | "
                        "jitter SEC\n");
        return 1;
    }
    lcm_t *l = lcm_create(NULL);
    if (!l)
        return 1;
    rsp_heartbeat_t_subscribe(l, "RSP_HEARTBEAT", on_hb, NULL);
    rsp_joint_setpoint_t_subscription_t *s = rsp_joint_setpoint_t_subscribe(l, "RSP_JOINT_SETPOINT", on_sp, NULL);
    rsp_joint_setpoint_t_subscription_set_queue_capacity(s, 100000);
    rsp_plan_status_t_subscribe(l, "RSP_PLAN_STATUS", on_status, NULL);
    if (!strcmp(argv[1], "jitter"))
        want_state = RSP_HEARTBEAT_T_STATE_EXECUTING;
    const double t0 = rsp_clock_s();
    while (!rspd_up && rsp_clock_s() - t0 < 60.0)
        lcm_handle_timeout(l, 50);
    if (!rspd_up) {
        fprintf(stderr, "daemon_bench_client: no rspd heartbeat (%s) within 60 s\n",
                want_state == RSP_HEARTBEAT_T_STATE_IDLE ? "idle" : "executing");
        return 1;
    }
    if (!strcmp(argv[1], "latency"))
        return latency(l, argc, argv);
    if (!strcmp(argv[1], "jitter")) {
        const double sec = atof(argv[2]);
        collecting = 1;
        spin(l, sec);
        collecting = 0;
        if (ns < 10) {
            fprintf(stderr, "daemon_bench_client: only %d setpoints\n", ns);
            return 1;
        }
        static double dev[MAXS];
        int nd = 0;
        int64_t gaps = 0;
        double sum = 0.0;
        for (int i = 1; i < ns; i++) {
            sum += arrive[i] - arrive[i - 1];
            if (seqs[i] != seqs[i - 1] + 1)
                gaps += seqs[i] - seqs[i - 1] - 1;
        }
        const double period = (arrive[ns - 1] - arrive[0]) / (seqs[ns - 1] - seqs[0]);
        for (int i = 1; i < ns; i++)
            if (seqs[i] == seqs[i - 1] + 1)
                dev[nd++] = fabs(arrive[i] - arrive[i - 1] - period);
        qsort(dev, (size_t)nd, sizeof dev[0], cmp);
        printf("setpoint stream at the receiver over %.0f s: %d setpoints, %.1f Hz, period jitter p50 %.1f us, "
               "p99 %.1f us, max %.1f us, %lld lost\n",
               sec, ns, 1.0 / period, 1e6 * dev[nd / 2], 1e6 * dev[(int)(0.99 * (nd - 1))], 1e6 * dev[nd - 1],
               (long long)gaps);
        (void)sum;
        return 0;
    }
    return 1;
}
