// The neural PSS's numerics: analytic gradients against finite differences,
// Levenberg-Marquardt on a known NARX system, reproducibility, model files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "stabilizers/ann/dense_network.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/ann/neural_controller.h"

using namespace stabnet::stabilizers::ann;

namespace {

Eigen::VectorXd randomVector(int n, std::uint64_t seed, double scale = 1.0) {
    SeededUniform r(seed);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = r.next(-scale, scale);
    return v;
}

// Relative error of an analytic derivative against a central difference,
// with a floor so that derivatives near zero are judged absolutely.
double relativeError(double analytic, double numeric) {
    return std::abs(analytic - numeric) / std::max({std::abs(analytic), std::abs(numeric), 1e-3});
}

// A known nonlinear NARX system: y(k+1) = 0.6 y - 0.2 y(k-1) + 0.5 tanh(u) + 0.1 u(k-1) y.
Dataset knownNarxRecord(std::size_t n, std::uint64_t seed) {
    MultisineSpec spec;
    spec.bandLow = 0.01;
    spec.bandHigh = 0.5;
    spec.sinusoids = 40;
    spec.levelMinPu = -1.5;
    spec.levelMaxPu = 1.5;
    spec.seed = seed;
    const auto u = multisine(n, 1.0, spec).values;
    Dataset d;
    d.sampleTimeS = 1.0;
    d.timeS.resize(n);
    d.upssPu = u;
    d.omegaPu.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) d.timeS[k] = static_cast<double>(k);
    for (std::size_t k = 1; k + 1 < n; ++k)
        d.omegaPu[k + 1] = 0.6 * d.omegaPu[k] - 0.2 * d.omegaPu[k - 1] + 0.5 * std::tanh(u[k]) + 0.1 * u[k - 1] * d.omegaPu[k];
    return d;
}

}  // namespace

TEST(DenseNetwork, WeightAndInputJacobiansMatchFiniteDifferences) {
    for (auto output : {OutputActivation::Linear, OutputActivation::Tanh}) {
        DenseNetwork net({4, 7, 5, 2}, output);
        net.initialise(3);
        const Eigen::VectorXd x = randomVector(4, 11, 0.9);
        const Eigen::MatrixXd jw = net.jacobianWrtWeights(x);
        const Eigen::MatrixXd jx = net.jacobianWrtInputs(x);
        const double eps = 1e-6;
        double worst = 0.0;
        const Eigen::VectorXd w0 = net.weights();
        for (int i = 0; i < net.numWeights(); ++i) {
            Eigen::VectorXd w = w0;
            w[i] += eps;
            net.setWeights(w);
            const Eigen::VectorXd yp = net.forward(x);
            w[i] -= 2 * eps;
            net.setWeights(w);
            const Eigen::VectorXd ym = net.forward(x);
            for (int o = 0; o < 2; ++o) worst = std::max(worst, relativeError(jw(o, i), (yp[o] - ym[o]) / (2 * eps)));
        }
        net.setWeights(w0);
        for (int i = 0; i < 4; ++i) {
            Eigen::VectorXd xp = x, xm = x;
            xp[i] += eps;
            xm[i] -= eps;
            const Eigen::VectorXd d = (net.forward(xp) - net.forward(xm)) / (2 * eps);
            for (int o = 0; o < 2; ++o) worst = std::max(worst, relativeError(jx(o, i), d[o]));
        }
        EXPECT_LT(worst, 1e-6) << toString(output);
    }
}

TEST(DenseNetwork, BatchedJacobianEqualsThePerSampleOne) {
    DenseNetwork net({3, 6, 1}, OutputActivation::Linear);
    net.initialise(5);
    Eigen::MatrixXd samples(9, 3);
    for (int r = 0; r < 9; ++r) samples.row(r) = randomVector(3, 100 + static_cast<std::uint64_t>(r)).transpose();
    Eigen::VectorXd y;
    Eigen::MatrixXd jac;
    net.forwardBatch(samples, y, &jac);
    for (int r = 0; r < 9; ++r) {
        const Eigen::VectorXd x = samples.row(r).transpose();
        EXPECT_NEAR(y[r], net.forward(x)[0], 1e-14);
        EXPECT_LT((jac.row(r) - net.jacobianWrtWeights(x).row(0)).cwiseAbs().maxCoeff(), 1e-14);
    }
}

TEST(DenseNetwork, RejectsWrongSizesAndNonFiniteWeights) {
    DenseNetwork net({2, 3, 1}, OutputActivation::Linear);
    EXPECT_THROW(net.setWeights(Eigen::VectorXd::Zero(3)), std::invalid_argument);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(net.numWeights());
    w[2] = std::nan("");
    EXPECT_THROW(net.setWeights(w), std::invalid_argument);
    EXPECT_THROW(net.forward(Eigen::VectorXd::Zero(3)), std::invalid_argument);
    EXPECT_THROW(DenseNetwork({2}, OutputActivation::Linear), std::invalid_argument);
}

