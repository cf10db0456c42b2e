#include "plant/machine/machine_model.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace stabnet::plant {

TheveninDq theveninInDq(Complex vth, Complex zth, double delta) {
    const Complex v = toDq(vth, delta);
    return {v.real(), v.imag(), zth.real(), zth.imag()};
}

MachineModel::BehindReactance MachineModel::behindReactance(const double*) const {
    throw std::logic_error(modelName() + ": behindReactance() not implemented");
}

StatorSolution MachineModel::solveStator(const double* x, const TheveninDq& th) const {
    return solveBehindReactance(behindReactance(x), armatureResistance(), th);
}

StatorSolution MachineModel::solveBehindReactance(const BehindReactance& e, double ra, const TheveninDq& th) {
    // Machine:  vd = ed - Ra id + xq iq,      vq = eq - Ra iq - xd id
    // Network:  vd = vthd + r id - x iq,      vq = vthq + r iq + x id
    const double rt = ra + th.r;
    const double a11 = rt, a12 = -(e.xq + th.x);
    const double a21 = e.xd + th.x, a22 = rt;
    const double b1 = e.ed - th.vd, b2 = e.eq - th.vq;
    const double det = a11 * a22 - a12 * a21;
    StatorSolution s;
    s.id = (b1 * a22 - a12 * b2) / det;
    s.iq = (a11 * b2 - a21 * b1) / det;
    s.vd = th.vd + th.r * s.id - th.x * s.iq;
    s.vq = th.vq + th.r * s.iq + th.x * s.id;
    return s;
}

MachineEquilibrium MachineModel::initialise(Complex vt, Complex it) {
    return polishEquilibrium(initialGuess(vt, it), vt, it);
}

MachineEquilibrium MachineModel::polishEquilibrium(MachineEquilibrium eq, Complex vt, Complex it) const {
    const std::size_t n = numStates();
    // Unknowns: every state but dw (zero at equilibrium), then Efd and Tm.
    // Equations: every derivative but d(delta)/dt (= omega0*dw = 0), then
    // the two components of the terminal current.
    const std::size_t m = n + 1;
    auto pack = [&](const MachineEquilibrium& e) {
        Eigen::VectorXd z(m);
        z(0) = e.states[kDelta];
        for (std::size_t i = 2; i < n; ++i) z(static_cast<Eigen::Index>(i - 1)) = e.states[i];
        z(static_cast<Eigen::Index>(n - 1)) = e.efdPu;
        z(static_cast<Eigen::Index>(n)) = e.tmPu;
        return z;
    };
    auto unpack = [&](const Eigen::VectorXd& z) {
        MachineEquilibrium e;
        e.states.assign(n, 0.0);
        e.states[kDelta] = z(0);
        for (std::size_t i = 2; i < n; ++i) e.states[i] = z(static_cast<Eigen::Index>(i - 1));
        e.efdPu = z(static_cast<Eigen::Index>(n - 1));
        e.tmPu = z(static_cast<Eigen::Index>(n));
        return e;
    };
    auto residual = [&](const Eigen::VectorXd& z) {
        const MachineEquilibrium e = unpack(z);
        // An ideal source at the terminals: Thevenin voltage vt, no impedance.
        const TheveninDq th = theveninInDq(vt, Complex(0.0, 0.0), e.states[kDelta]);
        const StatorSolution s = solveStator(e.states.data(), th);
        std::vector<double> dx(n);
        derivatives(e.states.data(), s, e.efdPu, e.tmPu, dx.data());
        const Complex iNet = fromDq(Complex(s.id, s.iq), e.states[kDelta]);
        Eigen::VectorXd r(m);
        r(0) = dx[kSpeed];
        for (std::size_t i = 2; i < n; ++i) r(static_cast<Eigen::Index>(i - 1)) = dx[i];
        r(static_cast<Eigen::Index>(n - 1)) = iNet.real() - it.real();
        r(static_cast<Eigen::Index>(n)) = iNet.imag() - it.imag();
        return r;
    };

    Eigen::VectorXd z = pack(eq);
    Eigen::VectorXd r = residual(z);
    for (int iter = 0; iter < 50 && r.lpNorm<Eigen::Infinity>() > 1e-13; ++iter) {
        Eigen::MatrixXd jac(m, m);
        for (std::size_t j = 0; j < m; ++j) {
            const auto jj = static_cast<Eigen::Index>(j);
            const double h = 1e-7 * std::max(1.0, std::abs(z(jj)));
            Eigen::VectorXd zp = z, zm = z;
            zp(jj) += h;
            zm(jj) -= h;
            jac.col(jj) = (residual(zp) - residual(zm)) / (2.0 * h);
        }
        const Eigen::VectorXd step = jac.fullPivLu().solve(-r);
        // Damped: halve the step until the residual falls.
        double lambda = 1.0;
        Eigen::VectorXd zTry = z + step, rTry = residual(zTry);
        while (rTry.lpNorm<Eigen::Infinity>() > r.lpNorm<Eigen::Infinity>() && lambda > 1e-4) {
            lambda *= 0.5;
            zTry = z + lambda * step;
            rTry = residual(zTry);
        }
        z = zTry;
        r = rTry;
    }
    if (!(r.lpNorm<Eigen::Infinity>() <= 1e-10))
        throw std::runtime_error(modelName() + ": machine initialisation did not converge (residual " +
                                 fmtValue(r.lpNorm<Eigen::Infinity>()) + ")");
    return unpack(z);
}

}  // namespace stabnet::plant
