// Closed-loop small-signal analysis with a sampled stabilizer
// (plant/sampled_modal.h, config/sampled_modal.h).
#include "plant/sampled_modal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "config/sampled_modal.h"
#include "config/scenario.h"
#include "stabilizers/lead_lag_pss.h"

using namespace stabnet;

namespace sampled_modal_test {

const std::string kScenarioDir = STABNET_SOURCE_DIR "/scenarios/";

control::LeadLagPssParams cpssOf(const config::Scenario& s) { return std::get<control::LeadLagPssParams>(s.pss); }

// The scenario's plant without its embedded PSS.
config::Scenario withoutEmbeddedPss(config::Scenario s) {
    s.pss = plant::NoPss{};
    return s;
}

// The sampled closed loop's electromechanical mode against the continuous
// embedded CPSS's, as h shrinks.
struct ConvergenceRow {
    double hS;
    plant::Mode sampled;
    double dampingError, frequencyError, eigenvalueError;  // |dzeta|, |df|/f, |ds|/|s|
};

std::vector<ConvergenceRow> convergence(const config::Scenario& withCpss, const std::vector<double>& steps,
                                        plant::Mode& continuous) {
    auto embedded = config::buildPlant(withCpss);
    const plant::ModalResult ref = plant::analyseModes(*embedded, embedded->initialState(), embedded->stateNames());
    continuous = *plant::dominantMode(ref);
    auto bare = config::buildPlant(withoutEmbeddedPss(withCpss));
    const plant::LinearPlant lp = plant::linearisePlant(*bare);
    std::vector<ConvergenceRow> rows;
    for (double h : steps) {
        const auto ctrl = stabilizers::LeadLagPss(cpssOf(withCpss), h).smallSignalModel();
        const plant::SampledModalResult r = plant::analyseSampledModes(lp, ctrl, h, 0);
        const plant::SampledMode* m = plant::dominantMode(r);
        EXPECT_NE(m, nullptr);
        if (!m) return rows;
        rows.push_back({h, *m, std::abs(m->dampingRatio - continuous.dampingRatio),
                        std::abs(m->frequencyHz - continuous.frequencyHz) / continuous.frequencyHz,
                        std::abs(m->eigenvalue - continuous.eigenvalue) / std::abs(continuous.eigenvalue)});
    }
    return rows;
}

void printTable(const std::string& title, const plant::Mode& c, const std::vector<ConvergenceRow>& rows) {
    std::printf("%s: continuous embedded CPSS  s = %.5f %+.5fj  f = %.5f Hz  zeta = %.5f\n", title.c_str(),
                c.eigenvalue.real(), c.eigenvalue.imag(), c.frequencyHz, c.dampingRatio);
    std::printf("| h (ms) | s = ln(z)/h | f (Hz) | zeta | abs(dzeta) | abs(df)/f | abs(ds)/abs(s) |\n|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows)
        std::printf("| %g | %.5f %+.5fj | %.5f | %.5f | %.2e | %.2e | %.2e |\n", r.hS * 1e3, r.sampled.eigenvalue.real(),
                    r.sampled.eigenvalue.imag(), r.sampled.frequencyHz, r.sampled.dampingRatio, r.dampingError,
                    r.frequencyError, r.eigenvalueError);
}

}  // namespace sampled_modal_test

using namespace sampled_modal_test;

TEST(SampledCpssModel, StateSpaceFormReproducesStepResponseOfTheSampledStabilizer) {
    // Both stages with a state, an input small enough never to reach the limiter.
    control::LeadLagPssParams p;
    p.t3S = 0.05;
    p.t4S = 0.02;
    for (double h : {0.001, 0.01, 0.02}) {
        stabilizers::LeadLagPss pss(p, h);
        const control::DiscreteStateSpace ss = pss.smallSignalModel();
        ASSERT_EQ(ss.numStates(), 3);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> dist(-1e-4, 1e-4);
        for (int k = 0; k < 500; ++k) {
            const double u = dist(rng);
            const double y = pss.step(u);
            const double yss = ss.c.dot(x) + ss.d * u;
            ASSERT_NEAR(yss, y, 1e-14) << "h " << h << " step " << k;
            ASSERT_LT(std::abs(y), p.vsMaxPu);
            x = ss.a * x + ss.b * u;
        }
    }
    // T3 = T4 = 0: the second stage has no state, as in step() and the embedded CPSS.
    EXPECT_EQ(stabilizers::LeadLagPss(control::LeadLagPssParams{}, 0.01).smallSignalModel().numStates(), 2);
}

TEST(SampledModal, WithoutAStabilizerTheDiscreteEigenvaluesMapBackToTheContinuousOnes) {
    for (const std::string file : {"kundur_ex12_4.yaml", "cosim_cpss_a.yaml"}) {
        const config::Scenario sc = config::loadScenario(kScenarioDir + file);
        auto p = config::buildPlant(sc);
        const plant::ModalResult cont = plant::analyseModes(*p, p->initialState(), p->stateNames());
        Eigen::EigenSolver<Eigen::MatrixXd> es(cont.stateMatrix);
        const plant::LinearPlant lp = plant::linearisePlant(*p);
        for (double h : {0.001, 0.01}) {
            const plant::SampledModalResult r = plant::analyseSampledModes(lp, control::staticGain(0.0), h, 0);
            ASSERT_EQ(r.eigenvaluesZ.size(), es.eigenvalues().size());
            int compared = 0;
            for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
                const std::complex<double> lambda = es.eigenvalues()(i);
                if (std::abs(lambda.imag()) * h > M_PI / 2.0) continue;  // near or beyond Nyquist: aliased
                double best = 1e300;
                for (Eigen::Index j = 0; j < r.eigenvaluesZ.size(); ++j)
                    best = std::min(best, std::abs(std::log(r.eigenvaluesZ(j)) / h - lambda));
                EXPECT_LE(best, 1e-9 * std::abs(lambda)) << file << " h " << h << " lambda " << lambda;
                ++compared;
            }
            EXPECT_EQ(compared, es.eigenvalues().size()) << file << ": every mode is well below Nyquist at h " << h;
        }
        // Bd against the closed form A^-1 (Ad - I) B (A is invertible here).
        const double h = 0.01;
        const plant::ZohPlant z = plant::discretiseZoh(lp.a, lp.b, h);
        const Eigen::VectorXd bdRef =
            lp.a.fullPivLu().solve((z.ad - Eigen::MatrixXd::Identity(lp.a.rows(), lp.a.rows())) * lp.b);
        EXPECT_LE((z.bd - bdRef).norm(), 1e-9 * bdRef.norm()) << file;
        EXPECT_GT(bdRef.norm(), 0.0) << file;
    }
}

