// The neural PSS trained over a horizon: free-run identifier training,
// imitation of a lead-lag, the horizon cost's gradient, the keep-if-better
// rule and the sample-and-hold of a stabilizer with its own sample time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/ann/free_run_training.h"
#include "stabilizers/ann/horizon_training.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/registry.h"

namespace stabnet::stabilizers::ann {
namespace {

// A known nonlinear NARX system driven by a seeded random staircase:
//   e = y - 1:  e(k+1) = 1.6 e(k) - 0.68 e(k-1) + 0.002 tanh(3 u(k)) + 2 e(k)^2.
Dataset knownNarxRecord(std::size_t n, std::uint64_t seed) {
    Dataset d;
    d.sampleTimeS = 0.04;
    SeededUniform r(seed);
    double y1 = 1.0, y0 = 1.0, u = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        if (k % 8 == 0) u = r.next(-0.1, 0.1);
        d.timeS.push_back(static_cast<double>(k) * d.sampleTimeS);
        d.omegaPu.push_back(y0);
        d.upssPu.push_back(u);
        const double e = y0 - 1.0, e1 = y1 - 1.0;
        const double next = 1.0 + 1.6 * e - 0.68 * e1 + 0.002 * std::tanh(3.0 * u) + 2.0 * e * e;
        y1 = y0;
        y0 = next;
    }
    return d;
}

TEST(FreeRunTraining, LowersTheFreeRunErrorOnAKnownNonlinearSystem) {
    const Dataset d = knownNarxRecord(4000, 7);
    PlantModelTrainingSettings s;
    s.structure.channels = {Channel::Omega};
    s.structure.increments = true;
    s.structure.delays = 2;
    s.structure.hiddenNeurons = 8;
    s.lm.maxEpochs = 100;
    s.freeRun.windowSteps = 30;
    s.freeRun.windowStride = 15;
    s.freeRun.lm.maxEpochs = 30;
    PlantModelTrainingReport withFree;
    const NarxIdentifier m = trainPlantModel(d, s, withFree);
    s.freeRun.enabled = false;
    PlantModelTrainingReport without;
    const NarxIdentifier m0 = trainPlantModel(d, s, without);
    // Held out: a record from another seed, free run over its whole length.
    const Dataset test = knownNarxRecord(1500, 99);
    const PredictionError e = m.freeRunError(test);
    const PredictionError e0 = m0.freeRunError(test);
    EXPECT_LT(e.nrmse, 0.05) << "free-run NRMSE on the held-out record";
    EXPECT_LE(e.nrmse, e0.nrmse) << "the free-run refinement must not make the free run worse";
    // The refinement must do something: a lower free-run cost on the validation windows.
    EXPECT_LT(withFree.freeRunValidationAfter, withFree.freeRunValidationBefore);
    EXPECT_GT(withFree.freeRun.epochs, 0);
}

TEST(FreeRunTraining, SegmentsSkipTheSamplesOfEachEvent) {
    const auto s = segmentsBetweenEvents(100, 0.0, 0.1, {2.0, 2.5}, 1);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].first, 0u);
    EXPECT_EQ(s[0].last, 20u);
    EXPECT_EQ(s[1].first, 21u);
    EXPECT_EQ(s[1].last, 25u);
    EXPECT_EQ(s[2].first, 26u);
    EXPECT_EQ(s[2].last, 100u);
}

control::LeadLagPssParams kundurCpss() {
    control::LeadLagPssParams p;
    p.gain = 9.5;
    p.tWashoutS = 1.4;
    p.t1S = 0.154;
    p.t2S = 0.033;
    p.t3S = p.t4S = 0.0;
    p.vsMaxPu = 0.1;
    p.vsMinPu = -0.1;
    return p;
}

TEST(Imitation, ReproducesALeadLagWithinTwoPercent) {
    // Speed records that move like a damped swing plus noise.
    Dataset d;
    d.sampleTimeS = 0.04;
    SeededUniform r(3);
    for (std::size_t k = 0; k < 3000; ++k) {
        const double t = static_cast<double>(k) * d.sampleTimeS;
        double w = 0.0;
        for (int j = 1; j <= 12; ++j) w += 0.0004 * std::sin(2.0 * M_PI * 0.25 * j * t + 0.7 * j * j);
        d.timeS.push_back(t);
        d.omegaPu.push_back(1.0 + w + 1e-5 * r.next(-1, 1));
        d.upssPu.push_back(0.0);
    }
    NeuralController nc(ControllerStructure{}, 0.04, 0.01, -0.1, 0.1);
    nc.network().initialise(1);
    LmSettings lm;
    lm.maxEpochs = 200;
    const ImitationReport rep = imitateLeadLag(nc, {d}, kundurCpss(), lm);
    EXPECT_LT(rep.heldOutNrmse, 0.02) << "u NRMSE, controller on its own past outputs, held-out 15 %";
}

// A small identifier and controller with seeded weights for the gradient test.
struct SmallLoop {
    NarxIdentifier model;
    NeuralController nc;
    HorizonRecord record;
};

