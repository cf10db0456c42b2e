// TGOV1 steam turbine-governor (PSS/E):
//
//   u    = Pref - dw / R
//   x1   = [1/(1+sT1)]_nonwindup(VMIN, VMAX) (u)       valve position
//   Pm   = (1+sT2)/(1+sT3) x1 - Dt dw                  reheater / turbine
#pragma once

#include "control/blocks.h"
#include "plant/governor/governor.h"
#include "common/param_error.h"

namespace stabnet::plant {

struct Tgov1Params {
    double r = 0.05;      // R, permanent droop, pu speed / pu power
    double t1S = 0.5;     // T1, governor time constant, s
    double vMaxPu = 1.0;  // VMAX, valve upper limit, pu
    double vMinPu = 0.0;  // VMIN, valve lower limit, pu
    double t2S = 3.0;     // T2, turbine lead, s
    double t3S = 10.0;    // T3, turbine lag (reheat), s
    double dt = 0.0;      // Dt, turbine damping, pu

    void validate() const {
        requirePositive("R", r);
        requireNonNegative("T1", t1S);
        requireLess("VMIN", vMinPu, "VMAX", vMaxPu);
        requireNonNegative("T2", t2S);
        requireNonNegative("T3", t3S);
        if (t3S == 0.0 && t2S != 0.0) throw ParamError("T3", "must be > 0 when T2 is given");
        requireNonNegative("Dt", dt);
    }
};

class Tgov1 : public Governor {
public:
    explicit Tgov1(const Tgov1Params& p);
    std::string modelName() const override { return "TGOV1"; }
    std::vector<std::string> stateNames() const override;
    void derivatives(const double* x, const PlantSignals& s, double* dxdt) const override;
    double mechanicalPower(const double* x, const PlantSignals& s) const override;
    std::size_t numRoots() const override { return 2; }
    void roots(const double* x, const PlantSignals& s, double* g) const override;
    bool updateModes(double* x, const PlantSignals& s) override;
    std::vector<double> initialise(double pm0) override;

private:
    double valveInput(const PlantSignals& s) const { return prefPu_ - s.dw / p_.r; }
    double valve(const double* x, const PlantSignals& s) const;

    Tgov1Params p_;
    control::NonWindupLag valve_;
    control::LeadLag turbine_;
    control::NonWindupLag::Mode mode_ = control::NonWindupLag::Mode::Free;
    int iValve_ = -1, iTurbine_ = -1;
};

}  // namespace stabnet::plant