TEST(SampledModal, ElectromechanicalModeConvergesToTheEmbeddedCpssAsTheStepShrinks) {
    const std::vector<double> steps{0.020, 0.010, 0.005, 0.002, 0.001};
    config::Scenario genrou = config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml");
    genrou.pss = *genrou.cosim.stabilizer.leadLag;  // the same CPSS in the plant's ODE
    genrou.cosim.stabilizer.kind = "none";
    for (const auto& [title, sc] : {std::pair{std::string("kundur_ex12_5 (field circuit)"),
                                              config::loadScenario(kScenarioDir + "kundur_ex12_5.yaml")},
                                    std::pair{std::string("cosim_cpss_a (GENROU, TGOV1)"), genrou}}) {
        plant::Mode c;
        const auto rows = convergence(sc, steps, c);
        ASSERT_EQ(rows.size(), steps.size());
        printTable(title, c, rows);
        for (std::size_t i = 1; i < rows.size(); ++i)
            EXPECT_LT(rows[i].eigenvalueError, rows[i - 1].eigenvalueError) << title << " h " << rows[i].hS;
        // Roughly first order (the hold's half-step delay): halving h from 2 to 1 ms halves the error.
        const double order = std::log2(rows[3].eigenvalueError / rows[4].eigenvalueError);
        EXPECT_GT(order, 0.7) << title;
        EXPECT_LT(order, 1.3) << title;
        EXPECT_LT(rows.back().dampingError, 0.01) << title;
        EXPECT_LT(rows.back().frequencyError, 0.01) << title;
    }
}

// The electromechanical damping ratio of cosim_cpss_a closed through its
// sampled CPSS at h, with d steps of computation delay; `lead`: the CPSS's
// lead-lag as shipped, or removed (T1 = T2 = 0: gain and washout only).
std::vector<double> dampingWithDelay(bool lead, std::size_t& n, std::vector<std::size_t>& counts) {
    config::Scenario sc = config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml");
    EXPECT_EQ(sc.cosim.exchangeStepS, 0.01);
    if (!lead) sc.cosim.stabilizer.leadLag->t1S = sc.cosim.stabilizer.leadLag->t2S = 0.0;
    n = config::buildPlant(sc)->numStates();
    std::vector<double> zeta;
    for (unsigned d : {0u, 1u, 2u}) {
        sc.cosim.computationDelaySteps = d;
        const plant::SampledModalResult r = config::analyseSampledStabilizer(sc, "cpss");
        EXPECT_EQ(r.stateNames.size(), static_cast<std::size_t>(r.eigenvaluesZ.size()));
        EXPECT_EQ(r.computationDelaySteps, d);
        counts.push_back(static_cast<std::size_t>(r.eigenvaluesZ.size()));
        zeta.push_back(plant::dominantMode(r)->dampingRatio);
    }
    return zeta;
}