// powerDelays >= 0: the controller also takes the electrical power through
// a 2 s washout, xp(k..k-powerDelays).
SmallLoop smallLoop(double speedWashoutS = 0.0, int powerDelays = -1) {
    NarxStructure st;
    st.channels = {Channel::Omega, Channel::Pe};
    st.increments = true;
    st.delays = 2;
    st.hiddenNeurons = 5;
    SmallLoop l{NarxIdentifier(st, 0.04, {MinMax{0.99, 1.01}, MinMax{0.5, 1.3}}, MinMax{-0.1, 0.1}, {1e-3, 0.05}),
                NeuralController(ControllerStructure{2, 2, 5, speedWashoutS, powerDelays, 2.0, 0.1}, 0.04, 0.01, -0.1, 0.1), {}};
    l.model.network().initialise(11);
    l.nc.network().initialise(12);
    Dataset& d = l.record.data;
    d.sampleTimeS = 0.04;
    for (std::size_t k = 0; k < 60; ++k) {
        const double t = static_cast<double>(k) * 0.04;
        d.timeS.push_back(t);
        d.omegaPu.push_back(1.0 + 0.004 * std::exp(-0.3 * t) * std::sin(8.0 * t));
        d.pePu.push_back(0.9 + 0.2 * std::exp(-0.3 * t) * std::cos(8.0 * t));
        d.upssPu.push_back(0.02 * std::sin(8.0 * t + 1.0));
    }
    l.record.segments = {{0, 60}};
    return l;
}

class HorizonGradient : public ::testing::TestWithParam<double> {};

// Without a speed washout (the controller on dw) and with one (the gradient
// then also runs through the washout's recursion on the predicted speed).
TEST_P(HorizonGradient, MatchesFiniteDifferences) {
    SmallLoop l = smallLoop(GetParam());
    HorizonSettings s;
    s.horizon = 12;
    s.discount = 0.95;
    s.effortWeight = 0.1;
    s.startStride = 7;
    s.trustRatio = 1e9;  // every start: this is a test of the derivative
    HorizonTrainer t(l.model, l.nc, s, {l.record});
    ASSERT_GT(t.starts(), 3u);
    Eigen::MatrixXd jtj;
    Eigen::VectorXd jte;
    t.cost(&jtj, &jte);
    const Eigen::VectorXd grad = -2.0 * jte;  // d(sum e^2)/dtheta with e = target - model, J = d model/d theta
    const Eigen::VectorXd w0 = l.nc.network().weights();
    Eigen::VectorXd fdGrad(w0.size());
    for (Eigen::Index i = 0; i < w0.size(); ++i) {
        const double hstep = 1e-6 * std::max(1.0, std::abs(w0[i]));
        Eigen::VectorXd w = w0;
        w[i] += hstep;
        l.nc.network().setWeights(w);
        const double up = t.cost(nullptr, nullptr);
        w[i] = w0[i] - hstep;
        l.nc.network().setWeights(w);
        const double down = t.cost(nullptr, nullptr);
        l.nc.network().setWeights(w0);
        fdGrad[i] = (up - down) / (2.0 * hstep);
    }
    EXPECT_LT((fdGrad - grad).norm() / grad.norm(), 1e-6) << "relative error of the horizon cost's gradient";
    // J'J and J'e are those of the residuals' Jacobian by finite differences
    // (J = d model / d weights = -d e / d weights). A J'J with the residual
    // weights applied once instead of squared passes the gradient check above
    // and steers Levenberg-Marquardt wrongly: Eigen 3.4.0's rankUpdate(v * a)
    // adds a v v'.
    std::vector<double> e0;
    t.cost(nullptr, nullptr, &e0);
    Eigen::MatrixXd fdJ(static_cast<Eigen::Index>(e0.size()), w0.size());
    for (Eigen::Index i = 0; i < w0.size(); ++i) {
        const double hstep = 1e-6 * std::max(1.0, std::abs(w0[i]));
        std::vector<double> up, down;
        Eigen::VectorXd w = w0;
        w[i] += hstep;
        l.nc.network().setWeights(w);
        t.cost(nullptr, nullptr, &up);
        w[i] = w0[i] - hstep;
        l.nc.network().setWeights(w);
        t.cost(nullptr, nullptr, &down);
        l.nc.network().setWeights(w0);
        ASSERT_EQ(up.size(), e0.size());
        for (std::size_t k = 0; k < e0.size(); ++k) fdJ(static_cast<Eigen::Index>(k), i) = -(up[k] - down[k]) / (2.0 * hstep);
    }
    const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(e0.data(), static_cast<Eigen::Index>(e0.size()));
    EXPECT_LT((fdJ.transpose() * fdJ - jtj).norm() / jtj.norm(), 1e-6) << "relative error of J'J";
    EXPECT_LT((fdJ.transpose() * e - jte).norm() / jte.norm(), 1e-6) << "relative error of J'e";
}
INSTANTIATE_TEST_SUITE_P(SpeedWashout, HorizonGradient, ::testing::Values(0.0, 1.4, 0.1));

