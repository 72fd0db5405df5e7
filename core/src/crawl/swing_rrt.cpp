// The RRT baseline swing on OMPL (rsp_swing_rrt.h; Ha & Byl sec. I, the
// earlier RRT-based planner; Kuffner & LaValle 2000 RRT-Connect).
#include "rsp/rsp_swing_rrt.h"
#include "rsp/rsp_clock.h"

#include "model_internal.h"

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct rsp_rrt_work {
    int cap = 0, n = 0;
    double (*q)[RSP_LIMB_JOINTS] = nullptr;
    int *part = nullptr;
    double *t = nullptr;
    double (*lower)[RSP_LIMB_JOINTS] = nullptr; // the lower's samples before they are appended
};

namespace {

constexpr int J = RSP_LIMB_JOINTS;
constexpr double STAR_REACH = 0.6; // rad (joint-space distance): RRT*'s goal region (ReachGoal)
// RRT* extends towards the goal this often (OMPL's default 0.05): with one
// tree, the goal is reached only by growing towards it.
constexpr double STAR_GOAL_BIAS = 0.2;

// Each random stream of a run is its own OMPL RNG, seeded from the
// request, so a run repeats whatever ran before it in the process.
class SeededSampler : public ob::RealVectorStateSampler {
public:
    SeededSampler(const ob::StateSpace *s, uint32_t seed) : ob::RealVectorStateSampler(s) { rng_.setLocalSeed(seed); }
};
class SeededConnect : public og::RRTConnect {
public:
    SeededConnect(const ob::SpaceInformationPtr &si, uint32_t seed) : og::RRTConnect(si) { rng_.setLocalSeed(seed); }
};
class SeededStar : public og::RRTstar {
public:
    SeededStar(const ob::SpaceInformationPtr &si, uint32_t seed) : og::RRTstar(si) { rng_.setLocalSeed(seed); }
};
// RRT*'s goal: the goal state, or any tree state within STAR_REACH of it
// from which the straight motion to it is valid (checked at the edges'
// resolution); the solution then ends with that motion. A tree that must
// land on one state on the standoff surface (the sole there sits exactly
// at the standoff height) rarely does within its iterations.
class ReachGoal : public ob::GoalState {
public:
    explicit ReachGoal(const ob::SpaceInformationPtr &si) : ob::GoalState(si) { setThreshold(1e-12); }
    bool isSatisfied(const ob::State *st, double *distance) const override
    {
        const double d = distanceGoal(st);
        if (distance)
            *distance = d;
        return d <= threshold_ || (d <= STAR_REACH && si_->checkMotion(st, state_));
    }
    bool isSatisfied(const ob::State *st) const override { return isSatisfied(st, nullptr); }
};

class SeededSimplifier : public og::PathSimplifier {
public:
    SeededSimplifier(const ob::SpaceInformationPtr &si, uint32_t seed) : og::PathSimplifier(si)
    {
        rng_.setLocalSeed(seed);
    }
};

const double *values(const ob::State *s) { return s->as<ob::RealVectorStateSpace::StateType>()->values; }

// Appends the segment a -> b (a excluded, b included) at most step apart in
// every joint, with the given part; false when the work is full.
bool append_segment(rsp_rrt_work *w, const double *a, const double *b, double step, int part)
{
    double dmax = 0.0;
    for (int j = 0; j < J; j++)
        dmax = std::fmax(dmax, std::fabs(b[j] - a[j]));
    const int k = std::max(1, (int)std::ceil(dmax / step));
    if (w->n + k > w->cap)
        return false;
    for (int i = 1; i <= k; i++, w->n++) {
        const double u = (double)i / k;
        for (int j = 0; j < J; j++)
            w->q[w->n][j] = a[j] + u * (b[j] - a[j]);
        w->part[w->n] = part;
    }
    return true;
}

int check_params(const rsp_rrt_params_t *p, rsp_err_t *err)
{
    if ((unsigned)p->algorithm > 1u)
        return rsp_err_set(err, RSP_EINVAL, "rrt: unknown algorithm %d", (int)p->algorithm);
    if (p->max_iterations < 1 || p->max_iterations > 10000000)
        return rsp_err_set(err, RSP_EINVAL, "rrt: max_iterations %d outside 1..10^7", p->max_iterations);
    if (!(p->max_seconds > 0.0 && p->max_seconds <= 3600.0))
        return rsp_err_set(err, RSP_EINVAL, "rrt: max_seconds %g outside (0, 3600]", p->max_seconds);
    if (!(p->range > 0.0 && p->range <= 10.0))
        return rsp_err_set(err, RSP_EINVAL, "rrt: range %g outside (0, 10] rad", p->range);
    if (!(p->check_step > 0.0 && p->check_step <= 0.05))
        return rsp_err_set(err, RSP_EINVAL, "rrt: check_step %g outside (0, 0.05] rad", p->check_step);
    if (!(p->sample_step > 0.0 && p->sample_step <= 0.05))
        return rsp_err_set(err, RSP_EINVAL, "rrt: sample_step %g outside (0, 0.05] rad", p->sample_step);
    if (p->shortcut_steps < 0 || p->shortcut_steps > 100000)
        return rsp_err_set(err, RSP_EINVAL, "rrt: shortcut_steps %d outside 0..100000", p->shortcut_steps);
    return RSP_OK;
}

double path_length(const og::PathGeometric &path) { return path.length(); }

} // namespace

