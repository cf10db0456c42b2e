#include "stabilizers/ann/horizon_training.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stabilizers/ann/least_squares.h"

namespace stabnet::stabilizers::ann {

namespace {

// The loop's forward sensitivities to the controller's weights, histories
// newest first: Sy row c H + i = d y_c(k-i), Su row i = d u(k-1-i), Sx row i =
// d x(k-i) (x: the controller's speed input, dw or dw washed out), Sp row i =
// d xp(k-i) (xp: the power input, Pe washed out, when it has one). One
// recursion for the identifier's free runs (cost) and for the plant's records
// (trajectoryCost); only where the values come from differs.
class LoopSensitivity {
public:
    LoopSensitivity(const NarxIdentifier& ni, const NeuralController& nc, int history)
        : n_(ni.structure().delays), channels_(ni.structure().numChannels()), m_(nc.structure().speedDelays),
          p_(nc.structure().outputDelays), q_(nc.structure().numPowerInputs()), H_(history), washed_(nc.structure().washedSpeed()),
          xGain_(nc.speedInputGain()), xPole_(nc.speedInputPole()), pGain_(nc.powerInputGain()), pPole_(nc.powerInputPole()),
          powerChannel_(powerChannelOf(ni, nc)), weights_(nc.network().numWeights()) {}
    // The identifier's channel a power input follows; -1 without one.
    static int powerChannelOf(const NarxIdentifier& ni, const NeuralController& nc) {
        if (!nc.structure().hasPowerInput()) return -1;
        const auto& ch = ni.structure().channels;
        const auto it = std::find(ch.begin(), ch.end(), Channel::Pe);
        if (it == ch.end())
            throw std::invalid_argument("horizon training: the controller takes the electrical power and the identifier has no "
                                        "pe channel to give its derivatives");
        return static_cast<int>(it - ch.begin());
    }
    void reset() {
        Sy_.setZero(channels_ * H_, weights_);
        Su_.setZero(H_, weights_);
        Sx_.setZero(H_, weights_);
        Sp_.setZero(q_ > 0 ? H_ : 0, weights_);
    }
    // d u(k) / d weights, from the controller's derivatives with respect to
    // its weights (gW), its speed inputs (gDw), its past outputs (gPu) and
    // its power inputs (gPw, empty without them).
    const Eigen::VectorXd& output(const Eigen::VectorXd& gW, const Eigen::VectorXd& gDw, const Eigen::VectorXd& gPu,
                                  const Eigen::VectorXd& gPw = Eigen::VectorXd()) {
        du_ = gW;
        for (int j = 0; j <= m_; ++j) du_.noalias() += gDw[j] * Sx_.row(j).transpose();
        for (int j = 0; j < p_; ++j) du_.noalias() += gPu[j] * Su_.row(j).transpose();
        for (int j = 0; j < q_; ++j) du_.noalias() += gPw[j] * Sp_.row(j).transpose();
        return du_;
    }
    // d y(k+1) / d weights (channels x weights), from the identifier's
    // Jacobians dY, dU at sample k and output()'s d u(k).
    const Eigen::MatrixXd& next(const Eigen::MatrixXd& dY, const Eigen::MatrixXd& dU) {
        dNext_ = dU.col(0) * du_.transpose();
        for (int c = 0; c < channels_; ++c)
            for (int j = 0; j <= n_; ++j) dNext_.noalias() += dY.col(c * (n_ + 1) + j) * Sy_.row(c * H_ + j);
        for (int j = 1; j <= n_; ++j) dNext_.noalias() += dU.col(j) * Su_.row(j - 1);
        return dNext_;
    }
    // Shift: y(k+1) and u(k) become the newest samples; the speed input
    // follows the speed (through the washout: x' = gain (dw' - dw) + pole x).
    void advance() {
        const Eigen::RowVectorXd sxNext =
            washed_ ? Eigen::RowVectorXd(xGain_ * (dNext_.row(0) - Sy_.row(0)) + xPole_ * Sx_.row(0)) : Eigen::RowVectorXd(dNext_.row(0));
        for (int j = H_ - 1; j > 0; --j) Sx_.row(j) = Sx_.row(j - 1);
        Sx_.row(0) = sxNext;
        if (q_ > 0) {  // the power input follows the electrical power through its washout
            const Eigen::RowVectorXd spNext = pGain_ * (dNext_.row(powerChannel_) - Sy_.row(powerChannel_ * H_)) + pPole_ * Sp_.row(0);
            for (int j = H_ - 1; j > 0; --j) Sp_.row(j) = Sp_.row(j - 1);
            Sp_.row(0) = spNext;
        }
        for (int c = 0; c < channels_; ++c) {
            for (int j = H_ - 1; j > 0; --j) Sy_.row(c * H_ + j) = Sy_.row(c * H_ + j - 1);
            Sy_.row(c * H_) = dNext_.row(c);
        }
        for (int j = H_ - 1; j > 0; --j) Su_.row(j) = Su_.row(j - 1);
        Su_.row(0) = du_.transpose();
    }

private:
    int n_, channels_, m_, p_, q_, H_;
    bool washed_;
    double xGain_, xPole_, pGain_, pPole_;
    int powerChannel_;
    Eigen::Index weights_;
    Eigen::MatrixXd Sy_, Su_, Sx_, Sp_, dNext_;
    Eigen::VectorXd du_;
};

// The controller's power inputs over a record (empty without a power input);
// a record without the electrical power cannot feed one.
std::vector<double> powerInputsOf(const NeuralController& nc, const Dataset& d) {
    if (!nc.structure().hasPowerInput()) return {};
    if (d.pePu.size() != d.size())
        throw std::invalid_argument("the controller takes the electrical power and a record has none (a synthetic swing record, "
                                    "imitation_swings, has only speed)");
    return nc.powerInputs(d.pePu);
}

// The CPSS's output on a record's speed, from rest.
std::vector<double> leadLagOutput(const Dataset& d, const LeadLagPssParams& p) {
    LeadLagPss pss(p, d.sampleTimeS);
    std::vector<double> u(d.size());
    for (std::size_t k = 0; k < d.size(); ++k) u[k] = pss.step(d.omegaPu[k] - 1.0);
    return u;
}

// Squared error of the controller on its own past outputs against the CPSS,
// and the CPSS output's variation about its mean (both summed), over [first, last).
struct ImitationSums {
    double squaredError = 0.0, variation = 0.0;
};

ImitationSums imitationSums(const NeuralController& nc, const Dataset& d, const LeadLagPssParams& cpss, std::size_t first,
                            std::size_t last) {
    const std::vector<double> target = leadLagOutput(d, cpss);
    const std::vector<double> x = nc.speedInputs(d.omegaPu);
    const std::vector<double> xp = powerInputsOf(nc, d);
    const int m = nc.structure().speedDelays, p = nc.structure().outputDelays, q = nc.structure().numPowerInputs();
    const std::size_t lag = static_cast<std::size_t>(std::max({m, p, q - 1}));
    first = std::max(first, lag);
    last = std::min(last, d.size());
    if (last <= first + 1) throw std::invalid_argument("imitation error: too few samples");
    // The controller's own past outputs, started from the CPSS's.
    std::vector<double> own(target.begin(), target.begin() + static_cast<std::ptrdiff_t>(first));
    std::vector<double> dw(static_cast<std::size_t>(m + 1)), past(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> power(static_cast<std::size_t>(std::max(q, 1)));
    double se = 0.0, sum = 0.0, sumSq = 0.0;
    for (std::size_t k = first; k < last; ++k) {
        for (int j = 0; j <= m; ++j) dw[static_cast<std::size_t>(j)] = x[k - static_cast<std::size_t>(j)];
        for (int j = 0; j < p; ++j) past[static_cast<std::size_t>(j)] = own[k - 1 - static_cast<std::size_t>(j)];
        for (int j = 0; j < q; ++j) power[static_cast<std::size_t>(j)] = xp[k - static_cast<std::size_t>(j)];
        own.push_back(nc.output(dw.data(), past.data(), q > 0 ? power.data() : nullptr));
        const double e = target[k] - own.back();
        se += e * e;
        sum += target[k];
        sumSq += target[k] * target[k];
    }
    const double n = static_cast<double>(last - first);
    return {se, sumSq - sum * sum / n};
}

}  // namespace

Dataset swingRecord(double sampleTimeS, int episodes, double episodeS, double peakPu, double lowHz, double highHz,
                    std::uint64_t seed) {
    if (!(sampleTimeS > 0.0) || episodes < 1 || !(episodeS > sampleTimeS) || !(peakPu > 0.0) || !(lowHz > 0.0) || !(highHz >= lowHz))
        throw std::invalid_argument("swing record: need Ts > 0, episodes >= 1, an episode longer than Ts, a peak > 0, 0 < low <= high Hz");
    Dataset d;
    d.sampleTimeS = sampleTimeS;
    SeededUniform r(seed);
    const auto perEpisode = static_cast<std::size_t>(std::llround(episodeS / sampleTimeS));
    double offset = 0.0;
    for (int e = 0; e < episodes; ++e) {
        const double f = r.next(lowHz, highHz);
        const double amp = peakPu * std::exp(r.next(std::log(0.05), 0.0));
        const double decay = r.next(0.2, 1.5);
        const double offsetTarget = r.next(-0.1, 0.1) * peakPu;
        for (std::size_t k = 0; k < perEpisode; ++k) {
            const double age = static_cast<double>(k) * sampleTimeS;
            offset += (1.0 - std::exp(-sampleTimeS / 2.0)) * (offsetTarget - offset);  // a 2 s lag
            const double swing = amp * std::exp(-decay * age) * std::sin(2.0 * M_PI * f * age);
            d.timeS.push_back(static_cast<double>(d.size()) * sampleTimeS);
            d.omegaPu.push_back(1.0 + offset + swing);
            d.upssPu.push_back(0.0);
        }
    }
    return d;
}

double imitationError(const NeuralController& nc, const Dataset& d, const LeadLagPssParams& cpss, std::size_t first,
                      std::size_t last) {
    const ImitationSums e = imitationSums(nc, d, cpss, first, last);
    return e.variation > 0.0 ? std::sqrt(e.squaredError / e.variation) : std::numeric_limits<double>::infinity();
}

ImitationReport imitateLeadLag(NeuralController& nc, const std::vector<Dataset>& records, const LeadLagPssParams& cpss,
                               const LmSettings& lm) {
    if (records.empty()) throw std::invalid_argument("imitation: no records");
    const int m = nc.structure().speedDelays, p = nc.structure().outputDelays, q = nc.structure().numPowerInputs();
    const std::size_t lag = static_cast<std::size_t>(std::max({m, p, q - 1}));
    const double mid = 0.5 * (nc.upssMaxPu() + nc.upssMinPu()), half = 0.5 * (nc.upssMaxPu() - nc.upssMinPu());
    std::vector<Eigen::VectorXd> xs;
    std::vector<double> ts;
    std::vector<bool> heldOut;
    std::vector<double> dw(static_cast<std::size_t>(m + 1)), past(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> power(static_cast<std::size_t>(std::max(q, 1)));
    for (const auto& d : records) {
        if (std::abs(d.sampleTimeS - nc.sampleTimeS()) > 1e-9 * nc.sampleTimeS())
            throw std::invalid_argument("imitation: a record's sample time differs from the controller's");
        const std::vector<double> target = leadLagOutput(d, cpss);
        const std::vector<double> x = nc.speedInputs(d.omegaPu);
        const std::vector<double> xp = powerInputsOf(nc, d);
        const std::size_t split = d.size() - d.size() * 15 / 100;
        for (std::size_t k = lag; k < d.size(); ++k) {
            for (int j = 0; j <= m; ++j) dw[static_cast<std::size_t>(j)] = x[k - static_cast<std::size_t>(j)];
            for (int j = 0; j < p; ++j) past[static_cast<std::size_t>(j)] = target[k - 1 - static_cast<std::size_t>(j)];
            for (int j = 0; j < q; ++j) power[static_cast<std::size_t>(j)] = xp[k - static_cast<std::size_t>(j)];
            xs.push_back(nc.regressor(dw.data(), past.data(), q > 0 ? power.data() : nullptr));
            // The tanh output reaches the limits only asymptotically.
            ts.push_back(std::clamp((target[k] - mid) / half, -0.99, 0.99));
            heldOut.push_back(k >= split);
        }
    }
    RegressionBlocks b;
    const auto nv = static_cast<Eigen::Index>(std::count(heldOut.begin(), heldOut.end(), true));
    const auto nt = static_cast<Eigen::Index>(xs.size()) - nv;
    b.trainInputs.resize(nt, nc.structure().numInputs());
    b.trainTargets.resize(nt);
    b.validationInputs.resize(nv, nc.structure().numInputs());
    b.validationTargets.resize(nv);
    Eigen::Index it = 0, iv = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        if (heldOut[i]) {
            b.validationInputs.row(iv) = xs[i].transpose();
            b.validationTargets[iv++] = ts[i];
        } else {
            b.trainInputs.row(it) = xs[i].transpose();
            b.trainTargets[it++] = ts[i];
        }
    }
    ImitationReport r;
    r.lm = trainLevenbergMarquardt(nc.network(), b, lm);
    r.samples = xs.size();
    // Pooled over the records: the held-out tail of a disturbance record is
    // its quiet end, where the CPSS's output hardly varies, and an NRMSE of
    // that record alone says little.
    ImitationSums pooled;
    for (const auto& d : records) {
        const std::size_t split = d.size() - d.size() * 15 / 100;
        const ImitationSums e = imitationSums(nc, d, cpss, split, d.size());
        pooled.squaredError += e.squaredError;
        pooled.variation += e.variation;
    }
    r.heldOutNrmse = pooled.variation > 0.0 ? std::sqrt(pooled.squaredError / pooled.variation) : std::numeric_limits<double>::infinity();
    return r;
}

HorizonTrainer::HorizonTrainer(const NarxIdentifier& identifier, NeuralController& controller, HorizonSettings settings,
                               std::vector<HorizonRecord> records)
    : ni_(identifier), nc_(controller), s_(settings), records_(std::move(records)) {
    if (s_.horizon < 1 || s_.horizon > 1000) throw std::invalid_argument("horizon training: horizon must be in 1..1000");
    if (!(s_.discount > 0.0 && s_.discount <= 1.0)) throw std::invalid_argument("horizon training: discount must be in (0, 1]");
    if (!(s_.effortWeight >= 0.0)) throw std::invalid_argument("horizon training: effort weight must be >= 0");
    if (s_.startStride < 1) throw std::invalid_argument("horizon training: start stride must be >= 1");
    if (std::abs(ni_.sampleTimeS() - nc_.sampleTimeS()) > 1e-9 * nc_.sampleTimeS())
        throw std::invalid_argument("horizon training: the identifier's sample time differs from the controller's");
    const int n = ni_.structure().delays, m = nc_.structure().speedDelays, p = nc_.structure().outputDelays;
    history_ = std::max({n + 1, m + 1, p + 1, nc_.structure().numPowerInputs()});
    const auto span = static_cast<std::size_t>(std::llround(s_.startSpanS / nc_.sampleTimeS()));
    for (const auto& r : records_) speedIn_.push_back(nc_.speedInputs(r.data.omegaPu));
    for (const auto& r : records_) powerIn_.push_back(powerInputsOf(nc_, r.data));
    const bool onTrajectories = s_.gradient == HorizonSettings::Gradient::PlantTrajectory;
    if (nc_.structure().hasPowerInput() && !onTrajectories)
        throw std::invalid_argument("horizon training: a controller with a power input is trained along the plant's trajectories "
                                    "(gradient: plant_trajectory): the identifier's free runs do not feed it the power");
    LoopSensitivity::powerChannelOf(ni_, nc_);  // a power input needs the identifier's pe channel
    if (onTrajectories && !(s_.trajectoryDamping > 0.0 && std::isfinite(s_.trajectoryDamping)))
        throw std::invalid_argument("horizon training: trajectory damping must be > 0");
    if (onTrajectories && !(s_.itaeFloorPu > 0.0 && std::isfinite(s_.itaeFloorPu)))
        throw std::invalid_argument("horizon training: ITAE floor must be > 0 pu");
    if (s_.trajectoryWindow < 0) throw std::invalid_argument("horizon training: trajectory window must be >= 0 samples");
    for (std::size_t r = 0; r < records_.size(); ++r) {
        for (Channel c : ni_.structure().channels) records_[r].data.channel(c);  // throws when a channel is missing
        if (onTrajectories) {
            for (const auto& sg : records_[r].segments)
                if (sg.last > sg.first + static_cast<std::size_t>(history_) + 1 && sg.last <= records_[r].data.size())
                    trajectorySamples_ += sg.last - sg.first - static_cast<std::size_t>(history_) - 1;
            continue;  // no start states: the record is the trajectory
        }
        for (const auto& sg : records_[r].segments) {
            const std::size_t from = sg.first + static_cast<std::size_t>(history_);
            const std::size_t to = std::min(sg.last, sg.first + span);
            for (std::size_t k = from; k < to; k += static_cast<std::size_t>(s_.startStride)) {
                // Trusted only where the model reproduces the record.
                const Start st{r, k, static_cast<double>(k - sg.first) * nc_.sampleTimeS()};
                const std::vector<double> w = rollout(st);
                const Dataset& d = records_[r].data;
                double se = 0.0, sd = 0.0;
                std::size_t count = 0;
                for (std::size_t i = 0; i < w.size() && k + 1 + i < sg.last; ++i, ++count) {
                    const double e = w[i] - d.omegaPu[k + 1 + i];
                    se += e * e;
                    sd += (d.omegaPu[k + 1 + i] - 1.0) * (d.omegaPu[k + 1 + i] - 1.0);
                }
                const bool trusted = count > 0 && w.size() == static_cast<std::size_t>(s_.horizon) &&
                                     std::sqrt(se / static_cast<double>(count)) <=
                                         s_.trustRatio * std::sqrt(sd / static_cast<double>(count)) + s_.trustFloorPu;
                if (trusted) starts_.push_back(st);
                else ++untrusted_;
            }
        }
    }
    if (onTrajectories && trajectorySamples_ == 0)
        throw std::invalid_argument("horizon training: no record segment longer than the networks' history");
    if (!onTrajectories && starts_.empty())
        throw std::invalid_argument("horizon training: no start states in the records' segments where the identifier reproduces the record");
}

std::vector<double> HorizonTrainer::rollout(const Start& start) const {
    const auto& st = ni_.structure();
    const int n = st.delays, nc = st.numChannels(), m = nc_.structure().speedDelays, p = nc_.structure().outputDelays;
    const int H = history_;
    const Dataset& d = records_[start.record].data;
    std::vector<double> y(static_cast<std::size_t>(nc * H)), uPast(static_cast<std::size_t>(H));
    for (int c = 0; c < nc; ++c) {
        const std::vector<double>& v = d.channel(st.channels[static_cast<std::size_t>(c)]);
        for (int i = 0; i < H; ++i) y[static_cast<std::size_t>(c * H + i)] = v[start.sample - static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < H; ++i) uPast[static_cast<std::size_t>(i)] = d.upssPu[start.sample - 1 - static_cast<std::size_t>(i)];
    // The controller's speed inputs, newest first (dw, or dw washed out).
    std::vector<double> xs(static_cast<std::size_t>(H));
    for (int i = 0; i < H; ++i) xs[static_cast<std::size_t>(i)] = speedIn_[start.record][start.sample - static_cast<std::size_t>(i)];
    std::vector<double> yIn(static_cast<std::size_t>(nc * (n + 1))), uIn(static_cast<std::size_t>(n + 1));
    std::vector<double> dw(static_cast<std::size_t>(m + 1)), pu(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> out;
    for (int i = 0; i < s_.horizon; ++i) {
        for (int j = 0; j <= m; ++j) dw[static_cast<std::size_t>(j)] = xs[static_cast<std::size_t>(j)];
        for (int j = 0; j < p; ++j) pu[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j)];
        const double u = nc_.output(dw.data(), pu.data());
        for (int c = 0; c < nc; ++c)
            for (int j = 0; j <= n; ++j) yIn[static_cast<std::size_t>(c * (n + 1) + j)] = y[static_cast<std::size_t>(c * H + j)];
        uIn[0] = u;
        for (int j = 1; j <= n; ++j) uIn[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j - 1)];
        const Eigen::VectorXd next = ni_.predictNext(yIn.data(), uIn.data());
        if (!next.allFinite() || std::abs(next[0] - 1.0) > 1.0) break;
        out.push_back(next[0]);
        const double xNext = nc_.speedInput(next[0] - 1.0, y[0] - 1.0, xs[0]);
        for (int j = H - 1; j > 0; --j) xs[static_cast<std::size_t>(j)] = xs[static_cast<std::size_t>(j - 1)];
        xs[0] = xNext;
        for (int c = 0; c < nc; ++c) {
            for (int j = H - 1; j > 0; --j) y[static_cast<std::size_t>(c * H + j)] = y[static_cast<std::size_t>(c * H + j - 1)];
            y[static_cast<std::size_t>(c * H)] = next[c];
        }
        for (int j = H - 1; j > 0; --j) uPast[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j - 1)];
        uPast[0] = u;
    }
    return out;
}

double HorizonTrainer::cost(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte, std::vector<double>* residuals) const {
    const auto& st = ni_.structure();
    const int n = st.delays, nc = st.numChannels(), m = nc_.structure().speedDelays, p = nc_.structure().outputDelays;
    const int H = history_;
    const Eigen::Index np = nc_.network().numWeights();
    const bool jac = jtj != nullptr;
    if (jac) {
        jtj->setZero(np, np);
        jte->setZero(np);
    }
    const double uLimit = std::max(std::abs(nc_.upssMinPu()), std::abs(nc_.upssMaxPu()));
    const double dwScale = nc_.dwScalePu();
    // Histories, newest first: y[c][0..H), uPast[0..H) = u(k-1), u(k-2), ...
    std::vector<double> y(static_cast<std::size_t>(nc * H)), uPast(static_cast<std::size_t>(H));
    std::vector<double> yIn(static_cast<std::size_t>(nc * (n + 1))), uIn(static_cast<std::size_t>(n + 1));
    std::vector<double> dw(static_cast<std::size_t>(m + 1)), pu(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> xs(static_cast<std::size_t>(H));  // the controller's speed inputs, newest first
    LoopSensitivity sens(ni_, nc_, H);
    Eigen::MatrixXd dY, dU;
    Eigen::VectorXd gW, gDw, gPu, du;
    Eigen::MatrixXd rows;
    Eigen::VectorXd errs;
    DenseNetwork::Trace trace;
    double sse = 0.0;
    auto Y = [&](int c, int i) -> double& { return y[static_cast<std::size_t>(c * H + i)]; };
    for (const Start& start : starts_) {
        const Dataset& d = records_[start.record].data;
        const std::size_t k0 = start.sample;
        for (int c = 0; c < nc; ++c) {
            const std::vector<double>& v = d.channel(st.channels[static_cast<std::size_t>(c)]);
            for (int i = 0; i < H; ++i) Y(c, i) = v[k0 - static_cast<std::size_t>(i)];
        }
        for (int i = 0; i < H; ++i) uPast[static_cast<std::size_t>(i)] = d.upssPu[k0 - 1 - static_cast<std::size_t>(i)];
        for (int i = 0; i < H; ++i) xs[static_cast<std::size_t>(i)] = speedIn_[start.record][k0 - static_cast<std::size_t>(i)];
        if (jac) {
            sens.reset();
        }
        double discount = 1.0;
        for (int i = 0; i < s_.horizon; ++i, discount *= s_.discount) {
            const double weight =
                discount * (s_.timeWeighted ? start.sinceDisturbanceS + static_cast<double>(i + 1) * nc_.sampleTimeS() : 1.0);
            for (int j = 0; j <= m; ++j) dw[static_cast<std::size_t>(j)] = xs[static_cast<std::size_t>(j)];
            for (int j = 0; j < p; ++j) pu[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j)];
            const double u = nc_.output(dw.data(), pu.data(), trace);
            if (jac) {
                gW.setZero(np);
                nc_.backward(trace, 1.0, gW, gDw, gPu);
                du = sens.output(gW, gDw, gPu);
            }
            for (int c = 0; c < nc; ++c)
                for (int j = 0; j <= n; ++j) yIn[static_cast<std::size_t>(c * (n + 1) + j)] = Y(c, j);
            uIn[0] = u;
            for (int j = 1; j <= n; ++j) uIn[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j - 1)];
            const Eigen::VectorXd next = ni_.predictNext(yIn.data(), uIn.data(), dY, dU, nullptr);
            if (!next.allFinite() || !std::isfinite(u) || std::abs(next[0] - 1.0) > 1.0) return std::numeric_limits<double>::infinity();
            const double wSpeed = std::sqrt(weight) / dwScale, wEffort = std::sqrt(weight * s_.effortWeight) / uLimit;
            const double eSpeed = -(next[0] - 1.0) * wSpeed, eEffort = -u * wEffort;
            sse += eSpeed * eSpeed + eEffort * eEffort;
            if (residuals) residuals->insert(residuals->end(), {eSpeed, eEffort});
            if (jac) {
                const Eigen::MatrixXd& dNextAll = sens.next(dY, dU);
                // The weight as rankUpdate's alpha, the vector unscaled: Eigen
                // 3.4.0 applies a scalar factor inside the vector expression
                // once, not squared (rankUpdate(v * a) adds a v v').
                jtj->selfadjointView<Eigen::Lower>().rankUpdate(dNextAll.row(0).transpose(), wSpeed * wSpeed);
                jtj->selfadjointView<Eigen::Lower>().rankUpdate(du, wEffort * wEffort);
                jte->noalias() += dNextAll.row(0).transpose() * (wSpeed * eSpeed) + du * (wEffort * eEffort);
                sens.advance();
            }
            // Shift: the prediction and the output become the newest samples;
            // the speed input follows the predicted speed (through the washout:
            // x' = gain (dw' - dw) + pole x).
            const double xNext = nc_.speedInput(next[0] - 1.0, Y(0, 0) - 1.0, xs[0]);
            for (int j = H - 1; j > 0; --j) xs[static_cast<std::size_t>(j)] = xs[static_cast<std::size_t>(j - 1)];
            xs[0] = xNext;
            for (int c = 0; c < nc; ++c) {
                for (int j = H - 1; j > 0; --j) Y(c, j) = Y(c, j - 1);
                Y(c, 0) = next[c];
            }
            for (int j = H - 1; j > 0; --j) uPast[static_cast<std::size_t>(j)] = uPast[static_cast<std::size_t>(j - 1)];
            uPast[0] = u;
        }
    }
    if (jac) jtj->triangularView<Eigen::StrictlyUpper>() = jtj->transpose();
    return sse;
}

