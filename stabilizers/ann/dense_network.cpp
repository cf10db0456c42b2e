#include "stabilizers/ann/dense_network.h"

#include <cmath>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

std::string toString(OutputActivation a) { return a == OutputActivation::Linear ? "linear" : "tanh"; }

OutputActivation outputActivationFromString(const std::string& s) {
    if (s == "linear") return OutputActivation::Linear;
    if (s == "tanh") return OutputActivation::Tanh;
    throw std::invalid_argument("output activation '" + s + "' is not one of: linear, tanh");
}

double SeededUniform::next() {
    // splitmix64 (Steele, Lea, Flood 2014): tiny, well mixed, fully specified.
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

DenseNetwork::DenseNetwork(std::vector<int> layerSizes, OutputActivation output)
    : sizes_(std::move(layerSizes)), output_(output) {
    if (sizes_.size() < 2) throw std::invalid_argument("a network needs at least an input and an output layer");
    for (int n : sizes_)
        if (n < 1 || n > 10000) throw std::invalid_argument("layer size " + std::to_string(n) + " is not in 1..10000");
    Eigen::Index total = 0;
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
        offsets_.push_back(total);
        total += static_cast<Eigen::Index>(sizes_[l + 1]) * (sizes_[l] + 1);
    }
    weights_ = Eigen::VectorXd::Zero(total);
}

void DenseNetwork::setWeights(const Eigen::VectorXd& w) {
    if (w.size() != weights_.size())
        throw std::invalid_argument("the network has " + std::to_string(weights_.size()) + " weights, got " +
                                    std::to_string(w.size()));
    for (Eigen::Index i = 0; i < w.size(); ++i)
        if (!std::isfinite(w[i])) throw std::invalid_argument("weight " + std::to_string(i) + " is not finite");
    weights_ = w;
}

DenseNetwork::LayerView DenseNetwork::layer(std::size_t l) const {
    const Eigen::Index rows = sizes_[l + 1], cols = sizes_[l];
    const double* base = weights_.data() + offsets_[l];
    return {Eigen::Map<const Eigen::MatrixXd>(base, rows, cols), Eigen::Map<const Eigen::VectorXd>(base + rows * cols, rows)};
}

void DenseNetwork::initialise(std::uint64_t seed) {
    SeededUniform rng(seed);
    for (std::size_t l = 0; l < numLayers(); ++l) {
        const Eigen::Index rows = sizes_[l + 1], cols = sizes_[l];
        double* w = weights_.data() + offsets_[l];
        double* b = w + rows * cols;
        if (isOutput(l)) {
            for (Eigen::Index i = 0; i < rows * cols + rows; ++i) w[i] = rng.next(-0.5, 0.5);
            continue;
        }
        // Nguyen-Widrow: random directions of length beta, biases spread so
        // that the active regions of the neurons tile the input range.
        const double beta = 0.7 * std::pow(static_cast<double>(rows), 1.0 / static_cast<double>(cols));
        for (Eigen::Index r = 0; r < rows; ++r) {
            double norm = 0.0;
            for (Eigen::Index c = 0; c < cols; ++c) {
                w[c * rows + r] = rng.next(-1.0, 1.0);
                norm += w[c * rows + r] * w[c * rows + r];
            }
            norm = std::sqrt(norm);
            for (Eigen::Index c = 0; c < cols; ++c) w[c * rows + r] *= beta / (norm > 0.0 ? norm : 1.0);
            b[r] = rows == 1 ? 0.0 : beta * (2.0 * static_cast<double>(r) / static_cast<double>(rows - 1) - 1.0) *
                                         (rng.next() < 0.5 ? -1.0 : 1.0);
        }
    }
}

Eigen::VectorXd DenseNetwork::forward(const Eigen::VectorXd& x) const {
    Trace t;
    forward(x, t);
    return t.activations.back();
}

void DenseNetwork::forward(const Eigen::VectorXd& x, Trace& trace) const {
    if (x.size() != numInputs())
        throw std::invalid_argument("the network takes " + std::to_string(numInputs()) + " inputs, got " +
                                    std::to_string(x.size()));
    trace.activations.resize(sizes_.size());
    trace.activations[0] = x;
    for (std::size_t l = 0; l < numLayers(); ++l) {
        const LayerView v = layer(l);
        Eigen::VectorXd z = v.w * trace.activations[l] + v.b;
        if (!isOutput(l) || output_ == OutputActivation::Tanh) z = tanhActivation(z.array()).matrix();
        trace.activations[l + 1] = std::move(z);
    }
}

