// Magnetic saturation in Kundur's exponential form (Power System Stability and
// Control, sec. 3.9):
//   psiI = Asat * exp(Bsat * (psiAt - psiT1))  for psiAt > psiT1, else 0,
// where psiAt is the air-gap flux magnitude and psiI the extra field current
// (Xad*ifd units) that saturation costs. The saturation factor is
//   Ksat = psiAt / (psiAt + psiI).
// The curve jumps by Asat at psiT1 (a property of the fit, kept so that the
// textbook's numbers are reproduced); models using it register a root at
// psiAt = psiT1 so the integrator never steps across the jump.
#pragma once

#include <cmath>

#include "common/param_error.h"

namespace stabnet::plant {

struct SaturationParams {
    bool enabled = false;
    double aSat = 0.0;   // Asat, pu
    double bSat = 0.0;   // Bsat, 1/pu
    double psiT1 = 0.8;  // threshold air-gap flux, pu

    void validate() const {
        if (!enabled) return;
        requireNonNegative("saturation.Asat", aSat);
        requireNonNegative("saturation.Bsat", bSat);
        requirePositive("saturation.psiT1", psiT1);
    }
    // Extra field current psiI for an air-gap flux psiAt.
    double increment(double psiAt) const {
        if (!enabled || psiAt <= psiT1) return 0.0;
        return aSat * std::exp(bSat * (psiAt - psiT1));
    }
    double factor(double psiAt) const {
        const double inc = increment(psiAt);
        return psiAt > 0.0 ? psiAt / (psiAt + inc) : 1.0;
    }
    double rootFunction(double psiAt) const { return psiAt - psiT1; }
};

}  // namespace stabnet::plant
