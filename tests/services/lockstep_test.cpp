// The lockstep protocol without a transport: judging stabilizer samples,
// the computation delay, and the sampled CPSS against the continuous one.
#include <gtest/gtest.h>

#include <cmath>

#include "services/lockstep.h"
#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/ann/model_file.h"

using namespace stabnet;
using namespace stabnet::services;
using Verdict = OutputGate::Verdict;

namespace {
config::Scenario cosimScenario() { return config::loadScenario(STABNET_SOURCE_DIR "/scenarios/cosim_cpss_a.yaml"); }
}  // namespace

TEST(OutputGate, AStabilizerIdListedTwiceIsRefusedNamingItsPlaces) {
    config::CosimSettings settings;
    try {
        OutputGate gate("run-1", {"pss-a", "pss-b", "pss-a"}, settings);
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("stabilizer id 'pss-a' is listed twice (entries 1 and 3)"), std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(OutputGate("run-1", {"pss-a", "pss-b"}, settings));
}

TEST(OutputGate, AStepAnsweredAfterTheDeadlineIsCountedAndTheSlowestWaitKept) {
    config::CosimSettings settings;
    EXPECT_EQ(settings.effectiveAnswerDeadlineS(), settings.exchangeStepS);  // 0: the exchange step
    settings.answerDeadlineS = 0.004;
    EXPECT_EQ(settings.effectiveAnswerDeadlineS(), 0.004);
    OutputGate gate("run-1", {"pss-a"}, settings);
    gate.noteAnswerTime(0.003, 0.004);
    gate.noteAnswerTime(0.004, 0.004);  // on the deadline is in time
    gate.noteAnswerTime(0.0125, 0.004);
    gate.noteAnswerTime(0.006, 0.004);
    EXPECT_EQ(gate.counters().deadlineMisses, 2u);
    EXPECT_DOUBLE_EQ(gate.counters().slowestAnswerS, 0.0125);
    EXPECT_EQ(gate.counters().total(), 0u);  // late is not dropped
}

TEST(OutputGate, DropsAndCountsEverySampleThatIsNotThisStepsAnswer) {
    config::CosimSettings settings;
    OutputGate gate("run-1", {"pss-a"}, settings);
    gate.beginStep(5, 0.05);
    EXPECT_EQ(gate.offer("run-2", "pss-a", 5, 0.05, 0.01), Verdict::OtherRun);
    EXPECT_EQ(gate.offer("run-1", "intruder", 5, 0.05, 0.01), Verdict::UnknownSender);
    EXPECT_EQ(gate.offer("run-1", "pss-a", 4, 0.04, 0.01), Verdict::Stale);
    EXPECT_EQ(gate.offer("run-1", "pss-a", 6, 0.06, 0.01), Verdict::Future);
    EXPECT_FALSE(gate.complete());
    EXPECT_EQ(gate.offer("run-1", "pss-a", 5, 0.05, 0.02), Verdict::Accepted);
    EXPECT_TRUE(gate.complete());
    EXPECT_EQ(gate.offer("run-1", "pss-a", 5, 0.05, 0.05), Verdict::Duplicate);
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
    holdZero.beginStep(0, 0.0);
    EXPECT_EQ(holdZero.offer("r", "s", 0, 0.0, 0.1), Verdict::Accepted);
    holdZero.beginStep(1, 0.01);
    EXPECT_EQ(holdZero.offer("r", "s", 1, 0.01, std::nan("")), Verdict::AcceptedReplaced);
    EXPECT_EQ(holdZero.combined(), 0.0);
    holdZero.beginStep(2, 0.02);
    EXPECT_EQ(holdZero.offer("r", "s", 2, 0.02, 0.7), Verdict::AcceptedReplaced);  // beyond output_limit
    EXPECT_EQ(holdZero.combined(), 0.0);
    EXPECT_EQ(holdZero.counters().badValues, 2u);

    settings.badValuePolicy = config::CosimSettings::BadValuePolicy::HoldLast;
    OutputGate holdLast("r", {"s"}, settings);
    holdLast.beginStep(0, 0.0);
    holdLast.offer("r", "s", 0, 0.0, 0.1);
    holdLast.beginStep(1, 0.01);
    EXPECT_EQ(holdLast.offer("r", "s", 1, 0.01, INFINITY), Verdict::AcceptedReplaced);
    EXPECT_DOUBLE_EQ(holdLast.combined(), 0.1);
}

TEST(OutputGate, AHandedOverStabilizerIsAnsweredForByTheSubstituteAndItsOwnAnswersAreIgnored) {
    OutputGate gate("r", {"a", "b"}, config::CosimSettings{});
    EXPECT_FALSE(gate.handOver("stranger"));
    EXPECT_FALSE(gate.anyHandedOver());
    gate.beginStep(3, 0.03);
    EXPECT_EQ(gate.offer("r", "a", 3, 0.03, 0.01), Verdict::Accepted);
    ASSERT_TRUE(gate.handOver("b"));  // b found dead while step 3 waits for it
    EXPECT_FALSE(gate.complete());
    gate.substitute(0.04);
    ASSERT_TRUE(gate.complete());
    EXPECT_DOUBLE_EQ(gate.combined(), 0.05);
    gate.beginStep(4, 0.04);
    gate.substitute(-0.02);
    EXPECT_FALSE(gate.complete());  // a still answers for itself
    EXPECT_EQ(gate.offer("r", "b", 4, 0.04, 0.09), Verdict::HandedOver);  // b was not dead after all: ignored
    EXPECT_EQ(gate.offer("r", "a", 4, 0.04, 0.03), Verdict::Accepted);
    ASSERT_TRUE(gate.complete());
    EXPECT_DOUBLE_EQ(gate.combined(), 0.01);
    EXPECT_EQ(gate.counters().ignoredAfterHandOver, 1u);
    EXPECT_EQ(gate.counters().total(), 0u);  // not a dropped sample
}

// A StabilizerOutput of another layout under the same type name (Fast DDS 2.9
// matches by name): its time_s is not the state's, and it must neither be
// applied nor block the real answer (tests/services/rogue_layout_test.sh does
// it over DDS).
TEST(OutputGate, AnAnswerWhoseTimeIsNotItsStatesIsDroppedAndTheRealAnswerStillCounts) {
    OutputGate gate("r", {"a"}, config::CosimSettings{});
    gate.beginStep(7, 0.07);
    // time_s and upss_pu swapped, as such a sample is read.
    EXPECT_EQ(gate.offer("r", "a", 7, 0.05, 0.07), Verdict::Inconsistent);
    EXPECT_FALSE(gate.complete());
    EXPECT_EQ(gate.offer("r", "a", 7, 0.07 + 0.5 * OutputGate::kTimeToleranceS, 0.05), Verdict::Accepted);
    EXPECT_TRUE(gate.complete());
    EXPECT_DOUBLE_EQ(gate.combined(), 0.05);
    EXPECT_EQ(gate.offer("r", "a", 7, std::nan(""), 0.05), Verdict::Inconsistent);  // NaN is no time either
    EXPECT_EQ(gate.counters().droppedInconsistent, 2u);
    EXPECT_EQ(gate.counters().total(), 2u);
}

TEST(StateTime, IsTheStepTimesTheExchangeStepWithinAMicrosecond) {
    EXPECT_TRUE(stateTimeConsistent(0, 0.0, 0.01));
    EXPECT_TRUE(stateTimeConsistent(1234, 1234 * 0.01, 0.01));
    EXPECT_TRUE(stateTimeConsistent(1234, 12.34, 0.01));  // k h computed another way
    EXPECT_FALSE(stateTimeConsistent(1234, 12.35, 0.01));
    EXPECT_FALSE(stateTimeConsistent(3, 0.0312, 0.01));  // a value of another field
    EXPECT_FALSE(stateTimeConsistent(3, std::nan(""), 0.01));
}

TEST(OutputGate, WaitsForEveryStabilizerOfTheRunAndSumsThem) {
    OutputGate gate("r", {"a", "b"}, config::CosimSettings{});
    gate.beginStep(0, 0.0);
    gate.offer("r", "a", 0, 0.0, 0.01);
    EXPECT_FALSE(gate.complete());
    gate.offer("r", "b", 0, 0.0, 0.02);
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

namespace {

// Forwards to a stabilizer and records what it returned at each step: the
// applied values are then checked against the stabilizer's own outputs.
class Recording : public stabilizers::Stabilizer {
public:
    explicit Recording(stabilizers::Stabilizer& inner) : inner_(inner) {}
    std::string kind() const override { return inner_.kind(); }
    void reset() override { inner_.reset(); }
    double step(const stabilizers::StabilizerInput& in) override {
        outputs.push_back(inner_.step(in));
        return outputs.back();
    }
    std::vector<double> outputs;

private:
    stabilizers::Stabilizer& inner_;
};

// An untrained neural PSS (fixed seeds): its output is a nonlinear function
// of the speed history, so a wrong step index shows as a wrong value. The
// supervisor and the rate limit are off: the ann's own output is applied.
stabilizers::ann::AnnModel untrainedModel() {
    namespace ann = stabilizers::ann;
    ann::NarxIdentifier id({2, 4}, 0.01, ann::MinMax{0.99, 1.01}, ann::MinMax{-0.1, 0.1});
    id.network().initialise(1);
    id.residualSigmaPu = 1e-4;
    ann::NeuralController nc({2, 2, 4}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(2);
    return {id, nc};
}

std::vector<StepState> annRun(int delaySteps, std::vector<double>& annOutputs) {
    config::Scenario sc = cosimScenario();
    sc.simulation.tEndS = 3.0;
    sc.cosim.computationDelaySteps = delaySteps;
    stabilizers::ann::AssuranceSettings free;
    free.supervisorEnabled = false;
    free.rateLimitPuPerS = 0.0;
    stabilizers::ann::AnnStabilizer ann(untrainedModel(), nullptr, free, sc.cosim.exchangeStepS);
    Recording rec(ann);
    std::vector<StepState> states;
    runDirect(sc, rec, [&](const StepState& s) { states.push_back(s); });
    annOutputs = rec.outputs;
    return states;
}

}  // namespace

TEST(Lockstep, ComputationDelayWithTheNeuralPssAppliesItsOutputOfDStepsBefore) {
    for (int d : {1, 3}) {
        std::vector<double> u;
        const auto states = annRun(d, u);
        ASSERT_EQ(states.size(), 301u);
        ASSERT_EQ(u.size(), 300u);  // one answer per exchange step, none at the final state
        // Expected by the protocol's definition (services/lockstep.h): upss in
        // state k+1 is what was held over step k, u(k - d), zero before.
        int nonZero = 0;
        for (std::size_t k = 0; k + 1 < states.size(); ++k) {
            const double expected = k >= static_cast<std::size_t>(d) ? u[k - static_cast<std::size_t>(d)] : 0.0;
            EXPECT_EQ(states[k + 1].outputs.upssPu, expected) << "d " << d << ", step " << k;
            nonZero += expected != 0.0;
        }
        EXPECT_GT(nonZero, 250) << "the check above is not about zeros only";
        // Consecutive outputs differ, so a delay off by one step would be seen.
        int changes = 0;
        for (std::size_t k = 1; k < u.size(); ++k) changes += u[k] != u[k - 1];
        EXPECT_GT(changes, 250) << "d " << d;
    }
}
