#include "stabilizers/ann/free_run_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stabilizers/ann/least_squares.h"

namespace stabnet::stabilizers::ann {

std::vector<Segment> segmentsBetweenEvents(std::size_t samples, double startTimeS, double h,
                                           const std::vector<double>& eventTimesS, std::size_t settle) {
    std::vector<double> t = eventTimesS;
    std::sort(t.begin(), t.end());
    std::vector<Segment> out;
    std::size_t first = 0;
    auto sampleAfter = [&](double te) {
        const double k = std::ceil((te - startTimeS) / h - 1e-9);
        return k <= 0.0 ? std::size_t{0} : std::min(samples, static_cast<std::size_t>(k));
    };
    for (double te : t) {
        const std::size_t at = sampleAfter(te);  // the first sample at or after the event
        if (at > first) out.push_back({first, at});
        first = std::min(samples, at + settle);
    }
    if (samples > first) out.push_back({first, samples});
    return out;
}

namespace {

// Speed errors over chosen samples.
struct ErrorSum {
    double se = 0.0, sum = 0.0, sumSq = 0.0, maxAbs = 0.0;
    std::size_t count = 0;
    bool diverged = false;
    void add(double measured, double predicted) {
        const double e = measured - predicted;
        se += e * e;
        sum += measured;
        sumSq += measured * measured;
        maxAbs = std::max(maxAbs, std::abs(e));
        ++count;
    }
    PredictionError result() const {
        PredictionError e;
        e.samples = count;
        e.diverged = diverged;
        if (diverged || count == 0) {
            e.nrmse = e.rmsePu = e.maxAbsPu = std::numeric_limits<double>::infinity();
            return e;
        }
        const double n = static_cast<double>(count);
        const double var = sumSq - sum * sum / n;
        e.rmsePu = std::sqrt(se / n);
        e.maxAbsPu = maxAbs;
        e.nrmse = var > 0.0 ? std::sqrt(se / var) : std::numeric_limits<double>::infinity();
        e.persistenceNrmse = std::numeric_limits<double>::quiet_NaN();
        return e;
    }
};

// J'J and J'e accumulated a chunk of rows at a time (the chunk stays in cache).
class NormalEquations {
public:
    NormalEquations(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte, Eigen::Index params) : jtj_(jtj), jte_(jte) {
        if (!jtj_) return;
        jtj_->setZero(params, params);
        jte_->setZero(params);
        rows_.resize(kChunk, params);
        errors_.resize(kChunk);
    }
    bool wanted() const { return jtj_ != nullptr; }
    template <class Row>
    void add(const Row& row, double e) {
        rows_.row(used_) = row;
        errors_[used_] = e;
        if (++used_ == kChunk) flush();
    }
    void finish() {
        if (!jtj_) return;
        flush();
        jtj_->triangularView<Eigen::StrictlyUpper>() = jtj_->transpose();
    }

private:
    void flush() {
        if (used_ == 0) return;
        const auto r = rows_.topRows(used_);
        jtj_->selfadjointView<Eigen::Lower>().rankUpdate(r.transpose());
        jte_->noalias() += r.transpose() * errors_.head(used_);
        used_ = 0;
    }
    static constexpr Eigen::Index kChunk = 256;
    Eigen::MatrixXd* jtj_;
    Eigen::VectorXd* jte_;
    Eigen::MatrixXd rows_;
    Eigen::VectorXd errors_;
    Eigen::Index used_ = 0;
};

// One-step pairs, every channel: residual = normalised target - network output.
class SeriesParallelProblem : public LeastSquaresProblem {
public:
    SeriesParallelProblem(NarxIdentifier& model, Eigen::MatrixXd x, Eigen::MatrixXd t, Eigen::MatrixXd xv, Eigen::MatrixXd tv)
        : model_(model), x_(std::move(x)), t_(std::move(t)), xv_(std::move(xv)), tv_(std::move(tv)) {}
    Eigen::VectorXd parameters() const override { return model_.network().weights(); }
    void setParameters(const Eigen::VectorXd& p) override { model_.network().setWeights(p); }
    double residualCount() const override { return static_cast<double>(t_.size()); }
    double evaluate(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) override {
        const DenseNetwork& net = model_.network();
        NormalEquations ne(jtj, jte, net.numWeights());
        // One tanh hidden layer and a linear output (the identifier's form):
        // the Jacobian rows in closed form, without a backward pass per output.
        const std::vector<int>& L = net.layerSizes();
        const Eigen::Index I = L[0], H = L[1], C = L[2];
        const Eigen::VectorXd& w = net.weights();
        const Eigen::Map<const Eigen::MatrixXd> W1(w.data(), H, I), W2(w.data() + H * I + H, C, H);
        const Eigen::Map<const Eigen::VectorXd> b1(w.data() + H * I, H), b2(w.data() + H * I + H + C * H, C);
        const Eigen::Index off2 = H * I + H;
        Eigen::RowVectorXd row(net.numWeights());
        double sse = 0.0;
        for (Eigen::Index r = 0; r < x_.rows(); ++r) {
            const Eigen::VectorXd x = x_.row(r).transpose();
            const Eigen::VectorXd h = tanhActivation((W1 * x + b1).array()).matrix();
            const Eigen::VectorXd o = W2 * h + b2;
            const Eigen::ArrayXd dh = 1.0 - h.array().square();
            for (Eigen::Index c = 0; c < C; ++c) {
                const double e = t_(r, c) - o[c];
                sse += e * e;
                if (!ne.wanted()) continue;
                row.setZero();
                const Eigen::VectorXd g = (W2.row(c).transpose().array() * dh).matrix();  // d o_c / d (W1 x + b1)
                for (Eigen::Index i = 0; i < I; ++i) row.segment(i * H, H) = (g * x[i]).transpose();
                row.segment(H * I, H) = g.transpose();
                for (Eigen::Index j = 0; j < H; ++j) row[off2 + j * C + c] = h[j];
                row[off2 + C * H + c] = 1.0;
                ne.add(row, e);
            }
        }
        ne.finish();
        return sse;
    }
    double validationCost() override {
        if (tv_.size() == 0) return std::numeric_limits<double>::quiet_NaN();
        double sse = 0.0;
        for (Eigen::Index r = 0; r < xv_.rows(); ++r)
            sse += (tv_.row(r).transpose() - model_.network().forward(xv_.row(r).transpose())).squaredNorm();
        return sse / static_cast<double>(tv_.size());
    }

private:
    NarxIdentifier& model_;
    Eigen::MatrixXd x_, t_, xv_, tv_;
};

std::vector<std::size_t> windowStarts(const std::vector<Segment>& segments, std::size_t n, int steps, int stride) {
    std::vector<std::size_t> s;
    for (const auto& seg : segments)
        for (std::size_t k = seg.first + n; k + static_cast<std::size_t>(steps) < seg.last; k += static_cast<std::size_t>(stride))
            s.push_back(k);
    return s;
}

// Free runs of `steps` from measured history at each start; every channel's
// error over its normalisation's half range. With ne: the Jacobian rows by
// forward sensitivities through the recurrence. Returns +inf on divergence.
double freeRunWindows(const NarxIdentifier& model, const Dataset& d, const std::vector<std::size_t>& starts, int steps,
                      NormalEquations* ne, ErrorSum* speedErrors) {
    const auto& st = model.structure();
    const int m = st.delays + 1, nc = st.numChannels();
    const Eigen::Index np = model.network().numWeights();
    std::vector<const std::vector<double>*> meas;
    for (Channel c : st.channels) meas.push_back(&d.channel(c));
    std::vector<double> y(static_cast<std::size_t>(nc * m)), u(static_cast<std::size_t>(m));
    Eigen::MatrixXd S, dY, dU, dW, dNext;
    const bool jac = ne && ne->wanted();
    double sse = 0.0;
    for (std::size_t s : starts) {
        for (int c = 0; c < nc; ++c)
            for (int i = 0; i < m; ++i) y[static_cast<std::size_t>(c * m + i)] = (*meas[static_cast<std::size_t>(c)])[s - static_cast<std::size_t>(i)];
        if (jac) S.setZero(nc * m, np);
        for (int j = 0; j < steps; ++j) {
            const std::size_t k = s + static_cast<std::size_t>(j);
            for (int i = 0; i < m; ++i) u[static_cast<std::size_t>(i)] = d.upssPu[k - static_cast<std::size_t>(i)];
            Eigen::VectorXd next;
            if (jac) {
                next = model.predictNext(y.data(), u.data(), dY, dU, &dW);
                dNext.noalias() = dW + dY * S;
            } else {
                next = model.predictNext(y.data(), u.data());
            }
            for (int c = 0; c < nc; ++c) {
                const double v = next[c];
                if (!std::isfinite(v) || std::abs(v) > 1e6) {
                    if (speedErrors) speedErrors->diverged = true;
                    return std::numeric_limits<double>::infinity();
                }
                const double norm = model.channelScales()[static_cast<std::size_t>(c)].halfRange();
                const double e = ((*meas[static_cast<std::size_t>(c)])[k + 1] - v) / norm;
                sse += e * e;
                if (jac) ne->add(dNext.row(c) / norm, e);
            }
            if (speedErrors) speedErrors->add(d.omegaPu[k + 1], next[0]);
            // Shift the histories: the prediction becomes the newest sample.
            for (int c = 0; c < nc; ++c) {
                for (int i = m - 1; i > 0; --i) {
                    y[static_cast<std::size_t>(c * m + i)] = y[static_cast<std::size_t>(c * m + i - 1)];
                    if (jac) S.row(c * m + i) = S.row(c * m + i - 1);
                }
                y[static_cast<std::size_t>(c * m)] = next[c];
                if (jac) S.row(c * m) = dNext.row(c);
            }
        }
    }
    return sse;
}

class FreeRunProblem : public LeastSquaresProblem {
public:
    FreeRunProblem(NarxIdentifier& model, const Dataset& d, std::vector<std::size_t> train, std::vector<std::size_t> validation,
                   int steps)
        : model_(model), d_(d), train_(std::move(train)), validation_(std::move(validation)), steps_(steps) {}
    Eigen::VectorXd parameters() const override { return model_.network().weights(); }
    void setParameters(const Eigen::VectorXd& p) override { model_.network().setWeights(p); }
    double residualCount() const override {
        return static_cast<double>(train_.size()) * steps_ * model_.structure().numChannels();
    }
    double evaluate(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) override {
        NormalEquations ne(jtj, jte, model_.network().numWeights());
        const double sse = freeRunWindows(model_, d_, train_, steps_, &ne, nullptr);
        if (std::isfinite(sse)) ne.finish();
        return sse;
    }
    double validationCost() override {
        if (validation_.empty()) return std::numeric_limits<double>::quiet_NaN();
        return freeRunWindows(model_, d_, validation_, steps_, nullptr, nullptr) /
               (static_cast<double>(validation_.size()) * steps_ * model_.structure().numChannels());
    }

private:
    NarxIdentifier& model_;
    const Dataset& d_;
    std::vector<std::size_t> train_, validation_;
    int steps_;
};

// The segments clipped to [first, last).
std::vector<Segment> within(const std::vector<Segment>& segments, std::size_t first, std::size_t last) {
    std::vector<Segment> out;
    for (const auto& s : segments) {
        const std::size_t a = std::max(s.first, first), b = std::min(s.last, last);
        if (b > a) out.push_back({a, b});
    }
    return out;
}


}  // namespace

PredictionError windowedFreeRunError(const NarxIdentifier& model, const Dataset& data, const std::vector<Segment>& segments,
                                     int steps, int stride) {
    if (steps < 1 || stride < 1) throw std::invalid_argument("free-run windows: steps and stride must be >= 1");
    ErrorSum e;
    freeRunWindows(model, data, windowStarts(segments, static_cast<std::size_t>(model.structure().delays), steps, stride), steps,
                   nullptr, &e);
    return e.result();
}

NarxIdentifier trainPlantModel(const Dataset& data, const PlantModelTrainingSettings& s, PlantModelTrainingReport& report,
                               const std::vector<Segment>& segmentsIn,
                               const std::function<void(const std::string&, const LmEpoch&)>& onEpoch) {
    return trainPlantModel(std::vector<Dataset>{data}, s, report,
                           std::vector<std::vector<Segment>>{segmentsIn.empty() ? std::vector<Segment>{{0, data.size()}} : segmentsIn},
                           onEpoch);
}

Dataset concatenate(const std::vector<Dataset>& records, const std::vector<std::vector<Segment>>& segments,
                    std::vector<Segment>& joined) {
    if (records.empty() || records.size() != segments.size()) throw std::invalid_argument("concatenate: one segment list per record");
    Dataset d;
    d.sampleTimeS = records.front().sampleTimeS;
    joined.clear();
    double t0 = 0.0;
    for (std::size_t r = 0; r < records.size(); ++r) {
        const Dataset& x = records[r];
        if (std::abs(x.sampleTimeS - d.sampleTimeS) > 1e-12 * d.sampleTimeS)
            throw std::invalid_argument("concatenate: the records' sample times differ");
        const std::size_t off = d.size();
        for (const auto& sg : segments[r]) joined.push_back({sg.first + off, sg.last + off});
        const bool pe = x.pePu.size() == x.size(), vt = x.vtPu.size() == x.size();
        for (std::size_t k = 0; k < x.size(); ++k) {
            d.timeS.push_back(t0 + static_cast<double>(k) * d.sampleTimeS);
            d.upssPu.push_back(x.upssPu[k]);
            d.omegaPu.push_back(x.omegaPu[k]);
            if (pe) d.pePu.push_back(x.pePu[k]);
            if (vt) d.vtPu.push_back(x.vtPu[k]);
        }
        t0 += static_cast<double>(x.size()) * d.sampleTimeS;
    }
    if (d.pePu.size() != d.size()) d.pePu.clear();
    if (d.vtPu.size() != d.size()) d.vtPu.clear();
    return d;
}

NarxIdentifier trainPlantModel(const std::vector<Dataset>& records, const PlantModelTrainingSettings& s,
                               PlantModelTrainingReport& report, const std::vector<std::vector<Segment>>& recordSegments,
                               const std::function<void(const std::string&, const LmEpoch&)>& onEpoch) {
    const auto t0 = std::chrono::steady_clock::now();
    s.structure.validate();
    if (!(s.trainFraction > 0.0) || !(s.validationFraction > 0.0) || s.trainFraction + s.validationFraction >= 1.0)
        throw std::invalid_argument("identifier training: the train and validation fractions must be > 0 and sum to < 1");
    if (s.restarts < 1) throw std::invalid_argument("identifier training: restarts must be >= 1");
    if (s.freeRun.windowSteps < 1 || s.freeRun.windowStride < 1)
        throw std::invalid_argument("identifier training: free-run window steps and stride must be >= 1");
    std::vector<Segment> all;
    const Dataset data = concatenate(records, recordSegments, all);
    const std::size_t delays = static_cast<std::size_t>(s.structure.delays);
    // Each record's blocks in time order: train, validation, test.
    std::vector<Segment> trainBlocks, valBlocks, testBlocks;
    {
        std::size_t off = 0;
        for (const auto& r : records) {
            const std::size_t n = r.size();
            const std::size_t nTrain = static_cast<std::size_t>(std::floor(s.trainFraction * static_cast<double>(n)));
            const std::size_t nVal = static_cast<std::size_t>(std::floor(s.validationFraction * static_cast<double>(n)));
            if (nVal < delays + 2 || n - nTrain - nVal < delays + 2)
                throw std::invalid_argument("identifier training: a record is too short");
            trainBlocks.push_back({off, off + nTrain});
            valBlocks.push_back({off + nTrain, off + nTrain + nVal});
            testBlocks.push_back({off + nTrain + nVal, off + n});
            off += n;
        }
    }
    auto clip = [&](const std::vector<Segment>& blocks) {
        std::vector<Segment> out;
        for (const auto& b : blocks) {
            const auto part = within(all, b.first, b.last);
            out.insert(out.end(), part.begin(), part.end());
        }
        return out;
    };
    // Normalisation from the training blocks only, so the test blocks are unseen.
    auto rangeOf = [&](const std::vector<double>& v, const std::string& what) {
        MinMax m{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
        for (const auto& b : trainBlocks)
            for (std::size_t k = b.first; k < b.last; ++k) {
                m.min = std::min(m.min, v[k]);
                m.max = std::max(m.max, v[k]);
            }
        if (!(m.max > m.min)) throw std::invalid_argument(what + " is constant in the training blocks: nothing to learn from");
        return m;
    };
    auto largestIncrement = [&](const std::vector<double>& v, const std::string& what) {
        double m = 0.0;
        for (const auto& b : trainBlocks)
            for (std::size_t k = b.first; k + 1 < b.last; ++k) m = std::max(m, std::abs(v[k + 1] - v[k]));
        if (!(m > 0.0)) throw std::invalid_argument(what + " does not change in the training blocks: nothing to learn from");
        return m;
    };
    std::vector<MinMax> scales;
    std::vector<double> increments;
    for (Channel c : s.structure.channels) {
        const std::vector<double>& v = data.channel(c);
        scales.push_back(rangeOf(v, toString(c)));
        if (s.structure.increments) increments.push_back(largestIncrement(v, toString(c)));
    }
    NarxIdentifier model(s.structure, data.sampleTimeS, scales, rangeOf(data.upssPu, "UPSS"), increments);

    const auto trainSeg = clip(trainBlocks), valSeg = clip(valBlocks), testSeg = clip(testBlocks);
    // One-step pairs whose regressor and target lie inside a segment.
    auto pairs = [&](const std::vector<Segment>& segs, Eigen::MatrixXd& x, Eigen::MatrixXd& t) {
        std::vector<Eigen::MatrixXd> xs, ts;
        Eigen::Index rows = 0;
        for (const auto& sg : segs) {
            if (sg.last < sg.first + delays + 2) continue;
            Eigen::MatrixXd a, b;
            model.trainingPairs(data, sg.first + delays, sg.last - 2, a, b);
            rows += a.rows();
            xs.push_back(std::move(a));
            ts.push_back(std::move(b));
        }
        x.resize(rows, model.structure().numInputs());
        t.resize(rows, model.structure().numChannels());
        Eigen::Index r = 0;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            x.middleRows(r, xs[i].rows()) = xs[i];
            t.middleRows(r, ts[i].rows()) = ts[i];
            r += xs[i].rows();
        }
    };
    Eigen::MatrixXd xt, tt, xv, tv;
    pairs(trainSeg, xt, tt);
    pairs(valSeg, xv, tv);
    if (xt.rows() < model.network().numWeights())
        throw std::invalid_argument("identifier training: " + std::to_string(xt.rows()) + " training samples for " +
                                    std::to_string(model.network().numWeights()) + " weights");
    const int L = s.freeRun.windowSteps;
    const auto trainStarts = windowStarts(trainSeg, delays, L, s.freeRun.windowStride);
    const auto valStarts = windowStarts(valSeg, delays, L, s.freeRun.windowStride);

    double best = std::numeric_limits<double>::infinity();
    Eigen::VectorXd bestWeights;
    for (int r = 0; r < s.restarts; ++r) {
        const std::uint64_t seed = s.seed + static_cast<std::uint64_t>(r);
        model.network().initialise(seed);
        SeriesParallelProblem sp(model, xt, tt, xv, tv);
        const LmResult lm1 = minimiseLevenbergMarquardt(sp, s.lm, [&](const LmEpoch& e) {
            if (onEpoch) onEpoch("series-parallel", e);
        });
        LmResult lm2;
        double before = std::numeric_limits<double>::quiet_NaN(), after = before;
        double score = lm1.validationMse;
        if (s.freeRun.enabled && !trainStarts.empty()) {
            FreeRunProblem fr(model, data, trainStarts, valStarts, L);
            before = fr.validationCost();
            if (std::isfinite(fr.evaluate(nullptr, nullptr))) {
                lm2 = minimiseLevenbergMarquardt(fr, s.freeRun.lm, [&](const LmEpoch& e) {
                    if (onEpoch) onEpoch("free run", e);
                });
            } else {
                lm2.stopReason = "the series-parallel model diverges on a training window: not refined";
            }
            after = fr.validationCost();
            score = after;
        }
        if (!(score >= best)) {  // NaN-safe: the first finite score wins
            best = score;
            bestWeights = model.network().weights();
            report.seriesParallel = lm1;
            report.freeRun = lm2;
            report.keptSeed = seed;
            report.freeRunValidationBefore = before;
            report.freeRunValidationAfter = after;
        }
    }
    if (bestWeights.size() == 0) throw std::runtime_error("identifier training: every restart diverged");
    model.network().setWeights(bestWeights);
    report.trainSamples = static_cast<std::size_t>(xt.rows());
    report.validationSamples = static_cast<std::size_t>(xv.rows());

    // The one-step speed residual spread on the validation block (the supervisor's yardstick).
    {
        std::vector<double> res;
        for (Eigen::Index r = 0; r < xv.rows(); ++r) {
            const Eigen::VectorXd o = model.network().forward(xv.row(r).transpose());
            res.push_back((tv(r, 0) - o[0]) * model.outputScale(0));
        }
        double mean = 0.0;
        for (double v : res) mean += v;
        mean /= std::max<double>(1.0, static_cast<double>(res.size()));
        double var = 0.0;
        for (double v : res) var += (v - mean) * (v - mean);
        model.residualSigmaPu = std::sqrt(var / std::max<double>(1.0, static_cast<double>(res.size()) - 1.0));
    }
    // Test block: one step ahead, and windowed free runs.
    {
        ErrorSum one;
        const std::vector<double> pred = model.oneStepPrediction(data);
        for (const auto& sg : testSeg)
            for (std::size_t k = sg.first + delays + 1; k < sg.last; ++k) one.add(data.omegaPu[k], pred[k]);
        report.oneStepTest = one.result();
        report.testSamples = one.count;
        report.windowedFreeRunTest = windowedFreeRunError(model, data, testSeg, L, s.freeRun.windowStride);
    }
    report.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return model;
}

PredictionError closedLoopFreeRunError(const NarxIdentifier& model, const Dataset& d, const LeadLagPssParams& cpssParams,
                                       const std::vector<Segment>& segments, std::vector<double>* freeRun) {
    const auto& st = model.structure();
    const std::size_t m = static_cast<std::size_t>(st.delays) + 1, nc = st.channels.size();
    std::vector<const std::vector<double>*> meas;
    for (Channel c : st.channels) meas.push_back(&d.channel(c));
    // The record's CPSS output and its excitation x = u - CPSS(w).
    LeadLagPss recorded(cpssParams, d.sampleTimeS);
    std::vector<double> cpssRec(d.size()), excitation(d.size());
    for (std::size_t k = 0; k < d.size(); ++k) {
        cpssRec[k] = recorded.step(d.omegaPu[k] - 1.0);
        excitation[k] = d.upssPu[k] - cpssRec[k];
    }
    if (freeRun) freeRun->assign(d.size(), std::numeric_limits<double>::quiet_NaN());
    ErrorSum e;
    std::vector<double> y(nc * m), u(m);
    for (const auto& sg : segments) {
        if (sg.last < sg.first + m + 1) continue;
        const std::size_t s = sg.first + m - 1;  // first sample with a full history
        LeadLagPss cpss(cpssParams, d.sampleTimeS);
        for (std::size_t k = 0; k < s; ++k) cpss.step(d.omegaPu[k] - 1.0);  // warm from the record
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t i = 0; i < m; ++i) y[c * m + i] = (*meas[c])[s - i];
        for (std::size_t i = 1; i < m; ++i) u[i] = d.upssPu[s - i];
        for (std::size_t k = s; k + 1 < sg.last; ++k) {
            u[0] = cpss.step(y[0] - 1.0) + excitation[k];
            const Eigen::VectorXd next = model.predictNext(y.data(), u.data());
            if (!next.allFinite() || next.cwiseAbs().maxCoeff() > 1e6) {
                e.diverged = true;
                return e.result();
            }
            e.add(d.omegaPu[k + 1], next[0]);
            if (freeRun) (*freeRun)[k + 1] = next[0];
            for (std::size_t c = 0; c < nc; ++c) {
                for (std::size_t i = m - 1; i > 0; --i) y[c * m + i] = y[c * m + i - 1];
                y[c * m] = next[static_cast<Eigen::Index>(c)];
            }
            for (std::size_t i = m - 1; i > 0; --i) u[i] = u[i - 1];
        }
    }
    return e.result();
}