TEST(SampledModal, AComputationDelayActsAsPhaseLagAndAddsOneStatePerStep) {
    std::size_t n = 0;
    // Without its lead the CPSS (gain and washout) leaves the exciter's
    // phase lag uncompensated: more lag, less damping.
    std::vector<std::size_t> counts;
    const std::vector<double> lagging = dampingWithDelay(false, n, counts);
    EXPECT_EQ(counts, (std::vector<std::size_t>{n + 1, n + 2, n + 3}));  // washout only: 1 stabilizer state
    std::printf("cosim_cpss_a, CPSS without lead (T1 = T2 = 0), h = 10 ms: zeta d=0 %.5f, d=1 %.5f, d=2 %.5f\n",
                lagging[0], lagging[1], lagging[2]);
    EXPECT_LT(lagging[1], lagging[0]);
    EXPECT_LT(lagging[2], lagging[1]);
    // The shipped CPSS: its lead over-compensates at 1.2 Hz, and the lag of
    // the hold (h/2) already raised the damping above the continuous
    // CPSS's; the delay's h per step moves it the same way, about twice as
    // far per step as the hold's half step did.
    counts.clear();
    const std::vector<double> shipped = dampingWithDelay(true, n, counts);
    EXPECT_EQ(counts, (std::vector<std::size_t>{n + 2, n + 3, n + 4}));
    config::Scenario cont = config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml");
    cont.pss = *cont.cosim.stabilizer.leadLag;
    cont.cosim.stabilizer.kind = "none";
    auto p = config::buildPlant(cont);
    const double zetaContinuous =
        plant::dominantMode(plant::analyseModes(*p, p->initialState(), p->stateNames()))->dampingRatio;
    std::printf("cosim_cpss_a, shipped CPSS, h = 10 ms: zeta continuous %.5f, d=0 %.5f, d=1 %.5f, d=2 %.5f\n",
                zetaContinuous, shipped[0], shipped[1], shipped[2]);
    const double holdShift = shipped[0] - zetaContinuous;  // h/2 of lag
    EXPECT_GT(holdShift, 0.0);
    for (int d = 1; d <= 2; ++d) {
        const double perStep = (shipped[static_cast<std::size_t>(d)] - shipped[0]) / d;
        EXPECT_NEAR(perStep / (2.0 * holdShift), 1.0, 0.25) << "d " << d;
    }
}

