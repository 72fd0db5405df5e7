/* Unit test of rspd's parts that need no LCM, tables or threads: the
 * robot's limits as options (rspd_config.h), the request contract's vmax and
 * amax rules (rspd_request.h), request freshness and robot-state trust
 * (rspd_guard.h), the shape cache (rspd_shape_cache.h) and the request
 * log's record writer and flood rule (rspd_log.h, rspd_status.h). The
 * loopback tests (test/loopback) run the daemon itself. */
#include "rspd_config.h"
#include "rspd_guard.h"
#include "rspd_log.h"
#include "rspd_request.h"
#include "rspd_shape_cache.h"
#include "rspd_status.h"
#include "json_out.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int failures;

#define CHECK(c)                                                                 \
    do {                                                                         \
        if (!(c)) {                                                              \
            fprintf(stderr, "test_rspd:%d: check failed: %s\n", __LINE__, #c); \
            failures++;                                                          \
        }                                                                        \
    } while (0)

static int parse(rspd_config_t *c, const char *a1, const char *a2, const char *a3, const char *a4)
{
    char *argv[6] = {"rspd", (char *)a1, (char *)a2, (char *)a3, (char *)a4, NULL};
    int argc = 1;
    while (argc < 5 && argv[argc])
        argc++;
    return rspd_config_parse(c, argc, argv);
}

/* The joint-speed limit's default: the model's. */
static double parse_vmax_default(void)
{
    rspd_config_t c;
    char *argv[] = {(char *)"rspd", NULL};
    return rspd_config_parse(&c, 1, argv) == 0 ? c.vmax : -1.0;
}

static void test_config(void)
{
    rspd_config_t c;
    CHECK(parse(&c, NULL, NULL, NULL, NULL) == 0 && c.amax == RSPD_AMAX_DEFAULT);
    CHECK(parse(&c, "--amax", "15", NULL, NULL) == 0 && c.amax == 15.0);
    CHECK(parse(&c, "--max-joint-accel", "12", NULL, NULL) == 0 && c.amax == 12.0);
    CHECK(parse(&c, "--max-joint-speed", "2", NULL, NULL) == 0 && c.vmax == 2.0);
    CHECK(parse(&c, "--max-joint-speed", "0", NULL, NULL) == -1);
    CHECK(parse(&c, "--max-joint-speed", "nan", NULL, NULL) == -1);
    CHECK(parse(&c, "--amax", "0.05", NULL, NULL) == -1);
    CHECK(parse(&c, "--amax", "5000", NULL, NULL) == -1);
    CHECK(parse(&c, "--amax", "nan", NULL, NULL) == -1);
    CHECK(parse(&c, "--amax", "inf", NULL, NULL) == -1);
    CHECK(parse(&c, "--amax", "0", NULL, NULL) == -1);
    char path[] = "/tmp/test_rspd_XXXXXX";
    const int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0)
        return;
    const char text[] = "# the robot's joint-acceleration limit\namax = 7.5\n";
    CHECK(write(fd, text, sizeof text - 1) == (ssize_t)(sizeof text - 1));
    close(fd);
    CHECK(parse(&c, "--config", path, NULL, NULL) == 0 && c.amax == 7.5);
    CHECK(parse(&c, "--config", path, "--amax", "12") == 0 && c.amax == 12.0); /* the flag wins */
    unlink(path);
}

/* A request at amax a against the limit; returns the validation's result. */
static int validate(double a, double limit, int gait, rspd_request_t *o, char *why, size_t n)
{
    rspd_tables_t t;
    memset(&t, 0, sizeof t);
    t.has_ik[6] = 1; /* what rspd keeps of validated tables (rspd_tables_drop_data) */
    t.n_vi = 1;
    t.vi_family[0] = 3;
    t.vi_step_height[0] = 0.06;
    rsp_gait_request_t m;
    memset(&m, 0, sizeof m);
    m.request_id = 7;
    m.gait = (int8_t)gait;
    m.cycles = 2;
    m.vmax = 1.3;
    m.amax = a;
    why[0] = 0;
    const rspd_limits_t limits = {.vmax = 2.0, .amax = limit};
    return rspd_request_validate(&m, &t, &limits, o, why, n);
}

/* m against the two-at-a-time's table only and the robot's 2 rad/s, 20 rad/s^2. */
static int validate_message(const rsp_gait_request_t *m, rspd_request_t *o, char *why, size_t n)
{
    rspd_tables_t t;
    memset(&t, 0, sizeof t);
    t.has_ik[6] = 1; /* what rspd keeps of validated tables (rspd_tables_drop_data) */
    const rspd_limits_t limits = {.vmax = 2.0, .amax = 20.0};
    return rspd_request_validate(m, &t, &limits, o, why, n);
}

