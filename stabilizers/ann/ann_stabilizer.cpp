#include "stabilizers/ann/ann_stabilizer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/discrete_state_space.h"

namespace stabnet::stabilizers::ann {

AnnStabilizer::AnnStabilizer(AnnModel model, std::unique_ptr<Stabilizer> fallback, const AssuranceSettings& assurance,
                             double stepS, std::optional<ControllerTrainingSettings> onlineTraining)
    : model_(std::move(model)),
      fallback_(std::move(fallback)),
      assurance_(assurance),
      stepS_(stepS),
      supervisor_(assurance, model_.identifier.residualSigmaPu, model_.identifier.omegaScale()),
      speedWashout_(model_.controller.speedWashout(), model_.controller.sampleTimeS()),
      powerWashout_(model_.controller.powerWashout(), model_.controller.sampleTimeS()) {
    assurance_.validate();
    if (!fallback_ && assurance_.supervisorEnabled)
        throw std::invalid_argument("the neural PSS's supervisor needs a fallback stabilizer");
    if (std::abs(model_.controller.sampleTimeS() - stepS) > 1e-9 * stepS)
        throw std::invalid_argument("the neural PSS was trained at a sample time of " +
                                    std::to_string(model_.controller.sampleTimeS()) + " s, the run's exchange step is " +
                                    std::to_string(stepS) + " s");
    if (onlineTraining) trainer_.emplace(model_.identifier, model_.controller, *onlineTraining);
    const auto& c = model_.controller.structure();
    history_ = SignalHistory(static_cast<std::size_t>(
        std::max({model_.identifier.structure().delays + 1, c.speedDelays + 1, c.outputDelays, 1})));
    reset();
}

std::vector<std::string> AnnStabilizer::eventLog() const {
    std::vector<std::string> log;
    for (const auto& h : handOvers_) {
        char t[32];
        std::snprintf(t, sizeof t, "t=%.3f s", h.tS);
        log.push_back(std::string(t) + ": hand-over to the fallback: " + h.reason);
    }
    return log;
}

void AnnStabilizer::reset() {
    history_.reset(1.0, 0.0);
    washedSpeed_.assign(static_cast<std::size_t>(model_.controller.structure().speedDelays + 1), 0.0);
    washedPower_.assign(static_cast<std::size_t>(model_.controller.structure().numPowerInputs()), 0.0);
    lastPePu_ = 0.0;
    started_ = false;
    predictedOmega_ = lastResidual_ = std::numeric_limits<double>::quiet_NaN();
    lastOutput_ = transferOffset_ = handOverTimeS_ = 0.0;
    handOvers_.clear();
    trainingLog_.clear();
    supervisor_.reset();
    if (fallback_) fallback_->reset();
}

double AnnStabilizer::step(const StabilizerInput& inRaw) {
    // A non-finite speed never enters the networks or the fallback: they see
    // the last finite one, and the hand-over below fires at once.
    const bool inputFinite = std::isfinite(inRaw.dwPu);
    StabilizerInput in = inRaw;
    if (!inputFinite) in.dwPu = started_ ? history_.omega().front() - 1.0 : 0.0;
    const double omega = 1.0 + in.dwPu;
    // The identifier's channels (speed, electrical power, terminal voltage):
    // a non-finite one is replaced like the speed.
    const auto& channels = model_.identifier.structure().channels;
    const std::size_t depth = static_cast<std::size_t>(model_.identifier.structure().delays) + 1;
    channelHistory_.resize(channels.size());
    for (std::size_t c = 0; c < channels.size(); ++c) {
        double v = channels[c] == Channel::Omega ? omega : channels[c] == Channel::Pe ? in.pePu : in.vtPu;
        std::deque<double>& h = channelHistory_[c];
        if (!std::isfinite(v)) v = started_ && !h.empty() ? h.front() : 0.0;
        if (!started_) h.assign(depth, v);
        else {
            h.push_front(v);
            h.pop_back();
        }
    }
    // The power input: a non-finite Pe is replaced by the last finite one
    // (the hand-over below fires at once on a non-finite speed only: the
    // identifier's channels are replaced the same way).
    const bool powerInput = model_.controller.structure().hasPowerInput();
    const double pe = std::isfinite(in.pePu) ? in.pePu : (started_ ? lastPePu_ : 0.0);
    if (!started_) {
        history_.reset(omega, 0.0);  // at rest before the first sample
        speedWashout_.reset(omega - 1.0);
        powerWashout_.reset(pe);
        started_ = true;
    } else {
        history_.pushOmega(omega);
        if (model_.controller.structure().washedSpeed()) {
            // At rest before the first sample: the washout's output is 0 there.
            washedSpeed_.push_front(speedWashout_.step(omega - 1.0));
            washedSpeed_.pop_back();
        }
        if (powerInput) {
            washedPower_.push_front(powerWashout_.step(pe));
            washedPower_.pop_back();
        }
    }
    lastPePu_ = pe;
    lastResidual_ = omega - predictedOmega_;
    const double uFallback = fallback_ ? fallback_->step(in) : 0.0;
    const double uMin = model_.controller.upssMinPu(), uMax = model_.controller.upssMaxPu();

    double u = 0.0;
    if (!handedOver()) {
        const auto& c = model_.controller.structure();
        // Scratch buffers sized once: step() runs inside the lockstep loop.
        std::vector<double>& dw = dwScratch_;
        std::vector<double>& pastU = pastUScratch_;
        dw.resize(static_cast<std::size_t>(c.speedDelays + 1));
        pastU.resize(static_cast<std::size_t>(std::max(c.outputDelays, 1)));
        const bool washed = c.washedSpeed();
        for (std::size_t j = 0; j < dw.size(); ++j) dw[j] = washed ? washedSpeed_[j] : history_.omega()[j] - 1.0;
        for (std::size_t j = 0; j < pastU.size(); ++j) pastU[j] = history_.upss()[j];
        std::vector<double>& power = powerScratch_;
        power.assign(washedPower_.begin(), washedPower_.end());
        double uNeural;
        if (trainer_) {
            const TrainingStep s = trainer_->step(history_);
            trainingLog_.push_back(s);
            uNeural = s.upssPu;
        } else {
            uNeural = model_.controller.output(dw.data(), pastU.data(), powerInput ? power.data() : nullptr);
        }
        std::optional<std::string> reason;
        if (!std::isfinite(uNeural) || !inputFinite) {
            reason = "non-finite neural controller output or input";
            uNeural = lastOutput_;
        } else {
            const double band = 0.01 * (uMax - uMin);
            const bool saturated = uNeural >= uMax - band || uNeural <= uMin + band;
            reason = supervisor_.check(in.tS, lastResidual_, omega, saturated);
        }
        if (reason && fallback_) {
            handOvers_.push_back({in.tS, *reason});
            handOverTimeS_ = in.tS;
            transferOffset_ = lastOutput_ - uFallback;  // continue from what the plant last received
        } else {
            u = uNeural;
        }
    }
    if (handedOver()) {
        const double age = in.tS - handOverTimeS_;
        const double decay = assurance_.transferTimeS > 0.0 ? std::exp(-age / assurance_.transferTimeS) : 0.0;
        u = uFallback + transferOffset_ * decay;
    }
    if (!std::isfinite(u)) u = 0.0;
    if (assurance_.rateLimitPuPerS > 0.0) {
        const double du = assurance_.rateLimitPuPerS * stepS_;
        u = std::clamp(u, lastOutput_ - du, lastOutput_ + du);
    }
    u = std::clamp(u, uMin, uMax);
    lastOutput_ = u;

    // The NI's prediction of w(k+1) for the next residual.
    std::vector<double>& w = dwScratch_;
    std::vector<double>& uu = pastUScratch_;
    w.resize(depth * channels.size());
    uu.resize(depth);
    for (std::size_t j = 0; j < depth; ++j) {
        for (std::size_t c = 0; c < channels.size(); ++c) w[c * depth + j] = channelHistory_[c][j];
        uu[j] = j == 0 ? u : history_.upss()[j - 1];
    }
    predictedOmega_ = model_.identifier.predict(w.data(), uu.data());
    history_.pushUpss(u);
    return u;
}

std::optional<control::DiscreteStateSpace> AnnStabilizer::smallSignalModel() const {
    const NeuralController& nc = model_.controller;
    const int m = nc.structure().speedDelays, p = nc.structure().outputDelays, q = nc.structure().numPowerInputs();
    // The rest output: the fixed point u* = NC(0, u*, ..., u*, 0), every
    // washed input at rest at 0.
    std::vector<double> dw(static_cast<std::size_t>(m + 1), 0.0), past(static_cast<std::size_t>(std::max(p, 1)), 0.0);
    std::vector<double> power(static_cast<std::size_t>(std::max(q, 1)), 0.0);
    const double* pw = q > 0 ? power.data() : nullptr;
    double u = 0.0;
    for (int it = 0; it < 200; ++it) {
        std::fill(past.begin(), past.end(), u);
        const double next = nc.output(dw.data(), past.data(), pw);
        if (!std::isfinite(next)) return std::nullopt;
        if (std::abs(next - u) < 1e-15) break;
        u = next;
    }
    std::fill(past.begin(), past.end(), u);
    DenseNetwork::Trace trace;
    nc.output(dw.data(), past.data(), trace, pw);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nc.network().numWeights()), ddw, dpu, dpw;
    nc.backward(trace, 1.0, g, ddw, dpu, &dpw);  // du/d x(k-j), du/d u(k-1-j), du/d xp(k-j)
    // The network's own states z = [x(k-1..k-m), u(k-1..k-p), xp(k-1..k-q)],
    // its inputs x(k) (the speed input) and xp(k) (the power input):
    //   u(k) = Cz z + Dx x(k) + Dp xp(k).
    const Eigen::Index nz = m + p + std::max(q - 1, 0);
    const Eigen::Index zPower = m + p;  // the first xp(k-1) slot
    Eigen::MatrixXd az = Eigen::MatrixXd::Zero(nz, nz);
    Eigen::VectorXd bx = Eigen::VectorXd::Zero(nz), bp = Eigen::VectorXd::Zero(nz);
    Eigen::RowVectorXd cz = Eigen::RowVectorXd::Zero(nz);
    const double dx = ddw[0], dp = q > 0 ? dpw[0] : 0.0;
    for (int j = 1; j <= m; ++j) cz[j - 1] = ddw[j];
    for (int j = 1; j <= p; ++j) cz[m + j - 1] = dpu[j - 1];
    for (int j = 1; j < q; ++j) cz[zPower + j - 1] = dpw[j];
    if (m > 0) {  // x(k) enters the first speed state
        bx[0] = 1.0;
        for (int j = 1; j < m; ++j) az(j, j - 1) = 1.0;
    }
    if (p > 0) {  // u(k) enters the first output state
        az.row(m) = cz;
        bx[m] = dx;
        bp[m] = dp;
        for (int j = 1; j < p; ++j) az(m + j, m + j - 1) = 1.0;
    }
    if (q > 1) {  // xp(k) enters the first power state
        bp[zPower] = 1.0;
        for (int j = 1; j < q - 1; ++j) az(zPower + j, zPower + j - 1) = 1.0;
    }
    std::vector<std::string> names;
    const std::string x = nc.structure().washedSpeed() ? "nc_x(k-" : "nc_dw(k-";
    for (int j = 1; j <= m; ++j) names.push_back(x + std::to_string(j) + ")");
    for (int j = 1; j <= p; ++j) names.push_back("nc_u(k-" + std::to_string(j) + ")");
    for (int j = 1; j < q; ++j) names.push_back("nc_xp(k-" + std::to_string(j) + ")");
    const double ts = nc.sampleTimeS();
    // In front of the network: the washouts, x = W(dw) (or dw itself) and
    // xp = Wp(dPe): each a first-order section (cW, dW) or a gain of 1.
    const auto speedIn = nc.structure().washedSpeed() ? control::stateSpace(nc.speedWashout(), ts, "nc_washout")
                                                      : control::staticGain(1.0);
    const auto powerIn = q > 0 ? control::stateSpace(nc.powerWashout(), ts, "nc_power_washout") : control::staticGain(0.0);
    const Eigen::Index ns = speedIn.numStates(), np = powerIn.numStates(), n = ns + np + nz;
    control::DiscreteStateSpace s;
    s.a = Eigen::MatrixXd::Zero(n, n);
    s.b = Eigen::VectorXd::Zero(n);
    s.c = Eigen::RowVectorXd::Zero(n);
    s.a.topLeftCorner(ns, ns) = speedIn.a;
    s.a.block(ns, ns, np, np) = powerIn.a;
    s.a.block(ns + np, 0, nz, ns) = bx * speedIn.c;
    s.a.block(ns + np, ns, nz, np) = bp * powerIn.c;
    s.a.bottomRightCorner(nz, nz) = az;
    s.b.head(ns) = speedIn.b;
    s.b.tail(nz) = bx * speedIn.d;
    s.c.head(ns) = dx * speedIn.c;
    s.c.segment(ns, np) = dp * powerIn.c;
    s.c.tail(nz) = cz;
    s.d = dx * speedIn.d;
    if (q > 0) {
        s.bPower = Eigen::VectorXd::Zero(n);
        s.bPower.segment(ns, np) = powerIn.b;
        s.bPower.tail(nz) = bp * powerIn.d;
        s.dPower = dp * powerIn.d;
    }
    s.stateNames = speedIn.stateNames;
    s.stateNames.insert(s.stateNames.end(), powerIn.stateNames.begin(), powerIn.stateNames.end());
    s.stateNames.insert(s.stateNames.end(), names.begin(), names.end());
    s.sampleTimeS = ts;
    return s;
}

}  // namespace stabnet::stabilizers::ann
