/* Strict argument parsing for the rsp tools (see cli_args.h). */
#include "cli_args.h"

#include "rsp/rsp_model.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int cli_parse_double(const char *s, double *out)
{
    /* strtod alone would skip leading space, accept "inf"/"nan" and stop at
     * junk; each of those is a typo in a command line, so reject them. */
    if (!s || !*s || isspace((unsigned char)*s))
        return -1;
    char *end = NULL;
    errno = 0;
    const double v = strtod(s, &end);
    if (end == s || *end != '\0')
        return -1;
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0)) /* underflow to ~0 is fine */
        return -2;
    *out = v;
    return 0;
}

int cli_parse_int(const char *s, int *out)
{
    if (!s || !*s || isspace((unsigned char)*s))
        return -1;
    char *end = NULL;
    errno = 0;
    const long v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX)
        return -1;
    *out = (int)v;
    return 0;
}

void cli_error(const char *prog, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", prog);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_is_flag(const char *arg, const char *flag) { return arg && strcmp(arg, flag) == 0; }

int cli_take_string(const char *prog, int argc, char **argv, int *i, const char **out)
{
    if (*i + 1 >= argc) {
        cli_error(prog, "%s expects a value", argv[*i]);
        return -1;
    }
    *out = argv[*i + 1];
    *i += 2;
    return 0;
}

int cli_take_path(const char *prog, int argc, char **argv, int *i, const char **out)
{
    const char *flag = argv[*i];
    if (cli_take_string(prog, argc, argv, i, out) != 0)
        return -1;
    if (!(*out)[0]) {
        cli_error(prog, "%s expects a path", flag);
        return -1;
    }
    return 0;
}

int cli_take_double(const char *prog, int argc, char **argv, int *i, double *out)
{
    const char *flag = argv[*i], *v;
    if (cli_take_string(prog, argc, argv, i, &v) != 0)
        return -1;
    const int rc = cli_parse_double(v, out);
    if (rc != 0) {
        cli_error(prog, "%s expects a %snumber, got '%s'", flag, rc == -2 ? "finite " : "", v);
        return -1;
    }
    return 0;
}

int cli_take_int(const char *prog, int argc, char **argv, int *i, int *out)
{
    const char *flag = argv[*i], *v;
    if (cli_take_string(prog, argc, argv, i, &v) != 0)
        return -1;
    if (cli_parse_int(v, out) != 0) {
        cli_error(prog, "%s expects an integer, got '%s'", flag, v);
        return -1;
    }
    return 0;
}

int cli_version(const char *prog, int argc, char **argv)
{
    if (argc < 2 || !cli_is_flag(argv[1], "--version"))
        return 0;
    rsp_model_t *m = cli_default_model(prog);
    uint8_t h[32];
    char hex[65] = "unknown";
    if (m) {
        rsp_model_hash(m, h);
        for (int i = 0; i < 32; i++)
            snprintf(hex + 2 * i, 3, "%02x", h[i]);
    }
    printf("%s %s (model %s)\n", prog, RSP_VERSION, hex);
    rsp_model_destroy(m);
    return 1;
}

int cli_on_stop_signals(void (*handler)(int))
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    return sigaction(SIGINT, &sa, NULL) || sigaction(SIGTERM, &sa, NULL) ? -1 : 0;
}

const char *cli_tables_dir(const char *given, char *buf, unsigned long n)
{
    const char *env = getenv("RSP_TABLES");
    if (given)
        snprintf(buf, n, "%s", given);
    else if (env && env[0])
        snprintf(buf, n, "%s", env);
    else {
        char exe[4096];
        const ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
        exe[k > 0 ? k : 0] = 0;
        static const char build[] = RSP_BINARY_DIR "/";
        char *slash = strrchr(exe, '/');
        if (k <= 0 || !slash)
            snprintf(buf, n, "tables/default"); /* no /proc: the working directory's */
        else if (!strncmp(exe, build, sizeof build - 1))
            snprintf(buf, n, "%s/tables/default", RSP_SOURCE_DIR);
        else {
            *slash = 0; /* <prefix>/bin */
            char *up = strrchr(exe, '/');
            if (up)
                *up = 0; /* <prefix> */
            snprintf(buf, n, "%s/" RSP_INSTALL_TABLES_DIR, exe);
        }
    }
    return buf;
}

struct rsp_model *cli_default_model(const char *prog)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&p, &m, &err) != 0) {
        cli_error(prog, "cannot build the robot model: %s", err.message);
        return NULL;
    }
    return m;
}

int cli_take_double_in(const char *prog, int argc, char **argv, int *i, double *out, double lo, double hi)
{
    const char *flag = argv[*i];
    double v;
    if (cli_take_double(prog, argc, argv, i, &v))
        return -1;
    if (!(v >= lo && v <= hi)) {
        cli_error(prog, "%s expects a value in [%g, %g], got %g", flag, lo, hi, v);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_take_int_in(const char *prog, int argc, char **argv, int *i, int *out, int lo, int hi)
{
    const char *flag = argv[*i];
    int v;
    if (cli_take_int(prog, argc, argv, i, &v))
        return -1;
    if (v < lo || v > hi) {
        cli_error(prog, "%s expects %d..%d, got %d", flag, lo, hi, v);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_take_limit_or_inf(const char *prog, int argc, char **argv, int *i, double *out, double lo, double hi)
{
    if (*i + 1 < argc && strcmp(argv[*i + 1], "inf") == 0) {
        *out = INFINITY;
        *i += 2;
        return 0;
    }
    return cli_take_double_in(prog, argc, argv, i, out, lo, hi);
}
