// Neural identifier (NI): a NARX model of the plant seen from the PSS,
//
//   y^(k+1) = f( y(k), ..., y(k-n), u(k), ..., u(k-n) )
//
// with y the measured channels (the study's: the rotor speed w alone; also
// the electrical power Pe and the terminal voltage Vt, which a real PSS can
// measure), u the stabilizer signal UPSS (pu), f a DenseNetwork (one tanh
// hidden layer of 10, one linear output per channel) working on min-max
// normalised signals. With `increments` the network predicts y(k+1) - y(k)
// (scaled by the largest increment of the training block) rather than
// relearning the identity y(k+1) ~ y(k).
// Trained open loop (series-parallel: measured y in the regressor), then
// optionally refined in free run (stabilizers/ann/free_run_training.h);
// validated both one step ahead and in free run (its own predictions fed back).
#pragma once

#include <string>
#include <vector>

#include "stabilizers/ann/dense_network.h"
#include "stabilizers/ann/normalisation.h"

namespace stabnet::stabilizers::ann {

// A signal the identifier can model (and a PSS can measure).
enum class Channel { Omega, Pe, Vt };
std::string toString(Channel c);              // "omega", "pe", "vt"
Channel channelFromString(const std::string& s);  // throws std::invalid_argument

// A sampled record of the plant as the PSS sees it.
struct Dataset {
    double sampleTimeS = 0.01;
    std::vector<double> timeS;
    std::vector<double> upssPu;   // u(k), held over [k h, (k+1) h)
    std::vector<double> omegaPu;  // w(k), rotor speed
    std::vector<double> pePu;     // Pe(k), electrical power (empty: not recorded)
    std::vector<double> vtPu;     // Vt(k), terminal voltage (empty: not recorded)
    std::size_t size() const { return timeS.size(); }
    const std::vector<double>& channel(Channel c) const;  // throws when it was not recorded
    // Every `factor`-th sample, from sample 0 (the record at a multiple of its step).
    Dataset decimated(std::size_t factor) const;
    // Samples [first, last).
    Dataset slice(std::size_t first, std::size_t last) const;
};

struct NarxStructure {
    int delays = 2;        // n: y(k..k-n) and u(k..k-n)
    int hiddenNeurons = 10;
    std::vector<Channel> channels = {Channel::Omega};  // the outputs, fed back; the speed first
    bool increments = false;                           // predict y(k+1) - y(k)
    int numChannels() const { return static_cast<int>(channels.size()); }
    int numInputs() const { return (numChannels() + 1) * (delays + 1); }
    bool speedOnly() const { return channels.size() == 1 && !increments; }  // the study's form
    void validate() const;  // throws std::invalid_argument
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
    // Any channels: one min-max mapping per channel (inputs), and with
    // increments the output scale of each channel's increment (> 0).
    NarxIdentifier(NarxStructure structure, double sampleTimeS, std::vector<MinMax> channelScales, MinMax upss,
                   std::vector<double> incrementScales);

    const NarxStructure& structure() const { return structure_; }
    double sampleTimeS() const { return sampleTimeS_; }
    const MinMax& omegaScale() const { return scales_.front(); }
    const MinMax& upssScale() const { return upss_; }
    const std::vector<MinMax>& channelScales() const { return scales_; }
    const std::vector<double>& incrementScales() const { return incrementScales_; }
    DenseNetwork& network() { return net_; }
    const DenseNetwork& network() const { return net_; }

    // Standard deviation of the one-step residual on the validation block
    // (the supervisor's yardstick), pu.
    double residualSigmaPu = 0.0;

    // Any channels. y: channel-major, newest first: y[c (n+1) + i] = channel c
    // at k-i; u: u(k..k-n). For a speed-only model y is w(k..k-n).
    Eigen::VectorXd regressor(const double* yNewestFirst, const double* upssNewestFirst) const;
    // y^(k+1), one value per channel, pu.
    Eigen::VectorXd predictNext(const double* yNewestFirst, const double* upssNewestFirst) const;
    // y^(k+1) and its Jacobians (physical units): dY (channels x channels (n+1)),
    // dU (channels x (n+1)) and, when dWeights is not null, with respect to
    // the network's weights (channels x weights).
    Eigen::VectorXd predictNext(const double* yNewestFirst, const double* upssNewestFirst, Eigen::MatrixXd& dY,
                                Eigen::MatrixXd& dU, Eigen::MatrixXd* dWeights) const;
    // What one unit of network output is worth in pu, per channel.
    double outputScale(int channel) const;
    // Speed-only models (the study's): w^(k+1) in pu.
    double predict(const double* omegaNewestFirst, const double* upssNewestFirst) const;
    // w^(k+1) and its derivatives with respect to w(k-i) and u(k-i), physical units.
    double predictWithGradient(const double* omegaNewestFirst, const double* upssNewestFirst, Eigen::VectorXd& dOmega,
                               Eigen::VectorXd& dUpss) const;

    // Speed-only models: training pairs from a record, one row per k in
    // [first, last] (k >= n, k <= N-2), target w(k+1), all normalised.
    void trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                       Eigen::VectorXd& targets) const;

    // Any channels: regressor rows and normalised targets (one column per
    // channel: the next value, or the increment over its scale).
    void trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                       Eigen::MatrixXd& targets) const;

    // Errors on the speed (any channels).
    PredictionError oneStepError(const Dataset& d) const;
    // Free run from the first n+1 measured samples, u as recorded; speed
    // predictions (pu) written to freeRun when not null.
    PredictionError freeRunError(const Dataset& d, std::vector<double>* freeRun = nullptr) const;
    std::vector<double> oneStepPrediction(const Dataset& d) const;  // NaN for the first n+1 samples

private:
    void fillHistory(const Dataset& d, std::size_t k, std::vector<double>& y, std::vector<double>& u) const;
    NarxStructure structure_;
    double sampleTimeS_ = 0.01;
    std::vector<MinMax> scales_{MinMax{}};
    MinMax upss_;
    std::vector<double> incrementScales_;
    DenseNetwork net_;
};

}  // namespace stabnet::stabilizers::ann