static void test_request(void)
{
    rspd_request_t o;
    char why[256];
    CHECK(validate(0.0, 20.0, RSP_GAIT_REQUEST_T_GAIT_CRAWL, &o, why, sizeof why) == 0 && o.amax == 20.0);
    CHECK(validate(0.0, 7.0, RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, &o, why, sizeof why) == 0 && o.amax == 7.0);
    CHECK(validate(10.0, 20.0, RSP_GAIT_REQUEST_T_GAIT_AUTO, &o, why, sizeof why) == 0 && o.amax == 10.0);
    CHECK(validate(20.0, 20.0, RSP_GAIT_REQUEST_T_GAIT_CRAWL, &o, why, sizeof why) == 0 && o.amax == 20.0);
    CHECK(validate(RSPD_AMAX_MIN, 20.0, RSP_GAIT_REQUEST_T_GAIT_CRAWL, &o, why, sizeof why) == 0);
    /* above the limit: rejected, never clamped, and the reason says so */
    CHECK(validate(20.5, 20.0, RSP_GAIT_REQUEST_T_GAIT_CRAWL, &o, why, sizeof why) == -1);
    CHECK(strstr(why, "amax 20.5") && strstr(why, "above") && strstr(why, "limit 20"));
    const double bad[] = {NAN, INFINITY, -INFINITY, -1.0, 0.05, 1e9};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK(validate(bad[i], 20.0, RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, &o, why, sizeof why) == -1);
        CHECK(strncmp(why, "amax", 4) == 0);
    }
    /* above the robot's joint-speed limit (2 rad/s here): rejected naming it */
    rsp_gait_request_t m;
    memset(&m, 0, sizeof m);
    m.request_id = 8;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
    m.cycles = 1;
    m.vmax = 2.5;
    CHECK(validate_message(&m, &o, why, sizeof why) == -1);
    CHECK(strstr(why, "vmax 2.5 rad/s is above the robot's joint-speed limit 2 rad/s"));
    CHECK(parse_vmax_default() == 1.0);
    /* a stop carries no limits */
    CHECK(validate(NAN, 20.0, RSP_GAIT_REQUEST_T_GAIT_STOP, &o, why, sizeof why) == 0);
    /* only reset-robot names a robot, and only a positive id */
    memset(&m, 0, sizeof m);
    m.request_id = 9;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT;
    m.robot_id = 4242;
    CHECK(validate_message(&m, &o, why, sizeof why) == 0 && o.robot_id == 4242);
    m.robot_id = -1;
    CHECK(validate_message(&m, &o, why, sizeof why) == -1 && strstr(why, "robot_id -1"));
    rsp_gait_request_t m2 = m;
    m2.robot_id = 4243; /* the same id with another robot is another payload */
    CHECK(rspd_request_digest(&m) != rspd_request_digest(&m2));
    m.robot_id = 5;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    CHECK(validate_message(&m, &o, why, sizeof why) == -1 && strstr(why, "only reset-robot"));
    m.gait = RSP_GAIT_REQUEST_T_GAIT_STOP; /* a stop is honoured whatever else it carries */
    CHECK(validate_message(&m, &o, why, sizeof why) == 0);
}

static rsp_zmp_optimal_result_t result(int found, double speed, double L)
{
    rsp_zmp_optimal_result_t r;
    memset(&r, 0, sizeof r);
    r.found = found;
    r.speed_mps = speed;
    r.shape[RSP_ZMP_SHAPE_L] = r.step_length = L;
    r.shape[RSP_ZMP_SHAPE_TS] = 0.47;
    r.shape[RSP_ZMP_SHAPE_K] = 0.1;
    r.shape[RSP_ZMP_SHAPE_F] = 0.35;
    r.evals = 37;
    return r;
}

static void test_cache_lookup(rspd_shape_cache_t *c)
{
    rspd_shape_cache_init(c);
    const rspd_shape_key_t a = {1.3, 20.0, 0.06, NAN, 0, 0}, a_fixed = {1.3, 20.0, 0.06, 0.2, 0, 0}, b = {1.0, 20.0, 0.06, NAN, 0, 0};
    CHECK(rspd_shape_cache_find(c, &a) == NULL);
    CHECK(rspd_shape_cache_nearest(c, &a) == NULL);
    rsp_zmp_optimal_result_t r = result(1, 0.1677, 0.31);
    rspd_shape_cache_put(c, &a, &r);
    const rsp_zmp_optimal_result_t *hit = rspd_shape_cache_find(c, &a);
    CHECK(hit && hit->speed_mps == 0.1677 && hit->evals == 37);
    CHECK(rspd_shape_cache_find(c, &a_fixed) == NULL); /* a given step length is another key */
    const rspd_shape_key_t a_crawl = {1.3, 20.0, 0.06, NAN, 3, 0};
    CHECK(rspd_shape_cache_find(c, &a_crawl) == NULL); /* and another family */
    const rspd_shape_key_t a_paper = {1.3, 20.0, 0.06, NAN, 0, RSP_GAIT_REQUEST_T_CRAWL_CYCLE_PAPER};
    CHECK(rspd_shape_cache_find(c, &a_paper) == NULL); /* and another crawl cycle */
    CHECK(rspd_shape_cache_find(c, &b) == NULL);
    const rspd_shape_entry_t *w = rspd_shape_cache_nearest(c, &b);
    CHECK(w && w->key.vmax == 1.3);
    /* a search that found nothing is cached but never a start */
    const rspd_shape_key_t far = {1.05, 20.0, 0.06, 0.9, 0, 0};
    rsp_zmp_optimal_result_t none = result(0, 0.0, 0.0);
    rspd_shape_cache_put(c, &far, &none);
    CHECK(rspd_shape_cache_find(c, &far) && !rspd_shape_cache_find(c, &far)->found);
    w = rspd_shape_cache_nearest(c, &b);
    CHECK(w && w->key.vmax == 1.3);
    /* nearest by vmax first */
    const rspd_shape_key_t d = {2.0, 5.0, 0.06, NAN, 0, 0};
    rsp_zmp_optimal_result_t rd = result(1, 0.2, 0.31);
    rspd_shape_cache_put(c, &d, &rd);
    w = rspd_shape_cache_nearest(c, &(rspd_shape_key_t){1.9, 20.0, 0.06, NAN, 0, 0});
    CHECK(w && w->key.vmax == 2.0);
    w = rspd_shape_cache_nearest(c, &(rspd_shape_key_t){1.4, 5.0, 0.06, NAN, 0, 0});
    CHECK(w && w->key.vmax == 1.3);
    CHECK(c->hits == 3 && c->misses == 5);
}

