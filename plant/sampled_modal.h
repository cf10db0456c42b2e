// Small-signal analysis of the plant closed through a sampled stabilizer.
//
// The stabilizer sees dw(k) at t = k h and its output is held by the plant
// over [k h, (k+1) h) (zero-order hold), d steps late when the scenario has
// a computation delay. Over one step the linearised plant is exactly
//   x(k+1) = Ad x(k) + Bd u(k - d),  Ad = exp(A h),  Bd = int_0^h exp(A s) ds B,
// both from one exponential of the augmented matrix [[A, B], [0, 0]] h.
// The stabilizer is any linear discrete-time system (control::DiscreteStateSpace,
// input dw, output UPSS); u(k-1) .. u(k-d) are d more states. The eigenvalues
// z of the closed loop are mapped to the s-plane by s = ln(z) / h (principal
// branch: unique only for |Im s| < pi / h, the Nyquist frequency).
// Limiters are not modelled: this is the linearisation at the operating point.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "control/discrete_state_space.h"
#include "plant/modal.h"
#include "plant/smib.h"

namespace stabnet::plant {

// The plant linearised at an operating point: dx/dt = A x + B UPSS, dw = c x.
struct LinearPlant {
    Eigen::MatrixXd a;     // df/dx
    Eigen::VectorXd b;     // df/dUPSS (the external stabilizer input)
    Eigen::RowVectorXd c;  // dw = c x
    // dPe = cPower x: the electrical power at the terminals, for a stabilizer
    // with a power input (UPSS reaches Pe only through the states).
    Eigen::RowVectorXd cPower;
    std::vector<std::string> stateNames;
    Eigen::Index speedState = 0;  // the state c reads
};

// A and B by central differences at the plant's initial state (A exactly as
// analyseModes forms it), the external UPSS at 0 and restored afterwards.
// Throws std::runtime_error if a derivative is not finite.
LinearPlant linearisePlant(SmibPlant& plant);

// The plant over one step h with its input held (zero-order hold).
struct ZohPlant {
    Eigen::MatrixXd ad;  // exp(A h)
    Eigen::VectorXd bd;  // int_0^h exp(A s) ds B
};
ZohPlant discretiseZoh(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double hS);

// A mode of the closed loop: Mode's eigenvalue, frequency and damping ratio
// are those of s = ln(z) / h.
struct SampledMode : Mode {
    std::complex<double> z;
    bool deadbeat = false;  // z = 0 (a pure delay): s = -infinity, damping ratio 1
};

struct SampledModalResult {
    double sampleTimeS = 0.0;
    unsigned computationDelaySteps = 0;
    ZohPlant plant;
    Eigen::MatrixXd closedLoop;           // X(k+1) = closedLoop X(k), X = [x | controller | u(k-1) .. u(k-d)]
    std::vector<std::string> stateNames;  // of X
    std::size_t plantStates = 0, controllerStates = 0;
    Eigen::Index speedState = 0;          // in X
    Eigen::VectorXcd eigenvaluesZ;        // all of them, as the eigensolver gave them
    std::vector<SampledMode> modes;       // Im z >= 0 (each pair once), sorted as ModalResult::modes
};

// Throws std::invalid_argument for h <= 0 or not finite, inconsistent
// dimensions or a non-finite entry, naming which.
SampledModalResult analyseSampledModes(const LinearPlant& plant, const control::DiscreteStateSpace& controller,
                                       double hS, unsigned computationDelaySteps);

// The electromechanical mode: the oscillatory mode (Im z > 0) with the
// largest participation of the speed state; null if there is none.
const SampledMode* dominantMode(const SampledModalResult& r);

}  // namespace stabnet::plant
