// The electromechanical mode's damping ratio with each validation stabilizer,
// per operating point: the sampled small-signal analysis that
// `stabnet modal SCENARIO --stabilizer cpss` does (plant/sampled_modal.h),
// with the stabilizer built from the same configuration as the validation
// run (config::composeScenario with the experiment's entry and, for a
// trained one, its model directory). A stabilizer whose smallSignalModel()
// is none (the neural PSS today) gets a cell that says so; the table fills
// in when the kind returns a model.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "orchestrator/report.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::orchestrator {

// How the analysis builds a stabilizer from a run's cosim.stabilizer (the
// registry's makeStabilizer by default; tests give their own).
using StabilizerFactory =
    std::function<std::unique_ptr<stabilizers::Stabilizer>(const stabilizers::StabilizerConfig&, double stepS)>;

// "P = 0.9 pu, Q = 0.3 pu, Et = 1 pu; circuits X 0.5, 0.93 pu": what the
// linearisation and a training set's reach depend on.
std::string describeOperatingPoint(const config::Scenario& sc);

// One row per distinct operating point of the validation and held-out files
// over the sweep points. A failure of one analysis is a cell's note, not an error.
std::vector<DampingRow> closedLoopDamping(const config::Experiment& x, const std::vector<SeedArtifacts>& seeds,
                                          const StabilizerFactory& factory = {});

}  // namespace stabnet::orchestrator
