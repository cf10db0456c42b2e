// The lockstep protocol without a transport: judging stabilizer samples,
// the computation delay, and the sampled CPSS against the continuous one.
#include <gtest/gtest.h>

#include <cmath>

#include "services/lockstep.h"

using namespace stabnet;
using namespace stabnet::services;
using Verdict = OutputGate::Verdict;

namespace {
config::Scenario cosimScenario() { return config::loadScenario(STABNET_SOURCE_DIR "/scenarios/cosim_cpss_a.yaml"); }
}  // namespace

TEST(OutputGate, DropsAndCountsEverySampleThatIsNotThisStepsAnswer) {
    config::CosimSettings settings;
    OutputGate gate("run-1", {"pss-a"}, settings);
    gate.beginStep(5);
    EXPECT_EQ(gate.offer("run-2", "pss-a", 5, 0.01), Verdict::OtherRun);
    EXPECT_EQ(gate.offer("run-1", "intruder", 5, 0.01), Verdict::UnknownSender);
    EXPECT_EQ(gate.offer("run-1", "pss-a", 4, 0.01), Verdict::Stale);
    EXPECT_EQ(gate.offer("run-1", "pss-a", 6, 0.01), Verdict::Future);
    EXPECT_FALSE(gate.complete());
    EXPECT_EQ(gate.offer("run-1", "pss-a", 5, 0.02), Verdict::Accepted);
    EXPECT_TRUE(gate.complete());
    EXPECT_EQ(gate.offer("run-1", "pss-a", 5, 0.05), Verdict::Duplicate);
    EXPECT_DOUBLE_EQ(gate.combined(), 0.02);  // the duplicate did not count
    const SampleCounters& c = gate.counters();
    EXPECT_EQ(c.droppedOtherRun, 1u);
    EXPECT_EQ(c.droppedUnknownSender, 1u);
    EXPECT_EQ(c.droppedStale, 1u);
    EXPECT_EQ(c.droppedFuture, 1u);
    EXPECT_EQ(c.droppedDuplicate, 1u);
    EXPECT_EQ(c.badValues, 0u);
}

TEST(OutputGate, NonFiniteOrOutOfRangeValuesAreReplacedByThePolicyNeverPassedOn) {
    config::CosimSettings settings;
    settings.outputLimitPu = 0.5;
    OutputGate holdZero("r", {"s"}, settings);
    holdZero.beginStep(0);
    EXPECT_EQ(holdZero.offer("r", "s", 0, 0.1), Verdict::Accepted);
    holdZero.beginStep(1);
    EXPECT_EQ(holdZero.offer("r", "s", 1, std::nan("")), Verdict::AcceptedReplaced);
    EXPECT_EQ(holdZero.combined(), 0.0);
    holdZero.beginStep(2);
    EXPECT_EQ(holdZero.offer("r", "s", 2, 0.7), Verdict::AcceptedReplaced);  // beyond output_limit
    EXPECT_EQ(holdZero.combined(), 0.0);
    EXPECT_EQ(holdZero.counters().badValues, 2u);

    settings.badValuePolicy = config::CosimSettings::BadValuePolicy::HoldLast;
    OutputGate holdLast("r", {"s"}, settings);
    holdLast.beginStep(0);
    holdLast.offer("r", "s", 0, 0.1);
    holdLast.beginStep(1);
    EXPECT_EQ(holdLast.offer("r", "s", 1, INFINITY), Verdict::AcceptedReplaced);
    EXPECT_DOUBLE_EQ(holdLast.combined(), 0.1);
}

TEST(OutputGate, WaitsForEveryStabilizerOfTheRunAndSumsThem) {
    OutputGate gate("r", {"a", "b"}, config::CosimSettings{});
    gate.beginStep(0);
    gate.offer("r", "a", 0, 0.01);
    EXPECT_FALSE(gate.complete());
    gate.offer("r", "b", 0, 0.02);
    EXPECT_TRUE(gate.complete());
    EXPECT_DOUBLE_EQ(gate.combined(), 0.03);
}

TEST(Lockstep, ComputationDelayAppliesTheOutputOfDStepsBefore) {
    config::Scenario sc = cosimScenario();
    sc.simulation.tEndS = 2.0;
    sc.cosim.computationDelaySteps = 2;
    std::vector<StepState> states;
    runDirect(sc, [&](const StepState& s) { states.push_back(s); });
    ASSERT_EQ(states.size(), 201u);
    // Recompute the stabilizer's own outputs from what it saw.
    stabilizers::LeadLagPss pss(*sc.cosim.stabilizer.leadLag, sc.cosim.exchangeStepS);
    std::vector<double> u;
    for (const auto& s : states) u.push_back(pss.step(s.outputs.dwPu));
    // upss in state k+1 is what was held over step k: u(k - 2), zero before.
    for (std::size_t k = 0; k + 1 < states.size(); ++k)
        EXPECT_EQ(states[k + 1].outputs.upssPu, k >= 2 ? u[k - 2] : 0.0) << "step " << k;
    EXPECT_NE(u[150], 0.0);  // the check above is not about zeros only
}

TEST(Lockstep, SampledCpssConvergesOnTheContinuousCpss) {
    const config::Scenario continuous = config::loadScenario(STABNET_SOURCE_DIR "/scenarios/kharrazi2015_a.yaml");
    auto reference = config::buildSimulation(continuous);
    std::vector<double> dwRef;  // on a 1 ms grid
    for (int k = 1; k <= 15000; ++k) {
        reference->advanceTo(k * 1e-3, 0.0);
        dwRef.push_back(reference->outputs().dwPu);
    }
    auto maxDifference = [&](double h) {
        config::Scenario sc = cosimScenario();
        sc.cosim.exchangeStepS = h;
        const long every = std::lround(h / 1e-3);
        double worst = 0.0;
        runDirect(sc, [&](const StepState& s) {
            if (s.step == 0) return;
            worst = std::max(worst, std::abs(s.outputs.dwPu - dwRef[static_cast<std::size_t>(s.step * every - 1)]));
        });
        return worst;
    };
    const double at10ms = maxDifference(0.01), at1ms = maxDifference(0.001);
    std::printf("sampled CPSS vs continuous CPSS, max |dw| difference: 10 ms %.3e pu, 1 ms %.3e pu\n", at10ms, at1ms);
    EXPECT_LT(at1ms, 1e-4);
    EXPECT_LT(at1ms, at10ms);
}
