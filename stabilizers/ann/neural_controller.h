// Neural controller (NC): a time-delay network that is the PSS,
//
//   u(k) = uMid + uHalf * tanh( g( x(k), ..., x(k-m), u(k-1), ..., u(k-p) ) )
//
// x = dw = w - 1 (pu) (the study's form), or dw through a washout
// sTw / (1 + sTw) (bilinear at Ts) when the structure names one: every
// PSS washes its speed out, and a washout keeps the slow part of the
// speed's history that the output cannot carry while it sits at a limit
// (docs/ANN.md). Optionally a second input, as the industry's dual-input
// PSS2B has: the electrical power Pe through a washout of its own,
// xp(k..k-q), after the past outputs in the regressor (the power's
// operating value is not zero, so it is always washed out). Inputs scaled
// by dwScalePu, by the output range and by powerScalePu, 10 tanh hidden
// neurons by default; the tanh output keeps u inside the PSS limits
// [uMin, uMax] by construction.
//
// Training (ControllerTrainer), online at every exchange step in closed loop
// with the plant, through a frozen neural identifier (NI):
//   1-step (the published scheme): J(k) = 1/2 (wd - w^(k+1))^2, wd = 1 pu,
//     dJ/du(k) from back-propagation through the NI, then through the NC.
//   N-step: the NI and the NC unrolled N steps from the measured history,
//     J(k) = 1/N sum_i [ 1/2 (wd - w^(k+i))^2 + lambda/2 u(k+i-1)^2 ],
//     back-propagated through time (the NC's own feedback included).
// Speed errors are measured in the NI's normalised units (w / half its
// training range) and u in units of its limit, so one learning rate suits
// plants of any size. Plain gradient descent, with an optional clip on the
// gradient norm.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "control/blocks.h"
#include "stabilizers/ann/dense_network.h"
#include "stabilizers/ann/narx_identifier.h"

namespace stabnet::stabilizers::ann {

struct ControllerStructure {
    int speedDelays = 2;   // m: dw(k..k-m)
    int outputDelays = 2;  // p: u(k-1..k-p)
    int hiddenNeurons = 10;
    // Tw of the washout on the speed input (s); 0: none, x = dw.
    double speedWashoutS = 0.0;
    // q: the washed electrical power xp(k..k-q); -1: no power input (the
    // study's form, and every controller before the power input existed).
    int powerDelays = -1;
    double powerWashoutS = 0.0;  // Tw of the power's washout (s); > 0 with a power input
    double powerScalePu = 0.1;   // the power input's scale
    bool hasPowerInput() const { return powerDelays >= 0; }
    int numPowerInputs() const { return hasPowerInput() ? powerDelays + 1 : 0; }
    int numInputs() const { return speedDelays + 1 + outputDelays + numPowerInputs(); }
    bool washedSpeed() const { return speedWashoutS > 0.0; }
};

class NeuralController {
public:
    NeuralController() = default;
    NeuralController(ControllerStructure structure, double sampleTimeS, double dwScalePu, double upssMinPu,
                     double upssMaxPu);

    const ControllerStructure& structure() const { return structure_; }
    double sampleTimeS() const { return sampleTimeS_; }
    double dwScalePu() const { return dwScalePu_; }
    double upssMinPu() const { return uMin_; }
    double upssMaxPu() const { return uMax_; }
    DenseNetwork& network() { return net_; }
    const DenseNetwork& network() const { return net_; }

    // The speed input x(k) from dw(k), dw(k-1) and x(k-1): the washout's
    // recursion (control::DiscreteWashout's), or dw(k) itself. Its partial
    // derivatives, for gradients through the loop, are speedInputGain() on
    // dw(k) - dw(k-1) and speedInputPole() on x(k-1).
    double speedInput(double dw, double dwPrev, double xPrev) const {
        if (!structure_.washedSpeed()) return dw;
        return control::DiscreteWashout::next(speedWashout_, sampleTimeS_, dw, dwPrev, xPrev);
    }
    const control::Washout& speedWashout() const { return speedWashout_; }  // meaningful when washedSpeed()
    double speedInputGain() const;
    double speedInputPole() const;
    // x over a record of speeds, from rest at its first sample.
    std::vector<double> speedInputs(const std::vector<double>& omegaPu) const;
    // The power input xp(k) from Pe(k), Pe(k-1) and xp(k-1) (the power's
    // washout), with its partial derivatives as for the speed; xp over a
    // record of Pe from rest at its first sample (empty without a power input).
    double powerInput(double pePu, double pePrevPu, double xpPrev) const {
        return control::DiscreteWashout::next(powerWashout_, sampleTimeS_, pePu, pePrevPu, xpPrev);
    }
    const control::Washout& powerWashout() const { return powerWashout_; }  // meaningful when hasPowerInput()
    double powerInputGain() const;
    double powerInputPole() const;
    std::vector<double> powerInputs(const std::vector<double>& pePu) const;

