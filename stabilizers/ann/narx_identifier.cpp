#include "stabilizers/ann/narx_identifier.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace stabnet::stabilizers::ann {

std::string toString(Channel c) {
    switch (c) {
        case Channel::Omega: return "omega";
        case Channel::Pe: return "pe";
        case Channel::Vt: return "vt";
    }
    return "?";
}

Channel channelFromString(const std::string& s) {
    if (s == "omega") return Channel::Omega;
    if (s == "pe") return Channel::Pe;
    if (s == "vt") return Channel::Vt;
    throw std::invalid_argument("unknown identifier channel '" + s + "' (omega, pe, vt)");
}

const std::vector<double>& Dataset::channel(Channel c) const {
    const std::vector<double>& v = c == Channel::Omega ? omegaPu : c == Channel::Pe ? pePu : vtPu;
    if (v.size() != size())
        throw std::invalid_argument("the record has no " + toString(c) + " column (" + std::to_string(v.size()) +
                                    " values for " + std::to_string(size()) + " samples)");
    return v;
}

namespace {
std::vector<double> everyNth(const std::vector<double>& v, std::size_t factor) {
    std::vector<double> out;
    for (std::size_t k = 0; k < v.size(); k += factor) out.push_back(v[k]);
    return out;
}
std::vector<double> part(const std::vector<double>& v, std::size_t first, std::size_t last) {
    if (v.empty()) return {};
    return {v.begin() + static_cast<std::ptrdiff_t>(first), v.begin() + static_cast<std::ptrdiff_t>(last)};
}
}  // namespace

Dataset Dataset::decimated(std::size_t factor) const {
    if (factor < 1) throw std::invalid_argument("decimation factor must be >= 1");
    Dataset d;
    d.sampleTimeS = sampleTimeS * static_cast<double>(factor);
    d.timeS = everyNth(timeS, factor);
    d.upssPu = everyNth(upssPu, factor);
    d.omegaPu = everyNth(omegaPu, factor);
    d.pePu = everyNth(pePu, factor);
    d.vtPu = everyNth(vtPu, factor);
    return d;
}

Dataset Dataset::slice(std::size_t first, std::size_t last) const {
    if (first > last || last > size()) throw std::invalid_argument("dataset slice out of range");
    Dataset d;
    d.sampleTimeS = sampleTimeS;
    d.timeS = part(timeS, first, last);
    d.upssPu = part(upssPu, first, last);
    d.omegaPu = part(omegaPu, first, last);
    d.pePu = pePu.size() == size() ? part(pePu, first, last) : std::vector<double>{};
    d.vtPu = vtPu.size() == size() ? part(vtPu, first, last) : std::vector<double>{};
    return d;
}

void NarxStructure::validate() const {
    if (delays < 0 || delays > 50) throw std::invalid_argument("NARX delays n must be in 0..50");
    if (hiddenNeurons < 1 || hiddenNeurons > 1000) throw std::invalid_argument("NARX hidden neurons must be in 1..1000");
    if (channels.empty() || channels.front() != Channel::Omega)
        throw std::invalid_argument("NARX channels must start with omega (the speed the PSS damps)");
    for (std::size_t i = 0; i < channels.size(); ++i)
        for (std::size_t j = i + 1; j < channels.size(); ++j)
            if (channels[i] == channels[j]) throw std::invalid_argument("NARX channel '" + toString(channels[i]) + "' twice");
}

NarxIdentifier::NarxIdentifier(NarxStructure structure, double sampleTimeS, MinMax omega, MinMax upss)
    : NarxIdentifier([&] {
          if (!structure.speedOnly()) throw std::invalid_argument("this constructor makes a speed-only NARX");
          return structure;
      }(), sampleTimeS, std::vector<MinMax>{omega}, upss, {}) {}

NarxIdentifier::NarxIdentifier(NarxStructure structure, double sampleTimeS, std::vector<MinMax> channelScales, MinMax upss,
                               std::vector<double> incrementScales)
    : structure_(std::move(structure)),
      sampleTimeS_(sampleTimeS),
      scales_(std::move(channelScales)),
      upss_(upss),
      incrementScales_(std::move(incrementScales)) {
    structure_.validate();
    if (!(sampleTimeS_ > 0.0)) throw std::invalid_argument("NARX sample time must be > 0");
    const auto c = static_cast<std::size_t>(structure_.numChannels());
    if (scales_.size() != c) throw std::invalid_argument("NARX: one normalisation per channel needed");
    for (std::size_t i = 0; i < c; ++i) scales_[i].validate(toString(structure_.channels[i]) + " normalisation");
    upss_.validate("UPSS normalisation");
    if (structure_.increments) {
        if (incrementScales_.size() != c) throw std::invalid_argument("NARX: one increment scale per channel needed");
        for (double v : incrementScales_)
            if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("NARX increment scales must be finite and > 0");
    } else if (!incrementScales_.empty()) {
        throw std::invalid_argument("NARX: increment scales given for a model that does not predict increments");
    }
    net_ = DenseNetwork({structure_.numInputs(), structure_.hiddenNeurons, structure_.numChannels()}, OutputActivation::Linear);
}

