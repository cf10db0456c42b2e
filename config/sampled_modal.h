// Small-signal analysis of a scenario's plant closed through its sampled
// (cosim) stabilizer: the plant without an embedded PSS, the stabilizer's
// linear discrete-time model, the scenario's exchange step and computation
// delay (plant/sampled_modal.h does the numerics).
#pragma once

#include <string>

#include "config/scenario.h"
#include "plant/sampled_modal.h"

namespace stabnet::config {

// `kind`: the stabilizer asked for (the command line's --stabilizer), which
// must be the scenario's cosim.stabilizer kind. Throws ScenarioError naming
// the file and the field: an embedded PSS (pss.model), no such
// cosim.stabilizer section, a kind without a small-signal model.
plant::SampledModalResult analyseSampledStabilizer(const Scenario& s, const std::string& kind);
// The same with the plant linearised already (lineariseScenarioPlant(s)):
// the linearisation does not depend on the stabilizer, so a search over a
// stabilizer's parameters (orchestrator/cpss_tuning.h) does it once.
plant::SampledModalResult analyseSampledStabilizer(const Scenario& s, const std::string& kind,
                                                   const plant::LinearPlant& linearised);
plant::LinearPlant lineariseScenarioPlant(const Scenario& s);

}  // namespace stabnet::config
