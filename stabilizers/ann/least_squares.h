// Levenberg-Marquardt on any nonlinear least-squares problem, with the
// reference toolbox's trainlm rules (levenberg_marquardt.h): the multi-output
// identifier, its free-run refinement over unrolled windows, and the neural
// controller trained over a horizon through the frozen identifier all are
// sums of squared residuals of a parameter vector.
//
// The problem gives, at its current parameters, the sum of squared
// residuals e = target - model and, when asked, J'J and J'e with J = d model
// / d parameters; and, optionally, a validation cost for early stopping.
#pragma once

#include <Eigen/Dense>
#include <functional>

#include "stabilizers/ann/levenberg_marquardt.h"

namespace stabnet::stabilizers::ann {

class LeastSquaresProblem {
public:
    virtual ~LeastSquaresProblem() = default;
    virtual Eigen::VectorXd parameters() const = 0;
    virtual void setParameters(const Eigen::VectorXd& p) = 0;
    // Sum of squared residuals at the current parameters; with jtj and jte
    // not null, J'J (full, symmetric) and J'e as well. Non-finite: a step to reject.
    virtual double evaluate(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) = 0;
    virtual double residualCount() const = 0;  // for mean squared errors
    // The cost that decides early stopping (lower is better); NaN: none.
    virtual double validationCost() { return std::numeric_limits<double>::quiet_NaN(); }
};

// Minimises the problem from its current parameters; leaves it at the best
// ones (by validation cost when there is one, else the last accepted step).
// LmResult's mse fields are sum / residualCount at the end (validation:
// validationCost()).
LmResult minimiseLevenbergMarquardt(LeastSquaresProblem& problem, const LmSettings& settings,
                                    const std::function<void(const LmEpoch&)>& onEpoch = {});

}  // namespace stabnet::stabilizers::ann
