#include "orchestrator/phases.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/ids.h"
#include "orchestrator/run_attempts.h"
#include "services/service_lost.h"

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
        d.pePu.push_back(states[k].outputs.pePu);
        d.vtPu.push_back(states[k].outputs.vtPu);
        d.upssPu.push_back(states[k + 1].outputs.upssPu);
    }
    return d;
}

config::Scenario withExcitation(const config::Scenario& scenario, const IdentificationSignal& signal) {
    if (scenario.hasEmbeddedPss())
        throw std::invalid_argument(scenario.sourceFile + ": pss: the identification run needs pss.model: none "
                                    "(the excitation signal takes the PSS's place)");
    stabilizers::StabilizerConfig stabilizer = scenario.cosim.stabilizer;
    stabilizer.excitation = signal;
    return config::withStabilizer(scenario, stabilizer, "with its identification signal");
}

std::vector<double> excitationLinesHz(const config::Scenario& scenario, const IdentificationSignal& signal) {
    const double h = scenario.cosim.exchangeStepS;
    const auto samples = static_cast<std::size_t>(std::llround(scenario.simulation.tEndS / h)) + 1;
    return ann::makeExcitation(signal, samples, h).frequenciesHz;
}

ann::Dataset recordRun(Transport& transport, const config::Scenario& scenario, const std::string& runName,
                       const std::string& what, RunOutcome* outcome, const RunRetry& retry) {
    std::vector<services::StepState> states;
    const RunOutcome r = runWithAttempts(
        retry.attempts,
        [&](int) {
            states.clear();  // nothing of a start that did not count
            return transport.run(scenario, runName, [&](const services::StepState& s) { states.push_back(s); });
        },
        retry.onRetry, nullptr);
    if (outcome) *outcome = r;
    if (r.outcome == "aborted") throw std::runtime_error(scenario.sourceFile + ": " + what + " aborted: " + r.reason);
    return datasetFromTrace(states, scenario.cosim.exchangeStepS);
}

ann::Dataset runIdentification(Transport& transport, const config::Scenario& scenario, const IdentificationSignal& signal,
                               const std::string& runName, std::vector<double>* linesHz, RunOutcome* outcome,
                               const RunRetry& retry) {
    const ann::Dataset d = recordRun(transport, withExcitation(scenario, signal), runName, "the identification run", outcome, retry);
    if (linesHz) *linesHz = excitationLinesHz(scenario, signal);
    return d;
}

ann::NeuralController trainController(Transport& transport, const ann::NarxIdentifier& identifier,
                                      const ControllerTrainingPlan& plan, std::vector<EpisodeResult>& episodes,
                                      std::vector<TrainingLogRow>* log, const std::function<void(const EpisodeResult&)>& onEpisode) {
    if (plan.disturbances.empty()) throw std::invalid_argument("controller training: no training disturbances");
    if (plan.episodes < 1) throw std::invalid_argument("controller training: episodes must be >= 1");
    for (const auto& sc : plan.disturbances) {
        if (std::abs(sc.cosim.exchangeStepS - identifier.sampleTimeS()) > 1e-12)
            throw std::invalid_argument(sc.sourceFile + ": cosim.exchange_step (" + std::to_string(sc.cosim.exchangeStepS) +
                                        " s) differs from the identifier's sample time (" +
                                        std::to_string(identifier.sampleTimeS()) + " s)");
        if (sc.hasEmbeddedPss()) throw std::invalid_argument(sc.sourceFile + ": pss: training needs pss.model: none");
    }
    ann::NeuralController nc(plan.structure, identifier.sampleTimeS(), plan.dwScalePu, plan.upssMinPu, plan.upssMaxPu);
    nc.network().initialise(plan.seed);
    int n = 0;
    for (int ep = 1; ep <= plan.episodes; ++ep) {
        for (const auto& sc : plan.disturbances) {
            EpisodeResult r;
            r.episode = ep;
            r.scenario = sc.name;
            const double h = sc.cosim.exchangeStepS;
            const std::string name = "train-" + std::to_string(plan.seed) + "-" + plan.name + "-" + std::to_string(++n);
            // Each attempt from the same weights (nc) and a fresh ITAE; a name
            // of its own, so no late sample of a lost attempt's run or learnt
            // model is taken for this one's. A lost or aborted episode (its
            // weights learnt on half a run) is run again
            // (orchestrator/run_attempts.h).
            const EpisodeOutcome e = runWithAttempts(
                plan.runAttempts,
                [&](int attempt) {
                    r.itae = 0.0;
                    const std::string runName = attempt == 1 ? name : name + "-a" + std::to_string(attempt);
                    return transport.trainingEpisode({identifier, nc}, sc, plan.training, boundedId(runName, 64),
                                                     [&](const services::StepState& s) {
                                                         if (!s.finalStep) r.itae += s.outputs.tS * std::abs(s.outputs.dwPu) * h;
                                                     });
                },
                plan.onRequeue, &r.requeued);
            for (const auto& s : e.log) r.meanCost += s.cost;
            r.steps = e.log.size();
            if (r.steps) r.meanCost /= static_cast<double>(r.steps);
            r.outcome = e.run.outcome;
            r.peakAbsDwPu = e.run.peakAbsDwPu;
            if (log)
                for (std::size_t k = 0; k < e.log.size(); ++k) log->push_back({ep, static_cast<double>(k) * h, e.log[k]});
            nc = e.controller;  // the weights it learnt carry into the next episode
            episodes.push_back(r);
            if (onEpisode) onEpisode(r);
        }
    }
    return nc;
}

void writeTrainingLogCsv(const std::string& path, const std::vector<TrainingLogRow>& log) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error(path + ": cannot write");
    std::fprintf(f, "episode,step_time_s,upss_pu,predicted_omega_pu,error_pu,backpropagated_error,cost\n");
    for (const auto& r : log)
        std::fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.episode, r.tS, r.step.upssPu, r.step.predictedOmegaPu,
                     r.step.errorPu, r.step.backpropagatedError, r.step.cost);
    if (std::fclose(f) != 0) throw std::runtime_error(path + ": cannot write");
}

nlohmann::json episodesJson(const std::vector<EpisodeResult>& episodes) {
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& r : episodes)
        eps.push_back({{"episode", r.episode}, {"scenario", r.scenario}, {"mean_cost", r.meanCost}, {"itae", r.itae},
                       {"peak_abs_dw_pu", r.peakAbsDwPu}, {"outcome", r.outcome}});
    // Only where it happened: an episode run once keeps its record as it was.
    for (std::size_t i = 0; i < episodes.size(); ++i)
        if (!episodes[i].requeued.empty()) eps[i]["requeued"] = episodes[i].requeued;
    return eps;
}

}  // namespace stabnet::orchestrator
