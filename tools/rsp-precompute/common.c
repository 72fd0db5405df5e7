/* Helpers shared by the rsp-precompute subcommands (common.h). */
#include "common.h"
#include "rsp/rsp_clock.h"
#include "cli_args.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int parse_num(const char *s, double *v)
{
    if (!strcmp(s, "pi")) {
        *v = M_PI;
        return 0;
    }
    if (!strcmp(s, "-pi")) {
        *v = -M_PI;
        return 0;
    }
    return cli_parse_double(s, v);
}

int pc_parse_range(const char *prog, const char *flag, const char *s, int is_yaw, pc_range_t *r)
{
    char buf[256];
    if (strlen(s) >= sizeof buf) {
        cli_error(prog, "%s: value too long", flag);
        return -1;
    }
    strcpy(buf, s);
    char *a = buf, *b = strchr(a, ':'), *c = b ? strchr(b + 1, ':') : NULL;
    if (!b || !c || strchr(c + 1, ':')) {
        cli_error(prog, "%s expects MIN:MAX:STEP, got '%s'", flag, s);
        return -1;
    }
    *b++ = 0;
    *c++ = 0;
    double lo, hi, st;
    if (parse_num(a, &lo) || parse_num(b, &hi) || parse_num(c, &st)) {
        cli_error(prog, "%s expects three finite numbers MIN:MAX:STEP, got '%s'", flag, s);
        return -1;
    }
    if (!(lo < hi)) {
        cli_error(prog, "%s: MIN (%g) must be less than MAX (%g)", flag, lo, hi);
        return -1;
    }
    if (!(st > 0)) {
        cli_error(prog, "%s: STEP must be > 0, got %g", flag, st);
        return -1;
    }
    const double n = (hi - lo) / st, ni = floor(n + 0.5);
    if (fabs(n - ni) > 1e-6 || ni < 1) {
        cli_error(prog, "%s: MAX - MIN (%g) is not a whole number of steps of %g", flag, hi - lo, st);
        return -1;
    }
    if (ni > 100000) {
        cli_error(prog, "%s: %.0f steps is too many (at most 100000)", flag, ni);
        return -1;
    }
    const int periodic = is_yaw && fabs((hi - lo) - 2.0 * M_PI) <= 1e-6;
    r->min = lo;
    r->periodic = periodic;
    r->step = periodic ? 2.0 * M_PI / ni : (hi - lo) / ni;
    r->count = (int)(periodic ? ni : ni + 1);
    if (r->count < 2) {
        cli_error(prog, "%s: the grid needs at least 2 points", flag);
        return -1;
    }
    return 0;
}

void pc_progress_init(pc_progress_t *p, const char *prog, int quiet)
{
    memset(p, 0, sizeof *p);
    p->prog = prog;
    p->tty = isatty(STDERR_FILENO) && !quiet;
    p->t0 = p->t_stage = rsp_clock_s();
}

void pc_progress(void *ctx, const char *stage, uint64_t done, uint64_t total)
{
    pc_progress_t *p = ctx;
    if (!p || !p->tty)
        return;
    const double t = rsp_clock_s();
    if (strncmp(p->stage, stage, sizeof p->stage - 1)) {
        if (p->printed)
            fputc('\n', stderr);
        snprintf(p->stage, sizeof p->stage, "%s", stage);
        p->t_stage = t;
        p->last = 0.0;
    }
    if (done < total && t - p->last < 0.2)
        return;
    p->last = t;
    const double f = total ? (double)done / (double)total : 1.0, el = t - p->t_stage;
    if (f > 0.0 && done < total)
        fprintf(stderr, "\r%s: %s %5.1f%%  ETA %6.1f s ", p->prog, stage, 100.0 * f, el * (1.0 - f) / f);
    else
        fprintf(stderr, "\r%s: %s %5.1f%%  %6.1f s       ", p->prog, stage, 100.0 * f, el);
    fflush(stderr);
    p->printed = 1;
}

void pc_progress_end(pc_progress_t *p)
{
    if (p && p->printed)
        fputc('\n', stderr);
    if (p)
        p->printed = 0;
}