static void test_cache_replacement(rspd_shape_cache_t *c)
{
    rspd_shape_cache_init(c);
    rsp_zmp_optimal_result_t r = result(1, 0.1, 0.31);
    for (int i = 0; i < RSPD_SHAPE_CACHE_N; i++) {
        const rspd_shape_key_t k = {1.0 + 0.1 * i, 20.0, 0.06, NAN, 0, 0};
        r.speed_mps = 0.1 + 0.001 * i;
        rspd_shape_cache_put(c, &k, &r);
    }
    const rspd_shape_key_t first = {1.0, 20.0, 0.06, NAN, 0, 0}, second = {1.1, 20.0, 0.06, NAN, 0, 0};
    CHECK(rspd_shape_cache_find(c, &first) != NULL); /* now the most recently used */
    const rspd_shape_key_t extra = {9.0, 20.0, 0.06, NAN, 0, 0};
    rspd_shape_cache_put(c, &extra, &r);
    CHECK(rspd_shape_cache_find(c, &first) != NULL);
    CHECK(rspd_shape_cache_find(c, &second) == NULL); /* the least recently used went */
    CHECK(rspd_shape_cache_find(c, &extra) != NULL);
    /* putting a key again replaces its entry, not another one */
    r.speed_mps = 0.5;
    rspd_shape_cache_put(c, &extra, &r);
    CHECK(rspd_shape_cache_find(c, &extra)->speed_mps == 0.5);
    CHECK(rspd_shape_cache_find(c, &first) != NULL);
}

static void test_search_params(rspd_shape_cache_t *c)
{
    rsp_zmp_optimal_params_t d, o;
    rsp_zmp_optimal_params_default(&d);
    const rspd_shape_key_t free_L = {1.3, 20.0, 0.06, NAN, 0, 0}, fixed = {1.3, 20.0, 0.06, 0.22, 0, 0};
    rspd_shape_search_params(&free_L, NULL, &o);
    CHECK(isnan(o.start[RSP_ZMP_SHAPE_L]) && o.max_evals == d.max_evals && o.lo[0] == d.lo[0] && o.hi[0] == d.hi[0]);
    rspd_shape_search_params(&fixed, NULL, &o);
    CHECK(o.lo[RSP_ZMP_SHAPE_L] == 0.22 && o.hi[RSP_ZMP_SHAPE_L] == 0.22 && o.start[RSP_ZMP_SHAPE_L] == 0.22);
    rspd_shape_cache_init(c);
    rsp_zmp_optimal_result_t r = result(1, 0.17, 0.5); /* L outside the free search's bounds */
    rspd_shape_cache_put(c, &(rspd_shape_key_t){1.0, 20.0, 0.06, 0.5, 0, 0}, &r);
    const rspd_shape_entry_t *w = rspd_shape_cache_nearest(c, &free_L);
    CHECK(w != NULL);
    rspd_shape_search_params(&free_L, w, &o);
    CHECK(o.max_evals == RSPD_SHAPE_WARM_EVALS && o.start[RSP_ZMP_SHAPE_L] == d.hi[RSP_ZMP_SHAPE_L]);
    CHECK(o.start[RSP_ZMP_SHAPE_TS] == 0.47 && o.start[RSP_ZMP_SHAPE_K] == 0.1 && o.start[RSP_ZMP_SHAPE_F] == 0.35);
    rspd_shape_search_params(&fixed, w, &o);
    CHECK(o.start[RSP_ZMP_SHAPE_L] == 0.22 && o.max_evals == RSPD_SHAPE_WARM_EVALS);
}

/* The log's strings from outside (LCM URL, table paths) are escaped whole,
 * never cut. */
static void test_json_quote(void)
{
    char b[64];
    CHECK(json_quote("udpm://239.255.76.67:7667?ttl=0", b, sizeof b) == 0 &&
          !strcmp(b, "\"udpm://239.255.76.67:7667?ttl=0\""));
    CHECK(json_quote("a\"b\\c\nd\x01", b, sizeof b) == 0 && !strcmp(b, "\"a\\\"b\\\\c\\nd\\u0001\""));
    CHECK(json_quote("0123456789", b, 8) == -1 && !strcmp(b, "\"\""));
}

/* Statuses and events into the JSON-lines log (an in-process memq:// LCM):
 * one valid JSON object per line however the reason is written, and a
 * resend recognised. python3 parses the file, as an operator's tool would. */
