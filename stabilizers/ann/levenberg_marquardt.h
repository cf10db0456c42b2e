// Levenberg-Marquardt training of a single-output network on a regression
// set, with the stopping rules and defaults of the reference toolbox's
// trainlm: mu = 1e-3, x0.1 after a step that lowers the cost, x10 after one
// that does not, stop at mu > 1e10, 1000 epochs, gradient norm < 1e-7, or 6
// consecutive validation increases (the weights with the best validation
// error are returned).
//
// Cost: J = 1/2 sum (t - y)^2 over the training block, in normalised units.
// Step:  (J'J + mu I) dw = J'e, with J = dy/dw.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "stabilizers/ann/dense_network.h"

namespace stabnet::stabilizers::ann {

struct LmSettings {
    double mu = 1e-3;
    double muDecrease = 0.1;
    double muIncrease = 10.0;
    double muMax = 1e10;
    int maxEpochs = 1000;
    double minGradient = 1e-7;  // on the gradient of the training mean squared error
    int maxValidationFailures = 6;
    double goalMse = 0.0;
};

struct LmEpoch {
    int epoch = 0;
    double trainMse = 0.0;
    double validationMse = 0.0;
    double mu = 0.0;
    double gradientNorm = 0.0;
};

struct LmResult {
    int epochs = 0;
    int bestEpoch = 0;
    std::string stopReason;
    double trainMse = 0.0;       // at the returned weights
    double validationMse = 0.0;  // at the returned weights
    double testMse = 0.0;
};

// Data blocks: one sample per row (the design matrix); validation and test may be empty
// (then there is no early stopping).
struct RegressionBlocks {
    Eigen::MatrixXd trainInputs, validationInputs, testInputs;
    Eigen::VectorXd trainTargets, validationTargets, testTargets;
};

LmResult trainLevenbergMarquardt(DenseNetwork& net, const RegressionBlocks& data, const LmSettings& settings,
                                 const std::function<void(const LmEpoch&)>& onEpoch = {});

}  // namespace stabnet::stabilizers::ann
