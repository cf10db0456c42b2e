#include "plant/governor/tgov1.h"

#include <stdexcept>

namespace stabnet::plant {

Tgov1::Tgov1(const Tgov1Params& p) : p_(p) {
    p_.validate();
    valve_ = control::NonWindupLag(1.0, p_.t1S, p_.vMinPu, p_.vMaxPu, "T1 valve");
    turbine_ = control::LeadLag(p_.t2S, p_.t3S, "T2/T3");
    int next = 0;
    if (valve_.hasState()) iValve_ = next++;
    if (turbine_.hasState()) iTurbine_ = next++;
}

std::vector<std::string> Tgov1::stateNames() const {
    std::vector<std::string> names;
    if (iValve_ >= 0) names.push_back("valve");
    if (iTurbine_ >= 0) names.push_back("x_turbine");
    return names;
}

double Tgov1::valve(const double* x, const PlantSignals& s) const {
    return valve_.output(iValve_ >= 0 ? x[iValve_] : 0.0, valveInput(s));
}

double Tgov1::mechanicalPower(const double* x, const PlantSignals& s) const {
    return turbine_.output(iTurbine_ >= 0 ? x[iTurbine_] : 0.0, valve(x, s)) - p_.dt * s.dw;
}

void Tgov1::derivatives(const double* x, const PlantSignals& s, double* dxdt) const {
    if (iValve_ >= 0) dxdt[iValve_] = valve_.derivative(x[iValve_], valveInput(s), mode_);
    if (iTurbine_ >= 0) dxdt[iTurbine_] = turbine_.derivative(x[iTurbine_], valve(x, s));
}

void Tgov1::roots(const double* x, const PlantSignals& s, double* g) const {
    if (iValve_ >= 0) {
        valve_.roots(x[iValve_], valveInput(s), mode_, g);
    } else {
        g[0] = valveInput(s) - p_.vMaxPu;
        g[1] = valveInput(s) - p_.vMinPu;
    }
}

bool Tgov1::updateModes(double* x, const PlantSignals& s) {
    if (iValve_ < 0) return false;
    return valve_.updateMode(x[iValve_], valveInput(s), mode_);
}

std::vector<double> Tgov1::initialise(double pm0) {
    if (!(pm0 >= p_.vMinPu && pm0 <= p_.vMaxPu))
        throw std::invalid_argument("governor: the operating point needs Pm = " + fmtValue(pm0) +
                                    " pu, outside [VMIN, VMAX] = [" + fmtValue(p_.vMinPu) + ", " +
                                    fmtValue(p_.vMaxPu) + "]");
    prefPu_ = pm0;
    mode_ = control::NonWindupLag::Mode::Free;
    std::vector<double> x(numStates());
    if (iValve_ >= 0) x[iValve_] = pm0;
    if (iTurbine_ >= 0) x[iTurbine_] = pm0;
    return x;
}

}  // namespace stabnet::plant