static void test_status_log(void)
{
    char dir[] = "/tmp/test_rspd_XXXXXX", path[128], cmd[400], why[200] = "";
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/requests.jsonl", dir);
    lcm_t *lcm = lcm_create("memq://");
    CHECK(lcm != NULL);
    static rspd_status_store_t st;
    CHECK(lcm && rspd_status_init(&st, lcm, path, why, sizeof why) == 0);
    rspd_status_info_t info;
    memset(&info, 0, sizeof info);
    info.speed_mps = NAN; /* not a JSON number: written as null */
    rspd_status_report(&st, 7, RSP_PLAN_STATUS_T_STATE_REJECTED, "a \"quoted\" \\ reason\nover two lines", &info);
    CHECK(rspd_status_resend(&st, 7) == 1 && rspd_status_resend(&st, 8) == 0);
    CHECK(rspd_status_state(&st, 7) == RSP_PLAN_STATUS_T_STATE_REJECTED);
    rspd_status_log(&st, "note", "\"x\": 1");
    /* a running request's status survives a flood of other ids, and an
     * answer to a replay of its id leaves it as it was */
    info.speed_mps = 0.18;
    info.progress = 0.4;
    rspd_status_report(&st, 50, RSP_PLAN_STATUS_T_STATE_EXECUTING, "", &info);
    for (int i = 0; i < 3 * RSPD_RECENT; i++)
        rspd_status_report(&st, 1000 + i, RSP_PLAN_STATUS_T_STATE_REJECTED, "bad", NULL);
    rspd_status_answer(&st, 50, RSP_PLAN_STATUS_T_STATE_REJECTED, "replayed", 1);
    rspd_status_info_t kept;
    CHECK(rspd_status_info(&st, 50, &kept) == 1 && kept.speed_mps == 0.18 && kept.progress == 0.4);
    CHECK(rspd_status_state(&st, 50) == RSP_PLAN_STATUS_T_STATE_EXECUTING);
    CHECK(rspd_status_state(&st, 1000) == 0); /* the oldest finished ones went */
    rspd_status_close(&st);
    lcm_destroy(lcm);
    /* every line parses (python3), and the reason is escaped, not cut */
    snprintf(cmd, sizeof cmd, "python3 -c 'import json,sys; [json.loads(l) for l in open(sys.argv[1])]' %s", path);
    CHECK(system(cmd) == 0);
    FILE *f = fopen(path, "r");
    char line[2048];
    int lines = 0, escaped = 0, note = 0;
    while (f && fgets(line, sizeof line, f)) {
        lines++;
        escaped |= strstr(line, "\"a \\\"quoted\\\" \\\\ reason\\nover two lines\"") != NULL;
        note |= strstr(line, "\"event\": \"note\"") != NULL && strstr(line, "\"x\": 1") != NULL;
    }
    if (f)
        fclose(f);
    CHECK(escaped && note && lines >= 2);
    unlink(path);
    rmdir(dir);
}

/* Faults for the record writer: the next write(2) writes only its first
 * fault_short bytes (to fault_fd), or fails with fault_errno; fault_count
 * writes are affected. */
static int fault_fd = -1, fault_count, fault_short, fault_errno;

static ssize_t faulty_write(int fd, const void *buf, size_t n)
{
    if (fault_count > 0) {
        fault_count--;
        if (fault_errno) {
            errno = fault_errno;
            return -1;
        }
        return write(fault_fd >= 0 ? fault_fd : fd, buf, (size_t)fault_short < n ? (size_t)fault_short : n);
    }
    return write(fault_fd >= 0 ? fault_fd : fd, buf, n);
}

/* The file's lines: count, whether every one parses as JSON (python3), and
 * its text for strstr. */
static int log_lines(const char *path, int *all_json, char *text, size_t n)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd,
             "python3 -c 'import json,sys; [json.loads(l) for l in open(sys.argv[1], encoding=\"utf-8\")]' %s 2> /dev/null",
             path);
    *all_json = system(cmd) == 0;
    FILE *f = fopen(path, "r");
    size_t len = f ? fread(text, 1, n - 1, f) : 0;
    text[len] = '\0';
    if (f)
        fclose(f);
    int lines = 0;
    for (size_t i = 0; i < len; i++)
        lines += text[i] == '\n';
    return lines;
}

/* Whole lines or nothing: a write that fails (ENOSPC) or stops short drops
 * its record without a trace in the file, the next record written is
 * preceded by a log_resumed record with the count, a fragment that cannot
 * be cut off again is confined to a line of its own, and a record longer
 * than the buffer is cut at a field boundary and says so. */
