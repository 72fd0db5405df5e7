/* The crawl planning pipeline (Ha & Byl sec. III.B-C and the Ipopt polish):
 * from the value-iteration tables to a checked crawl plan, by one of four
 * methods. Used by rsp-crawl, rsp-figures and the daemon.
 *
 *   vi                  the table's policy path for the step length
 *                       (rsp_vi_table.h), evaluated as a crawl cycle;
 *   gradient-vi         the randomized gradient search (Algorithm 1,
 *                       rsp_gradient_search.h) started from it;
 *   gradient-heuristic  the gradient search from the heuristic path (Fig.
 *                       11): zero yaw relative to the stance headings (the
 *                       yaw linear from the VI path's lift heading to its
 *                       landing heading, its sole heading, its footholds),
 *                       pitch 0, constant z, y bulged 0, 0.02, 0.05 or
 *                       0.10 m, the fastest feasible (heuristic_stance_yaw
 *                       = 1); when none is feasible, rsp_heuristic_swing_scan
 *                       over start x (-0.10..0.40 m, 0.02 m), constant yaw
 *                       (24) and bulges 0, 0.05, 0.10 m; when no constant
 *                       yaw gives a feasible cycle, by the linear-yaw scan
 *                       (rsp_heuristic_swing_linear_scan, 24 x 24 end yaws)
 *                       at the VI path's start x (heuristic_linear_yaw = 1);
 *   polish              the gradient-vi and gradient-heuristic results
 *                       (the best paths found) and the VI path, each
 *                       polished with Ipopt
 *                       (rsp_swing_polish.h) against the FR swing's stance
 *                       neighbours, the faster cycle kept; a polish that
 *                       does not help or fails falls back to its unpolished
 *                       swing, and says so; then the winner's swing and the
 *                       body's pacing searched against the whole cycle's
 *                       timed length (rsp_cycle_polish.h, request
 *                       cycle_polish), kept when faster (cycle_polished).
 *   vi-polish           the table's path polished directly, without the
 *                       gradient searches: under a second, for planning
 *                       on request (the daemon), at some speed cost.
 *   rrt                 the RRT baseline (rsp_swing_rrt.h, OMPL): a swing
 *                       planned in joint space between the VI path's
 *                       footholds, clear of the FR swing's stance
 *                       neighbours, shortcut-smoothed, with the request's
 *                       seed (RRT-Connect, or RRT* by rrt.algorithm).
 * Step length: the requested one must be a table length (within half a
 * table step); NAN picks the table length whose VI crawl is fastest, but
 * for polish the fastest polished crawl it finds: vi-polish at every table
 * length (under a second each), then the whole polish method at the
 * RSP_CRAWL_POLISH_LENGTHS fastest of those, the fastest kept (the search
 * is in the result's length_search). Every
 * method's result is a feasible, checked cycle or an error saying why none
 * was found. The table may have been built for another v_max (values scale
 * as 1 / v_max, the policy does not change).
 * Timing: every cycle is timed at the request's v_max and a_max with the
 * base parameters' balance constraint (rsp_crawl.h). The searches compare
 * candidate cycles by that timing without the 1 ms re-check; every cycle the
 * planner returns or keeps as a start has passed it. The value iteration
 * itself (the table) is the paper's, by the saturation rule. */
#ifndef RSP_CRAWL_PLANNER_H
#define RSP_CRAWL_PLANNER_H

#include "rsp/rsp_cycle_polish.h"
#include "rsp/rsp_gradient_search.h"
#include "rsp/rsp_swing_polish.h"
#include "rsp/rsp_swing_rrt.h"
#include "rsp/rsp_crawl_vi.h"
#include "rsp/rsp_vi_table.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum rsp_crawl_method {
    RSP_CRAWL_VI = 0,
    RSP_CRAWL_GRADIENT_VI = 1,
    RSP_CRAWL_GRADIENT_HEURISTIC = 2,
    RSP_CRAWL_POLISH = 3,
    RSP_CRAWL_VI_POLISH = 4,
    RSP_CRAWL_RRT = 5
} rsp_crawl_method_t;
#define RSP_CRAWL_METHODS 6

