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
    int rc = 0;
    if (!v || !fgets(line, sizeof line, f)) {
        cli_error(PROG, "%s: empty file (expected a header line t,zmp_ref)", path);
        rc = -1;
    } else if (strncmp(line, "t,zmp_ref", 9) != 0 || (line[9] != '\n' && line[9] != '\r' && line[9] != 0)) {
        cli_error(PROG, "%s:1: the header must be 't,zmp_ref'", path);
        rc = -1;
    }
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
        char *comma = strchr(line, ',');
        double t, z;
        if (!comma || strchr(comma + 1, ',')) {
            cli_error(PROG, "%s:%ld: expected two fields t,zmp_ref", path, lineno);
            rc = -1;
            break;
        }
        *comma = 0;
        if (cli_parse_double(line, &t) || cli_parse_double(comma + 1, &z)) {
            cli_error(PROG, "%s:%ld: t and zmp_ref must be finite numbers", path, lineno);
            rc = -1;
            break;
        }
        if (k == 0)
            *t0 = t;
        else if (fabs(t - (*t0 + k * dt)) > 1e-6 * dt + 1e-12 * fabs(t)) {
            cli_error(PROG, "%s:%ld: t = %.9g, expected %.9g (rows must be uniform steps of --dt %g)", path, lineno, t,
                      *t0 + k * dt, dt);
            rc = -1;
            break;
        }
        if (k >= 10000000) {
            cli_error(PROG, "%s: more than 10 million rows", path);
            rc = -1;
            break;
        }
        if (k == cap) {
            cap *= 2;
            double *nv = realloc(v, sizeof(double) * (size_t)cap);
            if (!nv) {
                cli_error(PROG, "out of memory");
                rc = -1;
                break;
            }
            v = nv;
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

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    rsp_preview_params_t p;
    rsp_preview_params_default(&p);
    int have[5] = {0, 0, 0, 0, 0};
    const char *gains_out = NULL, *ref_in = NULL, *track_out = NULL;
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
            double *dst[6] = {&p.z_c, &p.dt, &p.q_e, &p.r, &p.horizon, &p.g};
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
                gains_out = v;
            else if (!strcmp(a, "--zmp-ref"))
                ref_in = v;
            else
                track_out = v;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!have[0] || !have[1] || !have[2] || !have[3] || !have[4]) {
        cli_error(PROG, "--zc, --dt, --qe, --r and --horizon are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    if ((ref_in != NULL) != (track_out != NULL)) {
        cli_error(PROG, "--zmp-ref and --out go together");
        return CLI_EXIT_USAGE;
    }
    rsp_err_t err;
    rsp_preview_t *pc = NULL;
    const int rc = rsp_preview_create(&p, &pc, &err);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    rsp_preview_info_t I;
    rsp_preview_get_info(pc, &I);
    printf("preview gains: N %d (horizon %.4g s / dt %.4g s), Riccati residual %.3g after %d doubling steps, "
           "max |closed-loop pole| %.6f, Gi %.6g, Gx %.6g %.6g %.6g, %.3f ms\n",
           I.n_preview, p.horizon, p.dt, I.riccati_residual, I.riccati_iterations, I.max_pole_abs, I.gi, I.gx[0],
           I.gx[1], I.gx[2], I.seconds * 1e3);
    int status = 0;
    if (gains_out) {
        FILE *f = fopen(gains_out, "w");
        if (!f) {
            cli_error(PROG, "cannot write %s: %s", gains_out, strerror(errno));
            status = 1;
        } else {
            const double *gp = rsp_preview_gains(pc);
            fprintf(f, "name,index,value\nGi,1,%.17g\n", I.gi);
            for (int k = 0; k < 3; k++)
                fprintf(f, "Gx,%d,%.17g\n", k + 1, I.gx[k]);
            for (int j = 0; j < I.n_preview; j++)
                fprintf(f, "Gp,%d,%.17g\n", j + 1, gp[j]);
            if (ferror(f) | (fclose(f) != 0)) {
                cli_error(PROG, "cannot write %s", gains_out);
                status = 1;
            }
        }
    }
    if (!status && ref_in) {
        double *ref = NULL, t0 = 0.0;
        long n = 0;
        if (read_ref(ref_in, p.dt, &ref, &t0, &n)) {
            rsp_preview_destroy(pc);
            return CLI_EXIT_USAGE;
        }
        /* The reference with the last value held for the preview window. */
        const long N = I.n_preview;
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
                fprintf(f, "%.9f,%.12g,%.12g,%.12g,%.12g,%.12g\n", t0 + k * p.dt, ref[k], x, xd, xdd, z);
            }
            if (ferror(f) | (fclose(f) != 0)) {
                cli_error(PROG, "cannot write %s", track_out);
                status = 1;
            }
        }
        free(ext);
        free(ref);
    }
    rsp_preview_destroy(pc);
    return status;
}