// A plant that is the identifier itself, in closed loop with the controller
// from the small loop's first samples: the record the plant_trajectory
// gradient reads, and the trajectory whose derivative it must be.
Dataset closedLoopOfTheModel(const SmallLoop& l, std::size_t samples) {
    const int H = 3;  // max(n + 1, m + 1, p + 1) of the small loop
    const Dataset& r = l.record.data;
    Dataset d;
    d.sampleTimeS = r.sampleTimeS;
    for (std::size_t k = 0; k < samples; ++k) d.timeS.push_back(r.timeS[k]);
    for (std::size_t k = 0; k <= static_cast<std::size_t>(H); ++k) {
        d.omegaPu.push_back(r.omegaPu[k]);
        d.pePu.push_back(r.pePu[k]);
    }
    for (std::size_t k = 0; k < static_cast<std::size_t>(H); ++k) d.upssPu.push_back(r.upssPu[k]);
    for (std::size_t k = static_cast<std::size_t>(H); k + 1 < samples; ++k) {
        const std::vector<double> x = l.nc.speedInputs(d.omegaPu);
        const std::vector<double> xp = l.nc.powerInputs(d.pePu);  // empty without a power input
        const double dw[3] = {x[k], x[k - 1], x[k - 2]};
        const double past[2] = {d.upssPu[k - 1], d.upssPu[k - 2]};
        double power[3] = {0.0, 0.0, 0.0};
        for (int j = 0; j < l.nc.structure().numPowerInputs(); ++j) power[j] = xp[k - static_cast<std::size_t>(j)];
        d.upssPu.push_back(l.nc.output(dw, past, l.nc.structure().hasPowerInput() ? power : nullptr));
        const double y[6] = {d.omegaPu[k], d.omegaPu[k - 1], d.omegaPu[k - 2], d.pePu[k], d.pePu[k - 1], d.pePu[k - 2]};
        const double u[3] = {d.upssPu[k], d.upssPu[k - 1], d.upssPu[k - 2]};
        const Eigen::VectorXd next = l.model.predictNext(y, u);
        d.omegaPu.push_back(next[0]);
        d.pePu.push_back(next[1]);
    }
    d.upssPu.push_back(d.upssPu.back());
    return d;
}

// The record of the model's own closed loop (60 samples), its ITAE from 0.1 s.
HorizonRecord modelTrajectory(const SmallLoop& l) {
    HorizonRecord rec;
    rec.data = closedLoopOfTheModel(l, 60);
    rec.segments = {{0, 60}};
    rec.itaeFromS = 0.1;
    return rec;
}

// {speed washout (s), power delays (-1: no power input)}
class TrajectoryGradient : public ::testing::TestWithParam<std::pair<double, int>> {};

// On a plant that is the identifier, the gradient along the recorded
// trajectory is the exact derivative of the trajectory's ITAE surrogate
// (weights fixed at the record): finite differences of the closed loop run
// again from the same first samples with perturbed controller weights. With
// a power input, the derivative runs also through the identifier's power
// channel and the power's washout.
TEST_P(TrajectoryGradient, IsTheDerivativeOfTheRecordedTrajectoryOnAPlantThatIsTheModel) {
    SmallLoop l = smallLoop(GetParam().first, GetParam().second);
    HorizonSettings s;
    s.gradient = HorizonSettings::Gradient::PlantTrajectory;
    const HorizonRecord rec = modelTrajectory(l);
    const Dataset base = rec.data;
    HorizonTrainer t(l.model, l.nc, s, {rec});
    Eigen::MatrixXd jtj;
    Eigen::VectorXd jte;
    const double cost = t.trajectoryCost(&jtj, &jte);
    // The surrogate at the record is its ITAE (|dw| above the floor here).
    double itae = 0.0;
    std::vector<double> weight(60, 0.0);
    for (std::size_t k = 4; k < 60; ++k) {
        const double tk = base.timeS[k] - rec.itaeFromS, dw = base.omegaPu[k] - 1.0;
        if (tk <= 0.0) continue;
        ASSERT_GT(std::abs(dw), s.itaeFloorPu);
        weight[k] = tk * base.sampleTimeS / std::abs(dw);
        itae += tk * std::abs(dw) * base.sampleTimeS;
    }
    EXPECT_NEAR(cost, itae, 1e-12 * itae);
    const Eigen::VectorXd grad = -2.0 * jte;
    const Eigen::VectorXd w0 = l.nc.network().weights();
    auto surrogate = [&](const Eigen::VectorXd& w) {
        l.nc.network().setWeights(w);
        const Dataset d = closedLoopOfTheModel(l, 60);
        l.nc.network().setWeights(w0);
        double sum = 0.0;
        for (std::size_t k = 4; k < 60; ++k) sum += weight[k] * (d.omegaPu[k] - 1.0) * (d.omegaPu[k] - 1.0);
        return sum;
    };
    EXPECT_NEAR(surrogate(w0), cost, 1e-12 * cost) << "the model's closed loop reproduces its record";
    Eigen::VectorXd fdGrad(w0.size());
    for (Eigen::Index i = 0; i < w0.size(); ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(w0[i]));
        Eigen::VectorXd up = w0, down = w0;
        up[i] += h;
        down[i] -= h;
        fdGrad[i] = (surrogate(up) - surrogate(down)) / (2.0 * h);
    }
    ASSERT_GT(grad.norm(), 0.0);
    EXPECT_LT((fdGrad - grad).norm() / grad.norm(), 1e-6) << "relative error of the gradient along the trajectory";
    // And J'J is that of the trajectory's Jacobian d (sqrt(w) dw) / d weights.
    Eigen::MatrixXd fdJ = Eigen::MatrixXd::Zero(60, w0.size());
    for (Eigen::Index i = 0; i < w0.size(); ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(w0[i]));
        Eigen::VectorXd up = w0, down = w0;
        up[i] += h;
        down[i] -= h;
        l.nc.network().setWeights(up);
        const Dataset du = closedLoopOfTheModel(l, 60);
        l.nc.network().setWeights(down);
        const Dataset dd = closedLoopOfTheModel(l, 60);
        l.nc.network().setWeights(w0);
        for (std::size_t k = 4; k < 60; ++k)
            fdJ(static_cast<Eigen::Index>(k), i) = std::sqrt(weight[k]) * (du.omegaPu[k] - dd.omegaPu[k]) / (2.0 * h);
    }
    EXPECT_LT((fdJ.transpose() * fdJ - jtj).norm() / jtj.norm(), 1e-6) << "relative error of J'J along the trajectory";
}
INSTANTIATE_TEST_SUITE_P(SpeedWashoutAndPowerInput, TrajectoryGradient,
                         ::testing::Values(std::make_pair(0.0, -1), std::make_pair(1.4, -1), std::make_pair(1.4, 0),
                                           std::make_pair(1.4, 2), std::make_pair(0.0, 2)));

