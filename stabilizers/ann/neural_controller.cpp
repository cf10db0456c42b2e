#include "stabilizers/ann/neural_controller.h"

#include <cmath>
#include <stdexcept>

namespace stabnet::stabilizers::ann {

NeuralController::NeuralController(ControllerStructure structure, double sampleTimeS, double dwScalePu, double upssMinPu,
                                   double upssMaxPu)
    : structure_(structure), sampleTimeS_(sampleTimeS), dwScalePu_(dwScalePu), uMin_(upssMinPu), uMax_(upssMaxPu) {
    if (structure_.speedDelays < 0 || structure_.speedDelays > 50) throw std::invalid_argument("controller speed delays must be in 0..50");
    if (structure_.outputDelays < 0 || structure_.outputDelays > 50) throw std::invalid_argument("controller output delays must be in 0..50");
    if (structure_.hiddenNeurons < 1 || structure_.hiddenNeurons > 1000)
        throw std::invalid_argument("controller hidden neurons must be in 1..1000");
    if (!(sampleTimeS_ > 0.0)) throw std::invalid_argument("controller sample time must be > 0");
    if (!(structure_.speedWashoutS >= 0.0) || !std::isfinite(structure_.speedWashoutS))
        throw std::invalid_argument("controller speed washout must be a finite time >= 0 s (0: none)");
    if (structure_.washedSpeed()) speedWashout_ = control::Washout(structure_.speedWashoutS, "controller speed washout");
    if (structure_.powerDelays < -1 || structure_.powerDelays > 50)
        throw std::invalid_argument("controller power delays must be in 0..50 (-1: no power input)");
    if (structure_.hasPowerInput()) {
        if (!(structure_.powerWashoutS > 0.0) || !std::isfinite(structure_.powerWashoutS))
            throw std::invalid_argument("controller power washout must be a finite time > 0 s: the electrical power's operating "
                                        "value is not zero, so the power input is always washed out");
        if (!(structure_.powerScalePu > 0.0) || !std::isfinite(structure_.powerScalePu))
            throw std::invalid_argument("controller power scale must be > 0 pu");
        powerWashout_ = control::Washout(structure_.powerWashoutS, "controller power washout");
    }
    if (!(dwScalePu_ > 0.0) || !std::isfinite(dwScalePu_)) throw std::invalid_argument("controller dw scale must be > 0");
    if (!std::isfinite(uMin_) || !std::isfinite(uMax_) || !(uMax_ > uMin_))
        throw std::invalid_argument("controller output limits: need finite min < max");
    net_ = DenseNetwork({structure_.numInputs(), structure_.hiddenNeurons, 1}, OutputActivation::Tanh);
}

double NeuralController::speedInputGain() const {
    return structure_.washedSpeed() ? control::DiscreteWashout::gain(speedWashout_, sampleTimeS_) : 1.0;
}

double NeuralController::speedInputPole() const {
    return structure_.washedSpeed() ? control::DiscreteWashout::pole(speedWashout_, sampleTimeS_) : 0.0;
}

double NeuralController::powerInputGain() const {
    return structure_.hasPowerInput() ? control::DiscreteWashout::gain(powerWashout_, sampleTimeS_) : 0.0;
}

double NeuralController::powerInputPole() const {
    return structure_.hasPowerInput() ? control::DiscreteWashout::pole(powerWashout_, sampleTimeS_) : 0.0;
}

std::vector<double> NeuralController::powerInputs(const std::vector<double>& pePu) const {
    if (!structure_.hasPowerInput()) return {};
    std::vector<double> x(pePu.size());
    control::DiscreteWashout washout(powerWashout_, sampleTimeS_);
    washout.reset(pePu.empty() ? 0.0 : pePu.front());
    for (std::size_t k = 0; k < pePu.size(); ++k) x[k] = washout.step(pePu[k]);
    return x;
}

std::vector<double> NeuralController::speedInputs(const std::vector<double>& omegaPu) const {
    std::vector<double> x(omegaPu.size());
    if (!structure_.washedSpeed()) {
        for (std::size_t k = 0; k < omegaPu.size(); ++k) x[k] = omegaPu[k] - 1.0;
        return x;
    }
    // From rest at the first sample.
    control::DiscreteWashout washout(speedWashout_, sampleTimeS_);
    washout.reset(omegaPu.empty() ? 0.0 : omegaPu.front() - 1.0);
    for (std::size_t k = 0; k < omegaPu.size(); ++k) x[k] = washout.step(omegaPu[k] - 1.0);
    return x;
}

Eigen::VectorXd NeuralController::regressor(const double* dw, const double* pastU, const double* power) const {
    const int m = structure_.speedDelays + 1, p = structure_.outputDelays, q = structure_.numPowerInputs();
    if (q > 0 && !power) throw std::invalid_argument("the neural controller has a power input and was given no power");
    const double mid = 0.5 * (uMax_ + uMin_), half = 0.5 * (uMax_ - uMin_);
    Eigen::VectorXd x(m + p + q);
    for (int i = 0; i < m; ++i) x[i] = dw[i] / dwScalePu_;
    for (int i = 0; i < p; ++i) x[m + i] = (pastU[i] - mid) / half;
    for (int i = 0; i < q; ++i) x[m + p + i] = power[i] / structure_.powerScalePu;
    return x;
}

double NeuralController::output(const double* dw, const double* pastU, const double* power) const {
    DenseNetwork::Trace t;
    return output(dw, pastU, t, power);
}

double NeuralController::output(const double* dw, const double* pastU, DenseNetwork::Trace& trace, const double* power) const {
    net_.forward(regressor(dw, pastU, power), trace);
    return 0.5 * (uMax_ + uMin_) + 0.5 * (uMax_ - uMin_) * trace.activations.back()[0];
}

void NeuralController::backward(const DenseNetwork::Trace& trace, double dLossDu, Eigen::VectorXd& gradWeights,
                                Eigen::VectorXd& dLossDdw, Eigen::VectorXd& dLossDpastU, Eigen::VectorXd* dLossDpower) const {
    const int m = structure_.speedDelays + 1, p = structure_.outputDelays, q = structure_.numPowerInputs();
    const double half = 0.5 * (uMax_ - uMin_);
    Eigen::VectorXd gIn;
    net_.backward(trace, Eigen::VectorXd::Constant(1, dLossDu * half), &gradWeights, &gIn);
    dLossDdw = gIn.head(m) / dwScalePu_;
    dLossDpastU = gIn.segment(m, p) / half;
    if (dLossDpower) *dLossDpower = gIn.tail(q) / structure_.powerScalePu;
}

void SignalHistory::reset(double omegaPu, double upssPu) {
    omega_.assign(length_, omegaPu);
    upss_.assign(length_, upssPu);
}
void SignalHistory::pushOmega(double omegaPu) {
    omega_.push_front(omegaPu);
    if (omega_.size() > length_) omega_.pop_back();
}
void SignalHistory::pushUpss(double upssPu) {
    upss_.push_front(upssPu);
    if (upss_.size() > length_) upss_.pop_back();
}

ControllerTrainer::ControllerTrainer(const NarxIdentifier& identifier, NeuralController& controller,
                                     ControllerTrainingSettings settings)
    : ni_(identifier), nc_(controller), settings_(settings) {
    if (nc_.structure().washedSpeed() || nc_.structure().hasPowerInput())
        throw std::invalid_argument("online controller training takes the study's controller, on dw itself: a speed washout or "
                                    "a power input is for a controller trained over a horizon");
    if (!ni_.structure().speedOnly())
        throw std::invalid_argument("online controller training needs a speed-only identifier (the study's form); "
                                    "one with more channels or increments is trained over a horizon (horizon_training.h)");
    if (settings_.horizon < 1 || settings_.horizon > 1000) throw std::invalid_argument("training horizon must be in 1..1000");
    if (!(settings_.learningRate >= 0.0)) throw std::invalid_argument("learning rate must be >= 0");
    if (!(settings_.effortWeight >= 0.0)) throw std::invalid_argument("effort weight must be >= 0");
    if (!(settings_.gradientClip >= 0.0)) throw std::invalid_argument("gradient clip must be >= 0");
    if (std::abs(ni_.sampleTimeS() - nc_.sampleTimeS()) > 1e-12 * ni_.sampleTimeS())
        throw std::invalid_argument("the identifier's sample time (" + std::to_string(ni_.sampleTimeS()) +
                                    " s) differs from the controller's (" + std::to_string(nc_.sampleTimeS()) + " s)");
}

std::size_t ControllerTrainer::historyLength() const {
    const int n = ni_.structure().delays;
    const auto& c = nc_.structure();
    return static_cast<std::size_t>(std::max({n + 1, c.speedDelays + 1, c.outputDelays, 1}));
}

double ControllerTrainer::cost(const SignalHistory& history, Eigen::VectorXd* gradient, TrainingStep* detail) const {
    const int N = settings_.horizon;
    const int n = ni_.structure().delays;
    const int m = nc_.structure().speedDelays;
    const int p = nc_.structure().outputDelays;
    const int P = static_cast<int>(historyLength());  // samples of the past we need
    if (history.omega().size() < static_cast<std::size_t>(P) || history.upss().size() < static_cast<std::size_t>(P))
        throw std::invalid_argument("training history is shorter than the networks' delays");
    const double wd = settings_.omegaRefPu;
    const double hrW = ni_.omegaScale().halfRange();
    const double uLimit = std::max(std::abs(nc_.upssMinPu()), std::abs(nc_.upssMaxPu()));

    // Time tau in [-P, N]: Y[tau] speeds (measured for tau <= 0), U[tau] outputs
    // (measured for tau <= -1). Index = tau + P.
    const int size = P + N + 1;
    std::vector<double> Y(static_cast<std::size_t>(size), 0.0), U(static_cast<std::size_t>(size), 0.0);
    auto at = [P](int tau) { return static_cast<std::size_t>(tau + P); };
    for (int j = 0; j < P; ++j) {
        Y[at(-j)] = history.omega()[static_cast<std::size_t>(j)];
        U[at(-1 - j)] = history.upss()[static_cast<std::size_t>(j)];
    }
    std::vector<DenseNetwork::Trace> ncTrace(static_cast<std::size_t>(N)), niTrace(static_cast<std::size_t>(N));
    std::vector<double> dwIn(static_cast<std::size_t>(m + 1)), uIn(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> wIn(static_cast<std::size_t>(n + 1)), uNiIn(static_cast<std::size_t>(n + 1));
    double J = 0.0;
    for (int tau = 0; tau < N; ++tau) {
        for (int j = 0; j <= m; ++j) dwIn[static_cast<std::size_t>(j)] = Y[at(tau - j)] - wd;
        for (int j = 0; j < p; ++j) uIn[static_cast<std::size_t>(j)] = U[at(tau - 1 - j)];
        U[at(tau)] = nc_.output(dwIn.data(), uIn.data(), ncTrace[static_cast<std::size_t>(tau)]);
        for (int j = 0; j <= n; ++j) {
            wIn[static_cast<std::size_t>(j)] = Y[at(tau - j)];
            uNiIn[static_cast<std::size_t>(j)] = U[at(tau - j)];
        }
        ni_.network().forward(ni_.regressor(wIn.data(), uNiIn.data()), niTrace[static_cast<std::size_t>(tau)]);
        Y[at(tau + 1)] = ni_.omegaScale().denormalise(niTrace[static_cast<std::size_t>(tau)].activations.back()[0]);
        const double e = (Y[at(tau + 1)] - wd) / hrW;
        const double un = U[at(tau)] / uLimit;
        J += (0.5 * e * e + 0.5 * settings_.effortWeight * un * un) / N;
    }
    if (detail) {
        detail->upssPu = U[at(0)];
        detail->predictedOmegaPu = Y[at(1)];
        detail->errorPu = wd - Y[at(1)];
        detail->cost = J;
    }
    if (!gradient) return J;

    // Back-propagation through time: adjoints gY, gU of the computed values.
    gradient->setZero(nc_.network().numWeights());
    std::vector<double> gY(static_cast<std::size_t>(size), 0.0), gU(static_cast<std::size_t>(size), 0.0);
    const double hrU = ni_.upssScale().halfRange();
    Eigen::VectorXd gNi, gDw, gPastU;
    for (int tau = N - 1; tau >= 0; --tau) {
        gY[at(tau + 1)] += (Y[at(tau + 1)] - wd) / (hrW * hrW) / N;
        // NI(tau): w^(tau+1) = denorm(f(norm(inputs))).
        ni_.network().backward(niTrace[static_cast<std::size_t>(tau)], Eigen::VectorXd::Constant(1, gY[at(tau + 1)] * hrW),
                               nullptr, &gNi);
        for (int j = 0; j <= n; ++j) {
            if (tau - j >= 1) gY[at(tau - j)] += gNi[j] / hrW;
            if (tau - j >= 0) gU[at(tau - j)] += gNi[n + 1 + j] / hrU;
        }
        gU[at(tau)] += settings_.effortWeight * U[at(tau)] / (uLimit * uLimit) / N;
        // NC(tau).
        nc_.backward(ncTrace[static_cast<std::size_t>(tau)], gU[at(tau)], *gradient, gDw, gPastU);
        for (int j = 0; j <= m; ++j)
            if (tau - j >= 1) gY[at(tau - j)] += gDw[j];
        for (int j = 0; j < p; ++j)
            if (tau - 1 - j >= 0) gU[at(tau - 1 - j)] += gPastU[j];
    }
    if (detail) {
        detail->backpropagatedError = gU[at(0)];
        detail->gradientNorm = gradient->norm();
    }
    return J;
}

TrainingStep ControllerTrainer::step(const SignalHistory& history) {
    TrainingStep s;
    Eigen::VectorXd g;
    cost(history, &g, &s);
    if (!g.allFinite()) return s;  // never learn from a non-finite gradient; the weights stay
    if (settings_.gradientClip > 0.0 && s.gradientNorm > settings_.gradientClip) g *= settings_.gradientClip / s.gradientNorm;
    nc_.network().setWeights(nc_.network().weights() - settings_.learningRate * g);
    return s;
}

}  // namespace stabnet::stabilizers::ann
