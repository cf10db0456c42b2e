// Which imitation attempt the horizon training starts from.
//
// The controller's imitation of the CPSS is tried from several initial
// weights. An attempt passes when its training runs on the plant all keep
// synchronism, its loop linearised at rest has every oscillatory mode damped
// at least min_damping, and (imitation_max_u_nrmse) its fit of the CPSS's
// output on the imitation's own held-out block is at most the bound.
//
// Why the fit bound: over nine seeds of the shipped experiment the three
// worst neural PSSs were the three whose imitation had failed (held-out u
// NRMSE 0.29-0.32, against 0.009-0.037 for the other six), and they passed
// the damping check, so no other attempt was made (docs/ANN.md "Nine
// seeds"). The fit is measured on training data only (the imitation
// records' held-out block), never on a validation case.
#pragma once

#include <cmath>
#include <limits>

namespace stabnet::orchestrator {

struct ImitationAttempt {
    bool feasible = false;  // every training run kept synchronism
    double minDamping = -std::numeric_limits<double>::infinity();
    double plantItae = std::numeric_limits<double>::infinity();  // over the training set
    double heldOutUNrmse = std::numeric_limits<double>::infinity();
};

struct ImitationRule {
    double minDamping = 0.05;
    double maxUNrmse = std::numeric_limits<double>::infinity();  // no bound
    bool lowestItae = false;  // make every attempt, start from the passing one of lowest ITAE
};

inline bool dampedAndStable(const ImitationAttempt& a, const ImitationRule& r) {
    return a.feasible && a.minDamping >= r.minDamping;
}

inline bool passes(const ImitationAttempt& a, const ImitationRule& r) {
    return dampedAndStable(a, r) && a.heldOutUNrmse <= r.maxUNrmse;  // NaN fails
}

// Whether attempt a is a better start than the one chosen so far (none
// chosen: any attempt is). A passing attempt beats a failing one; of two
// passing ones the lower training-set ITAE wins; of two failing ones, one
// that fails only the fit bound beats one that is under-damped or unstable,
// and then the better fit wins, else the better damping.
inline bool betterStart(const ImitationAttempt& a, const ImitationAttempt* chosen, const ImitationRule& r) {
    if (!chosen) return true;
    const bool ap = passes(a, r), cp = passes(*chosen, r);
    if (ap != cp) return ap;
    if (ap) return a.plantItae < chosen->plantItae;
    const bool ad = dampedAndStable(a, r), cd = dampedAndStable(*chosen, r);
    if (ad != cd) return ad;
    if (ad) return a.heldOutUNrmse < chosen->heldOutUNrmse;
    return a.minDamping > chosen->minDamping;
}

// Whether to stop trying after this attempt.
inline bool stopAfter(const ImitationAttempt& a, const ImitationRule& r) { return passes(a, r) && !r.lowestItae; }

}  // namespace stabnet::orchestrator
