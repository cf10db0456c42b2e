#include "orchestrator/phases.h"

#include <cmath>
#include <stdexcept>

#include "services/lockstep.h"
#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/registry.h"

namespace stabnet::orchestrator {

namespace ann = stabilizers::ann;

ann::Dataset datasetFromTrace(const std::vector<services::StepState>& states, double sampleTimeS) {
    ann::Dataset d;
    d.sampleTimeS = sampleTimeS;
    // Row k: the state at step k and the UPSS the plant applied over step k,
    // which state k + 1 carries (after the run's delay and bad-value policy).
    for (std::size_t k = 0; k + 1 < states.size(); ++k) {
        if (states[k].finalStep) break;
        d.timeS.push_back(states[k].outputs.tS);
        d.omegaPu.push_back(states[k].outputs.omegaPu);
        d.upssPu.push_back(states[k + 1].outputs.upssPu);
    }
    return d;
}

ann::Dataset recordRun(const config::Scenario& scenario, stabilizers::Stabilizer& stabilizer, plant::RunSummary* summary) {
    std::vector<services::StepState> states;
    const auto r = services::runDirect(scenario, stabilizer, [&](const services::StepState& s) { states.push_back(s); });
    if (summary) *summary = r.summary;
    if (r.summary.outcome == plant::Outcome::Aborted)
        throw std::runtime_error(scenario.sourceFile + ": the recorded run aborted: " + r.summary.reason);
    return datasetFromTrace(states, scenario.cosim.exchangeStepS);
}

config::Scenario withExcitation(const config::Scenario& scenario, const IdentificationSignal& signal) {
    if (scenario.hasEmbeddedPss())
        throw std::invalid_argument(scenario.sourceFile + ": pss: the identification run needs pss.model: none "
                                    "(the excitation signal takes the PSS's place)");
    stabilizers::StabilizerConfig stabilizer = scenario.cosim.stabilizer;
    stabilizer.excitation = signal;
    return config::withStabilizer(scenario, stabilizer, "with its identification signal");
}

ann::Dataset runIdentification(const config::Scenario& scenario, const IdentificationSignal& signal,
                               std::vector<double>* linesHz, plant::RunSummary* summary) {
    const config::Scenario sc = withExcitation(scenario, signal);
    const double h = sc.cosim.exchangeStepS;
    if (linesHz) *linesHz = ann::makeExcitation(signal, sc.cosim.stabilizer.excitationSamples, h).frequenciesHz;
    auto stabilizer = stabilizers::makeStabilizer(sc.cosim.stabilizer, h);
    return recordRun(sc, *stabilizer, summary);
}

ann::NeuralController trainController(const ann::NarxIdentifier& identifier, const ControllerTrainingPlan& plan,
                                      std::vector<EpisodeResult>& episodes, std::vector<TrainingLogRow>* log,
                                      const std::function<void(const EpisodeResult&)>& onEpisode) {
    if (plan.disturbances.empty()) throw std::invalid_argument("controller training: no training disturbances");
    if (plan.episodes < 1) throw std::invalid_argument("controller training: episodes must be >= 1");
    ann::NeuralController nc(plan.structure, identifier.sampleTimeS(), plan.dwScalePu, plan.upssMinPu, plan.upssMaxPu);
    nc.network().initialise(plan.seed);
    ann::AssuranceSettings training;  // the NC learns unsupervised and unlimited: its gradient must see what it applies
    training.supervisorEnabled = false;
    training.rateLimitPuPerS = 0.0;
    for (int ep = 1; ep <= plan.episodes; ++ep) {
        for (const auto& sc : plan.disturbances) {
            if (std::abs(sc.cosim.exchangeStepS - identifier.sampleTimeS()) > 1e-12)
                throw std::invalid_argument(sc.sourceFile + ": cosim.exchange_step (" + std::to_string(sc.cosim.exchangeStepS) +
                                            " s) differs from the identifier's sample time (" +
                                            std::to_string(identifier.sampleTimeS()) + " s)");
            if (sc.hasEmbeddedPss()) throw std::invalid_argument(sc.sourceFile + ": pss: training needs pss.model: none");
            ann::AnnStabilizer learner({identifier, nc}, nullptr, training, sc.cosim.exchangeStepS, plan.training);
            EpisodeResult r;
            r.episode = ep;
            r.scenario = sc.name;
            const double h = sc.cosim.exchangeStepS;
            const auto run = services::runDirect(sc, learner, [&](const services::StepState& s) {
                if (s.finalStep) return;
                r.itae += s.outputs.tS * std::abs(s.outputs.dwPu) * h;
            });
            const auto& logSteps = learner.trainingLog();
            for (const auto& s : logSteps) r.meanCost += s.cost;
            r.steps = logSteps.size();
            if (r.steps) r.meanCost /= static_cast<double>(r.steps);
            r.outcome = plant::toString(run.summary.outcome);
            r.peakAbsDwPu = run.summary.peakAbsDwPu;
            if (log)
                for (std::size_t k = 0; k < logSteps.size(); ++k)
                    log->push_back({ep, static_cast<double>(k) * h, logSteps[k]});
            nc = learner.controller();  // the weights it learnt carry into the next episode
            episodes.push_back(r);
            if (onEpisode) onEpisode(r);
        }
    }
    return nc;
}

}  // namespace stabnet::orchestrator
