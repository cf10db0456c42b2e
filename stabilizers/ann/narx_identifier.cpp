#include "stabilizers/ann/narx_identifier.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

NarxIdentifier::NarxIdentifier(NarxStructure structure, double sampleTimeS, MinMax omega, MinMax upss)
    : structure_(structure), sampleTimeS_(sampleTimeS), omega_(omega), upss_(upss) {
    if (structure_.delays < 0 || structure_.delays > 50) throw std::invalid_argument("NARX delays n must be in 0..50");
    if (structure_.hiddenNeurons < 1 || structure_.hiddenNeurons > 1000)
        throw std::invalid_argument("NARX hidden neurons must be in 1..1000");
    if (!(sampleTimeS_ > 0.0)) throw std::invalid_argument("NARX sample time must be > 0");
    omega_.validate("speed normalisation");
    upss_.validate("UPSS normalisation");
    net_ = DenseNetwork({structure_.numInputs(), structure_.hiddenNeurons, 1}, OutputActivation::Linear);
}

Eigen::VectorXd NarxIdentifier::regressor(const double* w, const double* u) const {
    const int m = structure_.delays + 1;
    Eigen::VectorXd x(2 * m);
    for (int i = 0; i < m; ++i) {
        x[i] = omega_.normalise(w[i]);
        x[m + i] = upss_.normalise(u[i]);
    }
    return x;
}

double NarxIdentifier::predict(const double* w, const double* u) const {
    return omega_.denormalise(net_.forward(regressor(w, u))[0]);
}

double NarxIdentifier::predictWithGradient(const double* w, const double* u, Eigen::VectorXd& dOmega,
                                           Eigen::VectorXd& dUpss) const {
    const int m = structure_.delays + 1;
    DenseNetwork::Trace t;
    net_.forward(regressor(w, u), t);
    Eigen::VectorXd g;
    net_.backward(t, Eigen::VectorXd::Ones(1), nullptr, &g);
    // w^ = denorm(yn): dw^/dyn = halfRange(w); dxn/dx = 1/halfRange(signal).
    dOmega = g.head(m) * (omega_.halfRange() / omega_.halfRange());
    dUpss = g.tail(m) * (omega_.halfRange() / upss_.halfRange());
    return omega_.denormalise(t.activations.back()[0]);
}

void NarxIdentifier::trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                                   Eigen::VectorXd& targets) const {
    const std::size_t n = static_cast<std::size_t>(structure_.delays);
    first = std::max(first, n);
    if (last + 1 >= d.size()) last = d.size() - 2;
    if (d.size() < n + 2 || last < first) throw std::invalid_argument("the record is too short for this NARX structure");
    const std::size_t count = last - first + 1;
    inputs.resize(static_cast<Eigen::Index>(count), structure_.numInputs());
    targets.resize(static_cast<Eigen::Index>(count));
    std::vector<double> w(n + 1), u(n + 1);
    for (std::size_t c = 0; c < count; ++c) {
        const std::size_t k = first + c;
        for (std::size_t i = 0; i <= n; ++i) {
            w[i] = d.omegaPu[k - i];
            u[i] = d.upssPu[k - i];
        }
        inputs.row(static_cast<Eigen::Index>(c)) = regressor(w.data(), u.data()).transpose();
        targets[static_cast<Eigen::Index>(c)] = omega_.normalise(d.omegaPu[k + 1]);
    }
}

namespace {
PredictionError compare(const std::vector<double>& measured, const std::vector<double>& predicted, std::size_t first) {
    PredictionError e;
    double mean = 0.0;
    for (std::size_t k = first; k < measured.size(); ++k) mean += measured[k];
    e.samples = measured.size() - first;
    if (e.samples == 0) throw std::invalid_argument("no samples to compare");
    mean /= static_cast<double>(e.samples);
    double se = 0.0, sv = 0.0, sp = 0.0;
    for (std::size_t k = first; k < measured.size(); ++k) {
        const double err = measured[k] - predicted[k];
        se += err * err;
        sv += (measured[k] - mean) * (measured[k] - mean);
        sp += (measured[k] - measured[k - 1]) * (measured[k] - measured[k - 1]);
        e.maxAbsPu = std::max(e.maxAbsPu, std::abs(err));
    }
    e.rmsePu = std::sqrt(se / static_cast<double>(e.samples));
    e.nrmse = sv > 0.0 ? std::sqrt(se / sv) : std::numeric_limits<double>::infinity();
    e.persistenceNrmse = sv > 0.0 ? std::sqrt(sp / sv) : std::numeric_limits<double>::infinity();
    return e;
}
}  // namespace

std::vector<double> NarxIdentifier::oneStepPrediction(const Dataset& d) const {
    const std::size_t n = static_cast<std::size_t>(structure_.delays);
    std::vector<double> p(d.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<double> w(n + 1), u(n + 1);
    for (std::size_t k = n; k + 1 < d.size(); ++k) {
        for (std::size_t i = 0; i <= n; ++i) {
            w[i] = d.omegaPu[k - i];
            u[i] = d.upssPu[k - i];
        }
        p[k + 1] = predict(w.data(), u.data());
    }
    return p;
}

PredictionError NarxIdentifier::oneStepError(const Dataset& d) const {
    return compare(d.omegaPu, oneStepPrediction(d), static_cast<std::size_t>(structure_.delays) + 1);
}

PredictionError NarxIdentifier::freeRunError(const Dataset& d, std::vector<double>* freeRun) const {
    const std::size_t n = static_cast<std::size_t>(structure_.delays);
    if (d.size() < n + 2) throw std::invalid_argument("the record is too short for a free run");
    std::vector<double> p(d.omegaPu.begin(), d.omegaPu.begin() + static_cast<std::ptrdiff_t>(n + 1));
    p.resize(d.size());
    std::vector<double> w(n + 1), u(n + 1);
    for (std::size_t k = n; k + 1 < d.size(); ++k) {
        for (std::size_t i = 0; i <= n; ++i) {
            w[i] = p[k - i];
            u[i] = d.upssPu[k - i];
        }
        p[k + 1] = predict(w.data(), u.data());
        if (!std::isfinite(p[k + 1]) || std::abs(p[k + 1]) > 1e6) {
            std::fill(p.begin() + static_cast<std::ptrdiff_t>(k + 1), p.end(), std::numeric_limits<double>::quiet_NaN());
            if (freeRun) *freeRun = p;
            PredictionError e = compare(d.omegaPu, p, n + 1);
            e.diverged = true;
            e.nrmse = e.rmsePu = e.maxAbsPu = std::numeric_limits<double>::infinity();
            return e;
        }
    }
    if (freeRun) *freeRun = p;
    return compare(d.omegaPu, p, n + 1);
}

}  // namespace stabnet::stabilizers::ann
