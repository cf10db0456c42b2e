// Settings of the neural PSS's assurance layer (the study's barrier to use
// was "lack of assurance"). Header-only so the scenario reader can hold them.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace stabnet::stabilizers::ann {

struct AssuranceSettings {
    double rateLimitPuPerS = 5.0;  // |du/dt| of the output; 0 = no rate limit
    bool supervisorEnabled = true;
    // Hand over to the fallback when ...
    double residualSigmas = 6.0;   // ... |w - w^| > k sigma (sigma: the NI's validation residual) ...
    double residualHoldS = 0.5;    // ... for this long,
    double envelopeMargin = 1.0;   // ... or w leaves the NI's training range widened by this fraction of it on each side ...
    double envelopeHoldS = 0.5;    // ... for this long,
    double saturationHoldS = 2.0;  // ... or the NC output sits at a limit this long.
    double transferTimeS = 0.2;    // time constant of the bumpless transfer to the fallback

    void validate() const {
        auto need = [](bool ok, const char* field, const char* rule) {
            if (!ok) throw std::invalid_argument(std::string(field) + ": " + rule);
        };
        need(rateLimitPuPerS >= 0.0 && std::isfinite(rateLimitPuPerS), "rate_limit", "must be >= 0 pu/s (0: none)");
        need(residualSigmas > 0.0 && std::isfinite(residualSigmas), "residual_sigmas", "must be > 0");
        need(residualHoldS >= 0.0 && std::isfinite(residualHoldS), "residual_hold", "must be >= 0 s");
        need(envelopeMargin >= 0.0 && std::isfinite(envelopeMargin), "envelope_margin", "must be >= 0");
        need(envelopeHoldS >= 0.0 && std::isfinite(envelopeHoldS), "envelope_hold", "must be >= 0 s");
        need(saturationHoldS >= 0.0 && std::isfinite(saturationHoldS), "saturation_hold", "must be >= 0 s");
        need(transferTimeS >= 0.0 && std::isfinite(transferTimeS), "transfer_time", "must be >= 0 s");
    }
};

}  // namespace stabnet::stabilizers::ann
