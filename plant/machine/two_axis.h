// Two-axis (4th order) model, Sauer & Pai, Power System Dynamics and
// Stability, sec. 6.1 (no saturation, no amortisseur dynamics).
//
// States: delta, dw, Eqp (E'q), Edp (E'd).
//   T'd0 dE'q/dt = Efd - E'q - (Xd - X'd) Id
//   T'q0 dE'd/dt = -E'd + (Xq - X'q) Iq
//   Vd = E'd - Ra Id + X'q Iq,   Vq = E'q - Ra Iq - X'd Id
#pragma once

#include "plant/machine/machine_model.h"

namespace stabnet::plant {

struct TwoAxisParams {
    MechanicalParams mech;
    double ra = 0.003;    // Ra, pu
    double xd = 1.81;     // Xd, synchronous reactance, pu
    double xq = 1.76;     // Xq, pu
    double xdp = 0.30;    // X'd, transient reactance, pu
    double xqp = 0.65;    // X'q, pu
    double tdop = 8.0;    // T'd0, open-circuit transient time constant, s
    double tqop = 1.0;    // T'q0, s

    void validate() const {
        mech.validate();
        requireNonNegative("Ra", ra);
        requirePositive("Xdp", xdp);
        requirePositive("Xqp", xqp);
        requireLess("Xdp", xdp, "Xd", xd);
        requireLess("Xqp", xqp, "Xq", xq);
        requirePositive("Tdop", tdop);
        requirePositive("Tqop", tqop);
    }
};

class TwoAxis : public MachineModel {
public:
    enum State { kEqp = 2, kEdp = 3 };

    explicit TwoAxis(const TwoAxisParams& p) : MachineModel(p.mech), p_(p) { p_.validate(); }
    std::string modelName() const override { return "TWO_AXIS"; }
    std::vector<std::string> stateNames() const override { return {"delta", "dw", "Eqp", "Edp"}; }
    double armatureResistance() const override { return p_.ra; }
    void derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                     double* dxdt) const override {
        swing(s, x, tmPu, dxdt);
        dxdt[kEqp] = (efdPu - x[kEqp] - (p_.xd - p_.xdp) * s.id) / p_.tdop;
        dxdt[kEdp] = (-x[kEdp] + (p_.xq - p_.xqp) * s.iq) / p_.tqop;
    }
    double fieldCurrent(const double* x, const StatorSolution& s) const override {
        return x[kEqp] + (p_.xd - p_.xdp) * s.id;
    }

protected:
    BehindReactance behindReactance(const double* x) const override {
        return {x[kEdp], x[kEqp], p_.xdp, p_.xqp};
    }
    MachineEquilibrium initialGuess(Complex vt, Complex it) const override {
        const double delta = qAxisAngle(vt, it, p_.ra, p_.xq);
        const Complex v = toDq(vt, delta), i = toDq(it, delta);
        const double edp = v.real() + p_.ra * i.real() - p_.xqp * i.imag();
        const double eqp = v.imag() + p_.ra * i.imag() + p_.xdp * i.real();
        MachineEquilibrium eq;
        eq.states = {delta, 0.0, eqp, edp};
        eq.efdPu = eqp + (p_.xd - p_.xdp) * i.real();
        eq.tmPu = (vt * std::conj(it)).real() + p_.ra * std::norm(it);
        return eq;
    }

private:
    TwoAxisParams p_;
};

}  // namespace stabnet::plant
