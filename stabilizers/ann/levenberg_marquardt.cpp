#include "stabilizers/ann/levenberg_marquardt.h"

#include "stabilizers/ann/least_squares.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

namespace {
double mse(const DenseNetwork& net, const Eigen::MatrixXd& x, const Eigen::VectorXd& t) {
    if (t.size() == 0) return 0.0;
    thread_local DenseNetwork::BatchWorkspace ws;
    net.forwardBatch(x, ws.y, nullptr, ws);
    return (t - ws.y).squaredNorm() / static_cast<double>(t.size());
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


// The regression set as a least-squares problem: residuals t - y over the
// training block (chunked J'J), early stopping on the validation block's mse.
class RegressionProblem : public LeastSquaresProblem {
public:
    RegressionProblem(DenseNetwork& net, const RegressionBlocks& data)
        : net_(net), data_(data), train_(data.trainInputs, data.trainTargets, kChunkRows) {}
    Eigen::VectorXd parameters() const override { return net_.weights(); }
    void setParameters(const Eigen::VectorXd& p) override { net_.setWeights(p); }
    double evaluate(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) override { return gaussNewton(net_, train_, jtj, jte, ws_); }
    double residualCount() const override { return static_cast<double>(data_.trainTargets.size()); }
    double validationCost() override {
        if (data_.validationTargets.size() == 0) return std::numeric_limits<double>::quiet_NaN();
        return mse(net_, data_.validationInputs, data_.validationTargets);
    }

private:
    DenseNetwork& net_;
    const RegressionBlocks& data_;
    const ChunkedBlock train_;
    DenseNetwork::BatchWorkspace ws_;
};

}  // namespace

LmResult trainLevenbergMarquardt(DenseNetwork& net, const RegressionBlocks& data, const LmSettings& s,
                                 const std::function<void(const LmEpoch&)>& onEpoch) {
    if (data.trainTargets.size() == 0) throw std::invalid_argument("Levenberg-Marquardt: no training samples");
    if (data.trainTargets.size() < net.numWeights())
        throw std::invalid_argument("Levenberg-Marquardt: " + std::to_string(data.trainTargets.size()) +
                                    " training samples for " + std::to_string(net.numWeights()) +
                                    " weights: the fit would be underdetermined");
    RegressionProblem problem(net, data);
    LmResult r = minimiseLevenbergMarquardt(problem, s, onEpoch);
    r.trainMse = mse(net, data.trainInputs, data.trainTargets);
    r.validationMse = mse(net, data.validationInputs, data.validationTargets);
    r.testMse = mse(net, data.testInputs, data.testTargets);
    return r;
}

}  // namespace stabnet::stabilizers::ann