static void test_log_writer(void)
{
    char dir[] = "/tmp/test_rspd_log_XXXXXX", path[128], why[200] = "";
    static char text[200000];
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/requests.jsonl", dir);
    static rspd_log_t l;
    CHECK(rspd_log_open(&l, path, why, sizeof why) == 0);
    l.write_fn = faulty_write;
    CHECK(rspd_log_record(&l, 1, "\"event\": \"a\"") == 0);
    fault_count = 1, fault_short = 17, fault_errno = 0; /* the disk fills up mid-record */
    CHECK(rspd_log_record(&l, 2, "\"event\": \"b\", \"x\": 12345") != 0);
    fault_count = 3, fault_errno = ENOSPC;
    for (int i = 0; i < 3; i++)
        CHECK(rspd_log_record(&l, 3 + i, "\"event\": \"c\"") != 0);
    CHECK(l.write_errors == 4 && l.short_writes == 1 && l.dropped == 4 && l.dropped_pending == 4 && !l.broken_line);
    CHECK(rspd_log_record(&l, 10, "\"event\": \"d\"") == 0); /* space is back */
    CHECK(l.dropped_pending == 0 && l.records == 3);
    int ok = 0;
    int lines = log_lines(path, &ok, text, sizeof text);
    CHECK(ok && lines == 3);
    CHECK(strstr(text, "{\"wall_us\": 1, \"event\": \"a\"}\n{\"wall_us\": 10, \"event\": \"log_resumed\", \"dropped\": 4, "
                       "\"dropped_since_wall_us\": 2, \"errno\": 28, ") == text);
    CHECK(strstr(text, "}\n{\"wall_us\": 10, \"event\": \"d\"}\n") != NULL);
    /* a fragment that cannot be cut off (lseek fails on a pipe): the next
     * record starts on a fresh line; every other line still parses */
    const int file_fd = l.fd;
    int pipe_fd[2];
    CHECK(pipe(pipe_fd) == 0);
    l.fd = pipe_fd[1];
    fault_fd = file_fd;
    fault_count = 1, fault_short = 9, fault_errno = 0;
    CHECK(rspd_log_record(&l, 11, "\"event\": \"e\"") != 0 && l.broken_line == 1);
    CHECK(rspd_log_record(&l, 12, "\"event\": \"f\"") == 0 && l.broken_line == 0);
    l.fd = file_fd;
    fault_fd = -1;
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    lines = log_lines(path, &ok, text, sizeof text);
    CHECK(!ok && lines == 6 && strstr(text, "\n{\"wall_us\n{\"wall_us\": 12, \"event\": \"log_resumed\", \"dropped\": 1") != NULL);
    /* too long: cut at the last whole field, marked, still one JSON line */
    static char big[3 * RSPD_LOG_RECORD_MAX];
    size_t off = 0;
    for (int i = 0; off + 40 < sizeof big; i++)
        off += (size_t)snprintf(big + off, sizeof big - off, "%s\"f%d\": [%d, \"a,b}\"]", i ? ", " : "", i, i);
    CHECK(rspd_log_record(&l, 13, big) == 0 && l.truncated == 1);
    rspd_log_close(&l);
    unlink(path);
    CHECK(rspd_log_open(&l, path, why, sizeof why) == 0);
    CHECK(rspd_log_record(&l, 14, big) == 0);
    rspd_log_close(&l);
    lines = log_lines(path, &ok, text, sizeof text);
    const size_t len = strlen(text);
    CHECK(ok && lines == 1 && len <= RSPD_LOG_RECORD_MAX && len > RSPD_LOG_RECORD_MAX - 40);
    CHECK(len > 30 && !strcmp(text + len - 22, "], \"truncated\": true}\n"));
    unlink(path);
    /* a real device with no space: ENOSPC from write(2) */
    CHECK(rspd_log_open(&l, "/dev/full", why, sizeof why) == 0);
    CHECK(rspd_log_record(&l, 1, "\"event\": \"g\"") != 0 && l.write_errors == 1 && l.last_errno == ENOSPC);
    rspd_log_close(&l);
    rmdir(dir);
}

/* Strings from outside (a sender's name) are escaped to valid JSON and
 * valid UTF-8, and cut only between characters. */
static void test_log_quote(void)
{
    char b[64];
    CHECK(rspd_log_quote("a\"b\\c\nd\x01\x7f", b, sizeof b) == 0 && !strcmp(b, "\"a\\\"b\\\\c\\nd\\u0001\\u007f\""));
    CHECK(rspd_log_quote("caf\xc3\xa9 \xe2\x82\xac", b, sizeof b) == 0 && !strcmp(b, "\"caf\xc3\xa9 \xe2\x82\xac\""));
    /* a lone continuation byte, an overlong '/', a surrogate, a cut sequence */
    CHECK(rspd_log_quote("\x80x\xc0\xaf\xed\xa0\x80\xe2\x82", b, sizeof b) == 0 &&
          !strcmp(b, "\"\\ufffdx\\ufffd\\ufffd\\ufffd\\ufffd\\ufffd\\ufffd\\ufffd\""));
    CHECK(rspd_log_quote("abc\"def", b, 7) == 1 && !strcmp(b, "\"abc\""));
    CHECK(rspd_log_quote("\x01", b, 8) == 1 && !strcmp(b, "\"\""));
    CHECK(rspd_log_quote("x", b, 2) == -1);
}

static int statuses_heard, last_lost, last_snap_failures;
static void on_plan_status(const lcm_recv_buf_t *rb, const char *ch, const rsp_plan_status_t *m, void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    statuses_heard++;
    last_lost = m->log_records_lost;
    last_snap_failures = m->snapshot_failures;
}

/* The status store over a failing log: a status says how many of its
 * request's records are missing (its own included) and how many of its
 * snapshots failed; the counters for the heartbeat add up. A flood of 20,000
 * rejections grows the log by far less than 1 MB, and every rejection is in
 * it: as a full record or counted in a summary. */
