/* Strict reader of trajectory CSVs (replay.h). */
#include "replay.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_header(const char *line, rsp_err_t *err)
{
    char want[1024];
    int n = snprintf(want, sizeof want, "t,body_x,body_y,body_z,body_yaw");
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        for (int k = 0; k < RSP_LIMB_JOINTS; k++)
            n += snprintf(want + n, sizeof want - (size_t)n, ",%s_q%d", rsp_limb_name((rsp_limb_t)l), k + 1);
    const size_t len = strcspn(line, "\r\n");
    if (len != strlen(want) || strncmp(line, want, len) != 0)
        return rsp_err_set(err, RSP_EFORMAT, "line 1: the header must be '%.60s...' (%d columns: t, body x y z yaw, "
                           "FR_q1..RL_q7)", want, REPLAY_COLUMNS);
    return RSP_OK;
}

static int parse_row(const char *line, int lineno, double v[REPLAY_COLUMNS], rsp_err_t *err)
{
    const char *p = line;
    for (int c = 0; c < REPLAY_COLUMNS; c++) {
        char *end;
        errno = 0;
        v[c] = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v[c]))
            return rsp_err_set(err, RSP_EFORMAT, "line %d, column %d: not a finite number", lineno, c + 1);
        p = end;
        const char want = (c + 1 < REPLAY_COLUMNS) ? ',' : '\0';
        if (want == ',' && *p != ',')
            return rsp_err_set(err, RSP_EFORMAT, "line %d: %d columns, expected %d", lineno, c + 1, REPLAY_COLUMNS);
        if (want == ',')
            p++;
    }
    if (p[strspn(p, " \t\r\n")] != '\0')
        return rsp_err_set(err, RSP_EFORMAT, "line %d: more than %d columns", lineno, REPLAY_COLUMNS);
    return RSP_OK;
}

static int read_rows(FILE *f, replay_t *r, rsp_err_t *err)
{
    char line[8192];
    if (!fgets(line, sizeof line, f))
        return rsp_err_set(err, RSP_EFORMAT, "empty file");
    int rc = check_header(line, err);
    int cap = 0;
    for (int lineno = 2; !rc && fgets(line, sizeof line, f); lineno++) {
        if (!strchr(line, '\n') && !feof(f))
            return rsp_err_set(err, RSP_EFORMAT, "line %d: longer than %zu bytes", lineno, sizeof line - 1);
        if (r->n == cap) {
            if (cap > (1 << 24))
                return rsp_err_set(err, RSP_EFORMAT, "more than %d rows", 1 << 24);
            cap = cap ? 2 * cap : 4096;
            void *grown = realloc(r->row, (size_t)cap * sizeof r->row[0]);
            if (!grown)
                return rsp_err_set(err, RSP_ENOMEM, "out of memory at line %d", lineno);
            r->row = grown;
        }
        double *v = r->row[r->n];
        rc = parse_row(line, lineno, v, err);
        if (!rc && r->n == 0 && v[0] != 0.0)
            rc = rsp_err_set(err, RSP_EFORMAT, "line %d: t must start at 0, got %g", lineno, v[0]);
        if (!rc && r->n > 0 && !(v[0] > r->row[r->n - 1][0]))
            rc = rsp_err_set(err, RSP_EFORMAT, "line %d: t = %.9g does not increase", lineno, v[0]);
        r->n++;
    }
    if (!rc && ferror(f))
        rc = rsp_err_set(err, RSP_EIO, "read error");
    if (!rc && r->n < 3)
        rc = rsp_err_set(err, RSP_EFORMAT, "%d rows: a trajectory needs at least 3", r->n);
    return rc;
}

int replay_load(const char *path, replay_t *out, rsp_err_t *err)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "r");
    if (!f)
        return rsp_err_set(err, RSP_EIO, "cannot read %s: %s", path, strerror(errno));
    int rc = read_rows(f, out, err);
    fclose(f);
    if (rc) {
        char msg[sizeof err->message];
        snprintf(msg, sizeof msg, "%s", err->message);
        rsp_err_set(err, rc, "%s: %s", path, msg);
        replay_free(out);
    }
    return rc;
}

void replay_free(replay_t *r)
{
    free(r->row);
    r->row = NULL;
    r->n = 0;
}

void replay_sample(const replay_t *r, double t, int *cursor, double q[RSP_NUM_JOINTS], double qd[RSP_NUM_JOINTS])
{
    int i = *cursor;
    while (i + 2 < r->n && r->row[i + 1][0] <= t)
        i++;
    *cursor = i;
    const double *a = r->row[i], *b = r->row[i + 1];
    const double h = b[0] - a[0];
    const int after = t >= r->row[r->n - 1][0];
    double u = (t - a[0]) / h;
    u = u < 0 ? 0 : (u > 1 ? 1 : u);
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        q[j] = a[5 + j] + u * (b[5 + j] - a[5 + j]);
        qd[j] = after ? 0.0 : (b[5 + j] - a[5 + j]) / h;
    }
}
