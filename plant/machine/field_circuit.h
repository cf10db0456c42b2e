// One-axis flux-decay model with the field circuit, in the formulation of
// Kundur, Power System Stability and Control, sec. 12.3 (the model behind
// Examples 12.3 to 12.5). Fundamental (L-based) parameters, no amortisseurs.
//
// States: delta, dw, psi_fd (field flux linkage, pu).
// Equations (per unit, time in s):
//   Lads = Ksd Ladu, Laqs = Ksq Laqu, L'ads = 1 / (1/Lads + 1/Lfd)
//   psi_ad = L'ads (-id + psi_fd / Lfd),  psi_aq = -Laqs iq
//   ed = -Ra id + (Ll + Laqs) iq,         eq = -Ra iq - (Ll + L'ads) id + L'ads psi_fd / Lfd
//   ifd = (psi_fd - psi_ad) / Lfd
//   d psi_fd / dt = omega0 Rfd (Efd / Ladu - ifd)
// Saturation: Ksd = Ksq = psi_at / (psi_at + psi_I) from the air-gap flux
// psi_at = |Et + (Ra + j Ll) It|, as in Kundur's example. With
// `frozen = true` the factor is computed at the operating point and held,
// which is how Kundur linearises (his K1..K6 use the total, not incremental,
// saturation factor); with `frozen = false` it follows the flux.
#pragma once

#include "plant/machine/machine_model.h"
#include "plant/machine/saturation.h"

namespace stabnet::plant {

struct FieldCircuitParams {
    MechanicalParams mech;
    double ra = 0.003;     // Ra, armature resistance, pu
    double ladu = 1.65;    // Ladu, unsaturated d-axis mutual inductance, pu
    double laqu = 1.60;    // Laqu, unsaturated q-axis mutual inductance, pu
    double ll = 0.16;      // Ll, stator leakage inductance, pu
    double lfd = 0.153;    // Lfd, field leakage inductance, pu
    double rfd = 0.0006;   // Rfd, field resistance, pu
    SaturationParams saturation;
    bool saturationFrozen = true;

    void validate() const {
        mech.validate();
        requireNonNegative("Ra", ra);
        requirePositive("Ladu", ladu);
        requirePositive("Laqu", laqu);
        requirePositive("Ll", ll);
        requirePositive("Lfd", lfd);
        requirePositive("Rfd", rfd);
        saturation.validate();
    }
};

class FieldCircuit : public MachineModel {
public:
    enum State { kPsiFd = 2 };

    explicit FieldCircuit(const FieldCircuitParams& p) : MachineModel(p.mech), p_(p) { p_.validate(); }
    std::string modelName() const override { return "FIELD_CIRCUIT"; }
    std::vector<std::string> stateNames() const override { return {"delta", "dw", "psi_fd"}; }
    double armatureResistance() const override { return p_.ra; }
    StatorSolution solveStator(const double* x, const TheveninDq& th) const override;
    void derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                     double* dxdt) const override;
    double fieldCurrent(const double* x, const StatorSolution& s) const override;
    std::size_t numRoots() const override { return dynamicSaturation() ? 1 : 0; }
    void roots(const double* x, const StatorSolution& s, double* g) const override;
    MachineEquilibrium initialise(Complex vt, Complex it) override;

    // Saturation factor Ksd (= Ksq) that holds for this stator solution.
    double saturationFactor(const StatorSolution& s) const;

protected:
    MachineEquilibrium initialGuess(Complex vt, Complex it) const override;

private:
    bool dynamicSaturation() const { return p_.saturation.enabled && !p_.saturationFrozen; }
    // The factor when it does not follow the flux: frozen, or 1 without saturation.
    double constantSaturationFactor() const;
    double airGapFlux(const StatorSolution& s) const;
    BehindReactance behindReactanceAt(const double* x, double ksat) const;
    double psiAd(const double* x, const StatorSolution& s, double ksat) const;

    FieldCircuitParams p_;
    double frozenKsat_ = 1.0;
};

}  // namespace stabnet::plant
