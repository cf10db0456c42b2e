#include "stabilizers/ann/supervisor.h"

#include <cmath>
#include <cstdio>

namespace stabnet::stabilizers::ann {

namespace {
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
    char buf[200];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}
}  // namespace

Supervisor::Supervisor(const AssuranceSettings& settings, double residualSigmaPu, MinMax omegaEnvelope)
    : s_(settings), sigma_(residualSigmaPu), envelope_(omegaEnvelope) {
    s_.validate();
    envelope_.validate("supervisor speed envelope");
    if (!(sigma_ >= 0.0) || !std::isfinite(sigma_)) throw std::invalid_argument("supervisor: residual sigma must be finite and >= 0");
}

void Supervisor::reset() { residual_ = envelope_t_ = saturation_ = Timer{}; }

bool Supervisor::Timer::held(bool violating, double tS, double holdS) {
    if (!violating) {
        since = -1.0;
        return false;
    }
    if (since < 0.0) since = tS;
    return tS - since >= holdS - 1e-12;
}

std::optional<std::string> Supervisor::check(double tS, double residualPu, double omegaPu, bool saturated) {
    if (!s_.supervisorEnabled) return std::nullopt;
    const double bound = s_.residualSigmas * sigma_;
    const bool residualBad = std::isfinite(residualPu) && std::abs(residualPu) > bound;
    if (residual_.held(residualBad, tS, s_.residualHoldS))
        return fmt("identifier residual |w - w^| = %.3g pu above %.3g pu (k sigma) for %.3g s", std::abs(residualPu), bound,
                   s_.residualHoldS);
    if (envelope_t_.held(envelope_.outside(omegaPu, s_.envelopeMargin), tS, s_.envelopeHoldS))
        return fmt("speed %.6f pu outside the identifier's training envelope [%.6f, %.6f] pu (with margin)", omegaPu,
                   envelope_.min - s_.envelopeMargin * (envelope_.max - envelope_.min),
                   envelope_.max + s_.envelopeMargin * (envelope_.max - envelope_.min));
    if (saturation_.held(saturated, tS, s_.saturationHoldS))
        return fmt("controller output at its limit for %.3g s", s_.saturationHoldS);
    return std::nullopt;
}

}  // namespace stabnet::stabilizers::ann
