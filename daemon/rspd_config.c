/* rspd options (rspd_config.h). */
#include "rspd_config.h"

#include "cli_args.h"
#include "rspd_request.h"
#include "rsp/rsp_model.h"

#include <stdio.h>
#include <string.h>

#define PROG "rspd"

/* The robot's joint-speed limit by default: the model's. */
static double model_vmax(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    return p.v_max;
}

static void usage(void)
{
    printf("usage: rspd [--config FILE] [--lcm-url URL] [--tables DIR] [--rate HZ] [--log-dir DIR]\n"
           "            [--watchdog-ms MS] [--polish-budget SEC] [--snapshot-size WxH] [--status-hz HZ]\n"
           "            [--max-joint-speed V] [--max-joint-accel A] [--rt-cpu auto|none|N]\n"
           "  The onboard gait planner: loads and checks the tables in DIR (default $RSP_TABLES, else the\n"
           "  build tree's tables/default or the installed share/rsp/tables), takes\n"
           "  gait requests on RSP_GAIT_REQUEST, streams joint setpoints on RSP_JOINT_SETPOINT at HZ (default\n"
           "  500), reports on RSP_PLAN_STATUS and RSP_HEARTBEAT, watches RSP_ROBOT_STATE (default timeout\n"
           "  500 ms), logs requests and outcomes as JSON lines and snapshots as PNG into the log dir\n"
           "  (default rspd-log). The LCM URL defaults to $LCM_DEFAULT_URL, else LCM's usual URL.\n"
           "  The robot's limits bound every request: V its joint-speed limit in rad/s (default the model's\n"
           "  %g, in [%g, %g]), A its joint-acceleration limit in rad/s^2 (--amax A is the same; default\n"
           "  %g, in [%g, %g]). A request above either is rejected naming the limit; one with amax 0\n"
           "  gets A. --rt-cpu: the setpoint thread's CPU, the other threads kept off it (default auto:\n"
           "  the last CPU rspd may use, when it may use two or more). SIGINT/SIGTERM: smooth stop, final\n"
           "  status, exit 0.\n",
           model_vmax(), RSPD_VMAX_MIN, RSPD_VMAX_MAX, RSPD_AMAX_DEFAULT, RSPD_AMAX_MIN, RSPD_AMAX_MAX);
}

/* One option by name with its value text (from a flag or the file). */
static int apply(rspd_config_t *c, const char *key, const char *val, const char *where)
{
    double d;
    int i;
    if (!strcmp(key, "lcm-url") || !strcmp(key, "tables") || !strcmp(key, "log-dir")) {
        char *dst = !strcmp(key, "lcm-url") ? c->lcm_url : !strcmp(key, "tables") ? c->tables : c->log_dir;
        const size_t cap = !strcmp(key, "lcm-url") ? sizeof c->lcm_url : sizeof c->tables;
        if (!val[0] || strlen(val) >= cap) {
            cli_error(PROG, "%s%s: --%s expects a non-empty value shorter than %zu characters", where,
                      where[0] ? ":" : "", key, cap);
            return -1;
        }
        snprintf(dst, cap, "%s", val);
        return 0;
    }
    if (!strcmp(key, "max-joint-speed")) {
        if (cli_parse_double(val, &d) || d < RSPD_VMAX_MIN || d > RSPD_VMAX_MAX) {
            cli_error(PROG, "%s%s--max-joint-speed expects rad/s in [%g, %g], got '%s'", where, where[0] ? ": " : "",
                      RSPD_VMAX_MIN, RSPD_VMAX_MAX, val);
            return -1;
        }
        c->vmax = d;
        return 0;
    }
    if (!strcmp(key, "max-joint-accel"))
        key = "amax";
    if (!strcmp(key, "rate") || !strcmp(key, "polish-budget") || !strcmp(key, "status-hz") || !strcmp(key, "amax")) {
        const int amax = !strcmp(key, "amax");
        const double lo = amax ? RSPD_AMAX_MIN : !strcmp(key, "rate") ? 10.0 : !strcmp(key, "status-hz") ? 0.1 : 0.05;
        const double hi = amax ? RSPD_AMAX_MAX : !strcmp(key, "rate") ? 2000.0 : !strcmp(key, "status-hz") ? 50.0 : 60.0;
        if (cli_parse_double(val, &d) || d < lo || d > hi) {
            cli_error(PROG, "%s%s--%s expects a number in [%g, %g], got '%s'", where, where[0] ? ": " : "", key, lo,
                      hi, val);
            return -1;
        }
        if (amax)
            c->amax = d;
        else if (!strcmp(key, "rate"))
            c->rate = d;
        else if (!strcmp(key, "status-hz"))
            c->status_hz = d;
        else
            c->polish_budget = d;
        return 0;
    }
    if (!strcmp(key, "rt-cpu")) {
        if (!strcmp(val, "auto"))
            c->rt_cpu = RSPD_RT_CPU_AUTO;
        else if (!strcmp(val, "none"))
            c->rt_cpu = RSPD_RT_CPU_NONE;
        else if (cli_parse_int(val, &i) || i < 0 || i > 1023) {
            cli_error(PROG, "%s%s--rt-cpu expects auto, none or a CPU number in [0, 1023], got '%s'", where,
                      where[0] ? ": " : "", val);
            return -1;
        } else
            c->rt_cpu = i;
        return 0;
    }
    if (!strcmp(key, "watchdog-ms")) {
        if (cli_parse_int(val, &i) || i < 20 || i > 60000) {
            cli_error(PROG, "%s%s--watchdog-ms expects an integer in [20, 60000], got '%s'", where,
                      where[0] ? ": " : "", val);
            return -1;
        }
        c->watchdog_ms = i;
        return 0;
    }
    if (!strcmp(key, "snapshot-size")) {
        int w = 0, h = 0, n = 0;
        if (sscanf(val, "%dx%d%n", &w, &h, &n) != 2 || val[n] || w < 64 || h < 64 || w > 4096 || h > 4096) {
            cli_error(PROG, "%s%s--snapshot-size expects WxH with 64..4096 each, got '%s'", where,
                      where[0] ? ": " : "", val);
            return -1;
        }
        c->snapshot_width = w;
        c->snapshot_height = h;
        return 0;
    }
    cli_error(PROG, "%s%sunknown option '%s' (see --help)", where, where[0] ? ": " : "", key);
    return -1;
}

