/* rsp-preview: ZMP preview control gains and tracking from the command line
 * (Ha & Byl sec. II.B, eq. (1); Kajita et al. 2003; rsp_preview.h).
 *   rsp-preview --zc Z --dt DT --qe Q --r R --horizon SEC [--g G]
 *               [--gains-out FILE.csv] [--zmp-ref REF.csv --out TRACK.csv]
 * Exit codes: 0 ok, 1 I/O failure, 2 bad arguments or input file. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_preview.h"

static const char *PROG = "rsp-preview";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-preview --zc Z --dt DT --qe Q --r R --horizon SEC [--g G]\n"
            "                   [--gains-out FILE.csv] [--zmp-ref REF.csv --out TRACK.csv]\n"
            "  Cart-table preview controller: COM height Z (m), sample time DT (s), weights\n"
            "  Q on the ZMP error and R on the jerk increment, preview horizon SEC (s),\n"
            "  gravity G (default 9.81). Prints the gain summary (N, Riccati residual, the\n"
            "  largest closed-loop pole). --gains-out writes rows name,index,value: Gi (1),\n"
            "  Gx (1..3: x, xd, xdd), Gp (1..N). --zmp-ref reads rows t,zmp_ref (a header\n"
            "  line, then uniform steps of DT) and --out writes t,zmp_ref,x,xd,xdd,zmp from\n"
            "  rest at the first reference value, holding the last value past the end.\n"
            "  Exit status: 0 ok, 1 I/O failure, 2 bad arguments or a bad input file.\n");
}

/* The header line of REF.csv: 0, or -1 (message printed) when the file is
 * empty (or there is no buffer for its rows) or the header is not t,zmp_ref. */
static int read_ref_header(FILE *f, const char *path, int have_buffer)
{
    char line[512];
    if (!have_buffer || !fgets(line, sizeof line, f)) {
        cli_error(PROG, "%s: empty file (expected a header line t,zmp_ref)", path);
        return -1;
    } else if (strncmp(line, "t,zmp_ref", 9) != 0 || (line[9] != '\n' && line[9] != '\r' && line[9] != 0)) {
        cli_error(PROG, "%s:1: the header must be 't,zmp_ref'", path);
        return -1;
    }
    return 0;
}

/* One data row (line lineno, the k-th): its zmp_ref in *z after checking the
 * two finite fields, the uniform time step dt from *t0 (set by the first
 * row) and the row limit. Returns 0, or -1 (message printed). */
static int read_ref_row(const char *path, long lineno, char *line, double dt, long k, double *t0, double *z)
{
    char *comma = strchr(line, ',');
    double t;
    if (!comma || strchr(comma + 1, ',')) {
        cli_error(PROG, "%s:%ld: expected two fields t,zmp_ref", path, lineno);
        return -1;
    }
    *comma = 0;
    if (cli_parse_double(line, &t) || cli_parse_double(comma + 1, z)) {
        cli_error(PROG, "%s:%ld: t and zmp_ref must be finite numbers", path, lineno);
        return -1;
    }
    if (k == 0)
        *t0 = t;
    else if (fabs(t - (*t0 + k * dt)) > 1e-6 * dt + 1e-12 * fabs(t)) {
        cli_error(PROG, "%s:%ld: t = %.9g, expected %.9g (rows must be uniform steps of --dt %g)", path, lineno, t,
                  *t0 + k * dt, dt);
        return -1;
    }
    if (k >= 10000000) {
        cli_error(PROG, "%s: more than 10 million rows", path);
        return -1;
    }
    return 0;
}

/* Room for row k in *v (capacity *cap, doubled when full): 0, or -1
 * (message printed) out of memory. */
static int ref_grow(double **v, long *cap, long k)
{
    if (k == *cap) {
        *cap *= 2;
        double *nv = realloc(*v, sizeof(double) * (size_t)*cap);
        if (!nv) {
            cli_error(PROG, "out of memory");
            return -1;
        }
        *v = nv;
    }
    return 0;
}

/* Reads REF.csv into *ref (malloc'd), *n rows; checks the format and the
 * uniform spacing dt. Prints the problem and returns -1 on bad input. */
static int read_ref(const char *path, double dt, double **ref, double *t0, long *n)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cli_error(PROG, "cannot open %s: %s", path, strerror(errno));
        return -1;
    }
    char line[512];
    long cap = 1024, k = 0, lineno = 1;
    double *v = malloc(sizeof(double) * (size_t)cap);
    int rc = read_ref_header(f, path, v != NULL);
    while (!rc && fgets(line, sizeof line, f)) {
        lineno++;
        if (!strchr(line, '\n') && !feof(f)) {
            cli_error(PROG, "%s:%ld: line too long", path, lineno);
            rc = -1;
            break;
        }
        line[strcspn(line, "\r\n")] = 0;
        if (!line[0])
            continue;
        double z;
        if (read_ref_row(path, lineno, line, dt, k, t0, &z) || ref_grow(&v, &cap, k)) {
            rc = -1;
            break;
        }
        v[k++] = z;
    }
    if (!rc && k == 0) {
        cli_error(PROG, "%s: no data rows", path);
        rc = -1;
    }
    fclose(f);
    if (rc) {
        free(v);
        return -1;
    }
    *ref = v;
    *n = k;
    return 0;
}

