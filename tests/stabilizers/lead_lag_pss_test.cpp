// The sampled CPSS driving the plant through the stepping API (zero-order
// hold), against the continuous CPSS embedded in the plant's ODE.
#include <gtest/gtest.h>

#include <cmath>

#include "plant/config/scenario.h"
#include "stabilizers/lead_lag_pss.h"

using namespace stabnet;

namespace {

// Max |dw| difference over scenario (a) between the embedded continuous CPSS
// and the sampled one at exchange step h.
double maxDifference(double stepS) {
    const plant::Scenario withCpss = plant::loadScenario(STABNET_SOURCE_DIR "/scenarios/kharrazi2015_a.yaml");
    plant::Scenario external = withCpss;
    external.pss = plant::NoPss{};
    const auto params = std::get<stabilizers::LeadLagPssParams>(withCpss.pss);

    auto continuous = plant::buildSimulation(withCpss);
    auto sampled = plant::buildSimulation(external);
    stabilizers::LeadLagPss pss(params, stepS);
    const long steps = std::lround(withCpss.simulation.tEndS / stepS);
    double worst = 0.0;
    for (long k = 0; k < steps; ++k) {
        const double u = pss.step(sampled->outputs().dwPu);
        sampled->advance(stepS, u);
        continuous->advance(stepS, 0.0);
        worst = std::max(worst, std::abs(sampled->outputs().dwPu - continuous->outputs().dwPu));
    }
    EXPECT_EQ(sampled->outcome(), plant::Outcome::Completed);
    return worst;
}

}  // namespace

TEST(SampledCpss, MatchesTheContinuousCpssWithinTolerance) {
    const double at10ms = maxDifference(0.01);
    const double at1ms = maxDifference(0.001);
    RecordProperty("max_abs_dw_difference_10ms", std::to_string(at10ms));
    RecordProperty("max_abs_dw_difference_1ms", std::to_string(at1ms));
    std::printf("max |dw| difference vs continuous CPSS: 10 ms %.3e pu, 1 ms %.3e pu\n", at10ms, at1ms);
    EXPECT_LT(at1ms, 1e-4);
    EXPECT_LT(at1ms, at10ms);  // a finer exchange step converges on the continuous PSS
}

TEST(SampledCpss, RestsAtZeroAndRejectsNonFiniteInput) {
    stabilizers::LeadLagPss pss(stabilizers::LeadLagPssParams{}, 0.01);
    EXPECT_EQ(pss.step(0.0), 0.0);
    EXPECT_THROW(pss.step(std::nan("")), std::invalid_argument);
    EXPECT_NEAR(pss.step(1.0), 0.1, 1e-12);  // a large step saturates at VSmax
}
