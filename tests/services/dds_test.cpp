// Lockstep over Fast DDS, all on this host (shared memory and 127.0.0.1):
// every mode gives the reference trajectory to the last bit; runs are
// isolated by partition; garbage on the step topics is dropped and counted;
// a silent stabilizer ends the run; a missing kind fails fast.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <thread>

#include "services/plant_service.h"
#include "services/run_controller.h"
#include "services/stabilizer_service.h"
#include "stabilizers/registry.h"

#include <set>

using namespace stabnet;
using namespace stabnet::services;

namespace {

constexpr int kTestDomain = 17;

services::dds::ConnectionSettings local(const std::string& partition) {
    services::dds::ConnectionSettings s;
    s.domainId = kTestDomain;
    s.partition = partition;
    s.localOnly = true;
    return s;
}

// The scenario travels as text, so variants are made by editing the text.
config::Scenario shortScenario(double tEnd = 3.0, double exchangeStep = 0.01, const char* faultX = nullptr,
                              const char* timeout = nullptr) {
    const config::Scenario base = config::loadScenario(STABNET_SOURCE_DIR "/scenarios/cosim_cpss_a.yaml");
    YAML::Node y = YAML::Load(base.text);
    y["simulation"]["t_end"] = tEnd;
    y["cosim"]["exchange_step"] = exchangeStep;
    if (faultX) y["events"][0]["X"] = faultX;
    if (timeout) y["cosim"]["timeout"] = timeout;
    YAML::Emitter out;
    out << y;
    return config::parseScenario(out.c_str(), "variant of cosim_cpss_a.yaml");
}

std::vector<StepState> direct(const config::Scenario& sc) {
    std::vector<StepState> states;
    runDirect(sc, [&](const StepState& s) { states.push_back(s); });
    return states;
}

bool sameBits(const StepState& a, const StepState& b) {
    const auto &x = a.outputs, &y = b.outputs;
    return a.step == b.step && a.finalStep == b.finalStep && x.tS == y.tS && x.omegaPu == y.omegaPu &&
           x.dwPu == y.dwPu && x.deltaRad == y.deltaRad && x.pePu == y.pePu && x.qePu == y.qePu &&
           x.vtPu == y.vtPu && x.efdPu == y.efdPu && x.ifdPu == y.ifdPu && x.pmPu == y.pmPu && x.tePu == y.tePu &&
           x.upssPu == y.upssPu;
}

void expectIdentical(const std::vector<StepState>& got, const std::vector<StepState>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < got.size(); ++k) ASSERT_TRUE(sameBits(got[k], want[k])) << "first difference at step " << k;
}

struct DdsRun {
    std::vector<StepState> states;
    RunReport report;
};

// A plant and a stabilizer service in threads, driven by a controller.
DdsRun runOverDds(const config::Scenario& sc, const std::string& partition, const std::string& tag) {
    const auto s = local(partition);
    PlantService plantService(s, "plant-" + tag);
    StabilizerService stabilizerService(s, "stabilizer-" + tag, sc.cosim.stabilizer.kind);
    std::thread p([&] { plantService.serve(true); }), q([&] { stabilizerService.serve(true); });
    DdsRun run;
    try {
        RunController controller(s, "controller-" + tag);
        run.report = controller.execute(sc, "run-" + tag, [&](const StepState& st) { run.states.push_back(st); });
    } catch (...) {
        stopRequested() = true;
        p.join();
        q.join();
        stopRequested() = false;
        throw;
    }
    p.join();
    q.join();
    return run;
}

}  // namespace

TEST(Lockstep, OverDdsIsBitIdenticalToTheInProcessReference) {
    const config::Scenario sc = shortScenario();
    const DdsRun run = runOverDds(sc, "t-identical", "a");
    EXPECT_EQ(run.report.outcome, "stable");
    EXPECT_EQ(run.report.steps, 300u);
    EXPECT_EQ(run.report.counters.total(), 0u);
    expectIdentical(run.states, direct(sc));
}

TEST(Lockstep, OneMillisecondExchangeStepWorks) {
    const config::Scenario sc = shortScenario(0.5, 0.001);
    const DdsRun run = runOverDds(sc, "t-1ms", "ms");
    EXPECT_EQ(run.report.steps, 500u);
    expectIdentical(run.states, direct(sc));
}