std::vector<double> modelStepResponse(const NarxIdentifier& model, const std::vector<double>& rest, double du, int samples) {
    const auto& st = model.structure();
    const std::size_t m = static_cast<std::size_t>(st.delays) + 1, nc = st.channels.size();
    if (rest.size() != nc) throw std::invalid_argument("step response: one rest value per channel needed");
    std::vector<double> y(nc * m), u(m, 0.0);
    for (std::size_t c = 0; c < nc; ++c)
        for (std::size_t i = 0; i < m; ++i) y[c * m + i] = rest[c];
    // The response to the step, less the model's drift at rest (its own bias).
    std::vector<double> yRest = y, uRest = u, out;
    for (int j = 0; j < samples; ++j) {
        for (std::size_t i = m - 1; i > 0; --i) u[i] = u[i - 1];
        u[0] = du;
        const Eigen::VectorXd next = model.predictNext(y.data(), u.data());
        const Eigen::VectorXd nextRest = model.predictNext(yRest.data(), uRest.data());
        out.push_back(next[0] - nextRest[0]);
        for (std::size_t c = 0; c < nc; ++c) {
            for (std::size_t i = m - 1; i > 0; --i) {
                y[c * m + i] = y[c * m + i - 1];
                yRest[c * m + i] = yRest[c * m + i - 1];
            }
            y[c * m] = next[static_cast<Eigen::Index>(c)];
            yRest[c * m] = nextRest[static_cast<Eigen::Index>(c)];
        }
    }
    return out;
}

}  // namespace stabnet::stabilizers::ann