TEST(NarxIdentifier, GradientThroughTheNormalisationMatchesFiniteDifferences) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.98, 1.02}, MinMax{-0.1, 0.1});
    id.network().initialise(9);
    double w[3] = {1.004, 1.001, 0.998}, u[3] = {0.03, -0.02, 0.05};
    Eigen::VectorXd dW, dU;
    id.predictWithGradient(w, u, dW, dU);
    double worst = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double eps = 1e-7;
        double wp[3] = {w[0], w[1], w[2]}, wm[3] = {w[0], w[1], w[2]};
        wp[i] += eps;
        wm[i] -= eps;
        worst = std::max(worst, relativeError(dW[i], (id.predict(wp, u) - id.predict(wm, u)) / (2 * eps)));
        double up[3] = {u[0], u[1], u[2]}, um[3] = {u[0], u[1], u[2]};
        up[i] += eps;
        um[i] -= eps;
        worst = std::max(worst, relativeError(dU[i], (id.predict(w, up) - id.predict(w, um)) / (2 * eps)));
    }
    EXPECT_LT(worst, 1e-6);
}

namespace {
// dJ/dtheta of the controller's training cost against central differences.
double trainerGradientError(int horizon, double effort) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.98, 1.02}, MinMax{-0.1, 0.1});
    id.network().initialise(21);
    NeuralController nc({2, 2, 10}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(22);
    ControllerTrainingSettings s;
    s.horizon = horizon;
    s.effortWeight = effort;
    ControllerTrainer trainer(id, nc, s);
    SignalHistory h(trainer.historyLength());
    h.reset(1.0, 0.0);
    for (double w : {1.003, 1.006, 1.004}) h.pushOmega(w);
    for (double u : {0.02, -0.03}) h.pushUpss(u);
    Eigen::VectorXd g;
    trainer.cost(h, &g);
    const Eigen::VectorXd theta = nc.network().weights();
    double worst = 0.0;
    auto costAt = [&](int i, double delta) {
        Eigen::VectorXd t = theta;
        t[i] += delta;
        nc.network().setWeights(t);
        return trainer.cost(h, nullptr);
    };
    for (int i = 0; i < theta.size(); ++i) {
        // Fourth-order central difference: truncation far below the 1e-6 bar.
        const double e = 1e-4 * std::max(1.0, std::abs(theta[i]));
        const double fd = (8.0 * (costAt(i, e) - costAt(i, -e)) - (costAt(i, 2 * e) - costAt(i, -2 * e))) / (12.0 * e);
        worst = std::max(worst, relativeError(g[i], fd));
    }
    nc.network().setWeights(theta);
    return worst;
}
}  // namespace

TEST(ControllerTrainer, OneStepGradientThroughTheIdentifierMatchesFiniteDifferences) {
    EXPECT_LT(trainerGradientError(1, 0.0), 1e-6);
}

TEST(ControllerTrainer, NStepUnrolledGradientMatchesFiniteDifferences) {
    EXPECT_LT(trainerGradientError(8, 0.0), 1e-6);
    EXPECT_LT(trainerGradientError(8, 0.3), 1e-6);  // with the control-effort term
}

TEST(LevenbergMarquardt, FitsAKnownNonlinearNarxSystemOnHeldOutData) {
    const Dataset d = knownNarxRecord(3000, 4);
    IdentifierTrainingSettings s;
    s.structure = {2, 10};
    s.seed = 1;
    IdentifierTrainingReport rep;
    const NarxIdentifier id = trainIdentifier(d, s, rep);
    EXPECT_LT(rep.oneStepTest.nrmse, 0.01) << rep.lm.stopReason;
    // A record the network never saw, other phases.
    const auto fresh = id.oneStepError(knownNarxRecord(2000, 99));
    EXPECT_LT(fresh.nrmse, 0.01);
    EXPECT_LT(id.freeRunError(knownNarxRecord(2000, 99)).nrmse, 0.05);
    EXPECT_GT(rep.lm.epochs, 1);
}

TEST(LevenbergMarquardt, TheSameSeedGivesBitIdenticalWeights) {
    const Dataset d = knownNarxRecord(1500, 4);
    IdentifierTrainingSettings s;
    s.lm.maxEpochs = 40;
    IdentifierTrainingReport r1, r2, r3;
    const auto a = trainIdentifier(d, s, r1);
    const auto b = trainIdentifier(d, s, r2);
    s.seed = 2;
    const auto c = trainIdentifier(d, s, r3);
    EXPECT_TRUE((a.network().weights().array() == b.network().weights().array()).all());
    EXPECT_FALSE((a.network().weights().array() == c.network().weights().array()).all());
}