static void test_status_faults(void)
{
    char dir[] = "/tmp/test_rspd_st_XXXXXX", path[128], why[200] = "";
    static char text[200000];
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/requests.jsonl", dir);
    lcm_t *lcm = lcm_create("memq://");
    CHECK(lcm != NULL);
    if (!lcm)
        return;
    rsp_plan_status_t_subscription_t *sub = rsp_plan_status_t_subscribe(lcm, "RSP_PLAN_STATUS", on_plan_status, NULL);
    CHECK(sub != NULL);
    static rspd_status_store_t st;
    CHECK(rspd_status_init(&st, lcm, path, why, sizeof why) == 0);
    st.log.write_fn = faulty_write;
    fault_count = 2, fault_errno = ENOSPC;
    rspd_status_report(&st, 5, RSP_PLAN_STATUS_T_STATE_ACCEPTED, "crawl", NULL);
    CHECK(lcm_handle_timeout(lcm, 100) > 0 && last_lost == 1);
    rspd_status_snapshot_failed(&st, 5);
    rspd_status_snapshot_failed(&st, 5);
    rspd_status_snapshot_failed(&st, 99); /* unknown id: counted for the heartbeat only */
    rspd_status_report(&st, 5, RSP_PLAN_STATUS_T_STATE_EXECUTING, "", NULL);
    CHECK(lcm_handle_timeout(lcm, 100) > 0 && last_lost == 2 && last_snap_failures == 2);
    rspd_status_report(&st, 5, RSP_PLAN_STATUS_T_STATE_DONE, "completed", NULL); /* space is back */
    CHECK(lcm_handle_timeout(lcm, 100) > 0 && last_lost == 2 && last_snap_failures == 2);
    rspd_status_counters_t c;
    rspd_status_get_counters(&st, &c);
    CHECK(c.log_write_errors == 2 && c.log_dropped == 2 && c.snapshot_failures == 3 && c.log_records == 2);
    fault_errno = 0;
    /* the credit spent: a second rejection in the window is counted, not
     * logged, and the window waits for the credit to pay for its summary;
     * the first rejection of a new window is logged whatever the credit */
    st.rej.credit = 0;
    rspd_status_reject(&st, 900, "a", 1, "bad 1");
    rspd_status_reject(&st, 901, "b", 1, "bad 2");
    st.rej.start_us -= 2 * RSPD_REJECT_WINDOW_US;
    rspd_status_tick(&st, 0);
    CHECK(st.rej.suppressed == 1 && st.rej.start_us != 0);
    rspd_status_tick(&st, 1);
    CHECK(st.rej.start_us == 0 && st.rej.credit < 0);
    rspd_status_reject(&st, 902, "c", 1, "bad 3");
    st.rej.credit = RSPD_REJECT_BURST_BYTES;
    /* a sender's name that is not UTF-8 (the file is parsed as UTF-8 below) */
    rspd_status_reject(&st, 800, "\xff\xfe\"x", 1, "bad \xc3");
    /* the flood: 4 senders, each with one kind of reason (numbers differ,
     * kinds not): 4 full records per window */
    const int n = 20000;
    for (int i = 0; i < n; i++) {
        char sender[32], reason[80];
        snprintf(sender, sizeof sender, "flood%d", i % 4);
        snprintf(reason, sizeof reason, i % 2 ? "vmax %d rad/s must be in (0, 2]" : "cycles %d is above 64", i);
        rspd_status_reject(&st, 1000 + i, sender, 1, reason);
    }
    rspd_status_get_counters(&st, &c);
    rspd_status_close(&st);
    while (lcm_handle_timeout(lcm, 0) > 0)
        ;
    rsp_plan_status_t_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    struct stat sb;
    CHECK(stat(path, &sb) == 0 && sb.st_size < 100000);
    int ok = 0;
    (void)log_lines(path, &ok, text, sizeof text);
    CHECK(ok);
    /* full rejection records + the summaries' counts = n */
    long long full = 0, summed = 0;
    for (const char *p = text; (p = strstr(p, "\"state\": \"rejected\"")) != NULL; p++)
        full++;
    for (const char *p = text; (p = strstr(p, "{\"count\": ")) != NULL; p++)
        summed += strtoll(p + 10, NULL, 10);
    CHECK(full >= 4 + 3 && full + summed == n + 4 && c.rejections_aggregated == summed);
    CHECK(strstr(text, "\"event\": \"log_resumed\", \"dropped\": 2") != NULL);
    CHECK(strstr(text, "\"reason\": \"bad \\ufffd\", \"sender\": \"\\ufffd\\ufffd\\\"x\"") != NULL);
    CHECK(strstr(text, "\"request_id\": 900, \"state\": \"rejected\"") != NULL &&
          strstr(text, "\"request_id\": 901, ") == NULL && strstr(text, "\"request_id\": 902, \"state\": \"rejected\"") &&
          strstr(text, "\"aggregated\": 1, \"kinds\": [{\"count\": 1, \"reason\": \"bad 2\", \"first_sender\": \"b\"}]"));
    CHECK(strstr(text, "\"sender\": \"flood3\"") != NULL && strstr(text, "\"first_sender\": \"flood") != NULL);
    fprintf(stderr, "test_rspd: %d rejections: %lld bytes of log, %lld in full, %lld aggregated\n", n,
            (long long)sb.st_size, full, summed);
    unlink(path);
    rmdir(dir);
}

static rsp_gait_request_t fresh(const char *sender, int64_t id, int64_t utime, double vmax)
{
    rsp_gait_request_t m;
    memset(&m, 0, sizeof m);
    m.sender = (char *)sender;
    m.request_id = id;
    m.utime = utime;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    m.cycles = 1;
    m.vmax = vmax;
    return m;
}

