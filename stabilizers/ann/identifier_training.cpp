#include "stabilizers/ann/identifier_training.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

BlockDivision divideBlocks(std::size_t n, const IdentifierTrainingSettings& s) {
    return {static_cast<std::size_t>(std::floor(s.trainFraction * static_cast<double>(n))),
            static_cast<std::size_t>(std::floor(s.validationFraction * static_cast<double>(n)))};
}

NarxIdentifier trainIdentifier(const Dataset& data, const IdentifierTrainingSettings& s, IdentifierTrainingReport& report,
                               const std::function<void(int, const LmEpoch&)>& onEpoch) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!(s.trainFraction > 0.0) || !(s.validationFraction >= 0.0) || s.trainFraction + s.validationFraction > 1.0)
        throw std::invalid_argument("identifier training: the train and validation fractions must be > 0, >= 0 and sum to <= 1");
    if (s.restarts < 1) throw std::invalid_argument("identifier training: restarts must be >= 1");
    const std::size_t n = data.size();
    const BlockDivision blocksOf = divideBlocks(n, s);
    const std::size_t nTrain = blocksOf.train, nVal = blocksOf.validation;
    const std::size_t delays = static_cast<std::size_t>(s.structure.delays);
    if (nTrain < delays + 2) throw std::invalid_argument("identifier training: the record is too short");

    // Normalisation from the training block only, so the test block is unseen.
    const MinMax omega = MinMax::of(data.omegaPu.data(), nTrain, "rotor speed in the training block");
    const MinMax upss = MinMax::of(data.upssPu.data(), nTrain, "UPSS in the training block");
    NarxIdentifier id(s.structure, data.sampleTimeS, omega, upss);

    // Targets w(k+1): block b holds the pairs whose target lies in it.
    RegressionBlocks blocks;
    id.trainingPairs(data, 0, nTrain - 2, blocks.trainInputs, blocks.trainTargets);
    if (nVal > 0) id.trainingPairs(data, nTrain - 1, nTrain + nVal - 2, blocks.validationInputs, blocks.validationTargets);
    if (nTrain + nVal + 1 < n) id.trainingPairs(data, nTrain + nVal - 1, n - 2, blocks.testInputs, blocks.testTargets);

    double bestValidation = std::numeric_limits<double>::infinity();
    Eigen::VectorXd bestWeights;
    for (int r = 0; r < s.restarts; ++r) {
        const std::uint64_t seed = s.seed + static_cast<std::uint64_t>(r);
        id.network().initialise(seed);
        const LmResult lm = trainLevenbergMarquardt(id.network(), blocks, s.lm, [&](const LmEpoch& e) {
            if (onEpoch) onEpoch(r, e);
        });
        const double v = blocks.validationTargets.size() > 0 ? lm.validationMse : lm.trainMse;
        if (v < bestValidation) {
            bestValidation = v;
            bestWeights = id.network().weights();
            report.lm = lm;
            report.keptSeed = seed;
        }
    }
    id.network().setWeights(bestWeights);
    report.restarts = s.restarts;
    report.trainSamples = static_cast<std::size_t>(blocks.trainTargets.size());
    report.validationSamples = static_cast<std::size_t>(blocks.validationTargets.size());
    report.testSamples = static_cast<std::size_t>(blocks.testTargets.size());

    // The one-step residual spread on the validation block (training block if none).
    const Eigen::MatrixXd& rx = nVal > 0 ? blocks.validationInputs : blocks.trainInputs;
    const Eigen::VectorXd& rt = nVal > 0 ? blocks.validationTargets : blocks.trainTargets;
    Eigen::VectorXd y;
    id.network().forwardBatch(rx, y, nullptr);
    const Eigen::VectorXd residual = (rt - y) * omega.halfRange();
    const double mean = residual.mean();
    id.residualSigmaPu = std::sqrt((residual.array() - mean).square().sum() / std::max<double>(1.0, static_cast<double>(residual.size() - 1)));

    if (nTrain + nVal + delays + 2 < n) {
        Dataset test;
        test.sampleTimeS = data.sampleTimeS;
        const std::size_t from = nTrain + nVal - delays - 1;
        test.timeS.assign(data.timeS.begin() + static_cast<std::ptrdiff_t>(from), data.timeS.end());
        test.upssPu.assign(data.upssPu.begin() + static_cast<std::ptrdiff_t>(from), data.upssPu.end());
        test.omegaPu.assign(data.omegaPu.begin() + static_cast<std::ptrdiff_t>(from), data.omegaPu.end());
        report.oneStepTest = id.oneStepError(test);
        report.freeRunTest = id.freeRunError(test);
    }
    report.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return id;
}

}  // namespace stabnet::stabilizers::ann