/* The command line's settings. */
typedef struct preview_opts {
    rsp_preview_params_t p;
    const char *gains_out, *ref_in, *track_out;
} preview_opts_t;

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int preview_parse_args(int argc, char **argv, preview_opts_t *o)
{
    rsp_preview_params_default(&o->p);
    int have[5] = {0, 0, 0, 0, 0};
    o->gains_out = o->ref_in = o->track_out = NULL;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        }
        static const char *nums[6] = {"--zc", "--dt", "--qe", "--r", "--horizon", "--g"};
        int which = -1;
        for (int k = 0; k < 6; k++)
            if (cli_is_flag(a, nums[k]))
                which = k;
        if (which >= 0) {
            double *dst[6] = {&o->p.z_c, &o->p.dt, &o->p.q_e, &o->p.r, &o->p.horizon, &o->p.g};
            if (cli_take_double(PROG, argc, argv, &i, dst[which]))
                return CLI_EXIT_USAGE;
            if (which < 5)
                have[which] = 1;
        } else if (cli_is_flag(a, "--gains-out") || cli_is_flag(a, "--zmp-ref") || cli_is_flag(a, "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (!v[0]) {
                cli_error(PROG, "%s expects a file name", a);
                return CLI_EXIT_USAGE;
            }
            if (!strcmp(a, "--gains-out"))
                o->gains_out = v;
            else if (!strcmp(a, "--zmp-ref"))
                o->ref_in = v;
            else
                o->track_out = v;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!have[0] || !have[1] || !have[2] || !have[3] || !have[4]) {
        cli_error(PROG, "--zc, --dt, --qe, --r and --horizon are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    if ((o->ref_in != NULL) != (o->track_out != NULL)) {
        cli_error(PROG, "--zmp-ref and --out go together");
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* The gains file: rows name,index,value of Gi, Gx 1..3 and Gp 1..N. Returns
 * 0, or 1 if it could not be written. */
static int preview_write_gains(const rsp_preview_t *pc, const rsp_preview_info_t *I, const char *gains_out)
{
    FILE *f = fopen(gains_out, "w");
    if (!f) {
        cli_error(PROG, "cannot write %s: %s", gains_out, strerror(errno));
        return 1;
    }
    const double *gp = rsp_preview_gains(pc);
    fprintf(f, "name,index,value\nGi,1,%.17g\n", I->gi);
    for (int k = 0; k < 3; k++)
        fprintf(f, "Gx,%d,%.17g\n", k + 1, I->gx[k]);
    for (int j = 0; j < I->n_preview; j++)
        fprintf(f, "Gp,%d,%.17g\n", j + 1, gp[j]);
    if (ferror(f) | (fclose(f) != 0)) {
        cli_error(PROG, "cannot write %s", gains_out);
        return 1;
    }
    return 0;
}

/* Tracks the reference ref_in from rest and writes the track to track_out.
 * Returns 0, 1 if the track could not be written, or CLI_EXIT_USAGE for a
 * bad reference file. */
static int preview_track(const rsp_preview_t *pc, const rsp_preview_info_t *I, double dt, const char *ref_in,
                         const char *track_out)
{
    int status = 0;
    double *ref = NULL, t0 = 0.0;
    long n = 0;
    if (read_ref(ref_in, dt, &ref, &t0, &n))
        return CLI_EXIT_USAGE;
    /* The reference with the last value held for the preview window. */
    const long N = I->n_preview;
    double *ext = malloc(sizeof(double) * (size_t)(n + N + 1));
    FILE *f = ext ? fopen(track_out, "w") : NULL;
    if (!f) {
        cli_error(PROG, "cannot write %s", track_out);
        status = 1;
    } else {
        for (long k = 0; k < n + N + 1; k++)
            ext[k] = ref[k < n ? k : n - 1];
        rsp_preview_state_t s;
        rsp_preview_reset(pc, &s, ref[0], ext);
        fprintf(f, "t,zmp_ref,x,xd,xdd,zmp\n");
        for (long k = 0; k < n; k++) {
            const double x = s.x[0], xd = s.x[1], xdd = s.x[2];
            double z;
            rsp_preview_step(pc, &s, &ext[k], &z);
            fprintf(f, "%.9f,%.12g,%.12g,%.12g,%.12g,%.12g\n", t0 + k * dt, ref[k], x, xd, xdd, z);
        }
        if (ferror(f) | (fclose(f) != 0)) {
            cli_error(PROG, "cannot write %s", track_out);
            status = 1;
        }
    }
    free(ext);
    free(ref);
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    preview_opts_t o;
    const int parsed = preview_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    rsp_err_t err;
    rsp_preview_t *pc = NULL;
    const int rc = rsp_preview_create(&o.p, &pc, &err);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    rsp_preview_info_t I;
    rsp_preview_get_info(pc, &I);
    printf("preview gains: N %d (horizon %.4g s / dt %.4g s), Riccati residual %.3g after %d doubling steps, "
           "max |closed-loop pole| %.6f, Gi %.6g, Gx %.6g %.6g %.6g, %.3f ms\n",
           I.n_preview, o.p.horizon, o.p.dt, I.riccati_residual, I.riccati_iterations, I.max_pole_abs, I.gi,
           I.gx[0], I.gx[1], I.gx[2], I.seconds * 1e3);
    int status = 0;
    if (o.gains_out)
        status = preview_write_gains(pc, &I, o.gains_out);
    if (!status && o.ref_in)
        status = preview_track(pc, &I, o.p.dt, o.ref_in, o.track_out);
    rsp_preview_destroy(pc);
    return status;
}
