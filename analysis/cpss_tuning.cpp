#include "analysis/cpss_tuning.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/nelder_mead.h"
#include "common/param_error.h"

namespace stabnet::analysis {

namespace {

void checkBounds(const std::string& field, const Bounds& b) {
    if (!(b.lower > 0.0) || !std::isfinite(b.lower)) throw ParamError(field, "lower bound must be > 0 (the search is in logarithms)");
    if (!(b.upper > b.lower) || !std::isfinite(b.upper)) throw ParamError(field, "upper bound must be > the lower bound");
}

}  // namespace

void CpssTuningSettings::validate() const {
    if (!(minDampingRatio >= 0.0 && minDampingRatio < 1.0)) throw ParamError("min_damping", "must be in [0, 1)");
    if (maxEvaluations < 4 || maxEvaluations > 10000)
        throw ParamError("max_evaluations", "must be in 4..10000 (the first simplex alone takes 4)");
    checkBounds("bounds.K", gain);
    checkBounds("bounds.T1", t1S);
    checkBounds("bounds.T2", t2S);
    if (!(penaltyWeight > 0.0)) throw ParamError("penalty_weight", "must be > 0");
    if (!(initialStepLog > 0.0)) throw ParamError("initial_step", "must be > 0");
}

CpssTuningResult tuneCpss(const control::LeadLagPssParams& start, const CpssTuningSettings& s, const CpssEvaluator& evaluate,
                          const std::function<void(const CpssEvaluation&, int)>& onEvaluation) {
    s.validate();
    start.validate();
    const Eigen::Vector3d lower(std::log(s.gain.lower), std::log(s.t1S.lower), std::log(s.t2S.lower));
    const Eigen::Vector3d upper(std::log(s.gain.upper), std::log(s.t1S.upper), std::log(s.t2S.upper));
    auto logOf = [](double v, const Bounds& b) { return std::log(std::clamp(v, b.lower, b.upper)); };
    const Eigen::Vector3d x0(logOf(start.gain, s.gain), logOf(start.t1S, s.t1S), logOf(start.t2S, s.t2S));
    // exp(ln v) need not give v back: the start and the bounds are mapped to
    // their own values exactly, so the start is evaluated as given.
    auto valueAt = [&](double xi, Eigen::Index i, double startValue, const Bounds& b) {
        if (xi == x0[i]) return std::clamp(startValue, b.lower, b.upper);
        if (xi == lower[i]) return b.lower;
        if (xi == upper[i]) return b.upper;
        return std::exp(xi);
    };
    auto paramsAt = [&](const Eigen::VectorXd& x) {
        control::LeadLagPssParams p = start;
        p.gain = valueAt(x[0], 0, start.gain, s.gain);
        p.t1S = valueAt(x[1], 1, start.t1S, s.t1S);
        p.t2S = valueAt(x[2], 2, start.t2S, s.t2S);
        return p;
    };

    CpssTuningResult r;
    double penaltyScale = 0.0;  // the start's cost, fixed at the first evaluation
    auto objective = [&](const Eigen::VectorXd& x) {
        CpssEvaluation e;
        e.params = paramsAt(x);
        e.candidate = evaluate(e.params);
        const CpssCandidate& c = e.candidate;
        if (r.evaluations.empty()) penaltyScale = c.synchronism && std::isfinite(c.cost) ? std::max(c.cost, 1e-12) : 1.0;
        if (!c.synchronism || !std::isfinite(c.cost)) {
            e.objective = std::numeric_limits<double>::infinity();
        } else {
            const double violation = std::max(0.0, s.minDampingRatio - c.minDampingRatio);
            e.feasible = violation == 0.0;
            e.objective = c.cost + (s.minDampingRatio > 0.0 ? s.penaltyWeight * penaltyScale * violation / s.minDampingRatio : 0.0);
        }
        r.evaluations.push_back(e);
        if (onEvaluation) onEvaluation(e, static_cast<int>(r.evaluations.size()) - 1);
        return e.objective;
    };
    NelderMeadSettings nm;
    nm.maxEvaluations = s.maxEvaluations;
    nm.xTolerance = 1e-4;  // 0.01 % in each parameter: below what the runs can tell apart
    nm.fTolerance = 0.0;
    const NelderMeadResult m = minimiseNelderMead(objective, x0, Eigen::Vector3d::Constant(s.initialStepLog), lower, upper, nm);
    r.converged = m.converged;
    r.start = r.evaluations.front();
    const CpssEvaluation* best = nullptr;
    for (const auto& e : r.evaluations)
        if (e.feasible && (!best || !best->feasible || e.candidate.cost < best->candidate.cost)) best = &e;
    if (!best)
        for (const auto& e : r.evaluations)
            if (!best || e.objective < best->objective) best = &e;
    r.best = *best;
    return r;
}

}  // namespace stabnet::analysis
