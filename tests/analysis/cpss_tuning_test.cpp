// The optimiser and the CPSS tuning's search logic on functions with known
// minima (no plant here: tests/orchestrator/cpss_tuning_test.cpp tunes on the
// plant). Each known answer is computed from the test function's formula.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analysis/cpss_tuning.h"
#include "analysis/nelder_mead.h"
#include "common/param_error.h"

using namespace stabnet;
using namespace stabnet::analysis;

TEST(NelderMead, FindsTheMinimumOfAShiftedQuadraticInsideTheBox) {
    // Minimum at (1, -0.5), value 3; elongated (condition number 100).
    int calls = 0;
    auto f = [&](const Eigen::VectorXd& x) {
        ++calls;
        return 3.0 + (x[0] - 1.0) * (x[0] - 1.0) + 100.0 * (x[1] + 0.5) * (x[1] + 0.5);
    };
    NelderMeadSettings s;
    s.maxEvaluations = 400;
    s.xTolerance = 1e-7;
    const auto r = minimiseNelderMead(f, Eigen::Vector2d(-2.0, 2.0), Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(-5, -5),
                                      Eigen::Vector2d(5, 5), s);
    EXPECT_NEAR(r.x[0], 1.0, 1e-4);
    EXPECT_NEAR(r.x[1], -0.5, 1e-4);
    EXPECT_NEAR(r.f, 3.0, 1e-7);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.evaluations, calls);
    EXPECT_LE(calls, 400);
}

TEST(NelderMead, StopsAtItsBudgetAndNeverEvaluatesOutsideTheBox) {
    // Rosenbrock's minimum (1, 1) lies outside the box [-2, 0.5]^2: the best
    // point is on the boundary x = 0.5 (y = 0.25, where f = 0.25).
    int calls = 0;
    auto f = [&](const Eigen::VectorXd& x) {
        ++calls;
        EXPECT_GE(x[0], -2.0);
        EXPECT_LE(x[0], 0.5);
        EXPECT_GE(x[1], -2.0);
        EXPECT_LE(x[1], 0.5);
        return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
    };
    NelderMeadSettings s;
    s.maxEvaluations = 500;
    const auto r = minimiseNelderMead(f, Eigen::Vector2d(-1.5, -1.5), Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(-2, -2),
                                      Eigen::Vector2d(0.5, 0.5), s);
    EXPECT_NEAR(r.x[0], 0.5, 1e-3);
    EXPECT_NEAR(r.x[1], 0.25, 2e-3);
    EXPECT_NEAR(r.f, 0.25, 1e-3);
    s.maxEvaluations = 17;
    calls = 0;
    const auto capped = minimiseNelderMead(f, Eigen::Vector2d(-1.5, -1.5), Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(-2, -2),
                                           Eigen::Vector2d(0.5, 0.5), s);
    EXPECT_EQ(calls, 17);
    EXPECT_EQ(capped.evaluations, 17);
    EXPECT_FALSE(capped.converged);
}

TEST(NelderMead, RejectsABadBoxOrStart) {
    auto f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
    NelderMeadSettings s;
    EXPECT_THROW(minimiseNelderMead(f, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -1), Eigen::Vector2d(0, 1), s),
                 std::invalid_argument);
    EXPECT_THROW(minimiseNelderMead(f, Eigen::Vector2d(3, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), s),
                 std::invalid_argument);
}

namespace {

// cost = 1 + sum (ln p - ln p*)^2 with p* = (K 20, T1 0.3 s, T2 0.05 s);
// damping = 0.1 + 0.1 (ln 10 - ln K): >= 0.1 exactly for K <= 10.
CpssCandidate synthetic(const control::LeadLagPssParams& p) {
    CpssCandidate c;
    c.cost = 1.0 + std::pow(std::log(p.gain / 20.0), 2) + std::pow(std::log(p.t1S / 0.3), 2) + std::pow(std::log(p.t2S / 0.05), 2);
    c.minDampingRatio = 0.1 + 0.1 * std::log(10.0 / p.gain);
    return c;
}

}  // namespace

