// A linear discrete-time single-input single-output system
//   xc(k+1) = A xc(k) + B u(k),   y(k) = C xc(k) + D u(k)
// or, for a dual-input stabilizer, with a second input p(k), the electrical
// power deviation (pu):
//   xc(k+1) = A xc(k) + B u(k) + Bp p(k),   y(k) = C xc(k) + D u(k) + Dp p(k),
// as sampled stabilizers present themselves to small-signal analysis
// (plant/sampled_modal.h): the sampled CPSS exactly (its bilinear stages,
// stabilizers/lead_lag_pss.h), a neural PSS through its input Jacobian at
// the operating point. Zero states is allowed (a pure gain, or nothing).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/blocks.h"

namespace stabnet::control {

struct DiscreteStateSpace {
    Eigen::MatrixXd a;  // n x n
    Eigen::VectorXd b;  // n
    Eigen::RowVectorXd c;  // n
    double d = 0.0;
    std::vector<std::string> stateNames;  // n
    // Its own sample time (a stabilizer that holds its output over several
    // exchange steps); 0: the caller's step.
    double sampleTimeS = 0.0;
    // The power input's Bp and Dp; bPower empty: a speed-input stabilizer.
    Eigen::VectorXd bPower;
    double dPower = 0.0;

    bool hasPowerInput() const { return bPower.size() > 0; }

    Eigen::Index numStates() const { return a.rows(); }

    // Dimensions agree and every entry is finite; throws std::invalid_argument naming the part.
    void validate(const std::string& name) const {
        const Eigen::Index n = a.rows();
        if (a.cols() != n || b.size() != n || c.size() != n || static_cast<Eigen::Index>(stateNames.size()) != n)
            throw std::invalid_argument(name + ": state-space dimensions disagree (A " + std::to_string(a.rows()) + "x" +
                                        std::to_string(a.cols()) + ", B " + std::to_string(b.size()) + ", C " +
                                        std::to_string(c.size()) + ", " + std::to_string(stateNames.size()) + " names)");
        if (!a.allFinite() || !b.allFinite() || !c.allFinite() || !std::isfinite(d))
            throw std::invalid_argument(name + ": a state-space entry is not finite");
        if (hasPowerInput() && bPower.size() != n)
            throw std::invalid_argument(name + ": the power input's B has " + std::to_string(bPower.size()) + " rows, A " +
                                        std::to_string(n));
        if (!bPower.allFinite() || !std::isfinite(dPower)) throw std::invalid_argument(name + ": a power-input entry is not finite");
    }
};

// The system that passes its input through unchanged times `gain`, no state.
inline DiscreteStateSpace staticGain(double gain) {
    DiscreteStateSpace s;
    s.a.resize(0, 0);
    s.b.resize(0);
    s.c.resize(0);
    s.d = gain;
    return s;
}

// first then second: y = second(first(u)).
inline DiscreteStateSpace series(const DiscreteStateSpace& first, const DiscreteStateSpace& second) {
    if (first.hasPowerInput() || second.hasPowerInput())
        throw std::invalid_argument("series: a dual-input system is not a link of a single-input chain");
    const Eigen::Index n1 = first.numStates(), n2 = second.numStates();
    DiscreteStateSpace s;
    s.a = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
    s.a.topLeftCorner(n1, n1) = first.a;
    s.a.bottomLeftCorner(n2, n1) = second.b * first.c;
    s.a.bottomRightCorner(n2, n2) = second.a;
    s.b.resize(n1 + n2);
    s.b << first.b, second.b * first.d;
    s.c.resize(n1 + n2);
    s.c << second.d * first.c, second.c;
    s.d = second.d * first.d;
    s.stateNames = first.stateNames;
    s.stateNames.insert(s.stateNames.end(), second.stateNames.begin(), second.stateNames.end());
    return s;
}

// A first-order section y(k) = b0 u(k) + b1 u(k-1) - a1 y(k-1) with the state
// x(k) = b1 u(k-1) - a1 y(k-1):  x(k+1) = -a1 x + (b1 - a1 b0) u,  y = x + b0 u.
// Its rest state for u = 0 is x = 0, where the discrete blocks' reset(0) starts.
inline DiscreteStateSpace firstOrderSection(double b0, double b1, double a1, const std::string& stateName) {
    DiscreteStateSpace s;
    s.a = Eigen::MatrixXd::Constant(1, 1, -a1);
    s.b = Eigen::VectorXd::Constant(1, b1 - a1 * b0);
    s.c = Eigen::RowVectorXd::Constant(1, 1.0);
    s.d = b0;
    s.stateNames = {stateName};
    return s;
}

// The state-space forms of DiscreteLeadLag and DiscreteWashout (control/blocks.h):
// the same bilinear coefficients, so step() and these agree to rounding
// (tests/stabilizers/sampled_modal_test.cpp probes step() against them).
inline DiscreteStateSpace stateSpace(const LeadLag& block, double hS, const std::string& stateName) {
    if (!block.hasState()) return staticGain(1.0);
    const double a = 2.0 * block.t1S / hS, b = 2.0 * block.t2S / hS;
    return firstOrderSection((1.0 + a) / (1.0 + b), (1.0 - a) / (1.0 + b), (1.0 - b) / (1.0 + b), stateName);
}
inline DiscreteStateSpace stateSpace(const Washout& block, double hS, const std::string& stateName) {
    const double a = 2.0 * block.tS / hS;
    return firstOrderSection(a / (1.0 + a), -a / (1.0 + a), (1.0 - a) / (1.0 + a), stateName);
}

}  // namespace stabnet::control