extern "C" void rsp_rrt_params_default(rsp_rrt_params_t *p, rsp_rrt_algorithm_t a)
{
    if (!p)
        return;
    std::memset(p, 0, sizeof *p);
    p->algorithm = a;
    p->seed = 1;
    // RRT-Connect stops at its first connection; RRT* spends every
    // iteration improving, so fewer of them keep it to seconds.
    p->max_iterations = a == RSP_RRT_STAR ? 10000 : 20000;
    p->max_seconds = 30.0;
    p->range = 0.4;
    p->check_step = 0.01;
    p->simplify = 1;
    p->shortcut_steps = 200;
    p->sample_step = 0.01;
}

extern "C" int rsp_rrt_work_create(int capacity, rsp_rrt_work_t **out, rsp_err_t *err)
{
    if (!out || capacity < 16)
        return rsp_err_set(err, RSP_EINVAL, "rrt: NULL argument or capacity %d below 16", capacity);
    *out = nullptr;
    rsp_rrt_work *w = new (std::nothrow) rsp_rrt_work;
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "rrt: out of memory");
    w->cap = capacity;
    w->q = new (std::nothrow) double[capacity][J];
    w->lower = new (std::nothrow) double[capacity][J];
    w->part = new (std::nothrow) int[capacity];
    w->t = new (std::nothrow) double[capacity];
    if (!w->q || !w->lower || !w->part || !w->t) {
        rsp_rrt_work_destroy(w);
        return rsp_err_set(err, RSP_ENOMEM, "rrt: out of memory for %d samples", capacity);
    }
    *out = w;
    return RSP_OK;
}

extern "C" void rsp_rrt_work_destroy(rsp_rrt_work_t *w)
{
    if (!w)
        return;
    delete[] w->q;
    delete[] w->lower;
    delete[] w->part;
    delete[] w->t;
    delete w;
}

extern "C" int rsp_rrt_samples(const rsp_rrt_work_t *w, const double (**q)[RSP_LIMB_JOINTS], const int **part,
                               const double **t)
{
    if (!w)
        return 0;
    if (q)
        *q = (const double(*)[RSP_LIMB_JOINTS])w->q;
    if (part)
        *part = w->part;
    if (t)
        *t = w->t;
    return w->n;
}