/* The cycle structure (rsp_crawl.h). The moving-body cycle moves the body
 * during the swings as well: with the request's swing_advance NAN, the
 * largest share (1, 3/4, 1/2, 1/4) of b_max = (D - 4 RSP_CRAWL_MIN_SHIFT) / 3
 * (D the step length) at which the VI path's cycle is feasible, else the
 * paper's cycle; every method then plans and times its swings in that
 * cycle. When the method then finds no feasible crawl in the moving cycle
 * (boxes that the swing must clear as the body moves), the planner runs it
 * again in the paper's cycle and says so (result cycle_fallback). Each shift keeps RSP_CRAWL_MIN_SHIFT: a four-foot support between a
 * touchdown and the next liftoff, where the ZMP passes from one triangle to
 * the next (with no shift the rest point between two swings must hold the
 * ZMP in both triangles at once, which the default model cannot). */
typedef enum rsp_crawl_cycle {
    RSP_CRAWL_CYCLE_PAPER = 0,
    RSP_CRAWL_CYCLE_MOVING = 1
} rsp_crawl_cycle_t;
#define RSP_CRAWL_ADVANCE_SHARE_COUNT 4
#define RSP_CRAWL_MIN_SHIFT 0.001 /* m */
/* The moving cycle's true-ZMP margin is at least this (m): its ZMP binds
 * inside the three-foot triangles (the paper's cycle binds only in the
 * four-foot shifts), and in MuJoCo the centre of pressure runs up to 2-3 cm
 * from the planned ZMP there: at 1 cm it reached the soles' rim (0.1 mm
 * inside), at 3 cm it stays 13 mm inside, as the paper's cycle's 17 mm. */
#define RSP_CRAWL_MOVING_ZMP_MARGIN 0.03
const char *rsp_crawl_cycle_name(rsp_crawl_cycle_t c); /* "paper", "moving" */
int rsp_crawl_cycle_from_name(const char *name, rsp_crawl_cycle_t *c); /* 0 or RSP_EINVAL */
#define RSP_CRAWL_POLISH_LENGTHS 3 /* lengths the polish default tries in full */

/* The polish default's search over step lengths. */
typedef struct rsp_crawl_length_search {
    int n;                                      /* table lengths tried, 0: no search */
    double length[RSP_CRAWL_VI_MAX_LENGTHS];    /* m */
    double vi_polish[RSP_CRAWL_VI_MAX_LENGTHS]; /* m/s of vi-polish there, 0: none feasible */
    double polish[RSP_CRAWL_VI_MAX_LENGTHS];    /* m/s of the whole method there, NAN: not run */
} rsp_crawl_length_search_t;

const char *rsp_crawl_method_name(rsp_crawl_method_t m); /* "vi", "gradient-vi", ... */
int rsp_crawl_method_from_name(const char *name, rsp_crawl_method_t *m); /* 0 or RSP_EINVAL */

typedef struct rsp_crawl_request {
    rsp_crawl_method_t method;
    double v_max;                 /* rad/s */
    double a_max;                 /* rad/s^2 (INFINITY: none), the timing's (rsp_crawl.h) */
    double step_length;           /* m, or NAN for the table's fastest */
    rsp_crawl_cycle_t cycle;      /* default RSP_CRAWL_CYCLE_MOVING */
    double swing_advance;         /* moving cycle: the body's advance per swing, m (0..step length / 3),
                                     or NAN (default) for the largest feasible share */
    rsp_gradient_params_t gradient;
    rsp_polish_params_t polish;
    rsp_cycle_polish_params_t cycle_polish; /* RSP_CRAWL_POLISH: after the Ipopt polish (iterations 0: none) */
    rsp_rrt_params_t rrt;
} rsp_crawl_request_t;

/* Defaults: polish, v_max 1, a_max RSP_AMAX_DEFAULT, the table's fastest
 * length, the moving-body cycle at its largest feasible share, default
 * gradient, polish and RRT-Connect parameters. */
