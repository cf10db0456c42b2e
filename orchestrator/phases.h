// The neural PSS's phases as building blocks: the identification run (the
// plant excited by a multisine or PRBS in place of, or added to, UPSS), the
// identifier's dataset from a run's states, and the closed-loop online
// training of the neural controller. Each runs on a Transport (in process or
// over DDS, orchestrator/transport.h): the orchestrator's pipeline
// (orchestrator/pipeline.h) and the command line (stabnet identify,
// train-identifier, train-controller) call the same functions.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "config/scenario.h"
#include "orchestrator/run_attempts.h"
#include "orchestrator/transport.h"
#include "services/lockstep.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/narx_identifier.h"
#include "stabilizers/ann/neural_controller.h"

namespace stabnet::orchestrator {

using config::IdentificationSignal;

// The identifier's dataset from a run's states (time, speed, and the UPSS
// applied over each step: after the computation delay and the bad-value
// policy). The same for a run in process and one recorded over DDS.
stabilizers::ann::Dataset datasetFromTrace(const std::vector<services::StepState>& states, double sampleTimeS);

// The identification scenario: `scenario` with the signal added to its
// cosim.stabilizer's output (the excitation travels with the scenario, so a
// stabilizer service on another host plays the same samples). The scenario
// must not embed a PSS. When its cosim.stabilizer is not "none", that
// stabilizer stays in the loop and the signal is added to its output
// (closed-loop identification: a plant that is unstable without a PSS, like
// the study's high-gain AVR case, cannot be identified open loop; the record
// holds the total UPSS).
config::Scenario withExcitation(const config::Scenario& scenario, const IdentificationSignal& signal);

// The frequencies of the signal's lines over the scenario's run, Hz.
std::vector<double> excitationLinesHz(const config::Scenario& scenario, const IdentificationSignal& signal);

// The plant's record (time, applied UPSS, speed) of one run of `scenario`
// under its cosim.stabilizer, each start recorded afresh (a start whose
// service was lost or that aborted is no record: a 200 s identification run
// on a loaded machine meets the same lapses as a validation run); a run aborted at
// its last start throws, naming `what` (an abort of the plant model itself
// repeats at every start); a service lost at its last start throws
// ServiceLost.
stabilizers::ann::Dataset recordRun(Transport& transport, const config::Scenario& scenario, const std::string& runName,
                                    const std::string& what, RunOutcome* outcome = nullptr, const RunRetry& retry = {});

// The identification run: withExcitation(scenario, signal) on `transport`,
// its record; the signal's lines (Hz) in *linesHz.
stabilizers::ann::Dataset runIdentification(Transport& transport, const config::Scenario& scenario,
                                            const IdentificationSignal& signal, const std::string& runName,
                                            std::vector<double>* linesHz = nullptr, RunOutcome* outcome = nullptr,
                                            const RunRetry& retry = {});

struct ControllerTrainingPlan {
    std::vector<config::Scenario> disturbances;  // one episode = each of these once (no stabilizer of their own)
    int episodes = 3;
    stabilizers::ann::ControllerStructure structure;
    stabilizers::ann::ControllerTrainingSettings training;
    double dwScalePu = 0.01;
    double upssMinPu = -0.1, upssMaxPu = 0.1;
    std::uint64_t seed = 1;
    std::string name = "controller";  // names the episodes' runs and models (unique per experiment)
    // An episode whose service went away (services::ServiceLost: its plant,
    // or its neural stabilizer, killed or cut off) is run again from the
    // same starting weights on whatever services are idle then, up to this
    // many attempts in all; onRequeue hears each re-run (why, attempt).
    int runAttempts = 1;
    std::function<void(const std::string& why, int attempt)> onRequeue;
};

struct EpisodeResult {
    int episode = 0;
    std::string scenario;
    std::string outcome;
    double meanCost = 0.0;   // mean J(k) over the run
    double itae = 0.0;       // integral of t |dw| dt, pu s^2
    double peakAbsDwPu = 0.0;
    std::size_t steps = 0;
    std::vector<std::string> requeued;  // why each earlier attempt was given up (a service lost)
};

struct TrainingLogRow {
    int episode = 0;
    double tS = 0.0;
    stabilizers::ann::TrainingStep step;
};

// The controller training loop, for every transport: a controller initialised
// from the plan's seed learns online through `identifier` over
// plan.episodes passes of the disturbances; each episode starts from the
// weights the last one ended with.
stabilizers::ann::NeuralController trainController(Transport& transport, const stabilizers::ann::NarxIdentifier& identifier,
                                                   const ControllerTrainingPlan& plan, std::vector<EpisodeResult>& episodes,
                                                   std::vector<TrainingLogRow>* log = nullptr,
                                                   const std::function<void(const EpisodeResult&)>& onEpisode = {});

// The training log as CSV (episode, step time, u, w^(k+1), error, dJ/du, J).
void writeTrainingLogCsv(const std::string& path, const std::vector<TrainingLogRow>& log);
// The episodes as JSON (a model file's training.episodes).
nlohmann::json episodesJson(const std::vector<EpisodeResult>& episodes);

}  // namespace stabnet::orchestrator
