// The neural PSS trained over a horizon (a controller variant with
// method: horizon), per seed, as one pipeline phase on the Transport:
//
//   1. identification at the networks' sample time Ts: the identification
//      scenario's CPSS and the multisine, both held over Ts;
//   2. the identifier (speed, electrical power, terminal voltage,
//      increments): series-parallel, then free-run Levenberg-Marquardt;
//      checked in closed loop with the CPSS on the test block and on the
//      first validation scenario, and its input sensitivity against the
//      plant's (a Vref step, which enters the AVR where UPSS does);
//   (optional, identify_with_teacher: identification in the imitated CPSS's
//   loop too, and both loops' records for the identifier and the imitation);
//   3. the controller: imitation of the CPSS (tried again from other initial
//      weights while its loop has a mode damped below min_damping; optional,
//      identifier_refit: the identifier fitted again with a record of the
//      imitated controller's own loop), then rounds of horizon
//      training through the frozen identifier from states of closed-loop
//      runs of the training disturbances at the training operating points;
//      each update kept only if it lowers the ITAE measured on the plant
//      over that training set (KeepIfBetter), else halved and tried again.
// The validation scenarios are never used for training: the first one only
// checks the identifier.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "orchestrator/pipeline.h"

namespace stabnet::orchestrator {

class HorizonControllerPhase : public Phase {
public:
    // imitated: the CPSS the controller starts from (nullopt: the
    // identification scenario's).
    HorizonControllerPhase(const PipelineContext& ctx, SeedArtifacts& seed, const config::ControllerVariant& variant,
                           std::optional<control::LeadLagPssParams> imitated = std::nullopt);
    std::string label() const override;
    std::string markerPath() const override;
    std::string settingsKey() const override { return key_; }
    bool outputsPresent() const override;
    void reuse() override;
    void run() override;

private:
    const PipelineContext& ctx_;
    SeedArtifacts& art_;
    const config::ControllerVariant& variant_;
    const config::HorizonVariant& h_;
    std::optional<control::LeadLagPssParams> imitated_;
    std::filesystem::path dir_;
    std::string key_;
    VariantArtifacts va_;
};

}  // namespace stabnet::orchestrator
