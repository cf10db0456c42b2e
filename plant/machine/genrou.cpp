#include "plant/machine/genrou.h"

#include <cmath>

namespace stabnet::plant {

double Genrou::psiDdpp(const double* x) const {
    return (p_.xdpp - p_.xl) / (p_.xdp - p_.xl) * x[kEqp] + (p_.xdp - p_.xdpp) / (p_.xdp - p_.xl) * x[kPsi1d];
}

double Genrou::psiQdpp(const double* x) const {
    return -(p_.xqpp - p_.xl) / (p_.xqp - p_.xl) * x[kEdp] + (p_.xqp - p_.xqpp) / (p_.xqp - p_.xl) * x[kPsi2q];
}

Genrou::SubtransientFlux Genrou::subtransientFlux(const double* x) const {
    SubtransientFlux f{psiDdpp(x), psiQdpp(x), 0.0};
    if (p_.saturation.enabled) {
        const double psi = std::hypot(f.d, f.q);
        f.se = psi > 0.0 ? p_.saturation.increment(psi) / psi : 0.0;
    }
    return f;
}

MachineModel::BehindReactance Genrou::behindReactance(const double* x) const {
    return {-psiQdpp(x), psiDdpp(x), p_.xdpp, p_.xqpp};
}

double Genrou::fieldCurrent(const double* x, const StatorSolution& s) const {
    return fieldCurrent(x, s, subtransientFlux(x));
}

double Genrou::fieldCurrent(const double* x, const StatorSolution& s, const SubtransientFlux& f) const {
    const double kd = (p_.xdp - p_.xdpp) / ((p_.xdp - p_.xl) * (p_.xdp - p_.xl));
    return x[kEqp] + (p_.xd - p_.xdp) * (s.id - kd * (x[kPsi1d] + (p_.xdp - p_.xl) * s.id - x[kEqp])) + f.se * f.d;
}

void Genrou::derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                         double* dxdt) const {
    swing(s, x, tmPu, dxdt);
    const SubtransientFlux f = subtransientFlux(x);
    const double kq = (p_.xqp - p_.xqpp) / ((p_.xqp - p_.xl) * (p_.xqp - p_.xl));
    dxdt[kEqp] = (efdPu - fieldCurrent(x, s, f)) / p_.tdop;
    dxdt[kPsi1d] = (-x[kPsi1d] + x[kEqp] - (p_.xdp - p_.xl) * s.id) / p_.tdopp;
    dxdt[kEdp] = (-x[kEdp] + (p_.xq - p_.xqp) * (s.iq - kq * (x[kPsi2q] + (p_.xqp - p_.xl) * s.iq + x[kEdp])) +
                  (p_.xq - p_.xl) / (p_.xd - p_.xl) * f.se * f.q) /
                 p_.tqop;
    dxdt[kPsi2q] = (-x[kPsi2q] - x[kEdp] - (p_.xqp - p_.xl) * s.iq) / p_.tqopp;
}

void Genrou::roots(const double* x, const StatorSolution&, double* g) const {
    g[0] = p_.saturation.rootFunction(std::hypot(psiDdpp(x), psiQdpp(x)));
}

MachineEquilibrium Genrou::initialGuess(Complex vt, Complex it) const {
    // Unsaturated steady state; Newton then adds saturation.
    const double delta = qAxisAngle(vt, it, p_.ra, p_.xq);
    const Complex v = toDq(vt, delta), i = toDq(it, delta);
    const double id = i.real(), iq = i.imag();
    const double edp = (p_.xq - p_.xqp) * iq;
    const double eqp = v.imag() + p_.ra * iq + p_.xdp * id;
    MachineEquilibrium eq;
    eq.states = {delta, 0.0, eqp, edp, eqp - (p_.xdp - p_.xl) * id, -edp - (p_.xqp - p_.xl) * iq};
    eq.efdPu = eqp + (p_.xd - p_.xdp) * id;
    eq.tmPu = (vt * std::conj(it)).real() + p_.ra * std::norm(it);
    return eq;
}

}  // namespace stabnet::plant
