/* Whole-cycle polish (beyond the paper; its Algorithm 1 carried into joint
 * space): the polished FR swing's free part re-shaped against the timed
 * length of the whole cycle, under every limit the cycle is timed with.
 *
 * The Ipopt polish (rsp_swing_polish.h) minimises the FR swing's own time
 * at v_max; the cycle is then timed with the acceleration limit and the
 * true ZMP of all 28 joints and the moving body, and every leg runs the
 * swing mirrored. Where that timing binds (the balance rows in the front
 * swings, the acceleration limit) is not in the NLP. This stage searches
 * the swing for the cycle itself: a random direction over smooth joint-space
 * perturbations of the free part,
 *     q_j(s) + sum_k c_jk sin(k pi s),  s in [0, 1] over the free part,
 *     k = 1..modes (0 at both ends, so lift and lower are untouched),
 * a candidate kept when its swing passes the dense checks
 * (rsp_swing_verify_samples with the polish's obstacles) and its whole
 * cycle is feasible and faster (rsp_crawl_plan_build_samples: every leg,
 * the moving body, timed at v_max and a_max with the true ZMP inside the
 * support). The step grows on success and shrinks on failure, as
 * Algorithm 1's. In the moving cycle the body's pacing through the swings
 * (rsp_crawl_params_t.swing_pace) is chosen first, by a scan of its
 * exponent with the swing as polished, so the body's motion and the swing
 * are both chosen by the whole cycle's time. Deterministic for a seed. */
#ifndef RSP_CYCLE_POLISH_H
#define RSP_CYCLE_POLISH_H

#include "rsp/rsp_crawl.h"
#include "rsp/rsp_swing.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_cycle_polish_params {
    int iterations;   /* candidates tried (default 120; 0: none) */
    int modes;        /* sine modes per joint (default 3, 1..8) */
    double step;      /* initial step, rad (norm of the coefficient change; default 0.04) */
    int scan_pace;    /* 1 (default): in the moving cycle, first scan the body's pacing exponent */
    double grow, shrink, min_factor; /* step factor on success / failure and its floor (1.5, 0.9, 0.05) */
    uint64_t seed;    /* default 1 */
} rsp_cycle_polish_params_t;

void rsp_cycle_polish_params_default(rsp_cycle_polish_params_t *p);

typedef struct rsp_cycle_polish_report {
    int iterations, accepted;
    int rejected_swing;      /* candidates whose swing failed the dense checks */
    double speed_before, speed_after; /* m/s, the cycle timed without the 1 ms re-check */
    double pace;             /* the best cycle's swing_pace (rsp_crawl_params_t) */
    double seconds;
} rsp_cycle_polish_report_t;

typedef struct rsp_cycle_polish_work rsp_cycle_polish_work_t;
/* Work for swings of up to capacity samples. */
int rsp_cycle_polish_work_create(int capacity, rsp_cycle_polish_work_t **out, rsp_err_t *err);
void rsp_cycle_polish_work_destroy(rsp_cycle_polish_work_t *work);

/* Search from the feasible swing (n samples q, parts part) of path's
 * footholds; params times the candidates (its timed_check is ignored: the
 * caller rebuilds the result with its own). The best swing (the start when
 * nothing beat it) is left in the work (rsp_cycle_polish_samples) and its
 * cycle in plan. Returns 0; RSP_EINVAL for bad input or a start whose cycle
 * is infeasible; RSP_ERANGE if n exceeds the capacity. */
int rsp_cycle_polish(const rsp_model_t *model, const rsp_crawl_params_t *params, const rsp_swing_path_t *path,
                     const rsp_swing_obstacles_t *obstacles, int n, const double (*q)[RSP_LIMB_JOINTS],
                     const int *part, const rsp_cycle_polish_params_t *cp, rsp_cycle_polish_work_t *work,
                     rsp_crawl_plan_t *plan, rsp_cycle_polish_report_t *report, rsp_err_t *err);

/* The best swing: count, FR joints and parts, valid until the next search with this work. */
int rsp_cycle_polish_samples(const rsp_cycle_polish_work_t *work, const double (**q)[RSP_LIMB_JOINTS],
                             const int **part);

#ifdef __cplusplus
}
#endif
#endif