TEST(LevenbergMarquardt, StopsOnEachOfItsRules) {
    const Dataset d = knownNarxRecord(1500, 4);
    IdentifierTrainingSettings s;
    IdentifierTrainingReport rep;
    s.lm.maxEpochs = 3;
    trainIdentifier(d, s, rep);
    EXPECT_EQ(rep.lm.stopReason, "maximum epochs reached");
    s.lm.maxEpochs = 1000;
    s.lm.minGradient = 1e3;
    trainIdentifier(d, s, rep);
    EXPECT_EQ(rep.lm.stopReason, "minimum gradient reached");
    s.lm.minGradient = 1e-7;
    s.lm.goalMse = 1.0;
    trainIdentifier(d, s, rep);
    EXPECT_EQ(rep.lm.stopReason, "performance goal met");
    s.lm.goalMse = 0.0;
    s.lm.mu = 2e10;  // above mu_max: no step can be tried
    trainIdentifier(d, s, rep);
    EXPECT_EQ(rep.lm.stopReason, "maximum mu reached");
    s.lm.mu = 1e-3;
    s.lm.maxEpochs = 1000;
    s.lm.maxValidationFailures = 1;
    trainIdentifier(d, s, rep);
    EXPECT_EQ(rep.lm.stopReason.rfind("validation stop", 0), 0u) << rep.lm.stopReason;
}

TEST(ModelFile, IdentifierAndControllerRoundTripBitForBit) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.05, 0.05});
    id.network().initialise(31);
    id.residualSigmaPu = 1.25e-6;
    const auto back = identifierFromJson(nlohmann::json::parse(toJson(id).dump()), "test");
    EXPECT_TRUE((back.network().weights().array() == id.network().weights().array()).all());
    EXPECT_EQ(back.omegaScale().min, 0.99);
    EXPECT_EQ(back.residualSigmaPu, 1.25e-6);
    NeuralController nc({3, 2, 10}, 0.01, 0.02, -0.1, 0.1);
    nc.network().initialise(32);
    const auto nc2 = controllerFromJson(nlohmann::json::parse(toJson(nc).dump()), "test");
    EXPECT_TRUE((nc2.network().weights().array() == nc.network().weights().array()).all());
    EXPECT_EQ(nc2.structure().speedDelays, 3);
    EXPECT_EQ(nc2.dwScalePu(), 0.02);
}

TEST(ModelFile, BadModelsAreRejectedWithTheFieldAndTheReason) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.05, 0.05});
    id.network().initialise(31);
    const nlohmann::json good = toJson(id);
    struct Case {
        std::function<void(nlohmann::json&)> corrupt;
        std::string expected;
    };
    const std::vector<Case> cases = {
        {[](auto& j) { j["format"] = "onnx"; }, "format"},
        {[](auto& j) { j["version"] = kModelVersionLatest + 1; }, "version " + std::to_string(kModelVersionLatest + 1) + " is not supported"},
        {[](auto& j) { j["role"] = "controller"; }, "role"},
        {[](auto& j) { j["identifier"].erase("delays"); }, "identifier.delays: missing"},
        {[](auto& j) { j["identifier"]["delays"] = -1; }, "identifier.delays: must be in 0..50"},
        {[](auto& j) { j["identifier"]["normalisation"]["omega_pu"]["max"] = 0.5; }, "omega_pu: min must be < max"},
        {[](auto& j) { j["network"]["weights"].erase(0); }, "network.weights: has 80 values, the layers need 81"},
        {[](auto& j) { j["network"]["weights"][5] = "nan"; }, "network.weights: value 5 is not a number"},
        {[](auto& j) { j["network"]["layers"] = {6, 12, 1}; }, "network.layers"},
        {[](auto& j) { j["network"]["output_activation"] = "relu"; }, "output_activation"},
        {[](auto& j) { j["identifier"]["sample_time_s"] = 0; }, "sample_time_s: must be > 0"},
    };
    for (const auto& c : cases) {
        nlohmann::json j = good;
        c.corrupt(j);
        try {
            identifierFromJson(j, "bad.json");
            ADD_FAILURE() << "accepted: " << c.expected;
        } catch (const ModelFileError& e) {
            EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(loadIdentifier("/nonexistent/identifier.json"), ModelFileError);
}

TEST(ModelFile, ATruncatedOrEmptyFileIsRefusedNamingItAsNotValidJson) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.05, 0.05});
    id.network().initialise(31);
    const std::string text = toJson(id).dump(1);
    const auto path = std::filesystem::temp_directory_path() / ("stabnet_truncated_" + std::to_string(::getpid()) + ".json");
    for (const std::size_t keep : {std::size_t{0}, text.size() / 2, text.size() - 2}) {
        std::ofstream(path) << text.substr(0, keep);
        try {
            loadIdentifier(path.string());
            ADD_FAILURE() << "accepted the first " << keep << " of " << text.size() << " characters";
        } catch (const ModelFileError& e) {
            EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": not valid JSON", 0), 0u) << e.what();
        }
    }
    std::filesystem::remove(path);
}
