// The neural PSS's phases run in-process, without DDS: the identification
// run (the plant excited by a multisine or PRBS in place of UPSS), recording
// a run for the identifier's validation, and the closed-loop online training
// episodes of the neural controller. The orchestrator drives these; the
// command line exposes them one by one (stabnet identify, train-identifier,
// train-controller).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "config/scenario.h"
#include "services/lockstep.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/narx_identifier.h"
#include "stabilizers/ann/neural_controller.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::orchestrator {

using config::IdentificationSignal;

// The identifier's dataset from a run's states (time, speed, and the UPSS
// applied over each step: after the computation delay and the bad-value
// policy). The same for a run in process and one recorded over DDS.
stabilizers::ann::Dataset datasetFromTrace(const std::vector<services::StepState>& states, double sampleTimeS);

// The identification scenario: `scenario` with the signal added to its
// cosim.stabilizer's output (the excitation travels with the scenario, so a
// stabilizer service on another host plays the same samples).
config::Scenario withExcitation(const config::Scenario& scenario, const IdentificationSignal& signal);

// The plant's record (time, applied UPSS, speed) under a stabilizer.
stabilizers::ann::Dataset recordRun(const config::Scenario& scenario, stabilizers::Stabilizer& stabilizer,
                                    plant::RunSummary* summary = nullptr);

// The identification run: the scenario's plant (its events included) with
// the signal applied as UPSS. The scenario must not embed a PSS. When its
// cosim.stabilizer is not "none", that stabilizer stays in the loop and the
// signal is added to its output (closed-loop identification: a plant that
// is unstable without a PSS, like the study's high-gain AVR case, cannot be
// identified open loop; the record holds the total UPSS).
stabilizers::ann::Dataset runIdentification(const config::Scenario& scenario, const IdentificationSignal& signal,
                                            std::vector<double>* linesHz = nullptr, plant::RunSummary* summary = nullptr);

struct ControllerTrainingPlan {
    std::vector<config::Scenario> disturbances;  // one episode = each of these once
    int episodes = 3;
    stabilizers::ann::ControllerStructure structure;
    stabilizers::ann::ControllerTrainingSettings training;
    double dwScalePu = 0.01;
    double upssMinPu = -0.1, upssMaxPu = 0.1;
    std::uint64_t seed = 1;
};

struct EpisodeResult {
    int episode = 0;
    std::string scenario;
    std::string outcome;
    double meanCost = 0.0;   // mean J(k) over the run
    double itae = 0.0;       // integral of t |dw| dt, pu s^2
    double peakAbsDwPu = 0.0;
    std::size_t steps = 0;
};

struct TrainingLogRow {
    int episode = 0;
    double tS = 0.0;
    stabilizers::ann::TrainingStep step;
};

stabilizers::ann::NeuralController trainController(const stabilizers::ann::NarxIdentifier& identifier,
                                                   const ControllerTrainingPlan& plan, std::vector<EpisodeResult>& episodes,
                                                   std::vector<TrainingLogRow>* log = nullptr,
                                                   const std::function<void(const EpisodeResult&)>& onEpisode = {});

}  // namespace stabnet::orchestrator
