// A small dense feed-forward network on Eigen: tanh hidden layers and a
// linear (or tanh) output layer, as used by the neural identifier and the
// neural controller.
//
//   a0 = x,   a(l) = tanh(W(l) a(l-1) + b(l))   for hidden layers,
//   y  = W(L) a(L-1) + b(L)                     (or tanh(.) for a Tanh output)
//
// All weights live in one flat vector so that trainers (Levenberg-Marquardt,
// gradient descent) see a plain parameter vector. Layout, layer by layer:
// W(l) column-major (rows = outputs of the layer), then b(l). The model file
// stores the vector in this order (docs/ANN.md).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace stabnet::stabilizers::ann {

enum class OutputActivation { Linear, Tanh };
std::string toString(OutputActivation a);
OutputActivation outputActivationFromString(const std::string& s);  // throws std::invalid_argument

// tanh(x) = 1 - 2 / (exp(2x) + 1), element-wise with Eigen's vectorised exp
// (several times faster than std::tanh); every forward pass uses it, so
// single and batched passes agree exactly.
template <class Derived>
inline auto tanhActivation(const Eigen::ArrayBase<Derived>& x) {
    return 1.0 - 2.0 / ((2.0 * x).exp() + 1.0);
}

// Deterministic uniform numbers in [0,1) from a seed: the same on every
// platform and standard library, so that a seed gives bit-identical weights.
class SeededUniform {
public:
    explicit SeededUniform(std::uint64_t seed) : state_(seed) {}
    double next();  // in [0, 1)
    double next(double lo, double hi) { return lo + (hi - lo) * next(); }

private:
    std::uint64_t state_;  // splitmix64
};

class DenseNetwork {
public:
    DenseNetwork() = default;
    // layerSizes = {inputs, hidden..., outputs}; at least {inputs, outputs}.
    DenseNetwork(std::vector<int> layerSizes, OutputActivation output);

    int numInputs() const { return sizes_.front(); }
    int numOutputs() const { return sizes_.back(); }
    int numWeights() const { return static_cast<int>(weights_.size()); }
    const std::vector<int>& layerSizes() const { return sizes_; }
    OutputActivation outputActivation() const { return output_; }

    const Eigen::VectorXd& weights() const { return weights_; }
    // Throws std::invalid_argument on a wrong size or a non-finite value.
    void setWeights(const Eigen::VectorXd& w);

    // Nguyen-Widrow initialisation of the hidden layers (inputs assumed in
    // [-1, 1]), uniform [-0.5, 0.5] for the output layer.
    void initialise(std::uint64_t seed);

    Eigen::VectorXd forward(const Eigen::VectorXd& x) const;

    // What a forward pass keeps for back-propagation.
    struct Trace {
        std::vector<Eigen::VectorXd> activations;  // a0 = x, a1, ..., aL = y
    };
    void forward(const Eigen::VectorXd& x, Trace& trace) const;

    // Vector-Jacobian product. Given dL/dy, adds dL/dw to gradWeights (when
    // not null) and writes dL/dx to gradInputs (when not null).
    void backward(const Trace& trace, const Eigen::VectorXd& dLossDy, Eigen::VectorXd* gradWeights,
                  Eigen::VectorXd* gradInputs) const;

    // Full Jacobians at x (rows = outputs).
    Eigen::MatrixXd jacobianWrtWeights(const Eigen::VectorXd& x) const;
    Eigen::MatrixXd jacobianWrtInputs(const Eigen::VectorXd& x) const;

    // Batched, single output: one sample per row (N x numInputs, the design
    // matrix); outputs y (N) and, when jacobian is not null, the N x
    // numWeights Jacobian dy/dw. This is Levenberg-Marquardt's inner loop;
    // the workspace keeps its buffers between calls.
    // Every buffer keeps its shape per layer, so that calls with the same
    // number of rows allocate nothing (LM calls it a few times per epoch).
    struct BatchWorkspace {
        std::vector<Eigen::MatrixXd> activations;  // N x size of each layer
        std::vector<Eigen::MatrixXd> deltas;       // dy/dz of each layer's neurons, N x size
        std::vector<Eigen::MatrixXd> back;         // deltas(l) W(l), before the derivative of layer l's tanh
        Eigen::MatrixXd jacobian;
        Eigen::VectorXd y, error;
    };
    void forwardBatch(const Eigen::MatrixXd& samples, Eigen::VectorXd& y, Eigen::MatrixXd* jacobian,
                      BatchWorkspace& workspace) const;
    void forwardBatch(const Eigen::MatrixXd& samples, Eigen::VectorXd& y, Eigen::MatrixXd* jacobian) const {
        BatchWorkspace w;
        forwardBatch(samples, y, jacobian, w);
    }

private:
    struct LayerView {
        Eigen::Map<const Eigen::MatrixXd> w;
        Eigen::Map<const Eigen::VectorXd> b;
    };
    LayerView layer(std::size_t l) const;
    std::size_t numLayers() const { return sizes_.size() - 1; }
    bool isOutput(std::size_t l) const { return l + 1 == numLayers(); }

    std::vector<int> sizes_;
    std::vector<Eigen::Index> offsets_;  // start of W(l) in weights_
    OutputActivation output_ = OutputActivation::Linear;
    Eigen::VectorXd weights_;
};

}  // namespace stabnet::stabilizers::ann