namespace {
std::string errorOf(const config::Scenario& sc, const std::string& kind) {
    try {
        config::analyseSampledStabilizer(sc, kind);
    } catch (const config::ScenarioError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(SampledModal, RefusesAnEmbeddedPssOrAMissingCosimCpssNamingTheField) {
    const std::string embedded = errorOf(config::loadScenario(kScenarioDir + "kundur_ex12_5.yaml"), "cpss");
    EXPECT_NE(embedded.find("kundur_ex12_5.yaml: pss.model:"), std::string::npos) << embedded;
    const std::string missing = errorOf(config::loadScenario(kScenarioDir + "kundur_ex12_4.yaml"), "cpss");
    EXPECT_NE(missing.find("kundur_ex12_4.yaml: cosim.stabilizer:"), std::string::npos) << missing;
    EXPECT_NE(missing.find("kind 'none'"), std::string::npos) << missing;
    // kind ann needs a section of kind ann with a model (stabnet modal --stabilizer MODEL_DIR sets one).
    const std::string ann = errorOf(config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml"), "ann");
    EXPECT_NE(ann.find("cosim.stabilizer: --stabilizer ann needs a cosim.stabilizer section of kind ann with a model directory"),
              std::string::npos) << ann;
    const std::string unknown = errorOf(config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml"), "fuzzy");
    EXPECT_NE(unknown.find("cosim.stabilizer.kind:"), std::string::npos) << unknown;
    // PSS2B has two inputs: there is no single-input (speed) model to close the loop through.
    const std::string dual = errorOf(config::loadScenario(kScenarioDir + "cosim_pss2b_a.yaml"), "pss2b");
    EXPECT_NE(dual.find("cosim.stabilizer.kind: kind 'pss2b' has no small-signal model"), std::string::npos) << dual;
    // Bad numbers never reach the eigensolver.
    const config::Scenario sc = config::loadScenario(kScenarioDir + "kundur_ex12_4.yaml");
    auto p = config::buildPlant(sc);
    const plant::LinearPlant lp = plant::linearisePlant(*p);
    EXPECT_THROW(plant::analyseSampledModes(lp, control::staticGain(0.0), 0.0, 0), std::invalid_argument);
    EXPECT_THROW(plant::analyseSampledModes(lp, control::staticGain(std::nan("")), 0.01, 0), std::invalid_argument);
}

// A stabilizer's power input enters the loop through the plant's power row:
// a controller on the power alone has the closed-loop modes of the same
// controller on the speed of a plant whose speed row is that power row; and
// that row is the plant's own first-order change of Pe (its outputs moved
// off the operating point along each state).
TEST(SampledModal, APowerInputEntersThroughThePlantsPowerRow) {
    config::Scenario sc = config::loadScenario(kScenarioDir + "cosim_cpss_a.yaml");
    auto p = config::buildPlant(sc);
    const plant::LinearPlant lp = plant::linearisePlant(*p);
    ASSERT_EQ(lp.cPower.size(), lp.a.rows());
    const std::vector<double>& x0 = p->initialState();
    const double pe0 = p->outputs(0.0, x0.data()).pePu;
    std::mt19937 rng(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int trial = 0; trial < 3; ++trial) {
        std::vector<double> x = x0;
        Eigen::VectorXd dx(lp.a.rows());
        for (Eigen::Index i = 0; i < dx.size(); ++i) {
            dx[i] = 1e-6 * normal(rng) * std::max(1.0, std::abs(x0[static_cast<std::size_t>(i)]));
            x[static_cast<std::size_t>(i)] += dx[i];
        }
        const double dPe = p->outputs(0.0, x.data()).pePu - pe0;
        EXPECT_NEAR(lp.cPower.dot(dx), dPe, 1e-4 * std::abs(dPe) + 1e-13);
    }
    ASSERT_GT(lp.cPower.norm(), 0.0);
    // A washout and a gain on the power: -0.5 pu/pu through sT/(1+sT), T = 2 s, at 20 ms.
    const double h = 0.02;
    control::DiscreteStateSpace washout = control::stateSpace(control::Washout(2.0), h, "w");
    for (double* v : {&washout.c[0], &washout.d}) *v *= -0.5;
    control::DiscreteStateSpace onPower = washout;
    onPower.b = Eigen::VectorXd::Zero(1);
    onPower.d = 0.0;
    onPower.bPower = washout.b;
    onPower.dPower = washout.d;
    plant::LinearPlant powerAsSpeed = lp;
    powerAsSpeed.c = lp.cPower;
    const plant::SampledModalResult a = plant::analyseSampledModes(lp, onPower, h, 0);
    const plant::SampledModalResult b = plant::analyseSampledModes(powerAsSpeed, washout, h, 0);
    ASSERT_EQ(a.eigenvaluesZ.size(), b.eigenvaluesZ.size());
    auto sorted = [](Eigen::VectorXcd z) {
        std::vector<std::complex<double>> v(z.data(), z.data() + z.size());
        std::sort(v.begin(), v.end(), [](auto l, auto r) { return l.real() != r.real() ? l.real() < r.real() : l.imag() < r.imag(); });
        return v;
    };
    const auto za = sorted(a.eigenvaluesZ), zb = sorted(b.eigenvaluesZ);
    for (std::size_t i = 0; i < za.size(); ++i) EXPECT_LT(std::abs(za[i] - zb[i]), 1e-9) << i;
    // And the power path moves the modes: the loop without it differs.
    const plant::SampledModalResult without = plant::analyseSampledModes(lp, control::staticGain(0.0), h, 0);
    EXPECT_GT(std::abs(plant::dominantMode(a)->dampingRatio - plant::dominantMode(without)->dampingRatio), 1e-4);
    // A power-input stabilizer on a plant without a power row is refused.
    plant::LinearPlant noRow = lp;
    noRow.cPower.resize(0);
    EXPECT_THROW(plant::analyseSampledModes(noRow, onPower, h, 0), std::invalid_argument);
}
