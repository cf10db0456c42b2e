// Training the neural identifier so that it is right where the controller
// needs it: several steps ahead, on its own predictions.
//
// 1. Series-parallel (open loop): Levenberg-Marquardt on one-step pairs, the
//    measured channels in the regressor (any channels, multi-output).
// 2. Parallel (free run): Levenberg-Marquardt on windows of the record
//    unrolled `windowSteps` samples from their measured history, the model's
//    own predictions fed back and u as recorded; the Jacobian through the
//    recurrence by forward sensitivities (the reference toolbox's
//    `closeloop`, then retrain). Early stop on the free-run cost of the
//    validation block's windows.
// Free runs restart from measured history at each disturbance of the record
// (`Segment`): a fault is not an input of the model, so no model can predict
// the fault-on interval.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/narx_identifier.h"
#include "stabilizers/lead_lag_pss.h"

namespace stabnet::stabilizers::ann {

struct FreeRunSettings {
    bool enabled = true;
    int windowSteps = 25;   // samples per window
    int windowStride = 25;  // samples between window starts
    LmSettings lm = [] {
        LmSettings s;
        s.maxEpochs = 40;
        return s;
    }();
};

struct PlantModelTrainingSettings {
    NarxStructure structure;
    double trainFraction = 0.70;
    double validationFraction = 0.15;  // the rest is the test block
    std::uint64_t seed = 1;
    int restarts = 1;
    LmSettings lm;  // series-parallel
    FreeRunSettings freeRun;
};

// Samples [first, last) of a record the model can run over without an
// unmodelled event (a fault, a load step) inside.
struct Segment {
    std::size_t first = 0, last = 0;
};
// The segments of a record of `samples` samples at sampleTimeS between the
// event times given (s): each starts at the first sample after an event (or
// 0) plus `settle` samples, ends at the sample of the next event.
std::vector<Segment> segmentsBetweenEvents(std::size_t samples, double startTimeS, double sampleTimeS,
                                           const std::vector<double>& eventTimesS, std::size_t settle = 1);

struct PlantModelTrainingReport {
    LmResult seriesParallel, freeRun;
    std::uint64_t keptSeed = 0;
    std::size_t trainSamples = 0, validationSamples = 0, testSamples = 0;
    PredictionError oneStepTest;       // test block, one step ahead
    PredictionError windowedFreeRunTest;  // test block, windows of windowSteps from measured history
    double freeRunValidationBefore = 0.0, freeRunValidationAfter = 0.0;  // windowed free-run NRMSE, validation block
    double wallS = 0.0;
};

// `segments`: where free runs may go (empty: the whole record).
NarxIdentifier trainPlantModel(const Dataset& data, const PlantModelTrainingSettings& settings,
                               PlantModelTrainingReport& report, const std::vector<Segment>& segments = {},
                               const std::function<void(const std::string& stage, const LmEpoch&)>& onEpoch = {});
// Several records (e.g. one per operating point), each divided into its own
// training, validation and test blocks; segments per record.
NarxIdentifier trainPlantModel(const std::vector<Dataset>& records, const PlantModelTrainingSettings& settings,
                               PlantModelTrainingReport& report, const std::vector<std::vector<Segment>>& segments,
                               const std::function<void(const std::string& stage, const LmEpoch&)>& onEpoch = {});
// The records end to end (time continues), and their segments shifted to match.
Dataset concatenate(const std::vector<Dataset>& records, const std::vector<std::vector<Segment>>& segments,
                    std::vector<Segment>& joined);

// Speed NRMSE of free runs of `steps` samples from measured history, one
// starting every `stride` samples inside the segments, u as recorded.
PredictionError windowedFreeRunError(const NarxIdentifier& model, const Dataset& data, const std::vector<Segment>& segments,
                                     int steps, int stride);

// The model and a sampled lead-lag CPSS in a loop: in each segment the model
// runs free from the measured history at its start, u(k) = CPSS(w^(k)) + x(k),
// where x(k) = u_rec(k) - CPSS(w_rec(k)) is the record's excitation (zero for
// a record without one) and the CPSS (at the record's sample time) is warm
// from the record up to the segment. Speed NRMSE over the segments;
// predictions (NaN outside the segments) to `freeRun` when not null.
PredictionError closedLoopFreeRunError(const NarxIdentifier& model, const Dataset& data, const LeadLagPssParams& cpss,
                                       const std::vector<Segment>& segments, std::vector<double>* freeRun = nullptr);

// Speed response of the model at rest (every channel at `rest`, u = 0) to a
// step of `du` in u at sample 0: w^(j) - w_rest for j = 1..samples.
std::vector<double> modelStepResponse(const NarxIdentifier& model, const std::vector<double>& restChannels, double du,
                                      int samples);

}  // namespace stabnet::stabilizers::ann