// A power input makes a difference to the derivative (else the test above
// would not see the power path at all): the same weights on the speed and
// past outputs, the power's weights zero, give the speed-only controller's
// J'e; non-zero power weights do not.
TEST(TrajectoryGradient, ThePowerPathIsInTheDerivative) {
    SmallLoop speedOnly = smallLoop(1.4), withPower = smallLoop(1.4, 2);
    // Copy the speed-only network's weights into the power one, its power inputs' weights 0.
    const DenseNetwork& a = speedOnly.nc.network();
    DenseNetwork& b = withPower.nc.network();
    Eigen::VectorXd w = b.weights();
    ASSERT_EQ(w.size(), a.weights().size() + 3 * 5);  // 3 more inputs to 5 hidden neurons
    // Layout: each layer's weight matrix (outputs x inputs, column-major) then its biases.
    const int inA = 5, inB = 8, hidden = 5;
    Eigen::Index ia = 0, ib = 0;
    for (int col = 0; col < inB; ++col)
        for (int row = 0; row < hidden; ++row, ++ib)
            w[ib] = col < inA ? a.weights()[ia++] : 0.0;
    for (Eigen::Index i = ia; i < a.weights().size(); ++i) w[ib++] = a.weights()[i];
    b.setWeights(w);
    HorizonSettings s;
    s.gradient = HorizonSettings::Gradient::PlantTrajectory;
    const HorizonRecord rec = modelTrajectory(speedOnly);
    // The two controllers give the same output on the record.
    const Dataset again = closedLoopOfTheModel(withPower, 60);
    for (std::size_t k = 0; k < 60; ++k) ASSERT_NEAR(again.upssPu[k], rec.data.upssPu[k], 1e-15) << "the weight layout assumed above";
    Eigen::MatrixXd jtjA, jtjB;
    Eigen::VectorXd jteA, jteB;
    HorizonTrainer(speedOnly.model, speedOnly.nc, s, {rec}).trajectoryCost(&jtjA, &jteA);
    HorizonTrainer(withPower.model, withPower.nc, s, {rec}).trajectoryCost(&jtjB, &jteB);
    // The speed and output weights' entries agree; the power weights' are not zero.
    Eigen::VectorXd shared(jteA.size());
    Eigen::Index ja = 0;
    double powerPart = 0.0;
    ib = 0;
    for (int col = 0; col < inB; ++col)
        for (int row = 0; row < hidden; ++row, ++ib) {
            if (col < inA) shared[ja++] = jteB[ib];
            else powerPart = std::max(powerPart, std::abs(jteB[ib]));
        }
    for (; ib < jteB.size(); ++ib) shared[ja++] = jteB[ib];
    EXPECT_LT((shared - jteA).norm(), 1e-9 * jteA.norm());
    EXPECT_GT(powerPart, 1e-6 * jteA.norm());
}

// A sensitivity window restarts the sensitivities every W samples: the same
// cost, J'J and J'e as the record cut into segments at the window starts
// (each with the networks' history before it), where they restart anyway. A
// window longer than the segment changes nothing; one that restarts changes
// the derivative (else this test would not see the window at all).
TEST(TrajectoryGradient, AWindowIsTheRecordCutIntoSegmentsAtItsStarts) {
    SmallLoop l = smallLoop(1.4);
    HorizonSettings s;
    s.gradient = HorizonSettings::Gradient::PlantTrajectory;
    HorizonRecord whole;
    whole.data = closedLoopOfTheModel(l, 60);
    whole.segments = {{0, 60}};
    whole.itaeFromS = 0.1;
    auto derivative = [&](const HorizonSettings& settings, const HorizonRecord& rec) {
        HorizonTrainer t(l.model, l.nc, settings, {rec});
        Eigen::MatrixXd jtj;
        Eigen::VectorXd jte;
        const double cost = t.trajectoryCost(&jtj, &jte);
        return std::make_tuple(cost, jtj, jte);
    };
    const auto [cost0, jtj0, jte0] = derivative(s, whole);
    const std::size_t H = 3, W = 10;  // the small loop's history; the window
    HorizonSettings windowed = s;
    windowed.trajectoryWindow = static_cast<int>(W);
    const auto [costW, jtjW, jteW] = derivative(windowed, whole);
    HorizonRecord cut = whole;
    cut.segments.clear();
    for (std::size_t start = H; start + 1 < 60; start += W) cut.segments.push_back({start - H, std::min<std::size_t>(start + W + 1, 60)});
    ASSERT_EQ(cut.segments.size(), 6u);
    const auto [costC, jtjC, jteC] = derivative(s, cut);
    EXPECT_NEAR(costW, costC, 1e-14 * costC);
    EXPECT_NEAR(costW, cost0, 1e-14 * cost0) << "the cost is the record's, with or without a window";
    EXPECT_LT((jteW - jteC).norm(), 1e-12 * jteC.norm());
    EXPECT_LT((jtjW - jtjC).norm(), 1e-12 * jtjC.norm());
    EXPECT_GT((jteW - jte0).norm(), 1e-3 * jte0.norm()) << "a window that restarts changes the derivative";
    HorizonSettings longer = s;
    longer.trajectoryWindow = 1000;
    const auto [costL, jtjL, jteL] = derivative(longer, whole);
    EXPECT_EQ(costL, cost0);
    EXPECT_EQ(jteL, jte0);
    EXPECT_EQ(jtjL, jtj0);
    HorizonSettings negative = s;
    negative.trajectoryWindow = -1;
    EXPECT_THROW(HorizonTrainer(l.model, l.nc, negative, {whole}), std::invalid_argument);
}

