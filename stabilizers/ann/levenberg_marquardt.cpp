#include "stabilizers/ann/levenberg_marquardt.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

namespace {
double mse(const DenseNetwork& net, const Eigen::MatrixXd& x, const Eigen::VectorXd& t) {
    if (t.size() == 0) return 0.0;
    Eigen::VectorXd y;
    thread_local DenseNetwork::BatchWorkspace ws;
    net.forwardBatch(x, y, nullptr, ws);
    return (t - y).squaredNorm() / static_cast<double>(t.size());
}
}  // namespace

namespace {

constexpr Eigen::Index kChunkRows = 512;

// The training block cut into row chunks, so each chunk's Jacobian stays in
// cache while it is folded into J'J (twice as fast as one N x W Jacobian).
struct ChunkedBlock {
    std::vector<Eigen::MatrixXd> inputs;
    std::vector<Eigen::VectorXd> targets;
    ChunkedBlock(const Eigen::MatrixXd& x, const Eigen::VectorXd& t, Eigen::Index chunk) {
        for (Eigen::Index r = 0; r < x.rows(); r += chunk) {
            const Eigen::Index len = std::min(chunk, x.rows() - r);
            inputs.emplace_back(x.middleRows(r, len));
            targets.emplace_back(t.segment(r, len));
        }
    }
};

// Sum of squared errors; with jtj/jte not null also J'J (lower triangle and
// mirrored) and J'e.
double gaussNewton(const DenseNetwork& net, const ChunkedBlock& b, Eigen::MatrixXd* jtj, Eigen::VectorXd* jte,
                   DenseNetwork::BatchWorkspace& ws) {
    double sse = 0.0;
    Eigen::VectorXd& y = ws.y;
    Eigen::VectorXd& e = ws.error;
    Eigen::MatrixXd& jac = ws.jacobian;
    if (jtj) {
        jtj->setZero(net.numWeights(), net.numWeights());
        jte->setZero(net.numWeights());
    }
    for (std::size_t c = 0; c < b.inputs.size(); ++c) {
        net.forwardBatch(b.inputs[c], y, jtj ? &jac : nullptr, ws);
        e = b.targets[c] - y;
        sse += e.squaredNorm();
        if (jtj) {
            jtj->selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
            jte->noalias() += jac.transpose() * e;
        }
    }
    if (jtj) jtj->triangularView<Eigen::StrictlyUpper>() = jtj->transpose();
    return sse;
}

}  // namespace

LmResult trainLevenbergMarquardt(DenseNetwork& net, const RegressionBlocks& data, const LmSettings& s,
                                 const std::function<void(const LmEpoch&)>& onEpoch) {
    if (data.trainTargets.size() == 0) throw std::invalid_argument("Levenberg-Marquardt: no training samples");
    if (data.trainTargets.size() < net.numWeights())
        throw std::invalid_argument("Levenberg-Marquardt: " + std::to_string(data.trainTargets.size()) +
                                    " training samples for " + std::to_string(net.numWeights()) +
                                    " weights: the fit would be underdetermined");
    if (!(s.mu > 0.0) || !(s.muIncrease > 1.0) || !(s.muDecrease > 0.0 && s.muDecrease < 1.0) || s.maxEpochs < 0)
        throw std::invalid_argument("Levenberg-Marquardt: invalid settings");
    const bool earlyStopping = data.validationTargets.size() > 0;
    const double nTrain = static_cast<double>(data.trainTargets.size());
    const Eigen::Index nw = net.numWeights();
    const ChunkedBlock train(data.trainInputs, data.trainTargets, kChunkRows);

    DenseNetwork::BatchWorkspace ws;
    Eigen::VectorXd w = net.weights();
    Eigen::MatrixXd jtj(nw, nw), lhs(nw, nw);
    Eigen::VectorXd jte(nw);
    double cost = gaussNewton(net, train, &jtj, &jte, ws) / nTrain;
    double mu = s.mu;
    double bestValidation = earlyStopping ? mse(net, data.validationInputs, data.validationTargets) : cost;
    Eigen::VectorXd bestW = w;
    int bestEpoch = 0, failures = 0;
    LmResult r;
    r.stopReason = "maximum epochs reached";
    for (int epoch = 1; epoch <= s.maxEpochs; ++epoch) {
        const double gradNorm = 2.0 * jte.norm() / nTrain;  // |d mse / dw|
        if (cost <= s.goalMse) {
            r.stopReason = "performance goal met";
            break;
        }
        if (gradNorm < s.minGradient) {
            r.stopReason = "minimum gradient reached";
            break;
        }
        bool improved = false;
        while (mu <= s.muMax) {
            lhs = jtj;
            lhs.diagonal().array() += mu;
            const Eigen::VectorXd dw = lhs.ldlt().solve(jte);
            net.setWeights(w + dw);
            const double cost2 = gaussNewton(net, train, nullptr, nullptr, ws) / nTrain;
            if (std::isfinite(cost2) && cost2 < cost) {
                w += dw;
                mu *= s.muDecrease;
                improved = true;
                break;
            }
            mu *= s.muIncrease;
        }
        if (!improved) {
            net.setWeights(w);
            r.stopReason = "maximum mu reached";
            r.epochs = epoch;
            break;
        }
        cost = gaussNewton(net, train, &jtj, &jte, ws) / nTrain;
        r.epochs = epoch;
        const double validation = earlyStopping ? mse(net, data.validationInputs, data.validationTargets) : cost;
        if (onEpoch) onEpoch({epoch, cost, validation, mu, gradNorm});
        if (!earlyStopping || validation < bestValidation) {
            bestValidation = validation;
            bestW = w;
            bestEpoch = epoch;
            failures = 0;
        } else if (++failures >= s.maxValidationFailures) {
            r.stopReason = "validation stop (" + std::to_string(failures) + " increases)";
            break;
        }
    }
    if (!earlyStopping) bestW = w;  // without validation the last accepted step is the best
    net.setWeights(bestW);
    r.bestEpoch = earlyStopping ? bestEpoch : r.epochs;
    r.trainMse = mse(net, data.trainInputs, data.trainTargets);
    r.validationMse = mse(net, data.validationInputs, data.validationTargets);
    r.testMse = mse(net, data.testInputs, data.testTargets);
    return r;
}

}  // namespace stabnet::stabilizers::ann
