// The neural PSS around the networks: identification signals, records,
// controller training on a known plant, the supervisor and the assurance
// layer.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/supervisor.h"

using namespace stabnet::stabilizers;
using namespace stabnet::stabilizers::ann;

namespace {

double dftMagnitude(const std::vector<double>& x, double cyclesPerRecord) {
    std::complex<double> s = 0.0;
    const double n = static_cast<double>(x.size());
    for (std::size_t k = 0; k < x.size(); ++k)
        s += x[k] * std::exp(std::complex<double>(0.0, -2.0 * M_PI * cyclesPerRecord * static_cast<double>(k) / n));
    return std::abs(s) / n;
}

std::string tempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("stabnet_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

}  // namespace

TEST(Multisine, PutsItsLinesInTheBandOnlyAndFillsTheLevels) {
    MultisineSpec s;  // 0.1-3 Hz at h = 10 ms
    const std::size_t n = 20000;
    const double h = 0.01;
    const auto e = multisine(n, h, s);
    ASSERT_EQ(e.values.size(), n);
    ASSERT_EQ(e.frequenciesHz.size(), 30u);
    EXPECT_GE(e.frequenciesHz.front(), 0.1 - 1e-9);
    EXPECT_LE(e.frequenciesHz.back(), 3.0 + 1e-9);
    // Every oscillatory mode 0.1-3 Hz is near a line: spacing <= 0.1 Hz.
    for (std::size_t i = 1; i < e.frequenciesHz.size(); ++i)
        EXPECT_LE(e.frequenciesHz[i] - e.frequenciesHz[i - 1], 0.1 + 1e-9);
    const auto [lo, hi] = std::minmax_element(e.values.begin(), e.values.end());
    EXPECT_NEAR(*lo, s.levelMinPu, 1e-15);
    EXPECT_NEAR(*hi, s.levelMaxPu, 1e-15);
    // Energy at the lines, none between them or outside the band.
    const double line = dftMagnitude(e.values, e.frequenciesHz[10] * n * h);
    EXPECT_GT(line, 1e-3);
    EXPECT_LT(dftMagnitude(e.values, e.frequenciesHz[10] * n * h + 1.0), 1e-9);
    EXPECT_LT(dftMagnitude(e.values, 5.0 * n * h), 1e-9);  // 5 Hz
    // Reproducible from the seed, different with another.
    EXPECT_EQ(multisine(n, h, s).values, e.values);
    MultisineSpec other = s;
    other.seed = 2;
    EXPECT_NE(multisine(n, h, other).values, e.values);
}

TEST(Multisine, RejectsBadSpecificationsNamingTheField) {
    MultisineSpec s;
    s.bandHigh = 2.0;
    EXPECT_THROW(multisine(1000, 0.01, s), std::invalid_argument);
    s = MultisineSpec{};
    s.levelMinPu = 0.1;
    s.levelMaxPu = 0.1;
    try {
        multisine(1000, 0.01, s);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("levels"), std::string::npos);
    }
    s = MultisineSpec{};
    EXPECT_THROW(multisine(20, 0.01, s), std::invalid_argument);  // no grid line of a 0.2 s record in 0.1-3 Hz
}

TEST(Prbs, IsMaximumLengthForEveryRegisterOrder) {
    for (int order = 2; order <= 20; ++order) {
        PrbsSpec s;
        s.bandHigh = 1.0;  // clock = 1 sample
        s.registerLength = order;
        const std::size_t period = (std::size_t{1} << order) - 1;
        const auto x = prbs(2 * period, s).values;
        std::size_t smallest = 0;
        for (std::size_t p = 1; p <= period && !smallest; ++p) {
            bool repeats = true;
            for (std::size_t k = 0; k + p < x.size() && repeats; ++k) repeats = x[k] == x[k + p];
            if (repeats) smallest = p;
        }
        EXPECT_EQ(smallest, period) << "order " << order;
        EXPECT_EQ(std::count(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(period), s.levelMaxPu),
                  static_cast<std::ptrdiff_t>((period + 1) / 2))
            << "order " << order;
    }
}