/* Freshness: new ids go, a resend is recognised, a replay after any number
 * of other requests, a reused id with another payload, a stale or future
 * utime and a missing sender are rejected; a STOP always goes; a flood of
 * senders cannot evict a recent mark. */
static void test_senders(void)
{
    static rspd_senders_t s;
    memset(&s, 0, sizeof s);
    char why[256];
    const int64_t now = 1800000000000000LL, tol = RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US;
    rsp_gait_request_t a = fresh("op@a", 10, now, 1.0);
    CHECK(rspd_senders_check(&s, &a, now, why, sizeof why) == RSPD_REQ_NEW);
    CHECK(rspd_senders_check(&s, &a, now + 500000, why, sizeof why) == RSPD_REQ_RESEND);
    /* resent for longer than the tolerance (a long plan): still a resend */
    for (int64_t t = now; t <= now + 2 * tol; t += 500000) {
        rsp_gait_request_t r = a;
        r.utime = t;
        CHECK(rspd_senders_check(&s, &r, t, why, sizeof why) == RSPD_REQ_RESEND);
    }
    a.utime = now + 2 * tol;
    const int64_t base = now + 2 * tol;
    rsp_gait_request_t b = fresh("op@a", 10, base, 0.5); /* same id, another vmax */
    CHECK(rspd_senders_check(&s, &b, base, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "reused"));
    rsp_gait_request_t c = fresh("op@a", 11, base + 1, 1.0);
    CHECK(rspd_senders_check(&s, &c, base, why, sizeof why) == RSPD_REQ_NEW);
    for (int i = 0; i < 200; i++) { /* other senders' traffic in between */
        char name[32];
        snprintf(name, sizeof name, "other%d", i % 30);
        rsp_gait_request_t o = fresh(name, 1000 + i, base + 2, 1.0);
        rspd_senders_check(&s, &o, base, why, sizeof why);
    }
    CHECK(rspd_senders_check(&s, &a, base + 3, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "replayed"));
    rsp_gait_request_t old = fresh("op@a", 12, base - 5, 1.0); /* utime behind the last */
    CHECK(rspd_senders_check(&s, &old, base, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "behind"));
    rsp_gait_request_t stale = fresh("op@b", 1, base - tol - 1, 1.0), future = fresh("op@b", 1, base + tol + 1, 1.0);
    CHECK(rspd_senders_check(&s, &stale, base, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "stale"));
    CHECK(rspd_senders_check(&s, &future, base, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "stale"));
    const int64_t bad_utimes[] = {1, -1, INT64_MAX};
    for (int i = 0; i < 3; i++) {
        rsp_gait_request_t u = fresh("op@c", 1, bad_utimes[i], 1.0);
        CHECK(rspd_senders_check(&s, &u, base, why, sizeof why) == RSPD_REQ_REJECT);
    }
    rsp_gait_request_t anon = fresh("", 1, base, 1.0);
    CHECK(rspd_senders_check(&s, &anon, base, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "sender"));
    rsp_gait_request_t stop = fresh("", 10, 1, 0.0); /* a replayed, anonymous, stale stop: still honoured */
    stop.gait = RSP_GAIT_REQUEST_T_GAIT_STOP;
    CHECK(rspd_senders_check(&s, &stop, base, why, sizeof why) == RSPD_REQ_NEW);
    /* a flood of fresh senders fills the store, then is refused: op@a's mark stays */
    int refused = 0;
    for (int i = 0; i < 3 * RSPD_SENDERS; i++) {
        char name[32];
        snprintf(name, sizeof name, "flood%d", i);
        rsp_gait_request_t f = fresh(name, 1, base, 1.0);
        refused += rspd_senders_check(&s, &f, base, why, sizeof why) == RSPD_REQ_REJECT;
    }
    CHECK(refused > 0 && strstr(why, "too many senders"));
    CHECK(rspd_senders_check(&s, &a, base + 4, why, sizeof why) == RSPD_REQ_REJECT && strstr(why, "replayed"));
    /* past the tolerance the idle entries are reused, and a replay of theirs is stale anyway */
    rsp_gait_request_t late = fresh("late", 1, base + tol + 10, 1.0);
    CHECK(rspd_senders_check(&s, &late, base + tol + 10, why, sizeof why) == RSPD_REQ_NEW);
}

/* Robot states: implausible ones refused, a second robot and a stale echo are
 * alarms, the first plausible robot is latched until a reset. */