void rsp_crawl_request_default(rsp_crawl_request_t *r);

typedef struct rsp_crawl_result {
    rsp_crawl_method_t method;
    int length_index;
    rsp_crawl_report_t report;    /* the returned cycle */
    rsp_swing_path_t path;        /* its swing path (for polish: the path that was polished) */
    double vi_value;              /* V(start) of the table at v_max, s */
    double speed_vi;              /* m/s of the table's path as a cycle (1 ms-checked for RSP_CRAWL_VI;
                                     the other methods time it without the re-check) */
    rsp_gradient_report_t grad_vi, grad_heuristic; /* when run */
    int heuristic_stance_yaw;     /* the heuristic start is the zero-yaw path relative to the stance headings */
    int heuristic_linear_yaw;     /* the heuristic start needed the linear-yaw fallback */
    int polish_from;              /* RSP_CRAWL_GRADIENT_VI, _HEURISTIC or RSP_CRAWL_VI */
    rsp_polish_report_t polish;   /* when run */
    int cycle_polished;           /* 1: the returned swing is the whole-cycle polish's (faster, checked) */
    char cycle_polish_failed[200]; /* why the whole-cycle polish could not run or rebuild (empty: it ran) */
    rsp_cycle_polish_report_t cycle_polish; /* when run */
    rsp_rrt_report_t rrt;         /* when run */
    rsp_crawl_length_search_t length_search; /* polish with no step length given */
    rsp_crawl_cycle_t cycle;      /* the cycle planned (report.swing_advance its b) */
    int cycle_fallback;           /* the moving cycle was asked for (its share chosen by the planner) but
                                     gave no feasible crawl, the paper's did: why in cycle_reason */
    char cycle_reason[200];
    double seconds;               /* wall time of the run */
} rsp_crawl_result_t;

typedef struct rsp_crawl_planner rsp_crawl_planner_t;

/* All scratch preallocated (capacity: dense samples per cycle). */
int rsp_crawl_planner_create(const rsp_model_t *model, int capacity, rsp_crawl_planner_t **out,
                             rsp_err_t *err);
void rsp_crawl_planner_destroy(rsp_crawl_planner_t *planner);

/* Where rq's crawl starts, for moving the robot there while the plan is
 * finished: the step length rq will use (given, or the table's fastest VI
 * length: the same scan as rsp_crawl_planner_run, in the same cycle) into
 * *step_length, and the
 * first configuration (t = 0: four feet down, body at x 0) of its VI cycle
 * into q and body. Costs one step-length scan (none when rq gives the length)
 * and one cycle timed without the 1 ms re-check or the polish. Run with that
 * step length, RSP_CRAWL_VI starts from exactly this configuration; a
 * polished swing may start from other joints of the same footholds.
 * Returns like rsp_crawl_planner_run (RSP_EUNREACHABLE: no feasible cycle).
 * The planner's plan is overwritten. */
int rsp_crawl_planner_start(rsp_crawl_planner_t *planner, const rsp_vi_table_t *table,
                            const rsp_crawl_params_t *base, const rsp_crawl_request_t *rq, double *step_length,
                            double q[RSP_NUM_JOINTS], double body[4], rsp_err_t *err);

/* Plan. base: family, H and ground_z must match the table (checked); its
 * v_max is replaced by the request's. Returns 0 with a feasible plan in
 * rsp_crawl_planner_plan, RSP_EINVAL for bad input (named), RSP_EUNREACHABLE
 * when the method found no feasible cycle (err says why). */
int rsp_crawl_planner_run(rsp_crawl_planner_t *planner, const rsp_vi_table_t *table,
                          const rsp_crawl_params_t *base, const rsp_crawl_request_t *request,
                          rsp_crawl_result_t *result, rsp_err_t *err);
const rsp_crawl_plan_t *rsp_crawl_planner_plan(const rsp_crawl_planner_t *planner);

#ifdef __cplusplus
}
#endif
#endif
