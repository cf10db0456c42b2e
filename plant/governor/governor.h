// Interface of the turbine-governors, and the constant-power "governor".
#pragma once

#include "plant/control_component.h"

namespace stabnet::plant {

class Governor : public ControlComponent {
public:
    virtual double mechanicalPower(const double* x, const PlantSignals& s) const = 0;
    // States that hold pm0 at rated speed; sets the power reference.
    virtual std::vector<double> initialise(double pm0) = 0;
    // Mechanical power step (constant Pm) or load-reference step (governor).
    void stepReference(double dpPu) { prefPu_ += dpPu; }
    double reference() const { return prefPu_; }

protected:
    double prefPu_ = 0.0;
};

class ConstantMechanicalPower : public Governor {
public:
    std::string modelName() const override { return "CONSTANT_PM"; }
    std::vector<std::string> stateNames() const override { return {}; }
    void derivatives(const double*, const PlantSignals&, double*) const override {}
    double mechanicalPower(const double*, const PlantSignals&) const override { return prefPu_; }
    std::vector<double> initialise(double pm0) override {
        prefPu_ = pm0;
        return {};
    }
};

}  // namespace stabnet::plant
