// Training a neural identifier from a record: contiguous-block division
// (divideblock 70/15/15: train, validation, test in time order), min-max
// normalisation from the training block, Levenberg-Marquardt, optional
// restarts from other seeds keeping the best validation error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "stabilizers/ann/levenberg_marquardt.h"
#include "stabilizers/ann/narx_identifier.h"

namespace stabnet::stabilizers::ann {

struct IdentifierTrainingSettings {
    NarxStructure structure;
    double trainFraction = 0.70;
    double validationFraction = 0.15;  // the rest is the test block
    std::uint64_t seed = 1;
    int restarts = 1;  // training runs from seeds seed, seed+1, ...
    LmSettings lm;
};

struct IdentifierTrainingReport {
    LmResult lm;                // of the kept run
    std::uint64_t keptSeed = 0;
    int restarts = 0;
    std::size_t trainSamples = 0, validationSamples = 0, testSamples = 0;
    PredictionError oneStepTest;  // on the test block
    PredictionError freeRunTest;  // on the test block, from its first n+1 measured samples
    double wallS = 0.0;
};

// The division of a record of n samples: the training block is samples
// [0, train), validation [train, train + validation), the test block the rest.
struct BlockDivision {
    std::size_t train = 0, validation = 0;
};
BlockDivision divideBlocks(std::size_t n, const IdentifierTrainingSettings& settings);

NarxIdentifier trainIdentifier(const Dataset& data, const IdentifierTrainingSettings& settings,
                               IdentifierTrainingReport& report,
                               const std::function<void(int restart, const LmEpoch&)>& onEpoch = {});

}  // namespace stabnet::stabilizers::ann
