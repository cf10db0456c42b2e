// Neural identifier (NI): a NARX model of the plant seen from the PSS,
//
//   w^(k+1) = f( w(k), ..., w(k-n), u(k), ..., u(k-n) )
//
// with w the rotor speed (pu) and u the stabilizer signal UPSS (pu), f a
// DenseNetwork (default 2(n+1) inputs, one tanh hidden layer of 10, one
// linear output) working on min-max normalised signals. Trained open loop
// (series-parallel: measured w in the regressor); validated both one step
// ahead and in free run (parallel: its own predictions fed back).
#pragma once

#include <string>
#include <vector>

#include "stabilizers/ann/dense_network.h"
#include "stabilizers/ann/normalisation.h"

namespace stabnet::stabilizers::ann {

// A sampled record of the plant as the PSS sees it.
struct Dataset {
    double sampleTimeS = 0.01;
    std::vector<double> timeS;
    std::vector<double> upssPu;   // u(k), held over [k h, (k+1) h)
    std::vector<double> omegaPu;  // w(k), rotor speed
    std::size_t size() const { return timeS.size(); }
};

struct NarxStructure {
    int delays = 2;        // n: w(k..k-n) and u(k..k-n)
    int hiddenNeurons = 10;
    int numInputs() const { return 2 * (delays + 1); }
};

// The identifier's quality against a record.
struct PredictionError {
    double nrmse = 0.0;          // ||w - w^|| / ||w - mean(w)||  (0: perfect; 1: no better than the mean)
    double rmsePu = 0.0;
    double maxAbsPu = 0.0;
    double persistenceNrmse = 0.0;  // the same for w^(k+1) = w(k): the bar one-step prediction must clear
    std::size_t samples = 0;
    bool diverged = false;  // a free run that left the finite numbers: nrmse is infinite
};

class NarxIdentifier {
public:
    NarxIdentifier() = default;
    NarxIdentifier(NarxStructure structure, double sampleTimeS, MinMax omega, MinMax upss);

    const NarxStructure& structure() const { return structure_; }
    double sampleTimeS() const { return sampleTimeS_; }
    const MinMax& omegaScale() const { return omega_; }
    const MinMax& upssScale() const { return upss_; }
    DenseNetwork& network() { return net_; }
    const DenseNetwork& network() const { return net_; }

    // Standard deviation of the one-step residual on the validation block
    // (the supervisor's yardstick), pu.
    double residualSigmaPu = 0.0;

    // Normalised regressor from w(k..k-n) and u(k..k-n), newest first.
    Eigen::VectorXd regressor(const double* omegaNewestFirst, const double* upssNewestFirst) const;
    // w^(k+1) in pu.
    double predict(const double* omegaNewestFirst, const double* upssNewestFirst) const;
    // w^(k+1) and its derivatives with respect to w(k-i) and u(k-i), physical units.
    double predictWithGradient(const double* omegaNewestFirst, const double* upssNewestFirst, Eigen::VectorXd& dOmega,
                               Eigen::VectorXd& dUpss) const;

    // Training pairs from a record: one row per k in [first, last] (k >= n, k <= N-2),
    // target w(k+1), all normalised.
    void trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                       Eigen::VectorXd& targets) const;

    PredictionError oneStepError(const Dataset& d) const;
    // Free run from the first n+1 measured samples; predictions (pu) written to freeRun when not null.
    PredictionError freeRunError(const Dataset& d, std::vector<double>* freeRun = nullptr) const;
    std::vector<double> oneStepPrediction(const Dataset& d) const;  // NaN for the first n+1 samples

private:
    NarxStructure structure_;
    double sampleTimeS_ = 0.01;
    MinMax omega_, upss_;
    DenseNetwork net_;
};

}  // namespace stabnet::stabilizers::ann