// The plant_trajectory step, on a plant that is the model: the ITAE of the
// loop run again with the stepped controller is lower; and the model's own
// drift does not matter to it (the identifier is never run free).
TEST(TrajectoryGradient, ItsStepLowersTheITAEOfAPlantThatIsTheModel) {
    SmallLoop l = smallLoop(1.4);
    HorizonSettings s;
    s.gradient = HorizonSettings::Gradient::PlantTrajectory;
    s.trajectoryDamping = 1.0;
    auto itaeOf = [&](const Dataset& d) {
        double sum = 0.0;
        for (std::size_t k = 4; k < d.size(); ++k)
            if (d.timeS[k] > 0.1) sum += (d.timeS[k] - 0.1) * std::abs(d.omegaPu[k] - 1.0) * d.sampleTimeS;
        return sum;
    };
    HorizonRecord rec;
    rec.data = closedLoopOfTheModel(l, 60);
    rec.segments = {{0, 60}};
    rec.itaeFromS = 0.1;
    const double before = itaeOf(rec.data);
    const Eigen::VectorXd w0 = l.nc.network().weights();
    HorizonTrainer t(l.model, l.nc, s, {rec});
    const HorizonReport r = t.train();
    EXPECT_EQ(r.lm.epochs, 1);
    EXPECT_NEAR(r.costBefore, before, 1e-12 * before);
    EXPECT_LT(r.costAfter, r.costBefore) << "the linearisation predicts a lower cost";
    EXPECT_GE(r.costAfter, 0.0) << "a sum of squares";
    const double after = itaeOf(closedLoopOfTheModel(l, 60));
    EXPECT_LT(after, before) << "the stepped controller's loop has a lower ITAE";
    // More damping, a shorter step from the same records (trajectory_backtrack: damp).
    const Eigen::VectorXd stepped = l.nc.network().weights();
    l.nc.network().setWeights(w0);
    t.train(16.0);
    EXPECT_LT((l.nc.network().weights() - w0).norm(), (stepped - w0).norm());
    l.nc.network().setWeights(w0);
    EXPECT_THROW(t.train(0.0), std::invalid_argument);
    // A record too short for the networks' history is refused.
    HorizonRecord tooShort = rec;
    tooShort.segments = {{0, 3}};
    EXPECT_THROW(HorizonTrainer(l.model, l.nc, s, {tooShort}), std::invalid_argument);
}

// The washout on the controller's speed input is the CPSS's washout block,
// sampled the same way: its recursion, its record form and its derivative
// coefficients agree with control::DiscreteWashout.
TEST(ControllerSpeedWashout, IsTheSampledWashoutBlock) {
    const NeuralController nc(ControllerStructure{2, 2, 5, 1.4}, 0.02, 0.01, -0.1, 0.1);
    control::DiscreteWashout block(control::Washout(1.4), 0.02);
    block.reset(0.0);
    std::vector<double> omega;
    for (int k = 0; k < 200; ++k) omega.push_back(1.0 + (k >= 10 ? 0.002 * std::sin(0.2 * k) + 0.001 : 0.0));
    const std::vector<double> x = nc.speedInputs(omega);
    double xPrev = 0.0, dwPrev = 0.0;
    for (int k = 0; k < 200; ++k) {
        const double dw = omega[static_cast<std::size_t>(k)] - 1.0;
        EXPECT_EQ(x[static_cast<std::size_t>(k)], block.step(dw)) << "sample " << k;
        EXPECT_NEAR(x[static_cast<std::size_t>(k)], nc.speedInputGain() * (dw - dwPrev) + nc.speedInputPole() * xPrev, 1e-15);
        xPrev = x[static_cast<std::size_t>(k)];
        dwPrev = dw;
    }
    EXPECT_NEAR(x.back(), 0.0, 0.003) << "a washout forgets a constant offset";
    const NeuralController plain(ControllerStructure{}, 0.02, 0.01, -0.1, 0.1);
    EXPECT_EQ(plain.speedInputs(omega)[150], omega[150] - 1.0);
    EXPECT_THROW(NeuralController(ControllerStructure{2, 2, 5, -1.0}, 0.02, 0.01, -0.1, 0.1), std::invalid_argument);
    EXPECT_THROW(NeuralController(ControllerStructure{2, 2, 5, std::nan("")}, 0.02, 0.01, -0.1, 0.1), std::invalid_argument);
}

