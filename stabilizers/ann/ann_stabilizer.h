// The neural PSS as a sampled stabilizer: the trained controller behind the
// assurance layer. Per exchange step:
//   1. the NI's residual w(k) - w^(k) (its prediction from the last step);
//   2. the NC's output, guarded: a non-finite value hands over at once;
//   3. the supervisor's triggers (residual, envelope, saturation);
//   4. after a hand-over, the fallback's output (it has run in the shadow all
//      along, so its washout and lead-lags are warm) plus the last neural
//      offset decaying with the transfer time: no bump;
//   5. the rate limit and the clamp to the controller's limits.
// Optionally it keeps training online (the closed-loop training episodes).
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "stabilizers/ann/assurance_settings.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/ann/neural_controller.h"
#include "stabilizers/ann/supervisor.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::stabilizers::ann {

class AnnStabilizer : public Stabilizer {
public:
    // The fallback may be null only when the supervisor is disabled.
    AnnStabilizer(AnnModel model, std::unique_ptr<Stabilizer> fallback, const AssuranceSettings& assurance, double stepS,
                  std::optional<ControllerTrainingSettings> onlineTraining = std::nullopt);

    // The trainer holds references into the model: not copyable, not movable.
    AnnStabilizer(const AnnStabilizer&) = delete;
    AnnStabilizer& operator=(const AnnStabilizer&) = delete;

    std::string kind() const override { return "ann"; }
    void reset() override;
    double step(const StabilizerInput& in) override;

    const std::vector<HandOver>& handOvers() const { return handOvers_; }
    std::vector<std::string> eventLog() const override;
    bool handedOver() const { return !handOvers_.empty(); }
    // The online training record (empty unless training).
    const std::vector<TrainingStep>& trainingLog() const { return trainingLog_; }
    const NeuralController& controller() const { return model_.controller; }
    const NarxIdentifier& identifier() const { return model_.identifier; }
    double lastResidualPu() const { return lastResidual_; }
    // The controller network linearised at rest (dw = 0, its past outputs
    // at their rest value): u(k) = sum a_j dw(k-j) + sum b_j u(k-j), states
    // dw(k-1..k-m) and u(k-1..k-p), at its sample time. The supervisor, the
    // rate limit and the clamp are inactive for small signals around rest.
    std::optional<control::DiscreteStateSpace> smallSignalModel() const override;

private:
    AnnModel model_;
    std::unique_ptr<Stabilizer> fallback_;
    AssuranceSettings assurance_;
    double stepS_;
    Supervisor supervisor_;
    std::optional<ControllerTrainer> trainer_;
    SignalHistory history_;
    // The controller's washed speed inputs x(k), x(k-1), ... (a controller
    // with a speed washout; otherwise it takes dw from history_).
    std::deque<double> washedSpeed_;
    control::DiscreteWashout speedWashout_;
    // The controller's power input (when it has one): Pe washed out, newest first.
    std::deque<double> washedPower_;
    control::DiscreteWashout powerWashout_;
    double lastPePu_ = 0.0;  // the last finite Pe
    double predictedOmega_ = std::numeric_limits<double>::quiet_NaN();
    double lastResidual_ = std::numeric_limits<double>::quiet_NaN();
    double lastOutput_ = 0.0;
    double transferOffset_ = 0.0;
    double handOverTimeS_ = 0.0;
    bool started_ = false;
    std::vector<HandOver> handOvers_;
    std::vector<double> dwScratch_, pastUScratch_, powerScratch_;  // per-step network inputs, reused
    std::vector<std::deque<double>> channelHistory_;  // the identifier's channels, newest first
    std::vector<TrainingStep> trainingLog_;
};

}  // namespace stabnet::stabilizers::ann