extern "C" int rsp_swing_rrt(const rsp_model_t *model, const rsp_swing_params_t *swing, const rsp_swing_path_t *ends,
                             const double *q_hint, const rsp_swing_obstacles_t *obs, const rsp_rrt_params_t *P,
                             rsp_rrt_work_t *w, rsp_rrt_report_t *rep, rsp_err_t *err)
{
    const double t0 = rsp_clock_s();
    if (!model || !swing || !ends || !P || !w || !rep)
        return rsp_err_set(err, RSP_EINVAL, "rrt: NULL argument");
    std::memset(rep, 0, sizeof *rep);
    w->n = 0;
    int rc = check_params(P, err);
    if (rc)
        return rc;
    if (const int orc = rsp_swing_obstacles_check(obs, "rrt", err))
        return orc;
    static std::once_flag quiet;
    std::call_once(quiet, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });

    // The lift and the lower, exactly as the swing evaluation samples them.
    const int nl = rsp_swing_vertical(model, swing, ends, q_hint, 0, w->cap, w->q, rep->message, sizeof rep->message);
    if (nl < 0)
        return rsp_err_set(err, nl, "rrt: the lift could not be sampled (bad swing parameters or capacity %d)", w->cap);
    if (nl == 0) {
        rep->seconds = rsp_clock_s() - t0;
        return RSP_OK;
    }
    const int nd = rsp_swing_vertical(model, swing, ends, nullptr, 1, w->cap, w->lower, rep->message,
                                      sizeof rep->message);
    if (nd < 0)
        return rsp_err_set(err, nd, "rrt: the lower could not be sampled (capacity %d)", w->cap);
    if (nd == 0) {
        rep->seconds = rsp_clock_s() - t0;
        return RSP_OK;
    }
    for (int i = 0; i < nl; i++)
        w->part[i] = 0;
    w->n = nl;
    const double *qa = w->q[nl - 1], *qb = w->lower[0];
    char why[160];
    for (int e = 0; e < 2; e++)
        if (!rsp_swing_free_state_ok(model, swing, obs, e ? qb : qa, why, sizeof why)) {
            std::snprintf(rep->message, sizeof rep->message, "the top of the %s is not a valid state: %.140s",
                          e ? "lower" : "lift", why);
            w->n = 0;
            rep->seconds = rsp_clock_s() - t0;
            return RSP_OK;
        }

    try {
        auto space = std::make_shared<ob::RealVectorStateSpace>(J);
        ob::RealVectorBounds bounds(J);
        for (int j = 0; j < J; j++) {
            bounds.setLow(j, model->p.q_min[j]);
            bounds.setHigh(j, model->p.q_max[j]);
        }
        space->setBounds(bounds);
        const uint32_t seed = P->seed;
        space->setStateSamplerAllocator(
            [seed](const ob::StateSpace *s) { return std::make_shared<SeededSampler>(s, seed); });
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([model, swing, obs](const ob::State *s) {
            return rsp_swing_free_state_ok(model, swing, obs, values(s), nullptr, 0) != 0;
        });
        // Checked states along an edge at most check_step apart (Euclidean in
        // joint space, so in every joint too).
        si->setStateValidityCheckingResolution(P->check_step / space->getMaximumExtent());
        si->setup();
        ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
        for (int j = 0; j < J; j++) {
            start[j] = qa[j];
            goal[j] = qb[j];
        }
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        // RRT* grows from the start only (ReachGoal); RRT-Connect grows a
        // tree from the goal too.
        if (P->algorithm == RSP_RRT_STAR) {
            pdef->addStartState(start);
            auto g = std::make_shared<ReachGoal>(si);
            g->setState(goal);
            pdef->setGoal(g);
        } else {
            pdef->setStartAndGoalStates(start, goal, 1e-12);
        }
        ob::PlannerPtr planner;
        if (P->algorithm == RSP_RRT_STAR) {
            auto star = std::make_shared<SeededStar>(si, seed + 1);
            star->setRange(P->range);
            star->setGoalBias(STAR_GOAL_BIAS);
            planner = star;
        } else {
            auto connect = std::make_shared<SeededConnect>(si, seed + 1);
            connect->setRange(P->range);
            planner = connect;
        }
        planner->setProblemDefinition(pdef);
        planner->setup();
        // Ends after a count of termination checks (one or a few per
        // iteration, the same on every run), the wall-time guard aside.
        long checks = 0;
        int timed_out = 0;
        const double deadline = t0 + P->max_seconds;
        const long limit = P->max_iterations;
        ob::PlannerTerminationCondition ptc([&] {
            if (++checks > limit)
                return true;
            if ((checks & 63) == 0 && rsp_clock_s() > deadline) {
                timed_out = 1;
                return true;
            }
            return false;
        });
        const ob::PlannerStatus st = planner->solve(ptc);
        rep->iterations = (int)std::min(checks, limit);
        rep->timed_out = timed_out;
        ob::PlannerData pd(si);
        planner->getPlannerData(pd);
        rep->tree_states = (int)pd.numVertices();
        if (st != ob::PlannerStatus::EXACT_SOLUTION) {
            const double gap = pdef->hasApproximateSolution() ? pdef->getSolutionDifference() : NAN;
            std::snprintf(rep->message, sizeof rep->message,
                          "%s found no connection in %d iterations%s (%s, nearest %.3f rad from the goal)",
                          P->algorithm == RSP_RRT_STAR ? "RRT*" : "RRT-Connect", rep->iterations,
                          timed_out ? ", cut short by the time guard" : "", st.asString().c_str(), gap);
            w->n = 0;
            rep->seconds = rsp_clock_s() - t0;
            return RSP_OK;
        }
        og::PathGeometric &path = *pdef->getSolutionPath()->as<og::PathGeometric>();
        if (si->distance(path.getState(path.getStateCount() - 1), goal.get()) > 0.0) {
            if (!si->checkMotion(path.getState(path.getStateCount() - 1), goal.get())) {
                std::snprintf(rep->message, sizeof rep->message,
                              "RRT* came within %.2f rad of the goal, but not on a valid straight line", STAR_REACH);
                w->n = 0;
                rep->seconds = rsp_clock_s() - t0;
                return RSP_OK;
            }
            path.append(goal.get());
        }
        rep->solved = 1;
        rep->vertices_raw = (int)path.getStateCount();
        rep->length_raw = path_length(path);
        if (P->simplify) {
            SeededSimplifier simp(si, seed + 2);
            simp.reduceVertices(path);
            simp.shortcutPath(path, (unsigned)P->shortcut_steps);
            simp.smoothBSpline(path, 3);
        }
        rep->vertices_final = (int)path.getStateCount();
        rep->length_final = path_length(path);
        const int nv = (int)path.getStateCount();
        if (nv < 2 || std::memcmp(values(path.getState(0)), qa, sizeof(double) * J) ||
            std::memcmp(values(path.getState(nv - 1)), qb, sizeof(double) * J)) {
            std::snprintf(rep->message, sizeof rep->message, "the smoothed path does not run from the lift to the lower");
            w->n = 0;
            rep->seconds = rsp_clock_s() - t0;
            return RSP_OK;
        }
        for (int i = 1; i < nv; i++)
            if (!append_segment(w, values(path.getState(i - 1)), values(path.getState(i)), P->sample_step, 1)) {
                w->n = 0;
                return rsp_err_set(err, RSP_ERANGE, "rrt: the swing needs more than %d samples", w->cap);
            }
        w->part[w->n - 1] = 2; // qb, the top of the lower
    } catch (const ompl::Exception &e) {
        w->n = 0;
        return rsp_err_set(err, RSP_EINVAL, "rrt: OMPL: %.150s", e.what());
    } catch (const std::bad_alloc &) {
        w->n = 0;
        return rsp_err_set(err, RSP_ENOMEM, "rrt: out of memory in OMPL");
    }
    // The last appended sample is qb, the lower's first: the rest follows.
    if (w->n + nd - 1 > w->cap) {
        w->n = 0;
        return rsp_err_set(err, RSP_ERANGE, "rrt: the swing needs more than %d samples", w->cap);
    }
    for (int i = 1; i < nd; i++, w->n++) {
        std::memcpy(w->q[w->n], w->lower[i], sizeof w->q[0]);
        w->part[w->n] = 2;
    }
    if ((rc = rsp_swing_verify_samples(model, swing, obs, w->n, (const double(*)[RSP_LIMB_JOINTS])w->q, w->part,
                                       w->t, &rep->verified, err))) {
        w->n = 0;
        return rc;
    }
    if (!rep->verified.feasible) {
        std::snprintf(rep->message, sizeof rep->message, "the smoothed path failed the swing checks: %.140s",
                      rep->verified.reason);
        w->n = 0;
    } else {
        std::snprintf(rep->message, sizeof rep->message, "solved");
    }
    rep->seconds = rsp_clock_s() - t0;
    return RSP_OK;
}