TEST(DatasetCsv, RoundTripsAndReadsAGridSimulatorExport) {
    Dataset d;
    d.sampleTimeS = 0.01;
    for (int k = 0; k < 20; ++k) {
        d.timeS.push_back(0.01 * k);
        d.upssPu.push_back(0.001 * k);
        d.omegaPu.push_back(1.0 + 1e-5 * k);
    }
    const std::string p = tempPath("round.csv");
    writeDatasetCsv(p, d);
    const Dataset back = readDatasetCsv(p);
    EXPECT_EQ(back.omegaPu, d.omegaPu);
    EXPECT_EQ(back.upssPu, d.upssPu);
    EXPECT_NEAR(back.sampleTimeS, 0.01, 1e-15);
    // A semicolon export with units in the header, an extra column and a comment.
    const std::string q = tempPath("export.csv");
    {
        std::ofstream f(q);
        f << "# exported\nTime [s];Pe [pu];Speed [pu];UPSS [pu]\n";
        for (int k = 0; k < 12; ++k) f << 0.02 * k << ";0.9;" << 1.0 + 1e-4 * k << ";" << 0.01 * k << "\n";
    }
    const Dataset e = readDatasetCsv(q);
    EXPECT_EQ(e.size(), 12u);
    EXPECT_NEAR(e.omegaPu[3], 1.0003, 1e-15);
    EXPECT_NEAR(e.upssPu[2], 0.02, 1e-15);
    std::remove(p.c_str());
    std::remove(q.c_str());
}

TEST(DatasetCsv, BadRecordsNameTheLineAndTheColumn) {
    auto write = [](const std::string& body) {
        const std::string p = tempPath("bad.csv");
        std::ofstream(p) << body;
        return p;
    };
    std::string rows = "time,upss,omega\n";
    for (int k = 0; k < 12; ++k) rows += std::to_string(0.01 * k) + ",0,1\n";
    struct Case {
        std::string body, expected;
    };
    const std::vector<Case> cases = {
        {"time,u\n0,0\n", "no speed column"},
        {rows + "0.12,abc,1\n", ":14: column 'upss': 'abc' is not a number"},
        {rows + "0.125,0,1\n", ":14: time step"},
        {rows + "0.11,0,1\n", ":14: time 0.11 does not increase"},
        {rows + "0.12,0,nan\n", ":14: column 'omega': nan is not finite"},
        {"time,upss,omega\n0,0,1\n", "only 1 data rows"},
    };
    for (const auto& c : cases) {
        const std::string p = write(c.body);
        try {
            readDatasetCsv(p);
            ADD_FAILURE() << "accepted: " << c.expected;
        } catch (const DatasetError& e) {
            EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
        }
        std::remove(p.c_str());
    }
}