    // Arguments: the speed inputs x (dw itself without a washout), the past
    // outputs and, with a power input, the power inputs xp, newest first.
    Eigen::VectorXd regressor(const double* dwNewestFirst, const double* pastUpssNewestFirst,
                              const double* powerNewestFirst = nullptr) const;
    double output(const double* dwNewestFirst, const double* pastUpssNewestFirst, const double* powerNewestFirst = nullptr) const;
    // Output and its trace for back-propagation.
    double output(const double* dwNewestFirst, const double* pastUpssNewestFirst, DenseNetwork::Trace& trace,
                  const double* powerNewestFirst = nullptr) const;
    // Given dL/du, adds dL/dweights and writes dL/d(dw(k-i)), dL/d(u(k-1-i))
    // and, when dLossDpower is not null, dL/d(xp(k-i)) (empty without a power input).
    void backward(const DenseNetwork::Trace& trace, double dLossDu, Eigen::VectorXd& gradWeights,
                  Eigen::VectorXd& dLossDdw, Eigen::VectorXd& dLossDpastU, Eigen::VectorXd* dLossDpower = nullptr) const;

private:
    ControllerStructure structure_;
    control::Washout speedWashout_;  // the structure's speed washout (when it has one)
    control::Washout powerWashout_;  // the power input's washout (when it has one)
    double sampleTimeS_ = 0.01;
    double dwScalePu_ = 0.01;
    double uMin_ = -0.1, uMax_ = 0.1;
    DenseNetwork net_;
};

struct ControllerTrainingSettings {
    int horizon = 1;             // N: 1 is the published scheme
    double learningRate = 0.05;  // eta
    double effortWeight = 0.0;   // lambda on (u / u limit)^2
    double omegaRefPu = 1.0;     // wd
    double gradientClip = 0.0;   // clip |dJ/dtheta| to this (0: no clip)
};

// What one online update saw (the study's Fig. 13 quantities).
struct TrainingStep {
    double upssPu = 0.0;             // u(k), applied
    double predictedOmegaPu = 0.0;   // w^(k+1) from the NI
    double errorPu = 0.0;            // wd - w^(k+1)
    double backpropagatedError = 0.0;  // dJ/du(k)
    double cost = 0.0;               // J(k)
    double gradientNorm = 0.0;
};

// The measured history the NC and the NI need, newest first.
class SignalHistory {
public:
    explicit SignalHistory(std::size_t length = 8) : length_(length) {}
    void reset(double omegaPu, double upssPu);
    void pushOmega(double omegaPu);  // w(k): a new step begins
    void pushUpss(double upssPu);    // u(k) as applied
    const std::deque<double>& omega() const { return omega_; }  // w(k), w(k-1), ...
    const std::deque<double>& upss() const { return upss_; }    // u(k-1), u(k-2), ... (before pushUpss)

private:
    std::size_t length_;
    std::deque<double> omega_, upss_;
};

class ControllerTrainer {
public:
    ControllerTrainer(const NarxIdentifier& identifier, NeuralController& controller, ControllerTrainingSettings settings);

    // u(k) from the current weights for the history (w up to k, u up to k-1),
    // then one gradient step on J(k). Returns what was seen.
    TrainingStep step(const SignalHistory& history);

    // J(k) and, when gradient is not null, dJ/dtheta at the current weights
    // (the finite-difference tests call this).
    double cost(const SignalHistory& history, Eigen::VectorXd* gradient, TrainingStep* detail = nullptr) const;

    std::size_t historyLength() const;
    const ControllerTrainingSettings& settings() const { return settings_; }

private:
    const NarxIdentifier& ni_;
    NeuralController& nc_;
    ControllerTrainingSettings settings_;
};

}  // namespace stabnet::stabilizers::ann