double NarxIdentifier::outputScale(int c) const {
    return structure_.increments ? incrementScales_[static_cast<std::size_t>(c)] : scales_[static_cast<std::size_t>(c)].halfRange();
}

Eigen::VectorXd NarxIdentifier::regressor(const double* y, const double* u) const {
    const int m = structure_.delays + 1, nc = structure_.numChannels();
    Eigen::VectorXd x(structure_.numInputs());
    for (int c = 0; c < nc; ++c)
        for (int i = 0; i < m; ++i) x[c * m + i] = scales_[static_cast<std::size_t>(c)].normalise(y[c * m + i]);
    for (int i = 0; i < m; ++i) x[nc * m + i] = upss_.normalise(u[i]);
    return x;
}

Eigen::VectorXd NarxIdentifier::predictNext(const double* y, const double* u) const {
    const Eigen::VectorXd o = net_.forward(regressor(y, u));
    const int m = structure_.delays + 1;
    Eigen::VectorXd next(o.size());
    for (int c = 0; c < o.size(); ++c)
        next[c] = structure_.increments ? y[c * m] + incrementScales_[static_cast<std::size_t>(c)] * o[c]
                                        : scales_[static_cast<std::size_t>(c)].denormalise(o[c]);
    return next;
}

Eigen::VectorXd NarxIdentifier::predictNext(const double* y, const double* u, Eigen::MatrixXd& dY, Eigen::MatrixXd& dU,
                                            Eigen::MatrixXd* dWeights) const {
    const int m = structure_.delays + 1, nc = structure_.numChannels();
    const Eigen::VectorXd x = regressor(y, u);
    // One tanh hidden layer, linear output (the identifier's form): the
    // Jacobians in closed form, one pass (free-run and horizon training call
    // this at every step of every window).
    const std::vector<int>& L = net_.layerSizes();
    const Eigen::Index I = L[0], H = L[1], C = L[2];
    const Eigen::VectorXd& w = net_.weights();
    const Eigen::Map<const Eigen::MatrixXd> W1(w.data(), H, I), W2(w.data() + H * I + H, C, H);
    const Eigen::Map<const Eigen::VectorXd> b1(w.data() + H * I, H), b2(w.data() + H * I + H + C * H, C);
    const Eigen::VectorXd h = tanhActivation((W1 * x + b1).array()).matrix();
    const Eigen::VectorXd o = W2 * h + b2;
    const Eigen::ArrayXd dh = 1.0 - h.array().square();
    const Eigen::MatrixXd G = W2 * dh.matrix().asDiagonal();  // d o / d (W1 x + b1), C x H
    const Eigen::MatrixXd jx = G * W1;                           // d o / d x, C x I
    Eigen::VectorXd next(nc);
    dY.resize(nc, nc * m);
    dU.resize(nc, m);
    for (int r = 0; r < nc; ++r) {
        const double out = outputScale(r);
        next[r] = structure_.increments ? y[r * m] + incrementScales_[static_cast<std::size_t>(r)] * o[r]
                                        : scales_[static_cast<std::size_t>(r)].denormalise(o[r]);
        for (int c = 0; c < nc; ++c)
            for (int i = 0; i < m; ++i)
                dY(r, c * m + i) = out * jx(r, c * m + i) / scales_[static_cast<std::size_t>(c)].halfRange();
        for (int i = 0; i < m; ++i) dU(r, i) = out * jx(r, nc * m + i) / upss_.halfRange();
        if (structure_.increments) dY(r, r * m) += 1.0;
    }
    if (dWeights) {
        const Eigen::Index off2 = H * I + H;
        dWeights->setZero(C, net_.numWeights());
        for (Eigen::Index r = 0; r < C; ++r) {
            const double out = outputScale(static_cast<int>(r));
            for (Eigen::Index i = 0; i < I; ++i) dWeights->row(r).segment(i * H, H) = out * x[i] * G.row(r);
            dWeights->row(r).segment(H * I, H) = out * G.row(r);
            for (Eigen::Index j = 0; j < H; ++j) (*dWeights)(r, off2 + j * C + r) = out * h[j];
            (*dWeights)(r, off2 + C * H + r) = out;
        }
    }
    return next;
}

double NarxIdentifier::predict(const double* w, const double* u) const {
    if (!structure_.speedOnly()) return predictNext(w, u)[0];
    return scales_.front().denormalise(net_.forward(regressor(w, u))[0]);
}

double NarxIdentifier::predictWithGradient(const double* w, const double* u, Eigen::VectorXd& dOmega,
                                           Eigen::VectorXd& dUpss) const {
    if (!structure_.speedOnly()) throw std::logic_error("predictWithGradient: a speed-only NARX is needed");
    const int m = structure_.delays + 1;
    const MinMax& speed = scales_.front();
    DenseNetwork::Trace t;
    net_.forward(regressor(w, u), t);
    Eigen::VectorXd g;
    net_.backward(t, Eigen::VectorXd::Ones(1), nullptr, &g);
    // w^ = denorm(yn): dw^/dyn = halfRange(w); dxn/dx = 1/halfRange(signal).
    dOmega = g.head(m) * (speed.halfRange() / speed.halfRange());
    dUpss = g.tail(m) * (speed.halfRange() / upss_.halfRange());
    return speed.denormalise(t.activations.back()[0]);
}