namespace {

// A known plant seen from the PSS: a lightly damped 1.2 Hz oscillator,
// sampled at 10 ms, whose speed u acts on within one step.
//   x = [dw, a], dw(k+1) = dw + h(-2 zeta wn dw - wn^2 a + b u), a(k+1) = a + h dw(k+1)
struct KnownPlant {
    double h = 0.01, wn = 2 * M_PI * 1.2, zeta = 0.02, b = 0.5;
    double dw = 0.0, a = 0.0;
    double step(double u) {
        dw += h * (-2 * zeta * wn * dw - wn * wn * a + b * u);
        a += h * dw;
        return 1.0 + dw;
    }
};

const NarxIdentifier& identifyKnownPlant() {
    static const NarxIdentifier id = [] {
    MultisineSpec s;
    s.levelMinPu = -0.1;
    s.levelMaxPu = 0.1;
    const auto u = multisine(6000, 0.01, s).values;
    KnownPlant p;
    Dataset d;
    d.sampleTimeS = 0.01;
    for (std::size_t k = 0; k < u.size(); ++k) {
        d.timeS.push_back(0.01 * static_cast<double>(k));
        d.omegaPu.push_back(1.0 + p.dw);
        d.upssPu.push_back(u[k]);
        p.step(u[k]);
    }
    IdentifierTrainingSettings ts;
    ts.lm.maxEpochs = 200;
    IdentifierTrainingReport rep;
    return trainIdentifier(d, ts, rep);
    }();
    return id;
}

// Mean training cost of each episode: the plant starts from a speed kick.
std::vector<double> trainOnKnownPlant(int horizon, int episodes) {
    const NarxIdentifier& id = identifyKnownPlant();
    NeuralController nc({2, 2, 10}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(5);
    ControllerTrainingSettings s;
    s.horizon = horizon;
    s.learningRate = 0.05;
    AssuranceSettings free;
    free.supervisorEnabled = false;
    free.rateLimitPuPerS = 0.0;
    std::vector<double> costs;
    for (int ep = 0; ep < episodes; ++ep) {
        AnnStabilizer learner({id, nc}, nullptr, free, 0.01, s);
        KnownPlant p;
        p.dw = 0.004;
        double omega = 1.0 + p.dw;
        for (int k = 0; k < 500; ++k) omega = p.step(learner.step({static_cast<std::uint64_t>(k), 0.01 * k, omega - 1.0, 0, 1}));
        double mean = 0.0;
        for (const auto& t : learner.trainingLog()) mean += t.cost;
        costs.push_back(mean / static_cast<double>(learner.trainingLog().size()));
        nc = learner.controller();
    }
    return costs;
}

}  // namespace

TEST(ControllerTraining, OnlineTrainingLowersTheCostOnAKnownPlant) {
    for (int horizon : {1, 10}) {
        const auto costs = trainOnKnownPlant(horizon, 6);
        EXPECT_LT(costs.back(), 0.7 * costs.front()) << "horizon " << horizon << ": " << costs.front() << " -> " << costs.back();
    }
}

namespace {
AnnModel tinyModel() {
    NarxIdentifier id({2, 4}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.1, 0.1});
    id.network().initialise(1);
    id.residualSigmaPu = 1e-4;
    NeuralController nc({2, 2, 4}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(2);
    return {id, nc};
}
}  // namespace

TEST(Supervisor, EachTriggerFiresAfterItsHoldTimeAndNotBefore) {
    AssuranceSettings s;
    s.residualSigmas = 5.0;
    s.residualHoldS = 0.1;
    s.envelopeHoldS = 0.1;
    s.saturationHoldS = 0.2;
    s.envelopeMargin = 0.5;
    const MinMax env{0.99, 1.01};
    {  // nominal: nothing fires over 10 s
        Supervisor sup(s, 1e-4, env);
        for (int k = 0; k < 1000; ++k)
            EXPECT_FALSE(sup.check(0.01 * k, 4e-4 * std::sin(0.1 * k), 1.0 + 0.009 * std::sin(0.05 * k), false));
    }
    {  // residual above 5 sigma: fires at 0.1 s of it, not at 0.09 s; a short burst does not
        Supervisor sup(s, 1e-4, env);
        for (int k = 0; k < 9; ++k) EXPECT_FALSE(sup.check(0.01 * k, 6e-4, 1.0, false));
        EXPECT_FALSE(sup.check(0.09, 0.0, 1.0, false));  // the burst ends: the timer restarts
        for (int k = 10; k < 20; ++k) EXPECT_FALSE(sup.check(0.01 * k, 6e-4, 1.0, false));
        const auto r = sup.check(0.20, 6e-4, 1.0, false);
        ASSERT_TRUE(r);
        EXPECT_NE(r->find("residual"), std::string::npos);
    }
    {  // speed outside the widened envelope [0.98, 1.02]
        Supervisor sup(s, 1e-4, env);
        EXPECT_FALSE(sup.check(0.0, 0.0, 1.019, false));
        for (int k = 0; k < 10; ++k) EXPECT_FALSE(sup.check(0.01 * k, 0.0, 1.025, false));
        const auto r = sup.check(0.10, 0.0, 1.025, false);
        ASSERT_TRUE(r);
        EXPECT_NE(r->find("envelope"), std::string::npos);
    }
    {  // sustained saturation
        Supervisor sup(s, 1e-4, env);
        for (int k = 0; k < 20; ++k) EXPECT_FALSE(sup.check(0.01 * k, 0.0, 1.0, true));
        const auto r = sup.check(0.20, 0.0, 1.0, true);
        ASSERT_TRUE(r);
        EXPECT_NE(r->find("limit"), std::string::npos);
    }
    {  // disabled: never
        s.supervisorEnabled = false;
        Supervisor sup(s, 1e-4, env);
        for (int k = 0; k < 100; ++k) EXPECT_FALSE(sup.check(0.01 * k, 1.0, 2.0, true));
    }
}

TEST(AnnStabilizer, HandsOverBumplesslyToTheWarmFallbackAndStaysThere) {
    AssuranceSettings s;
    s.envelopeHoldS = 0.05;
    s.envelopeMargin = 0.1;  // [0.988, 1.012] pu
    s.residualSigmas = 1e9;  // only the envelope trigger in this test
    s.saturationHoldS = 100.0;
    s.rateLimitPuPerS = 0.0;
    s.transferTimeS = 0.2;
    auto run = [&](double transferTimeS, double& jumpAtHandOver, double& gapToFallbackAtEnd) {
        s.transferTimeS = transferTimeS;
        AnnStabilizer pss(tinyModel(), std::make_unique<LeadLagStabilizer>(LeadLagPssParams{}, 0.01), s, 0.01);
        LeadLagStabilizer reference(LeadLagPssParams{}, 0.01);  // what the warm fallback outputs
        double last = 0.0;
        jumpAtHandOver = -1.0;
        for (int k = 0; k < 300; ++k) {
            const double t = 0.01 * k;
            const double dw = t < 1.0 ? 0.002 * std::sin(8.0 * t) : 0.03 * std::sin(8.0 * t);  // leaves the envelope at 1 s
            const StabilizerInput in{static_cast<std::uint64_t>(k), t, dw, 0, 1};
            const bool before = pss.handedOver();
            const double u = pss.step(in);
            const double uRef = reference.step(in);
            if (!before && pss.handedOver()) jumpAtHandOver = std::abs(u - last);
            gapToFallbackAtEnd = std::abs(u - uRef);
            last = u;
        }
        ASSERT_EQ(pss.handOvers().size(), 1u);  // latched: one hand-over, no return
        EXPECT_GT(pss.handOvers()[0].tS, 1.0);
        EXPECT_NE(pss.handOvers()[0].reason.find("envelope"), std::string::npos);
    };
    double jump = 0, gap = 0, hardJump = 0, hardGap = 0;
    run(0.2, jump, gap);
    run(0.0, hardJump, hardGap);
    EXPECT_LT(jump, 1e-12);          // bumpless: the plant sees no step at the hand-over ...
    EXPECT_LT(gap, 1e-6);            // ... and ends on the fallback's own output (warm states)
    EXPECT_GT(hardJump, 1e-4);       // while an abrupt switch would have stepped
    EXPECT_LT(hardGap, 1e-15);
}

TEST(AnnStabilizer, NonFiniteInputHandsOverAtOnceAndOutputsStayInLimitsAndRate) {
    AssuranceSettings s;
    s.rateLimitPuPerS = 1.0;  // 0.01 pu per 10 ms step
    s.residualSigmas = 1e9;   // the untrained networks' residual must not hand over here
    s.saturationHoldS = 100.0;
    AnnStabilizer pss(tinyModel(), std::make_unique<LeadLagStabilizer>(LeadLagPssParams{}, 0.01), s, 0.01);
    double last = 0.0;
    for (int k = 0; k < 50; ++k) {
        const double u = pss.step({static_cast<std::uint64_t>(k), 0.01 * k, 0.005 * std::sin(0.3 * k), 0, 1});
        EXPECT_LE(std::abs(u - last), 0.01 + 1e-15);
        EXPECT_LE(std::abs(u), 0.1);
        last = u;
    }
    EXPECT_FALSE(pss.handedOver());
    const double u = pss.step({50, 0.5, std::nan(""), 0, 1});
    EXPECT_TRUE(std::isfinite(u));
    ASSERT_TRUE(pss.handedOver());
    EXPECT_NE(pss.handOvers()[0].reason.find("non-finite"), std::string::npos);
}

TEST(AnnStabilizer, RefusesAModelTrainedAtAnotherSampleTime) {
    EXPECT_THROW(AnnStabilizer(tinyModel(), std::make_unique<NoStabilizer>(), AssuranceSettings{}, 0.02), std::invalid_argument);
    EXPECT_THROW(AnnStabilizer(tinyModel(), nullptr, AssuranceSettings{}, 0.01), std::invalid_argument);  // supervisor without fallback
}