double HorizonTrainer::trajectoryCost(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) const {
    const auto& st = ni_.structure();
    const int n = st.delays, nc = st.numChannels(), m = nc_.structure().speedDelays, p = nc_.structure().outputDelays;
    const int H = history_;
    const Eigen::Index np = nc_.network().numWeights();
    const bool jac = jtj != nullptr;
    if (jac) {
        jtj->setZero(np, np);
        jte->setZero(np);
    }
    const double Ts = nc_.sampleTimeS();
    const auto window = static_cast<std::size_t>(s_.trajectoryWindow);
    // The sensitivities start at zero at each segment's start: what the
    // controller did before (during a fault) is not in the model; and at
    // each window's start when a window is set.
    LoopSensitivity sens(ni_, nc_, H);
    Eigen::MatrixXd dY, dU;
    Eigen::VectorXd gW, gDw, gPu, gPw;
    DenseNetwork::Trace trace;
    const int q = nc_.structure().numPowerInputs();
    std::vector<double> yIn(static_cast<std::size_t>(nc * (n + 1))), uIn(static_cast<std::size_t>(n + 1));
    std::vector<double> dw(static_cast<std::size_t>(m + 1)), pu(static_cast<std::size_t>(std::max(p, 1)));
    std::vector<double> pw(static_cast<std::size_t>(std::max(q, 1)));
    std::vector<const std::vector<double>*> channel(static_cast<std::size_t>(nc));
    double sum = 0.0;
    for (std::size_t r = 0; r < records_.size(); ++r) {
        const HorizonRecord& rec = records_[r];
        const Dataset& d = rec.data;
        if (rec.segments.empty()) continue;
        for (int c = 0; c < nc; ++c) channel[static_cast<std::size_t>(c)] = &d.channel(st.channels[static_cast<std::size_t>(c)]);
        const double t0 = std::isfinite(rec.itaeFromS) ? rec.itaeFromS : d.timeS[rec.segments.front().first];
        const std::vector<double>& x = speedIn_[r];
        const std::vector<double>& xp = powerIn_[r];
        for (const Segment& sg : rec.segments) {
            const std::size_t from = sg.first + static_cast<std::size_t>(H);
            if (sg.last > d.size() || sg.last <= from + 1) continue;
            for (std::size_t k = from; k + 1 < sg.last; ++k) {
                if (jac && (k == from || (window > 0 && (k - from) % window == 0))) sens.reset();
                // The residual: the recorded speed deviation at k+1, ITAE-weighted.
                const double dwNext = d.omegaPu[k + 1] - 1.0;
                const double t = d.timeS[k + 1] - t0;
                const double weight = t > 0.0 ? t * Ts / std::max(std::abs(dwNext), s_.itaeFloorPu) : 0.0;
                // sqrt(w) squared, not w: the shipped figures were measured so,
                // and the two differ in the last bit.
                const double root = std::sqrt(weight);
                sum += weight * dwNext * dwNext;
                if (!jac) continue;
                // The controller at the recorded inputs: its derivative only.
                for (int j = 0; j <= m; ++j) dw[static_cast<std::size_t>(j)] = x[k - static_cast<std::size_t>(j)];
                for (int j = 0; j < p; ++j) pu[static_cast<std::size_t>(j)] = d.upssPu[k - 1 - static_cast<std::size_t>(j)];
                for (int j = 0; j < q; ++j) pw[static_cast<std::size_t>(j)] = xp[k - static_cast<std::size_t>(j)];
                const double u = nc_.output(dw.data(), pu.data(), trace, q > 0 ? pw.data() : nullptr);
                gW.setZero(np);
                nc_.backward(trace, 1.0, gW, gDw, gPu, &gPw);
                sens.output(gW, gDw, gPu, gPw);
                // The identifier's Jacobians at the recorded inputs.
                for (int c = 0; c < nc; ++c)
                    for (int j = 0; j <= n; ++j)
                        yIn[static_cast<std::size_t>(c * (n + 1) + j)] = (*channel[static_cast<std::size_t>(c)])[k - static_cast<std::size_t>(j)];
                for (int j = 0; j <= n; ++j) uIn[static_cast<std::size_t>(j)] = d.upssPu[k - static_cast<std::size_t>(j)];
                const Eigen::VectorXd next = ni_.predictNext(yIn.data(), uIn.data(), dY, dU, nullptr);
                if (!next.allFinite() || !std::isfinite(u) || !dY.allFinite() || !dU.allFinite())
                    return std::numeric_limits<double>::infinity();
                const Eigen::MatrixXd& dNextAll = sens.next(dY, dU);
                if (weight > 0.0) {
                    jtj->selfadjointView<Eigen::Lower>().rankUpdate(dNextAll.row(0).transpose(), weight);  // alpha: see cost()
                    jte->noalias() -= dNextAll.row(0).transpose() * (root * root * dwNext);  // J = sqrt(w) dNext, e = -sqrt(w) dw
                }
                sens.advance();  // the record moves on
            }
        }
    }
    if (jac) jtj->triangularView<Eigen::StrictlyUpper>() = jtj->transpose();
    return sum;
}

