#include "plant/modal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stabnet::plant {

Eigen::MatrixXd stateJacobian(solver::OdeSystem& system, const std::vector<double>& x0,
                              const std::vector<std::string>& stateNames, double t) {
    const auto n = static_cast<Eigen::Index>(system.numStates());
    Eigen::MatrixXd a(n, n);
    std::vector<double> xp = x0, xm = x0, fp(static_cast<std::size_t>(n)), fm(static_cast<std::size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const double h = 1e-6 * std::max(1.0, std::abs(x0[jj]));
        xp[jj] = x0[jj] + h;
        xm[jj] = x0[jj] - h;
        system.rhs(t, xp.data(), fp.data());
        system.rhs(t, xm.data(), fm.data());
        for (Eigen::Index i = 0; i < n; ++i)
            a(i, j) = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2.0 * h);
        xp[jj] = xm[jj] = x0[jj];
        if (!a.col(j).allFinite())
            throw std::runtime_error("state matrix: a derivative with respect to state " +
                                     (jj < stateNames.size() ? stateNames[jj] : std::to_string(jj)) + " is not finite");
    }
    return a;
}

ModalResult analyseModes(solver::OdeSystem& system, const std::vector<double>& x0,
                         const std::vector<std::string>& stateNames, double t) {
    const auto n = static_cast<Eigen::Index>(system.numStates());
    ModalResult r;
    r.stateNames = stateNames;
    r.stateMatrix = stateJacobian(system, x0, stateNames, t);
    Eigen::EigenSolver<Eigen::MatrixXd> es(r.stateMatrix);
    const Eigen::MatrixXcd v = es.eigenvectors();
    const Eigen::MatrixXcd w = v.inverse();
    for (Eigen::Index k = 0; k < n; ++k) {
        const std::complex<double> lambda = es.eigenvalues()(k);
        if (lambda.imag() < 0.0) continue;  // report each conjugate pair once
        Mode m;
        setEigenvalue(m, lambda);
        m.participation = participationFactors(w, v, k);
        r.modes.push_back(std::move(m));
    }
    std::sort(r.modes.begin(), r.modes.end(), listedBefore);
    return r;
}

void setEigenvalue(Mode& m, std::complex<double> s) {
    m.eigenvalue = s;
    m.frequencyHz = s.imag() / (2.0 * M_PI);
    const double mag = std::abs(s);
    m.dampingRatio = mag > 0.0 ? -s.real() / mag : 1.0;
}

std::vector<double> participationFactors(const Eigen::MatrixXcd& w, const Eigen::MatrixXcd& v, Eigen::Index k) {
    std::vector<double> p;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
        p.push_back(std::abs(w(k, i) * v(i, k)));
        sum += p.back();
    }
    for (double& x : p) x = sum > 0.0 ? x / sum : 0.0;
    return p;
}

bool listedBefore(const Mode& a, const Mode& b) {
    const bool ao = a.eigenvalue.imag() > 0.0, bo = b.eigenvalue.imag() > 0.0;
    if (ao != bo) return ao;  // oscillatory modes first
    if (ao) return a.dampingRatio < b.dampingRatio;
    return a.eigenvalue.real() > b.eigenvalue.real();  // real modes: slowest (or unstable) first
}

const Mode* dominantMode(const ModalResult& r) {
    // The electromechanical mode: the oscillatory mode with the largest
    // participation of the speed state (index 1 by convention).
    const Mode* best = nullptr;
    for (const auto& m : r.modes) {
        if (m.eigenvalue.imag() <= 0.0) continue;
        if (!best || m.participation[1] > best->participation[1]) best = &m;
    }
    return best;
}

}  // namespace stabnet::plant
