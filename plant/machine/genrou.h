// GENROU-like round-rotor subtransient model (6th order), in the form of
// Sauer & Pai, Power System Dynamics and Stability, eq. (6.110)-(6.115),
// with PSS/E-style saturation on the subtransient flux magnitude |psi''|
// (Kundur's exponential curve, see saturation.h).
//
// States: delta, dw, Eqp (E'q), Edp (E'd), psi1d (d damper), psi2q (q damper).
//   psi''d =  (X''d-Xl)/(X'd-Xl) E'q + (X'd-X''d)/(X'd-Xl) psi1d
//   psi''q = -(X''q-Xl)/(X'q-Xl) E'd + (X'q-X''q)/(X'q-Xl) psi2q
//   T'd0 dE'q/dt  = Efd - E'q - (Xd-X'd)[Id - (X'd-X''d)/(X'd-Xl)^2 (psi1d + (X'd-Xl)Id - E'q)] - Se psi''d
//   T''d0 dpsi1d/dt = -psi1d + E'q - (X'd-Xl) Id
//   T'q0 dE'd/dt  = -E'd + (Xq-X'q)[Iq - (X'q-X''q)/(X'q-Xl)^2 (psi2q + (X'q-Xl)Iq + E'd)] + (Xq-Xl)/(Xd-Xl) Se psi''q
//   T''q0 dpsi2q/dt = -psi2q - E'd - (X'q-Xl) Iq
//   Vd = -psi''q - Ra Id + X''q Iq,   Vq = psi''d - Ra Iq - X''d Id
// with Se = psiI(|psi''|) / |psi''|.
#pragma once

#include "plant/machine/machine_model.h"
#include "plant/machine/saturation.h"

namespace stabnet::plant {

struct GenrouParams {
    MechanicalParams mech;
    double ra = 0.003;     // Ra, pu
    double xd = 1.81;      // Xd, pu
    double xq = 1.76;      // Xq, pu
    double xdp = 0.30;     // X'd, pu
    double xqp = 0.65;     // X'q, pu
    double xdpp = 0.23;    // X''d, pu
    double xqpp = 0.25;    // X''q, pu
    double xl = 0.16;      // Xl, leakage reactance, pu
    double tdop = 8.0;     // T'd0, s
    double tqop = 1.0;     // T'q0, s
    double tdopp = 0.03;   // T''d0, s
    double tqopp = 0.07;   // T''q0, s
    SaturationParams saturation;

    void validate() const {
        mech.validate();
        requireNonNegative("Ra", ra);
        requirePositive("Xl", xl);
        requireLess("Xl", xl, "Xdpp", xdpp);
        requireLess("Xl", xl, "Xqpp", xqpp);
        requireLess("Xdpp", xdpp, "Xdp", xdp);
        requireLess("Xqpp", xqpp, "Xqp", xqp);
        requireLess("Xdp", xdp, "Xd", xd);
        requireLess("Xqp", xqp, "Xq", xq);
        requirePositive("Tdop", tdop);
        requirePositive("Tqop", tqop);
        requirePositive("Tdopp", tdopp);
        requirePositive("Tqopp", tqopp);
        requireLess("Tdopp", tdopp, "Tdop", tdop);
        requireLess("Tqopp", tqopp, "Tqop", tqop);
        saturation.validate();
    }
};

class Genrou : public MachineModel {
public:
    enum State { kEqp = 2, kEdp = 3, kPsi1d = 4, kPsi2q = 5 };

    explicit Genrou(const GenrouParams& p) : MachineModel(p.mech), p_(p) { p_.validate(); }
    std::string modelName() const override { return "GENROU"; }
    std::vector<std::string> stateNames() const override {
        return {"delta", "dw", "Eqp", "Edp", "psi1d", "psi2q"};
    }
    double armatureResistance() const override { return p_.ra; }
    void derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                     double* dxdt) const override;
    double fieldCurrent(const double* x, const StatorSolution& s) const override;
    std::size_t numRoots() const override { return p_.saturation.enabled ? 1 : 0; }
    void roots(const double* x, const StatorSolution& s, double* g) const override;

protected:
    BehindReactance behindReactance(const double* x) const override;
    MachineEquilibrium initialGuess(Complex vt, Complex it) const override;

private:
    double psiDdpp(const double* x) const;
    double psiQdpp(const double* x) const;
    struct SubtransientFlux {
        double d, q;  // psi''d, psi''q
        double se;    // Se = psiI(|psi''|) / |psi''|
    };
    SubtransientFlux subtransientFlux(const double* x) const;
    double fieldCurrent(const double* x, const StatorSolution& s, const SubtransientFlux& f) const;

    GenrouParams p_;
};

}  // namespace stabnet::plant
