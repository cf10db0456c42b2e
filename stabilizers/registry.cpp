#include "stabilizers/registry.h"

#include "stabilizers/ann/ann_stabilizer.h"

namespace stabnet::stabilizers {

namespace {

// Adds a precomputed identification signal to a stabilizer's output.
class ExcitedStabilizer : public Stabilizer {
public:
    ExcitedStabilizer(std::vector<double> signal, std::unique_ptr<Stabilizer> base)
        : signal_(std::move(signal)), base_(std::move(base)) {}
    std::string kind() const override { return base_->kind(); }
    void reset() override { base_->reset(); }
    double step(const StabilizerInput& in) override {
        const double u = base_->step(in);
        return in.step < signal_.size() ? u + signal_[in.step] : u;
    }
    std::vector<std::string> eventLog() const override { return base_->eventLog(); }
    // The signal is an exogenous input: it does not change the loop's linear model.
    std::optional<control::DiscreteStateSpace> smallSignalModel() const override { return base_->smallSignalModel(); }

private:
    std::vector<double> signal_;
    std::unique_ptr<Stabilizer> base_;
};

// The stabilizer itself, before any identification signal is added.
std::unique_ptr<Stabilizer> makeBase(const StabilizerConfig& config, double stepS, const ann::AnnModel* annModel) {
    if (config.kind == "none") return std::make_unique<NoStabilizer>();
    if (config.kind == "cpss") {
        if (!config.leadLag) throw std::invalid_argument("stabilizer kind cpss needs its lead-lag parameters");
        return std::make_unique<LeadLagStabilizer>(*config.leadLag, stepS);
    }
    if (config.kind == "ann") {
        ann::AnnModel model;
        if (annModel) model = *annModel;
        else if (!config.annModelDir.empty()) model = ann::loadModelDirectory(config.annModelDir);
        else throw std::invalid_argument("stabilizer kind ann needs a trained model (cosim.stabilizer.model, or --model)");
        // A training episode learns unsupervised: no fallback (as in
        // process, orchestrator/phases.cpp). Otherwise the fallback is the
        // CPSS given in the section, else the default lead-lag parameters.
        if (config.onlineTraining)
            return std::make_unique<ann::AnnStabilizer>(std::move(model), nullptr, config.assurance, stepS, config.onlineTraining);
        auto fallback = std::make_unique<LeadLagStabilizer>(config.leadLag.value_or(LeadLagPssParams{}), stepS);
        return std::make_unique<ann::AnnStabilizer>(std::move(model), std::move(fallback), config.assurance, stepS);
    }
    std::string kinds;
    for (const auto& k : availableKinds()) kinds += (kinds.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown stabilizer kind '" + config.kind + "' (available: " + kinds + ")");
}

}  // namespace

std::unique_ptr<Stabilizer> makeStabilizer(const StabilizerConfig& config, double stepS, const ann::AnnModel* annModel) {
    auto base = makeBase(config, stepS, annModel);
    if (!config.excitation) return base;
    return std::make_unique<ExcitedStabilizer>(
        ann::makeExcitation(*config.excitation, config.excitationSamples, stepS).values, std::move(base));
}

}  // namespace stabnet::stabilizers