TEST(Lockstep, TwoRunsAtOnceAreIsolatedAndEachMatchesItsOwnReference) {
    const config::Scenario a = shortScenario();
    const config::Scenario b = shortScenario(3.0, 0.01, "0.8");  // a milder fault: a different trajectory
    DdsRun runA, runB;
    std::string errA, errB;
    auto guarded = [](auto f, std::string& err) {
        try {
            f();
        } catch (const std::exception& e) {
            err = e.what();
        }
    };
    std::thread ta([&] { guarded([&] { runA = runOverDds(a, "t-iso-1", "iso1"); }, errA); });
    std::thread tb([&] { guarded([&] { runB = runOverDds(b, "t-iso-2", "iso2"); }, errB); });
    ta.join();
    tb.join();
    ASSERT_EQ(errA + errB, "");
    expectIdentical(runA.states, direct(a));
    expectIdentical(runB.states, direct(b));
    EXPECT_EQ(runA.report.counters.total() + runB.report.counters.total(), 0u);
    EXPECT_FALSE(sameBits(runA.states[100], runB.states[100]));
}

TEST(Lockstep, GarbageOnTheOutputTopicIsDroppedAndCountedAndChangesNothing) {
    const config::Scenario sc = shortScenario();
    const std::string partition = "t-garbage";
    std::atomic<bool> done{false};
    std::atomic<int> injected{0};
    // An intruder in the same partition: for every plant state it sees, it
    // sends an answer from another run, one from an unknown stabilizer (NaN),
    // one for a step long gone and one for a step far ahead.
    std::thread intruder([&] {
        services::dds::Participant p(local(partition), "intruder");
        services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states(p, topic::kPlantState, "lockstep_reader");
        services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> out(p, topic::kStabilizerOutput,
                                                                                  "step_writer");
        cosim::PlantState st;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (!done && std::chrono::steady_clock::now() < deadline) {
            if (!states.wait(std::chrono::milliseconds(50))) continue;
            while (states.take(st)) {
                if (st.final_step()) continue;
                auto send = [&](const char* run, const char* who, std::uint64_t step, double u) {
                    cosim::StabilizerOutput o;
                    o.run_id(run);
                    o.stabilizer_id(who);
                    o.step(step);
                    o.upss_pu(u);
                    out.write(o);
                };
                send("another-run", "stabilizer-g", st.step(), 0.09);
                send(st.run_id().c_str(), "intruder", st.step(), std::nan(""));
                send(st.run_id().c_str(), "stabilizer-g", st.step() + 100000, 0.09);
                if (st.step() > 0) send(st.run_id().c_str(), "stabilizer-g", st.step() - 1, 0.09);
                ++injected;
            }
        }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the intruder be discovered
    const DdsRun run = runOverDds(sc, partition, "g");
    done = true;
    intruder.join();
    expectIdentical(run.states, direct(sc));
    ASSERT_GT(injected.load(), 10);
    const SampleCounters& c = run.report.counters;
    EXPECT_GT(c.droppedOtherRun, 0u);
    EXPECT_GT(c.droppedUnknownSender, 0u);
    EXPECT_GT(c.droppedFuture, 0u);
    EXPECT_GT(c.droppedStale, 0u);
    EXPECT_EQ(c.badValues, 0u);  // the NaN came from an unknown sender: never even judged
    EXPECT_FALSE(run.report.flagged);
}

namespace {
// Says READY for every run it is asked to join and then never answers.
class SilentStabilizer : public ServiceBase {
public:
    SilentStabilizer(const services::dds::ConnectionSettings& s, const std::string& id) : ServiceBase(s, id, "stabilizer", "cpss"),
        states_(participant_, topic::kPlantState, "lockstep_reader"),
        outputs_(participant_, topic::kStabilizerOutput, "step_writer") {}
    void serveOnce() {
        announce(cosim::SERVICE_IDLE);
        cosim::RunControl c;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (std::chrono::steady_clock::now() < deadline) {
            if (!nextCommand(c, std::chrono::milliseconds(50))) continue;
            if (c.command() == cosim::RUN_PREPARE && addressedToMe(c)) {
                announce(cosim::SERVICE_READY, c.run_id().to_string());
                return;
            }
        }
    }

private:
    services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
};
}  // namespace

TEST(Lockstep, ASilentStabilizerEndsTheRunWithAReason) {
    const config::Scenario sc = shortScenario(3.0, 0.01, nullptr, "0.5");
    const auto s = local("t-silent");
    PlantService plantService(s, "plant-silent");
    SilentStabilizer silent(s, "stabilizer-silent");
    std::thread p([&] { plantService.serve(true); }), q([&] { silent.serveOnce(); });
    RunController controller(s, "controller-silent");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-silent", [&](const StepState& st) { states.push_back(st); });
    p.join();
    q.join();
    EXPECT_EQ(r.outcome, "aborted");
    EXPECT_NE(r.reason.find("stabilizer silent"), std::string::npos) << r.reason;
    ASSERT_FALSE(states.empty());
    EXPECT_TRUE(states.back().finalStep);
}

TEST(Lockstep, AKindThatNoServiceOffersFailsFastListingWhatIsThere) {
    const auto s = local("t-missing");
    PlantService plantService(s, "plant-lonely");
    std::thread p([&] { plantService.serve(true); });
    RunController controller(s, "controller-missing");
    try {
        controller.execute(shortScenario(), "run-missing", nullptr, std::chrono::seconds(2));
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("stabilizer of kind 'cpss'"), std::string::npos) << what;
        EXPECT_NE(what.find("plant-lonely (plant"), std::string::npos) << what;
    }
    stopRequested() = true;
    p.join();
    stopRequested() = false;
}

namespace {
// A stabilizer behind a lossy link: the first copy of every 7th plant state
// never reaches it. Otherwise it follows the protocol (docs/PROTOCOL.md),
// including its rule for a repeated state.
class LossyStabilizer : public ServiceBase {
public:
    LossyStabilizer(const services::dds::ConnectionSettings& s, const std::string& id)
        : ServiceBase(s, id, "stabilizer", "cpss"),
          states_(participant_, topic::kPlantState, "lockstep_reader"),
          outputs_(participant_, topic::kStabilizerOutput, "step_writer") {}
    int lost = 0;
    void serveOnce() {
        announce(cosim::SERVICE_IDLE);
        cosim::RunControl c;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (std::chrono::steady_clock::now() < deadline && !(nextCommand(c, std::chrono::milliseconds(50)) &&
                                                              c.command() == cosim::RUN_PREPARE && addressedToMe(c))) {
        }
        const std::string runId = c.run_id().to_string();
        const config::Scenario sc = config::parseScenario(scenarioText(c), "lossy run");
        auto model = stabilizers::makeStabilizer(sc.cosim.stabilizer, c.exchange_step_s());
        announce(cosim::SERVICE_READY, runId);
        cosim::PlantState st;
        cosim::StabilizerOutput out;
        out.run_id(runId.c_str());
        out.stabilizer_id(id_.c_str());
        std::uint64_t expected = 0;
        std::set<std::uint64_t> seen;
        while (std::chrono::steady_clock::now() < deadline) {
            states_.wait(std::chrono::milliseconds(50));
            while (states_.take(st)) {
                if (st.run_id().to_string() != runId) continue;
                if (st.final_step()) return;
                if (st.step() % 7 == 3 && seen.insert(st.step()).second) {
                    ++lost;  // the first copy is lost on the way
                    continue;
                }
                if (expected > 0 && st.step() + 1 == expected) {
                    outputs_.write(out);  // repeated state: the same answer
                    continue;
                }
                if (st.step() < expected) continue;
                expected = st.step() + 1;
                out.step(st.step());
                out.time_s(st.time_s());
                out.upss_pu(model->step({st.step(), st.time_s(), st.dw_pu(), st.pe_pu(), st.vt_pu()}));
                outputs_.write(out);
            }
        }
    }

private:
    services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
};
}  // namespace

TEST(Lockstep, ALostStateIsSentAgainAndTheTrajectoryIsUnchanged) {
    const config::Scenario sc = shortScenario(1.0);
    const auto s = local("t-lossy");
    PlantService plantService(s, "plant-lossy");
    LossyStabilizer lossy(s, "stabilizer-lossy");
    std::thread p([&] { plantService.serve(true); }), q([&] { lossy.serveOnce(); });
    RunController controller(s, "controller-lossy");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-lossy", [&](const StepState& st) { states.push_back(st); });
    p.join();
    q.join();
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    expectIdentical(states, direct(sc));
    ASSERT_GT(lossy.lost, 10);
    // Every lost state was sent again. A slow answer (over 20 ms on a loaded
    // machine) is retransmitted too, and its second answer is dropped as a
    // duplicate or stale: only those extras may be counted, nothing else.
    const auto lost = static_cast<std::uint32_t>(lossy.lost);
    ASSERT_GE(r.counters.retransmittedStates, lost);
    const auto extra = r.counters.retransmittedStates - lost;
    EXPECT_LE(r.counters.droppedDuplicate + r.counters.droppedStale, extra);
    EXPECT_EQ(r.counters.droppedOtherRun + r.counters.droppedFuture + r.counters.droppedUnknownSender + r.counters.badValues, 0u);
}

TEST(Lockstep, AStabilizerAnswersARepeatedStateWithTheSameOutputWithoutSteppingAgainAndEndsOnTheResult) {
    // This test plays the plant: PREPARE to a real cpss service, states 0..5
    // with step 3 sent twice, and the answers compared with the CPSS stepped
    // once per step in process.
    const config::Scenario sc = shortScenario(1.0);
    const auto s = local("t-repeat");
    StabilizerService service(s, "stabilizer-repeat", "cpss");
    std::thread q([&] { service.serve(true); });
    std::vector<double> answers;
    {
        services::dds::Participant p(s, "fake-plant");
        services::dds::Writer<cosim::RunControl, cosim::RunControlPubSubType> control(p, topic::kRunControl, "state_writer");
        services::dds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> status(p, topic::kServiceStatus,
                                                                                           "state_reader");
        services::dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType> states(p, topic::kPlantState, "step_writer");
        services::dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs(p, topic::kStabilizerOutput,
                                                                                                  "lockstep_reader");
        cosim::RunControl c;
        c.run_id("run-repeat");
        c.command(cosim::RUN_PREPARE);
        c.plant_id("fake-plant");
        c.stabilizer_ids().push_back("stabilizer-repeat");
        c.exchange_step_s(sc.cosim.exchangeStepS);
        c.scenario_yaml().assign(sc.text.begin(), sc.text.end());
        control.write(c);
        bool ready = false;
        cosim::ServiceStatus st;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (!ready && std::chrono::steady_clock::now() < deadline) {
            status.wait(std::chrono::milliseconds(50));
            while (status.take(st)) ready = ready || (st.state() == cosim::SERVICE_READY && st.run_id().to_string() == "run-repeat");
        }
        ASSERT_TRUE(ready);
        while (states.matchedReaders() < 1 && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        const std::vector<std::uint64_t> sent{0, 1, 2, 3, 3, 4, 5};
        for (std::uint64_t k : sent) {
            cosim::PlantState m;
            m.run_id("run-repeat");
            m.step(k);
            m.time_s(0.01 * static_cast<double>(k));
            m.dw_pu(1e-6 * static_cast<double>(k + 1));  // a ramp, so every step changes the CPSS state
            m.pe_pu(0.9);
            m.vt_pu(1.0);
            states.write(m);
            cosim::StabilizerOutput o;
            bool got = false;
            while (!got && std::chrono::steady_clock::now() < deadline) {
                outputs.wait(std::chrono::milliseconds(20));
                while (outputs.take(o)) {
                    EXPECT_EQ(o.step(), k);
                    answers.push_back(o.upss_pu());
                    got = true;
                }
            }
            ASSERT_TRUE(got) << "no answer for step " << k;
        }
        // The final state "is lost" (never sent): the run's result, which is
        // reliable, ends the service's run all the same, well within the 60 s
        // it would otherwise wait for a silent plant.
        services::dds::Writer<cosim::RunResult, cosim::RunResultPubSubType> results(p, topic::kRunResult, "state_writer");
        cosim::RunResult result;
        result.run_id("run-repeat");
        result.outcome("stable");
        const auto ended = std::chrono::steady_clock::now();
        results.write(result);
        q.join();
        EXPECT_LT(std::chrono::steady_clock::now() - ended, std::chrono::seconds(10));
    }
    auto reference = stabilizers::makeStabilizer(sc.cosim.stabilizer, sc.cosim.exchangeStepS);
    std::vector<double> want;
    for (std::uint64_t k = 0; k <= 5; ++k)
        want.push_back(reference->step({k, 0.01 * static_cast<double>(k), 1e-6 * static_cast<double>(k + 1), 0.9, 1.0}));
    ASSERT_EQ(answers.size(), 7u);
    EXPECT_EQ(answers[3], want[3]);
    EXPECT_EQ(answers[4], want[3]);  // the repeat: same bits
    EXPECT_EQ(answers[5], want[4]);  // and the model was not stepped twice
    EXPECT_EQ(answers[6], want[5]);
    EXPECT_NE(want[4], want[3]);
}
