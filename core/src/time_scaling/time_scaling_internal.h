/* Shared by the time-scaling sources (rsp_time_scaling.h): the constraint
 * rows of each grid point and the solver's arrays. */
#ifndef RSP_TIME_SCALING_INTERNAL_H
#define RSP_TIME_SCALING_INTERNAL_H

#include "rsp/rsp_time_scaling.h"

/* 56 acceleration rows, the support edges (the disc polygon's 16 and two per
 * pair of soles: at most 28), the normal force and 8 friction faces. */
#define TS_MAX_EDGES (TS_DISC_POINTS + 12)
#define TS_MAX_ROWS (2 * RSP_NUM_JOINTS + TS_MAX_EDGES + 9)
#define TS_DISC_POINTS 16
#define TS_PERIODIC_PASSES 64
#define TS_PERIODIC_TOL 1e-7
/* The normal force kept on the ground, as a share of the weight. */
#define TS_MIN_NORMAL 0.05
/* Where nothing bounds s' (the path does not move) it is capped here so that
 * the LPs stay bounded. */
#define TS_X_CAP 1e12

/* max and min of finite values, inlined (fmax and fmin are library calls
 * that handle NaN). */
static inline double ts_max(double a, double b) { return a > b ? a : b; }
static inline double ts_min(double a, double b) { return a < b ? a : b; }

/* a u + b x <= c */
typedef struct ts_row {
    double a, b, c;
    int kind; /* RSP_TS_BIND_* */
} ts_row_t;

/* Point-mass sums of a grid point (time_scaling_constraints.c): the ZMP's
 * numerators, the normal and horizontal forces as coefficients of u and x. */
typedef struct ts_sums {
    double M, Sx, Sy;
    double Aux, Axx, Auy, Axy;
    double Zu, Zx;
    double Fxu, Fxx, Fyu, Fyx;
} ts_sums_t;

/* A body's point masses as a rigid body in its own frame: mass, first
 * moment sum m r and second moment J = sum m r r^T. */
typedef struct ts_moments {
    double m, c[3], J[9], trJ;
} ts_moments_t;

/* A limb that holds still (the body still too) at the last grid point that
 * had it so: its pose and its share of the position sums. */
typedef struct ts_still_limb {
    int valid;
    double q[RSP_LIMB_JOINTS], body[4];
    double M, p[3], sole[2];
} ts_still_limb_t;

/* What a grid point's rows are made from; the rows themselves are expanded
 * on use (ts_rows), which keeps a point at about 1 kB. */
typedef struct ts_point_rows {
    int brk, ne;
    double xmax;  /* the speed limit (and sd_max) on x */
    double xvel;  /* the speed limit alone */
    ts_sums_t S;
    double edge[TS_MAX_EDGES][3]; /* n . p <= e */
} ts_point_rows_t;

struct rsp_time_scaling {
    const rsp_model_t *model;
    ts_moments_t moments[RSP_NUM_BODIES]; /* the model's bodies (ts_body_moments) */
    ts_still_limb_t still[RSP_NUM_LIMBS];  /* point sums' reuse of still limbs */
    int cap, n, free_u;
    const rsp_ts_point_t *pts; /* the grid being solved (the caller's) */
    int n_build;               /* its size */
    int accel, balance, fric;  /* which rows exist */
    double A, mu, g;           /* the limits as imposed (margins applied; mu of the pyramid) */
    ts_point_rows_t *rows;
    double *s, *x, *u, *t, *klo, *khi;
    double *dq_next;  /* max_j |q_j(s_{i+1}) - q_j(s_i)| (the saturation rule's intervals) */
    double vel;       /* the speed limit the solver imposes, V (1 - v_margin) */
    double sd_max;    /* the bound on s' */
    int *bind;
};

/* The mass moments of the model's bodies from their point masses (the
 * wheel's folded into link 7's). */
void ts_body_moments(const rsp_model_t *model, ts_moments_t mo[RSP_NUM_BODIES]);
/* A grid point's point-mass sums, exact (the forward recursion of the
 * frames' s-derivatives), and the four sole centres (x, y in the world).
 * Returns 0 or RSP_EINVAL for a configuration that gives no finite sums. */
int ts_point_sums(rsp_time_scaling_t *ts, const rsp_ts_point_t *p, ts_sums_t *S, double soles[RSP_NUM_LIMBS][2]);
/* The rows of every grid point (time_scaling_constraints.c); sets s and
 * free_u. Returns 0 or RSP_EINVAL / RSP_EUNREACHABLE (named in err). */
int ts_build_rows(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *L,
                  rsp_err_t *err);
/* The rows of grid point i into out (TS_MAX_ROWS); returns their count. */
int ts_rows(const rsp_time_scaling_t *ts, int i, ts_row_t *out);
/* RSP_EUNREACHABLE naming grid point i and what is wrong there. */
int ts_unreachable(const rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int i, rsp_err_t *err);
/* bind[i] for the solved profile, and the counts per kind. */
void ts_classify(rsp_time_scaling_t *ts, int n, int count[6]);

/* Sole centres (x, y in the world) of the limbs in `stance` for a
 * configuration; returns their number. */
int ts_stance_soles(const rsp_model_t *model, const rsp_config_t *c, unsigned stance, double soles[4][2]);
/* s, s' and s'' at time t of a solved profile of n >= 2 points (s, x = s'^2,
 * u = s'', t; rsp_time_scaling_eval): the one evaluation of a profile,
 * wherever its arrays live (a flat path's too, rsp_flat_path.h). Bounded
 * reads for any contents. Returns 0, RSP_EINVAL (n < 2, t not finite). */
int ts_profile_eval(int n, const double *s, const double *x, const double *u, const double *t, int free_u,
                    double tt, double *so, double *sd, double *sdd);
/* The configuration of a grid point's pose and joints. */
void ts_config(const double body[4], const double q[RSP_NUM_JOINTS], rsp_config_t *c);

#endif