// A controller with a washout imitates the CPSS through its limits: while the
// CPSS sits at a limit its own output says nothing of its washout's state,
// which the network on dw must then guess; on the washed speed it need not.
TEST(Imitation, AWashedSpeedInputFollowsACpssThroughItsLimits) {
    control::LeadLagPssParams tuned = kundurCpss();
    tuned.gain = 44.5;
    tuned.t1S = 0.126;
    tuned.t2S = 0.005;
    // Swings after faults, large enough to drive the CPSS into its limits,
    // each decaying, on a slow drift (as after a load step).
    Dataset d;
    d.sampleTimeS = 0.02;
    SeededUniform r(5);
    double amp = 0.0, phase = 0.0, decay = 0.5, drift = 0.0, driftTarget = 0.0;
    for (std::size_t k = 0; k < 12000; ++k) {
        const double t = static_cast<double>(k) * d.sampleTimeS;
        if (k % 400 == 0) {
            amp = r.next(0.002, 0.012);
            phase = r.next(0.0, 6.28);
            decay = r.next(0.3, 1.2);
            driftTarget = r.next(-0.002, 0.002);
        }
        const double age = static_cast<double>(k % 400) * d.sampleTimeS;
        drift += 0.01 * (driftTarget - drift);
        d.timeS.push_back(t);
        d.omegaPu.push_back(1.0 + drift + amp * std::exp(-decay * age) * std::sin(2.0 * M_PI * 1.2 * age + phase));
        d.upssPu.push_back(0.0);
    }
    LmSettings lm;
    lm.maxEpochs = 200;
    // Three initial weights each; measured: on dw 0.32, 0.33, 0.71, washed
    // 0.27, 0.13, 0.17 (a CPSS of gain 44.5 is at a limit most of the time
    // in swings like these, so neither is close).
    double sum[2] = {0.0, 0.0};
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        double err[2];
        for (int washed = 0; washed < 2; ++washed) {
            NeuralController nc(ControllerStructure{2, 2, 10, washed ? tuned.tWashoutS : 0.0}, 0.02, 0.01, -0.1, 0.1);
            nc.network().initialise(seed);
            err[washed] = imitateLeadLag(nc, {d}, tuned, lm).heldOutNrmse;
            sum[washed] += err[washed];
        }
        EXPECT_LT(err[1], err[0]) << "seed " << seed << ": u NRMSE on its own past outputs, held-out 15 %";
    }
    EXPECT_LT(sum[1], 0.6 * sum[0]) << "mean u NRMSE on dw: " << sum[0] / 3 << ", on washed dw: " << sum[1] / 3;
}

// The imitation's synthetic swings: seeded, within the peak asked for, in
// the band asked for (the dominant frequency of each episode), and refused
// with nonsense settings.
TEST(Imitation, SyntheticSwingsAreSeededBoundedAndInTheirBand) {
    const Dataset a = swingRecord(0.02, 20, 8.0, 0.01, 0.5, 2.5, 7), b = swingRecord(0.02, 20, 8.0, 0.01, 0.5, 2.5, 7);
    ASSERT_EQ(a.size(), 20u * 400u);
    EXPECT_EQ(a.omegaPu, b.omegaPu);
    EXPECT_NE(swingRecord(0.02, 20, 8.0, 0.01, 0.5, 2.5, 8).omegaPu, a.omegaPu);
    double peak = 0.0;
    for (double w : a.omegaPu) peak = std::max(peak, std::abs(w - 1.0));
    EXPECT_LE(peak, 1.1 * 0.01);
    EXPECT_GT(peak, 0.5 * 0.01) << "20 log-uniform amplitudes up to the peak: the largest is near it";
    // Crossings of each episode's starting level in its first 3 s: twice the
    // frequency per second, where the swing is larger than the slow offset's
    // drift (at least half the episodes).
    int measured = 0;
    for (int e = 0; e < 20; ++e) {
        int crossings = 0;
        for (std::size_t k = 1; k < 150; ++k) {
            const std::size_t i = static_cast<std::size_t>(e) * 400u + k;
            const double d0 = a.omegaPu[i - 1] - a.omegaPu[static_cast<std::size_t>(e) * 400u];
            const double d1 = a.omegaPu[i] - a.omegaPu[static_cast<std::size_t>(e) * 400u];
            crossings += (d0 < 0.0) != (d1 < 0.0) ? 1 : 0;
        }
        if (crossings < 2) continue;
        ++measured;
        const double f = crossings / 2.0 / 3.0;
        EXPECT_GE(f, 0.5 - 0.34) << "episode " << e;
        EXPECT_LE(f, 2.5 + 0.34) << "episode " << e;
    }
    EXPECT_GE(measured, 10);
    EXPECT_THROW(swingRecord(0.02, 0, 8.0, 0.01, 0.5, 2.5, 1), std::invalid_argument);
    EXPECT_THROW(swingRecord(0.02, 5, 8.0, 0.01, 2.5, 0.5, 1), std::invalid_argument);
    EXPECT_THROW(swingRecord(0.02, 5, 8.0, -0.01, 0.5, 2.5, 1), std::invalid_argument);
}

TEST(ControllerSpeedWashout, RoundTripsInItsModelFileAndTheOnlineTrainerRefusesIt) {
    SmallLoop l = smallLoop(1.4);
    const nlohmann::json j = toJson(l.nc);
    EXPECT_EQ(j["version"], kModelVersion2);
    const NeuralController back = controllerFromJson(j, "mem");
    EXPECT_EQ(back.structure().speedWashoutS, 1.4);
    EXPECT_EQ(toJson(back).dump(), j.dump());
    EXPECT_EQ(toJson(smallLoop().nc)["version"], kModelVersion) << "no washout: a version-1 document, as before";
    EXPECT_FALSE(toJson(smallLoop().nc)["controller"].contains("speed_washout_s"));
    nlohmann::json bad = j;
    bad["controller"]["speed_washout_s"] = -2.0;
    try {
        controllerFromJson(bad, "mem");
        ADD_FAILURE() << "a negative washout was accepted";
    } catch (const ModelFileError& e) {
        EXPECT_NE(std::string(e.what()).find("speed_washout_s"), std::string::npos) << e.what();
    }
    const NarxIdentifier speedOnly(NarxStructure{}, 0.04, MinMax{0.99, 1.01}, MinMax{-0.1, 0.1});
    EXPECT_THROW(ControllerTrainer(speedOnly, l.nc, ControllerTrainingSettings{}), std::invalid_argument);
}

