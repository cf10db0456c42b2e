// GENCLS: classical model, a constant EMF E' behind the transient reactance
// X'd, on the q axis. States: delta, dw. E' is fixed by the initialisation;
// the model has no field circuit, so it takes no exciter.
#pragma once

#include "plant/machine/machine_model.h"

namespace stabnet::plant {

struct GenclsParams {
    MechanicalParams mech;
    double ra = 0.0;   // Ra, armature resistance, pu
    double xdp = 0.3;  // X'd, transient reactance, pu

    void validate() const {
        mech.validate();
        requireNonNegative("Ra", ra);
        requirePositive("Xdp", xdp);
    }
};

class Gencls : public MachineModel {
public:
    explicit Gencls(const GenclsParams& p) : MachineModel(p.mech), p_(p) { p_.validate(); }
    std::string modelName() const override { return "GENCLS"; }
    std::vector<std::string> stateNames() const override { return {"delta", "dw"}; }
    double armatureResistance() const override { return p_.ra; }
    void derivatives(const double* x, const StatorSolution& s, double /*efdPu*/, double tmPu,
                     double* dxdt) const override {
        swing(s, x, tmPu, dxdt);
    }
    // No field winding: reports the constant EMF |E'| in its place.
    double fieldCurrent(const double*, const StatorSolution&) const override { return emfPu_; }
    MachineEquilibrium initialise(Complex vt, Complex it) override;

protected:
    BehindReactance behindReactance(const double*) const override { return {0.0, emfPu_, p_.xdp, p_.xdp}; }
    MachineEquilibrium initialGuess(Complex vt, Complex it) const override;

private:
    GenclsParams p_;
    double emfPu_ = 1.0;
};

}  // namespace stabnet::plant