void DenseNetwork::backward(const Trace& trace, const Eigen::VectorXd& dLossDy, Eigen::VectorXd* gradWeights,
                            Eigen::VectorXd* gradInputs) const {
    if (dLossDy.size() != numOutputs()) throw std::invalid_argument("backward: dL/dy has the wrong size");
    if (gradWeights && gradWeights->size() != weights_.size()) throw std::invalid_argument("backward: gradient has the wrong size");
    // delta = dL/dz of the current layer.
    Eigen::VectorXd delta = dLossDy;
    if (output_ == OutputActivation::Tanh)
        delta = delta.array() * (1.0 - trace.activations.back().array().square());
    for (std::size_t l = numLayers(); l-- > 0;) {
        const LayerView v = layer(l);
        const Eigen::VectorXd& in = trace.activations[l];
        if (gradWeights) {
            const Eigen::Index rows = v.w.rows(), cols = v.w.cols();
            Eigen::Map<Eigen::MatrixXd> gw(gradWeights->data() + offsets_[l], rows, cols);
            gw.noalias() += delta * in.transpose();
            gradWeights->segment(offsets_[l] + rows * cols, rows) += delta;
        }
        if (l == 0 && !gradInputs) break;
        Eigen::VectorXd back = v.w.transpose() * delta;
        if (l == 0) {
            *gradInputs = std::move(back);
            break;
        }
        delta = back.array() * (1.0 - in.array().square());  // in = tanh(.) of the layer below
    }
}

Eigen::MatrixXd DenseNetwork::jacobianWrtWeights(const Eigen::VectorXd& x) const {
    Trace t;
    forward(x, t);
    Eigen::MatrixXd j(numOutputs(), numWeights());
    for (int o = 0; o < numOutputs(); ++o) {
        Eigen::VectorXd g = Eigen::VectorXd::Zero(numWeights());
        backward(t, Eigen::VectorXd::Unit(numOutputs(), o), &g, nullptr);
        j.row(o) = g.transpose();
    }
    return j;
}

Eigen::MatrixXd DenseNetwork::jacobianWrtInputs(const Eigen::VectorXd& x) const {
    Trace t;
    forward(x, t);
    Eigen::MatrixXd j(numOutputs(), numInputs());
    for (int o = 0; o < numOutputs(); ++o) {
        Eigen::VectorXd g;
        backward(t, Eigen::VectorXd::Unit(numOutputs(), o), nullptr, &g);
        j.row(o) = g.transpose();
    }
    return j;
}

void DenseNetwork::forwardBatch(const Eigen::MatrixXd& samples, Eigen::VectorXd& y, Eigen::MatrixXd* jacobian,
                                BatchWorkspace& ws) const {
    if (numOutputs() != 1) throw std::invalid_argument("forwardBatch: single-output networks only");
    if (samples.cols() != numInputs()) throw std::invalid_argument("forwardBatch: wrong number of input columns");
    const Eigen::Index n = samples.rows();
    ws.activations.resize(sizes_.size());
    for (std::size_t l = 0; l < numLayers(); ++l) {
        const LayerView v = layer(l);
        const Eigen::MatrixXd& in = l == 0 ? samples : ws.activations[l];
        Eigen::MatrixXd& z = ws.activations[l + 1];
        z.resize(n, v.w.rows());
        z.noalias() = in * v.w.transpose();
        z.rowwise() += v.b.transpose();
        if (!isOutput(l) || output_ == OutputActivation::Tanh) z.array() = tanhActivation(z.array());
    }
    y = ws.activations.back().col(0);
    if (!jacobian) return;
    jacobian->resize(n, numWeights());
    // deltas(l): dy/dz(l), one row per sample, one column per neuron of layer l.
    ws.deltas.resize(numLayers());
    ws.back.resize(numLayers());
    Eigen::MatrixXd& out = ws.deltas[numLayers() - 1];
    out.resize(n, 1);
    if (output_ == OutputActivation::Tanh)
        out.array() = 1.0 - ws.activations.back().array().square();
    else
        out.setOnes();
    for (std::size_t l = numLayers(); l-- > 0;) {
        const LayerView v = layer(l);
        const Eigen::Index rows = v.w.rows(), cols = v.w.cols();
        const Eigen::MatrixXd& in = l == 0 ? samples : ws.activations[l];
        const Eigen::MatrixXd& delta = ws.deltas[l];
        for (Eigen::Index c = 0; c < cols; ++c)
            for (Eigen::Index r = 0; r < rows; ++r)
                jacobian->col(offsets_[l] + c * rows + r).array() = delta.col(r).array() * in.col(c).array();
        jacobian->middleCols(offsets_[l] + rows * cols, rows) = delta;
        if (l == 0) break;
        Eigen::MatrixXd& back = ws.back[l];
        back.resize(n, cols);
        back.noalias() = delta * v.w;
        Eigen::MatrixXd& below = ws.deltas[l - 1];
        below.resize(n, cols);
        below.array() = back.array() * (1.0 - in.array().square());
    }
}

}  // namespace stabnet::stabilizers::ann