static int read_file(rspd_config_t *c, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cli_error(PROG, "cannot read the config file %s", path);
        return -1;
    }
    char line[8192], where[4200];
    int no = 0, rc = 0;
    while (!rc && fgets(line, sizeof line, f)) {
        no++;
        snprintf(where, sizeof where, "%s line %d", path, no);
        if (!strchr(line, '\n') && !feof(f)) {
            cli_error(PROG, "%s: line too long", where);
            rc = -1;
            break;
        }
        char *h = strchr(line, '#');
        if (h)
            *h = 0;
        char *s = line;
        while (*s == ' ' || *s == '\t')
            s++;
        char *end = s + strlen(s);
        while (end > s && (end[-1] == '\n' || end[-1] == '\r' || end[-1] == ' ' || end[-1] == '\t'))
            *--end = 0;
        if (!*s)
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            cli_error(PROG, "%s: expected `key = value`, got '%s'", where, s);
            rc = -1;
            break;
        }
        char *k_end = eq;
        while (k_end > s && (k_end[-1] == ' ' || k_end[-1] == '\t'))
            k_end--;
        *k_end = 0;
        char *v = eq + 1;
        while (*v == ' ' || *v == '\t')
            v++;
        if (!strcmp(s, "config")) {
            cli_error(PROG, "%s: a config file cannot include another", where);
            rc = -1;
            break;
        }
        rc = apply(c, s, v, where);
    }
    if (ferror(f)) {
        cli_error(PROG, "error reading %s", path);
        rc = -1;
    }
    fclose(f);
    return rc;
}

int rspd_config_parse(rspd_config_t *c, int argc, char **argv)
{
    memset(c, 0, sizeof *c);
    cli_tables_dir(NULL, c->tables, sizeof c->tables);
    snprintf(c->log_dir, sizeof c->log_dir, "rspd-log");
    c->rate = 500.0;
    c->watchdog_ms = 500;
    c->polish_budget = 2.0;
    c->snapshot_width = 640;
    c->snapshot_height = 480;
    c->status_hz = 2.0;
    c->amax = RSPD_AMAX_DEFAULT;
    c->vmax = model_vmax();
    c->rt_cpu = RSPD_RT_CPU_AUTO;
    /* the file first, so that flags override it */
    for (int i = 1; i < argc; i++) {
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage();
            return 1;
        }
        if (cli_is_flag(argv[i], "--config")) {
            if (i + 1 >= argc) {
                cli_error(PROG, "--config expects a file");
                return -1;
            }
            if (read_file(c, argv[i + 1]))
                return -1;
        }
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--config")) {
            i++;
            continue;
        }
        if (strncmp(a, "--", 2) || !a[2]) {
            cli_error(PROG, "unexpected argument '%s' (see --help)", a);
            return -1;
        }
        if (i + 1 >= argc) {
            cli_error(PROG, "%s expects a value", a);
            return -1;
        }
        if (apply(c, a + 2, argv[++i], ""))
            return -1;
    }
    return 0;
}
