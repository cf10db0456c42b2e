#include "plant/machine/gencls.h"

namespace stabnet::plant {

MachineEquilibrium Gencls::initialGuess(Complex vt, Complex it) const {
    const Complex e = vt + Complex(p_.ra, p_.xdp) * it;
    MachineEquilibrium eq;
    eq.states = {std::arg(e), 0.0};
    eq.efdPu = std::abs(e);
    eq.tmPu = (std::conj(it) * e).real();
    return eq;
}

MachineEquilibrium Gencls::initialise(Complex vt, Complex it) {
    MachineEquilibrium eq = initialGuess(vt, it);  // exact for this model
    emfPu_ = eq.efdPu;
    return polishEquilibrium(eq, vt, it);
}

}  // namespace stabnet::plant
