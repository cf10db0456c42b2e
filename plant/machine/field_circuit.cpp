#include "plant/machine/field_circuit.h"

#include <cmath>
#include <stdexcept>

namespace stabnet::plant {

double FieldCircuit::airGapFlux(const StatorSolution& s) const {
    const double ead = s.vd + p_.ra * s.id - p_.ll * s.iq;
    const double eaq = s.vq + p_.ra * s.iq + p_.ll * s.id;
    return std::hypot(ead, eaq);
}

double FieldCircuit::saturationFactor(const StatorSolution& s) const {
    return dynamicSaturation() ? p_.saturation.factor(airGapFlux(s)) : constantSaturationFactor();
}

double FieldCircuit::constantSaturationFactor() const { return p_.saturation.enabled ? frozenKsat_ : 1.0; }

MachineModel::BehindReactance FieldCircuit::behindReactanceAt(const double* x, double ksat) const {
    const double lads = ksat * p_.ladu, laqs = ksat * p_.laqu;
    const double ladsPrime = 1.0 / (1.0 / lads + 1.0 / p_.lfd);
    return {0.0, ladsPrime * x[kPsiFd] / p_.lfd, p_.ll + ladsPrime, p_.ll + laqs};
}

StatorSolution FieldCircuit::solveStator(const double* x, const TheveninDq& th) const {
    if (!dynamicSaturation()) return solveBehindReactance(behindReactanceAt(x, constantSaturationFactor()), p_.ra, th);
    // The saturation factor depends on the air-gap flux, which depends on the
    // currents: fixed-point iteration, contracting because dKsat/dpsi is small
    // against the network's stiffness.
    double ksat = 1.0;
    StatorSolution s;
    for (int iter = 0; iter < 100; ++iter) {
        s = solveBehindReactance(behindReactanceAt(x, ksat), p_.ra, th);
        const double next = p_.saturation.factor(airGapFlux(s));
        if (std::abs(next - ksat) < 1e-14) return s;
        ksat = next;
    }
    return s;  // the last iterate; the residual is at round-off level in practice
}

double FieldCircuit::psiAd(const double* x, const StatorSolution& s, double ksat) const {
    const double ladsPrime = 1.0 / (1.0 / (ksat * p_.ladu) + 1.0 / p_.lfd);
    return ladsPrime * (-s.id + x[kPsiFd] / p_.lfd);
}

double FieldCircuit::fieldCurrent(const double* x, const StatorSolution& s) const {
    const double ifd = (x[kPsiFd] - psiAd(x, s, saturationFactor(s))) / p_.lfd;
    return p_.ladu * ifd;
}

void FieldCircuit::derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                               double* dxdt) const {
    swing(s, x, tmPu, dxdt);
    const double ifd = (x[kPsiFd] - psiAd(x, s, saturationFactor(s))) / p_.lfd;
    dxdt[kPsiFd] = mech_.omega0 * p_.rfd * (efdPu / p_.ladu - ifd);
}

void FieldCircuit::roots(const double*, const StatorSolution& s, double* g) const {
    g[0] = p_.saturation.rootFunction(airGapFlux(s));
}

MachineEquilibrium FieldCircuit::initialGuess(Complex vt, Complex it) const {
    // Kundur's procedure (Example 12.3): saturation from the air-gap voltage,
    // the rotor angle from the saturated q-axis reactance.
    const double psiAt = std::abs(vt + Complex(p_.ra, p_.ll) * it);
    const double ksat = p_.saturation.enabled ? p_.saturation.factor(psiAt) : 1.0;
    const double xqs = p_.ll + ksat * p_.laqu;
    const double delta = qAxisAngle(vt, it, p_.ra, xqs);
    const Complex v = toDq(vt, delta), i = toDq(it, delta);
    const double ladsPrime = 1.0 / (1.0 / (ksat * p_.ladu) + 1.0 / p_.lfd);
    const double eqPrime = v.imag() + p_.ra * i.imag() + (p_.ll + ladsPrime) * i.real();
    const double psiFd = eqPrime * p_.lfd / ladsPrime;
    const double psiAdValue = ladsPrime * (-i.real() + psiFd / p_.lfd);
    const double ifd = (psiFd - psiAdValue) / p_.lfd;
    MachineEquilibrium eq;
    eq.states = {delta, 0.0, psiFd};
    eq.efdPu = p_.ladu * ifd;
    eq.tmPu = (vt * std::conj(it)).real() + p_.ra * std::norm(it);
    return eq;
}

MachineEquilibrium FieldCircuit::initialise(Complex vt, Complex it) {
    if (p_.saturation.enabled && p_.saturationFrozen)
        frozenKsat_ = p_.saturation.factor(std::abs(vt + Complex(p_.ra, p_.ll) * it));
    return polishEquilibrium(initialGuess(vt, it), vt, it);
}

}  // namespace stabnet::plant