static void test_robot_guard(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    CHECK(rsp_model_create(&mp, &model, &err) == 0);
    rsp_config_t c;
    rsp_model_nominal_config(model, &c);
    rsp_robot_state_t m;
    memset(&m, 0, sizeof m);
    memcpy(m.q, c.q, sizeof m.q);
    m.body[2] = 0.75;
    m.robot_id = 77;
    rspd_robot_guard_t g = {0};
    char why[200];
    const rspd_stream_seq_t none = {0, -1}, streaming = {5000, 1000};
    rsp_robot_state_t bad = m;
    bad.q[3] = 10.0; /* the limits are +-2.6 */
    CHECK(rspd_robot_guard_check(&g, model, &bad, none, 250, why, sizeof why) == RSPD_STATE_REFUSED);
    CHECK(strstr(why, "FR q4") && g.robot_id == 0);
    bad = m;
    bad.qd[0] = NAN;
    CHECK(rspd_robot_guard_check(&g, model, &bad, none, 250, why, sizeof why) == RSPD_STATE_REFUSED);
    bad = m;
    bad.robot_id = 0;
    CHECK(rspd_robot_guard_check(&g, model, &bad, none, 250, why, sizeof why) == RSPD_STATE_REFUSED);
    CHECK(rspd_robot_guard_check(&g, model, &m, none, 250, why, sizeof why) == RSPD_STATE_LIVE && g.robot_id == 77);
    rsp_robot_state_t other = m;
    other.robot_id = 78;
    CHECK(rspd_robot_guard_check(&g, model, &other, none, 250, why, sizeof why) == RSPD_STATE_ALARM);
    CHECK(strstr(why, "second robot"));
    m.setpoint_seq = 4900;
    CHECK(rspd_robot_guard_check(&g, model, &m, streaming, 250, why, sizeof why) == RSPD_STATE_LIVE);
    m.setpoint_seq = 100; /* a frozen echo */
    CHECK(rspd_robot_guard_check(&g, model, &m, streaming, 250, why, sizeof why) == RSPD_STATE_ALARM);
    CHECK(strstr(why, "stale setpoint echo"));
    m.setpoint_seq = 6000; /* ahead of what was sent */
    CHECK(rspd_robot_guard_check(&g, model, &m, streaming, 250, why, sizeof why) == RSPD_STATE_ALARM);
    const rspd_stream_seq_t fresh_stream = {5100, 5000}; /* just (re)started: the echo may lag */
    m.setpoint_seq = 0;
    CHECK(rspd_robot_guard_check(&g, model, &m, fresh_stream, 250, why, sizeof why) == RSPD_STATE_LIVE);
    rspd_robot_guard_reset(&g, 0);
    CHECK(rspd_robot_guard_check(&g, model, &other, none, 250, why, sizeof why) == RSPD_STATE_LIVE);
    CHECK(g.robot_id == 78 && g.refused == 3 && g.alarms == 3);
    /* a reset naming the robot: another source is an alarm at once, never latched */
    rspd_robot_guard_reset(&g, 77);
    CHECK(rspd_robot_guard_check(&g, model, &other, none, 250, why, sizeof why) == RSPD_STATE_ALARM);
    CHECK(g.robot_id == 77);
    CHECK(rspd_robot_guard_check(&g, model, &m, fresh_stream, 250, why, sizeof why) == RSPD_STATE_LIVE);
    rsp_model_destroy(model);
}

/* A request cut short after its sender string: nothing decoded is kept
 * (lcm-gen's decoder alone keeps the string, which its stub then leaks). */
static void test_request_decode(void)
{
    rsp_gait_request_t m, d;
    memset(&m, 0, sizeof m);
    m.utime = 1;
    m.sender = "a sender whose name is long";
    m.request_id = 3;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    uint8_t buf[256];
    const int n = rsp_gait_request_t_encode(buf, 0, (int)sizeof buf, &m);
    CHECK(n > 0);
    if (n <= 0)
        return;
    CHECK(rspd_request_decode(buf, (size_t)n, &d) == 0 && d.sender && !strcmp(d.sender, m.sender) &&
          d.request_id == 3);
    rsp_gait_request_t_decode_cleanup(&d);
    const size_t cut = 8 + 8 + 4 + strlen(m.sender) + 1 + 3; /* hash, utime, string, 3 bytes of the id */
    d.sender = (char *)"stale";
    CHECK(rspd_request_decode(buf, cut, &d) == -1 && d.sender == NULL && d.request_id == 0);
    CHECK(rspd_request_decode(buf, 7, &d) == -1 && d.sender == NULL);
    /* the sender's length field (big-endian int32 at byte 16, counting the
     * NUL): negative crashed lcm-gen's decoder, 0 or a last byte that is not
     * NUL left the string unterminated */
    uint8_t bad[256];
    const uint8_t lens[][4] = {{0xff, 0xff, 0xff, 0xff}, {0x80, 0, 0, 0}, {0, 0, 0, 0}, {0x7f, 0xff, 0xff, 0xff}};
    for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++) {
        memcpy(bad, buf, (size_t)n);
        memcpy(bad + 16, lens[i], 4);
        CHECK(rspd_request_decode(bad, (size_t)n, &d) == -1 && d.sender == NULL);
    }
    memcpy(bad, buf, (size_t)n);
    bad[20 + strlen(m.sender)] = 'x'; /* the NUL */
    CHECK(rspd_request_decode(bad, (size_t)n, &d) == -1 && d.sender == NULL);
    buf[0] ^= 1; /* another type's fingerprint */
    CHECK(rspd_request_decode(buf, (size_t)n, &d) == -1 && d.sender == NULL);
}

int main(void)
{
    static rspd_shape_cache_t cache;
    test_json_quote();
    test_status_log();
    test_log_writer();
    test_log_quote();
    test_status_faults();
    test_config();
    test_request();
    test_request_decode();
    test_senders();
    test_robot_guard();
    test_cache_lookup(&cache);
    test_cache_replacement(&cache);
    test_search_params(&cache);
    if (failures) {
        fprintf(stderr, "test_rspd: %d checks failed\n", failures);
        return 1;
    }
    printf("test_rspd: ok\n");
    return 0;
}
