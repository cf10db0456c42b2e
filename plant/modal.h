// Small-signal (modal) analysis of an OdeSystem at a point: the state matrix
// A = df/dx by central differences (the network is already eliminated inside
// the plant's right-hand side), its eigenvalues, and participation factors
// p_ki = |w_ik v_ki| / sum_k |w_ik v_ki| with V the right and W = V^-1 the
// left eigenvectors.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "plant/solver/ode_system.h"

namespace stabnet::plant {

struct Mode {
    std::complex<double> eigenvalue;
    double frequencyHz = 0.0;
    double dampingRatio = 1.0;
    std::vector<double> participation;  // one per state, sums to 1
};

struct ModalResult {
    Eigen::MatrixXd stateMatrix;
    std::vector<std::string> stateNames;
    std::vector<Mode> modes;  // oscillatory modes once (positive imaginary part), sorted by damping ratio
};

// df/dx at (t, x0) by central differences, step 1e-6 max(1, |x0_j|).
// Throws std::runtime_error naming the state if an entry is not finite.
Eigen::MatrixXd stateJacobian(solver::OdeSystem& system, const std::vector<double>& x0,
                              const std::vector<std::string>& stateNames, double t = 0.0);

ModalResult analyseModes(solver::OdeSystem& system, const std::vector<double>& x0,
                         const std::vector<std::string>& stateNames, double t = 0.0);

// Shared by the continuous and the sampled analysis: a mode's s-plane
// eigenvalue with its frequency and damping ratio; the participation factors
// of eigenvalue k from the right (v) and left (w = v^-1) eigenvectors; and
// the order modes are listed in (oscillatory first, least damped first; then
// real modes, slowest or unstable first).
void setEigenvalue(Mode& m, std::complex<double> s);
std::vector<double> participationFactors(const Eigen::MatrixXcd& w, const Eigen::MatrixXcd& v, Eigen::Index k);
bool listedBefore(const Mode& a, const Mode& b);

// The least-damped oscillatory mode (highest |participation| of speed if ties).
const Mode* dominantMode(const ModalResult& r);

}  // namespace stabnet::plant