TEST(CpssTuning, FindsTheUnconstrainedMinimumWhenTheDampingConstraintIsSlack) {
    CpssTuningSettings s;
    s.minDampingRatio = 0.0;
    s.maxEvaluations = 150;
    const auto r = tuneCpss(control::LeadLagPssParams{}, s, synthetic);
    EXPECT_NEAR(r.best.params.gain, 20.0, 20.0 * 0.01);
    EXPECT_NEAR(r.best.params.t1S, 0.3, 0.3 * 0.01);
    EXPECT_NEAR(r.best.params.t2S, 0.05, 0.05 * 0.01);
    EXPECT_TRUE(r.best.feasible);
    // The fixed parameters stay as they were.
    EXPECT_EQ(r.best.params.tWashoutS, 1.4);
    EXPECT_EQ(r.best.params.vsMaxPu, 0.1);
    EXPECT_EQ(r.best.params.vsMinPu, -0.1);
    // Every evaluation recorded; the start first, as given.
    EXPECT_LE(r.evaluations.size(), 150u);
    EXPECT_EQ(r.start.params.gain, 9.5);
    EXPECT_EQ(r.evaluations.front().params.t1S, 0.154);
}

TEST(CpssTuning, RespectsTheDampingConstraintWhereTheUnconstrainedOptimumViolatesIt) {
    // Unconstrained: K = 20, damping 0.1 - 0.1 ln 2 = 0.031 < 0.15. Constrained
    // (damping >= 0.15 <=> K <= 10 exp(-0.5) = 6.065): K on that boundary,
    // T1, T2 unchanged.
    CpssTuningSettings s;
    s.minDampingRatio = 0.15;
    s.maxEvaluations = 200;
    const auto r = tuneCpss(control::LeadLagPssParams{}, s, synthetic);
    ASSERT_TRUE(r.best.feasible);
    EXPECT_GE(r.best.candidate.minDampingRatio, 0.15);
    const double kStar = 10.0 * std::exp(-0.5);
    EXPECT_NEAR(r.best.params.gain, kStar, kStar * 0.02);
    EXPECT_NEAR(r.best.params.t1S, 0.3, 0.3 * 0.02);
    EXPECT_NEAR(r.best.params.t2S, 0.05, 0.05 * 0.02);
    // The search went where the cost was lower but the damping too low, and
    // did not take those points.
    bool sawBetterInfeasible = false;
    for (const auto& e : r.evaluations)
        sawBetterInfeasible = sawBetterInfeasible || (!e.feasible && e.candidate.cost < r.best.candidate.cost);
    EXPECT_TRUE(sawBetterInfeasible);
}

TEST(CpssTuning, APointThatLosesSynchronismIsNeverTheAnswer) {
    // The best cost would be at K = 20, but every K > 12 "loses synchronism".
    auto evaluate = [](const control::LeadLagPssParams& p) {
        CpssCandidate c = synthetic(p);
        c.minDampingRatio = 0.5;
        if (p.gain > 12.0) {
            c.synchronism = false;
            c.cost = std::numeric_limits<double>::infinity();
        }
        return c;
    };
    CpssTuningSettings s;
    s.maxEvaluations = 150;
    const auto r = tuneCpss(control::LeadLagPssParams{}, s, evaluate);
    ASSERT_TRUE(r.best.feasible);
    EXPECT_LE(r.best.params.gain, 12.0);
    EXPECT_GT(r.best.params.gain, 11.0);
    int lost = 0;
    for (const auto& e : r.evaluations) lost += e.candidate.synchronism ? 0 : 1;
    EXPECT_GT(lost, 0);
}

TEST(CpssTuning, BadSettingsNameTheirField) {
    CpssTuningSettings s;
    s.gain = {10.0, 5.0};
    try {
        s.validate();
        FAIL();
    } catch (const ParamError& e) {
        EXPECT_EQ(e.field(), "bounds.K");
    }
    s = CpssTuningSettings{};
    s.t2S = {0.0, 1.0};
    EXPECT_THROW(s.validate(), ParamError);
    s = CpssTuningSettings{};
    s.maxEvaluations = 2;
    try {
        s.validate();
        FAIL();
    } catch (const ParamError& e) {
        EXPECT_EQ(e.field(), "max_evaluations");
    }
}