namespace {
class HorizonProblem : public LeastSquaresProblem {
public:
    HorizonProblem(const HorizonTrainer& t, NeuralController& nc, double residuals) : t_(t), nc_(nc), residuals_(residuals) {}
    Eigen::VectorXd parameters() const override { return nc_.network().weights(); }
    void setParameters(const Eigen::VectorXd& p) override { nc_.network().setWeights(p); }
    double evaluate(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) override { return t_.cost(jtj, jte); }
    double residualCount() const override { return residuals_; }

private:
    const HorizonTrainer& t_;
    NeuralController& nc_;
    double residuals_;
};
}  // namespace

HorizonReport HorizonTrainer::train(double dampingFactor) {
    HorizonReport r;
    if (s_.gradient == HorizonSettings::Gradient::PlantTrajectory) {
        if (!(dampingFactor > 0.0) || !std::isfinite(dampingFactor)) throw std::invalid_argument("horizon training: damping factor must be > 0");
        r.starts = trajectorySamples_;
        const Eigen::VectorXd w0 = nc_.network().weights();
        if (along_.at.size() != w0.size() || along_.at != w0) {
            along_.cost = trajectoryCost(&along_.jtj, &along_.jte);
            along_.at = w0;
        }
        const Eigen::MatrixXd& jtj = along_.jtj;
        const Eigen::VectorXd& jte = along_.jte;
        r.costBefore = along_.cost;
        r.costAfter = r.costBefore;
        r.lm.epochs = 0;
        if (!std::isfinite(r.costBefore) || !jtj.allFinite() || !jte.allFinite()) {
            r.lm.stopReason = "non-finite derivative along the records";
            return r;
        }
        // Marquardt's scaling: each weight damped by its own curvature (a
        // floor of 1e-9 of the largest keeps unseen weights fixed).
        const double floor = 1e-9 * std::max(jtj.diagonal().maxCoeff(), std::numeric_limits<double>::min());
        Eigen::MatrixXd lhs = jtj;
        lhs.diagonal().array() += s_.trajectoryDamping * dampingFactor * jtj.diagonal().array().max(floor);
        const Eigen::VectorXd step = lhs.ldlt().solve(jte);
        if (!step.allFinite()) {
            r.lm.stopReason = "non-finite Gauss-Newton step";
            return r;
        }
        // The cost the linearisation predicts: |e - J step|^2.
        r.costAfter = r.costBefore - 2.0 * step.dot(jte) + step.dot(jtj * step);
        nc_.network().setWeights(w0 + step);
        r.lm.epochs = 1;
        r.lm.bestEpoch = 1;
        r.lm.stopReason = "one Gauss-Newton step along the plant's records";
        r.lm.trainMse = r.costAfter / static_cast<double>(std::max<std::size_t>(trajectorySamples_, 1));
        return r;
    }
    r.starts = starts_.size();
    r.untrustedStarts = untrusted_;
    r.costBefore = cost(nullptr, nullptr) / static_cast<double>(starts_.size());
    HorizonProblem problem(*this, nc_, static_cast<double>(starts_.size()) * s_.horizon * 2.0);
    r.lm = minimiseLevenbergMarquardt(problem, s_.lm);
    r.costAfter = cost(nullptr, nullptr) / static_cast<double>(starts_.size());
    return r;
}

KeepIfBetter::KeepIfBetter(Eigen::VectorXd start, double startCost) : best_(std::move(start)), bestCost_(startCost) {}

bool KeepIfBetter::offer(const Eigen::VectorXd& candidate, double cost) {
    if (std::isfinite(cost) && candidate.allFinite() && (cost < bestCost_ || !std::isfinite(bestCost_))) {
        best_ = candidate;
        bestCost_ = cost;
        ++accepted_;
        return true;
    }
    ++rejected_;
    return false;
}

}  // namespace stabnet::stabilizers::ann