void NarxIdentifier::trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                                   Eigen::VectorXd& targets) const {
    if (!structure_.speedOnly()) throw std::logic_error("trainingPairs: a speed-only NARX is needed");
    const MinMax& speed = scales_.front();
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
        targets[static_cast<Eigen::Index>(c)] = speed.normalise(d.omegaPu[k + 1]);
    }
}

void NarxIdentifier::fillHistory(const Dataset& d, std::size_t k, std::vector<double>& y, std::vector<double>& u) const {
    const std::size_t m = static_cast<std::size_t>(structure_.delays) + 1;
    y.resize(m * structure_.channels.size());
    u.resize(m);
    for (std::size_t c = 0; c < structure_.channels.size(); ++c) {
        const std::vector<double>& v = d.channel(structure_.channels[c]);
        for (std::size_t i = 0; i < m; ++i) y[c * m + i] = v[k - i];
    }
    for (std::size_t i = 0; i < m; ++i) u[i] = d.upssPu[k - i];
}

void NarxIdentifier::trainingPairs(const Dataset& d, std::size_t first, std::size_t last, Eigen::MatrixXd& inputs,
                                   Eigen::MatrixXd& targets) const {
    const std::size_t n = static_cast<std::size_t>(structure_.delays);
    first = std::max(first, n);
    if (last + 1 >= d.size()) last = d.size() - 2;
    if (d.size() < n + 2 || last < first) throw std::invalid_argument("the record is too short for this NARX structure");
    const std::size_t count = last - first + 1;
    const int nc = structure_.numChannels();
    inputs.resize(static_cast<Eigen::Index>(count), structure_.numInputs());
    targets.resize(static_cast<Eigen::Index>(count), nc);
    std::vector<double> y, u;
    for (std::size_t r = 0; r < count; ++r) {
        const std::size_t k = first + r;
        fillHistory(d, k, y, u);
        const auto row = static_cast<Eigen::Index>(r);
        inputs.row(row) = regressor(y.data(), u.data()).transpose();
        for (int c = 0; c < nc; ++c) {
            const std::vector<double>& v = d.channel(structure_.channels[static_cast<std::size_t>(c)]);
            targets(row, c) = structure_.increments ? (v[k + 1] - v[k]) / incrementScales_[static_cast<std::size_t>(c)]
                                                    : scales_[static_cast<std::size_t>(c)].normalise(v[k + 1]);
        }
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
    std::vector<double> y, u;
    for (std::size_t k = n; k + 1 < d.size(); ++k) {
        fillHistory(d, k, y, u);
        p[k + 1] = structure_.speedOnly() ? predict(y.data(), u.data()) : predictNext(y.data(), u.data())[0];
    }
    return p;
}

PredictionError NarxIdentifier::oneStepError(const Dataset& d) const {
    return compare(d.omegaPu, oneStepPrediction(d), static_cast<std::size_t>(structure_.delays) + 1);
}

PredictionError NarxIdentifier::freeRunError(const Dataset& d, std::vector<double>* freeRun) const {
    const std::size_t n = static_cast<std::size_t>(structure_.delays);
    const std::size_t m = n + 1;
    const std::size_t nc = structure_.channels.size();
    if (d.size() < n + 2) throw std::invalid_argument("the record is too short for a free run");
    // Predicted channels, measured for the first n+1 samples.
    std::vector<std::vector<double>> p(nc);
    for (std::size_t c = 0; c < nc; ++c) {
        const std::vector<double>& v = d.channel(structure_.channels[c]);
        p[c].assign(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
        p[c].resize(d.size());
    }
    std::vector<double> y(m * nc), u(m);
    for (std::size_t k = n; k + 1 < d.size(); ++k) {
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t i = 0; i <= n; ++i) y[c * m + i] = p[c][k - i];
        for (std::size_t i = 0; i <= n; ++i) u[i] = d.upssPu[k - i];
        const Eigen::VectorXd next = predictNext(y.data(), u.data());
        bool finite = true;
        for (std::size_t c = 0; c < nc; ++c) {
            p[c][k + 1] = next[static_cast<Eigen::Index>(c)];
            finite = finite && std::isfinite(p[c][k + 1]) && std::abs(p[c][k + 1]) < 1e6;
        }
        if (!finite) {
            std::fill(p[0].begin() + static_cast<std::ptrdiff_t>(k + 1), p[0].end(), std::numeric_limits<double>::quiet_NaN());
            if (freeRun) *freeRun = p[0];
            PredictionError e = compare(d.omegaPu, p[0], n + 1);
            e.diverged = true;
            e.nrmse = e.rmsePu = e.maxAbsPu = std::numeric_limits<double>::infinity();
            return e;
        }
    }
    if (freeRun) *freeRun = p[0];
    return compare(d.omegaPu, p[0], n + 1);
}

}  // namespace stabnet::stabilizers::ann
