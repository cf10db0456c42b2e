// Tuning of the lead-lag CPSS (control::LeadLagPssParams): K, T1 and T2 are
// optimised, Tw, T3, T4 and the limits VSmax/VSmin stay as given.
//
//   minimise   cost(K, T1, T2) = sum over the training runs of ITAE(dw)
//   subject to zeta(K, T1, T2) >= zetaMin  (the electromechanical mode's
//              damping ratio, the smallest over the training operating points)
//              and no training run losing synchronism,
//   within     K in [Kmin, Kmax], T1 in [T1min, T1max], T2 in [T2min, T2max].
//
// The search is Nelder-Mead (analysis/nelder_mead.h) on the logarithms of
// the three parameters, deterministic and bounded in evaluations. The damping
// constraint is an exterior penalty, objective = cost + penaltyWeight *
// cost(start) * (zetaMin - zeta) / zetaMin when zeta < zetaMin (scaled by the
// start's cost so it is commensurate with the ITAE whatever the scenarios);
// a run that loses synchronism makes the point infeasible (objective +inf).
// The answer is the feasible evaluation with the smallest cost, never a
// penalised one; when no evaluation is feasible, the one with the smallest
// objective, marked infeasible.
//
// How a candidate is evaluated (plant runs, modal analysis) is the caller's:
// this module knows no plant and no transport.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "control/lead_lag_pss_params.h"

namespace stabnet::analysis {

struct Bounds {
    double lower = 0.0, upper = 0.0;  // both > 0 (the search is in logarithms), lower < upper
};

struct CpssTuningSettings {
    double minDampingRatio = 0.1;  // zetaMin; 0: no constraint
    int maxEvaluations = 60;       // candidate evaluations, the start's included
    Bounds gain{1.0, 100.0};       // K, pu/pu
    Bounds t1S{0.01, 2.0};         // T1, s
    Bounds t2S{0.005, 1.0};        // T2, s
    double penaltyWeight = 10.0;   // see above
    double initialStepLog = 0.5;   // the first simplex's step in ln(parameter)

    // Throws ParamError naming the field ("max_evaluations", "bounds.K", ...).
    void validate() const;
};

// What one candidate gave.
struct CpssCandidate {
    double cost = 0.0;             // sum of ITAE of dw over the training runs, pu s^2
    double minDampingRatio = 0.0;  // smallest over the training operating points
    bool synchronism = true;       // false: a training run lost synchronism (or the mode was not found)
    std::string why;               // what failed, when !synchronism
};

struct CpssEvaluation {
    control::LeadLagPssParams params;
    CpssCandidate candidate;
    double objective = 0.0;  // cost + penalty, +inf when infeasible
    bool feasible = false;   // synchronism kept and damping >= zetaMin
};

struct CpssTuningResult {
    CpssEvaluation start;  // = evaluations.front()
    CpssEvaluation best;
    std::vector<CpssEvaluation> evaluations;  // in order
    bool converged = false;
};

using CpssEvaluator = std::function<CpssCandidate(const control::LeadLagPssParams&)>;

// `start`'s K, T1, T2 are clamped into the bounds (T1 = T2 = 0, no lead,
// becomes the lower bounds). Throws ParamError for bad settings or start.
CpssTuningResult tuneCpss(const control::LeadLagPssParams& start, const CpssTuningSettings& settings,
                          const CpssEvaluator& evaluate,
                          const std::function<void(const CpssEvaluation&, int index)>& onEvaluation = {});

}  // namespace stabnet::analysis