// A controller with a power input is a version-3 document (a version-2
// reader would run it without the power); it reads back the same; a bad
// power field is named; the online trainer and the identifier's free runs
// refuse it, and so does the imitation on a record without power.
TEST(ControllerPowerInput, RoundTripsAsVersion3AndWhatCannotFeedItRefusesIt) {
    SmallLoop l = smallLoop(1.4, 2);
    const nlohmann::json j = toJson(l.nc);
    EXPECT_EQ(j["version"], kModelVersionLatest);
    EXPECT_EQ(kModelVersionLatest, 3);
    const NeuralController back = controllerFromJson(j, "mem");
    EXPECT_EQ(back.structure().powerDelays, 2);
    EXPECT_EQ(back.structure().powerWashoutS, 2.0);
    EXPECT_EQ(back.structure().powerScalePu, 0.1);
    EXPECT_EQ(toJson(back).dump(), j.dump());
    EXPECT_FALSE(toJson(smallLoop(1.4).nc)["controller"].contains("power_delays"));
    for (const char* field : {"power_washout_s", "power_scale_pu"}) {
        nlohmann::json bad = j;
        bad["controller"][field] = 0.0;
        try {
            controllerFromJson(bad, "mem");
            ADD_FAILURE() << field << " 0 was accepted";
        } catch (const ModelFileError& e) {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    }
    {
        nlohmann::json old = j;
        old["version"] = kModelVersion2;
        try {
            controllerFromJson(old, "mem");
            ADD_FAILURE() << "a power input in a version-2 document was accepted";
        } catch (const ModelFileError& e) {
            EXPECT_NE(std::string(e.what()).find("power_delays: is a version-3 field"), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(NeuralController(ControllerStructure{2, 2, 5, 1.4, 2, 0.0, 0.1}, 0.04, 0.01, -0.1, 0.1), std::invalid_argument);
    const NarxIdentifier speedOnly(NarxStructure{}, 0.04, MinMax{0.99, 1.01}, MinMax{-0.1, 0.1});
    EXPECT_THROW(ControllerTrainer(speedOnly, l.nc, ControllerTrainingSettings{}), std::invalid_argument);
    HorizonSettings rollout;  // the identifier's free runs
    rollout.trustRatio = 1e9;
    EXPECT_THROW(HorizonTrainer(l.model, l.nc, rollout, {l.record}), std::invalid_argument);
    HorizonSettings along;
    along.gradient = HorizonSettings::Gradient::PlantTrajectory;
    EXPECT_THROW(HorizonTrainer(speedOnly, l.nc, along, {l.record}), std::invalid_argument) << "no pe channel";
    Dataset noPower = l.record.data;
    noPower.pePu.clear();
    EXPECT_THROW(imitateLeadLag(l.nc, {noPower}, kundurCpss(), LmSettings{}), std::invalid_argument);
    EXPECT_THROW(l.nc.output(std::vector<double>(3, 0.0).data(), std::vector<double>(2, 0.0).data()), std::invalid_argument);
}

TEST(HorizonTraining, LevenbergMarquardtLowersTheModelCost) {
    SmallLoop l = smallLoop();
    HorizonSettings s;
    s.horizon = 12;
    s.startStride = 5;
    s.trustRatio = 1e9;
    HorizonTrainer t(l.model, l.nc, s, {l.record});
    const HorizonReport r = t.train();
    EXPECT_LT(r.costAfter, r.costBefore);
}

TEST(KeepIfBetter, NeverAcceptsAWorseOrNonFiniteUpdate) {
    KeepIfBetter k(Eigen::VectorXd::Constant(3, 1.0), 0.5);
    EXPECT_FALSE(k.offer(Eigen::VectorXd::Constant(3, 2.0), 0.7));  // worse
    EXPECT_FALSE(k.offer(Eigen::VectorXd::Constant(3, 2.0), 0.5));  // equal is not better
    EXPECT_FALSE(k.offer(Eigen::VectorXd::Constant(3, 2.0), std::nan("")));
    EXPECT_FALSE(k.offer(Eigen::VectorXd::Constant(3, 2.0), std::numeric_limits<double>::infinity()));
    EXPECT_EQ(k.best()[0], 1.0);
    EXPECT_EQ(k.bestCost(), 0.5);
    EXPECT_TRUE(k.offer(Eigen::VectorXd::Constant(3, 3.0), 0.4));
    EXPECT_EQ(k.best()[0], 3.0);
    EXPECT_EQ(k.accepted(), 1);
    EXPECT_EQ(k.rejected(), 4);
}

TEST(SampleAndHold, ACpssWithItsOwnSampleTimeHoldsItsOutput) {
    StabilizerConfig c;
    c.kind = "cpss";
    c.leadLag = kundurCpss();
    c.sampleTimeS = 0.04;
    auto held = makeStabilizer(c, 0.01);
    c.sampleTimeS = 0.0;
    auto slow = makeStabilizer(c, 0.04);  // the same CPSS stepped every 40 ms
    double last = 0.0;
    for (std::uint64_t k = 0; k < 40; ++k) {
        StabilizerInput in;
        in.step = k;
        in.tS = 0.01 * static_cast<double>(k);
        in.dwPu = 0.001 * std::sin(0.3 * static_cast<double>(k));
        const double u = held->step(in);
        if (k % 4 == 0) {
            StabilizerInput s = in;
            s.step = k / 4;
            EXPECT_EQ(u, slow->step(s)) << "step " << k;
        }
        if (k % 4 != 0) {
            EXPECT_EQ(u, last) << "held between samples, step " << k;
        }
        last = u;
    }
    c.sampleTimeS = 0.025;
    EXPECT_THROW(makeStabilizer(c, 0.01), std::invalid_argument);  // not a whole multiple
}

}  // namespace
}  // namespace stabnet::stabilizers::ann

namespace stabnet::stabilizers::ann {
namespace {

// The neural PSS's small-signal model is the network's own response to a
// small speed impulse at rest (and, with a power input, to a power
// impulse): simulate both and compare. {speed washout (s), power delays (-1: none)}
class AnnSmallSignal : public ::testing::TestWithParam<std::pair<double, int>> {};

TEST_P(AnnSmallSignal, ModelMatchesTheNetworksImpulseResponsesAtRest) {
    SmallLoop l = smallLoop(GetParam().first, GetParam().second);
    AssuranceSettings a;
    a.supervisorEnabled = false;
    a.rateLimitPuPerS = 0.0;
    const auto m = AnnStabilizer(AnnModel{l.model, l.nc}, nullptr, a, 0.04).smallSignalModel();
    ASSERT_TRUE(m.has_value());
    EXPECT_EQ(m->sampleTimeS, 0.04);
    const int q = GetParam().second;
    EXPECT_EQ(m->hasPowerInput(), q >= 0);
    m->validate("the model");
    for (const bool powerPulse : {false, true}) {
        if (powerPulse && q < 0) continue;
        AnnStabilizer r(AnnModel{l.model, l.nc}, nullptr, a, 0.04), s(AnnModel{l.model, l.nc}, nullptr, a, 0.04);
        std::vector<double> rest, pulsed;
        for (int k = 0; k < 400; ++k) {
            StabilizerInput in;
            in.step = static_cast<std::uint64_t>(k);
            in.tS = 0.04 * k;
            in.pePu = 0.9;
            rest.push_back(r.step(in));
            if (k == 300) (powerPulse ? in.pePu : in.dwPu) += 1e-6;
            pulsed.push_back(s.step(in));
        }
        Eigen::VectorXd x = Eigen::VectorXd::Zero(m->numStates());
        double worst = 0.0, peak = 0.0;
        for (int k = 300; k < 330; ++k) {
            const double v = k == 300 ? 1e-6 : 0.0, dw = powerPulse ? 0.0 : v, dpe = powerPulse ? v : 0.0;
            const double y = m->c.dot(x) + m->d * dw + (m->hasPowerInput() ? m->dPower * dpe : 0.0);
            x = m->a * x + m->b * dw;
            if (m->hasPowerInput()) x += m->bPower * dpe;
            const double measured = pulsed[static_cast<std::size_t>(k)] - rest[static_cast<std::size_t>(k)];
            worst = std::max(worst, std::abs(measured - y));
            peak = std::max(peak, std::abs(y));
        }
        ASSERT_GT(peak, 0.0) << (powerPulse ? "power" : "speed");
        EXPECT_LT(worst, 1e-4 * peak + 1e-15) << (powerPulse ? "power" : "speed") << " impulse: linear model against the network";
    }
    // States: the speed delays, the output delays, the power delays, the washouts.
    EXPECT_EQ(m->numStates(), 2 + 2 + std::max(q, 0) + (GetParam().first > 0.0 ? 1 : 0) + (q >= 0 ? 1 : 0));
}
INSTANTIATE_TEST_SUITE_P(SpeedWashoutAndPowerDelays, AnnSmallSignal,
                         ::testing::Values(std::make_pair(0.0, -1), std::make_pair(1.4, -1), std::make_pair(1.4, 2),
                                           std::make_pair(0.0, 0), std::make_pair(1.4, 1)));


}  // namespace
}  // namespace stabnet::stabilizers::ann

#include "stabilizers/ann/model_file.h"

namespace stabnet::stabilizers::ann {
namespace {

TEST(ModelFileV2, AMultiChannelIdentifierRoundTripsAndBadFieldsAreNamed) {
    SmallLoop l = smallLoop();
    l.model.residualSigmaPu = 1.5e-5;
    const nlohmann::json j = toJson(l.model);
    EXPECT_EQ(j["version"], kModelVersion2);
    const NarxIdentifier back = identifierFromJson(j, "mem");
    EXPECT_EQ(back.structure().channels, l.model.structure().channels);
    EXPECT_TRUE(back.structure().increments);
    EXPECT_EQ(back.incrementScales(), l.model.incrementScales());
    EXPECT_EQ(back.network().weights(), l.model.network().weights());
    EXPECT_EQ(toJson(back).dump(), j.dump());
    auto errorOf = [&](const std::function<void(nlohmann::json&)>& corrupt) {
        nlohmann::json bad = j;
        corrupt(bad);
        try {
            identifierFromJson(bad, "mem");
        } catch (const ModelFileError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(errorOf([](auto& b) { b["identifier"]["channels"] = {"omega", "angle"}; }).find("identifier.channels: unknown identifier channel 'angle'"),
              std::string::npos);
    EXPECT_NE(errorOf([](auto& b) { b["identifier"]["channels"] = {"pe", "omega"}; }).find("must start with omega"), std::string::npos);
    EXPECT_NE(errorOf([](auto& b) { b["identifier"]["increment_scale"].erase("pe_pu"); }).find("identifier.increment_scale.pe_pu: missing"),
              std::string::npos);
    // A speed-only identifier stays a version-1 document.
    const NarxIdentifier v1(NarxStructure{}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.1, 0.1});
    EXPECT_EQ(toJson(v1)["version"], kModelVersion);
    EXPECT_FALSE(toJson(v1)["identifier"].contains("channels"));
}

}  // namespace
}  // namespace stabnet::stabilizers::ann
