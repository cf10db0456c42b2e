// The supervisor of the neural PSS: watches the identifier's residual, the
// operating envelope and the controller's saturation, and decides when the
// fallback stabilizer takes over. A trigger must persist for its hold time
// (a single outlier does not hand over); the first trigger latches: a PSS
// that flips back and forth is worse than either.
#pragma once

#include <optional>
#include <string>

#include "stabilizers/ann/assurance_settings.h"
#include "stabilizers/ann/normalisation.h"

namespace stabnet::stabilizers::ann {

struct HandOver {
    double tS = 0.0;
    std::string reason;
};

class Supervisor {
public:
    Supervisor(const AssuranceSettings& settings, double residualSigmaPu, MinMax omegaEnvelope);

    void reset();
    // One exchange step. residualPu: w(k) - w^(k) (NaN when there is no
    // prediction yet). Returns the reason when the hand-over fires now.
    std::optional<std::string> check(double tS, double residualPu, double omegaPu, bool saturated);

private:
    struct Timer {
        double since = -1.0;  // start of the current violation, -1: none
        bool held(bool violating, double tS, double holdS);
    };
    AssuranceSettings s_;
    double sigma_;
    MinMax envelope_;
    Timer residual_, envelope_t_, saturation_;
};

}  // namespace stabnet::stabilizers::ann
