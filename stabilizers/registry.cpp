#include "stabilizers/registry.h"

#include "stabilizers/ann/ann_stabilizer.h"

namespace stabnet::stabilizers {

std::unique_ptr<Stabilizer> makeStabilizer(const StabilizerConfig& config, double stepS, const ann::AnnModel* annModel) {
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
        // The fallback is the CPSS given in the section, else the default lead-lag parameters.
        auto fallback = std::make_unique<LeadLagStabilizer>(config.leadLag.value_or(LeadLagPssParams{}), stepS);
        return std::make_unique<ann::AnnStabilizer>(std::move(model), std::move(fallback), config.assurance, stepS);
    }
    std::string kinds;
    for (const auto& k : availableKinds()) kinds += (kinds.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown stabilizer kind '" + config.kind + "' (available: " + kinds + ")");
}

}  // namespace stabnet::stabilizers
