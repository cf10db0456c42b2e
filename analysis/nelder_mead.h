// A deterministic Nelder-Mead simplex minimiser on a box, bounded in
// evaluations. Every point is clamped into the box before it is evaluated, so
// f never sees a point outside it; the first simplex is x0 and x0 + step_i e_i
// (the step taken inwards where it would leave the box). Standard
// coefficients (reflection 1, expansion 2, contraction 0.5, shrink 0.5).
// f may return +infinity (an infeasible point): it is simply the worst.
#pragma once

#include <Eigen/Dense>
#include <functional>

namespace stabnet::analysis {

struct NelderMeadSettings {
    int maxEvaluations = 60;
    // Stop when the simplex's values differ by less than this (absolute) and
    // its points by less than xTolerance in every coordinate.
    double fTolerance = 0.0;
    double xTolerance = 1e-6;
};

struct NelderMeadResult {
    Eigen::VectorXd x;  // the best point evaluated
    double f = 0.0;
    int evaluations = 0;
    bool converged = false;  // the tolerances were met before maxEvaluations
};

// Throws std::invalid_argument for mismatched sizes, lower >= upper, x0
// outside the box, a non-positive step or maxEvaluations < 1.
NelderMeadResult minimiseNelderMead(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                                    const Eigen::VectorXd& step, const Eigen::VectorXd& lower,
                                    const Eigen::VectorXd& upper, const NelderMeadSettings& settings);

}  // namespace stabnet::analysis
