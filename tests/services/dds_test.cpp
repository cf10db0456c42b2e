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
plant::Scenario shortScenario(double tEnd = 3.0, double exchangeStep = 0.01, const char* faultX = nullptr,
                              const char* timeout = nullptr) {
    const plant::Scenario base = plant::loadScenario(STABNET_SOURCE_DIR "/scenarios/cosim_cpss_a.yaml");
    YAML::Node y = YAML::Load(base.text);
    y["simulation"]["t_end"] = tEnd;
    y["cosim"]["exchange_step"] = exchangeStep;
    if (faultX) y["events"][0]["X"] = faultX;
    if (timeout) y["cosim"]["timeout"] = timeout;
    YAML::Emitter out;
    out << y;
    return plant::parseScenario(out.c_str(), "variant of cosim_cpss_a.yaml");
}

std::vector<StepState> direct(const plant::Scenario& sc) {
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
DdsRun runOverDds(const plant::Scenario& sc, const std::string& partition, const std::string& tag) {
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
    const plant::Scenario sc = shortScenario();
    const DdsRun run = runOverDds(sc, "t-identical", "a");
    EXPECT_EQ(run.report.outcome, "stable");
    EXPECT_EQ(run.report.steps, 300u);
    EXPECT_EQ(run.report.counters.total(), 0u);
    expectIdentical(run.states, direct(sc));
}

TEST(Lockstep, OneMillisecondExchangeStepWorks) {
    const plant::Scenario sc = shortScenario(0.5, 0.001);
    const DdsRun run = runOverDds(sc, "t-1ms", "ms");
    EXPECT_EQ(run.report.steps, 500u);
    expectIdentical(run.states, direct(sc));
}

TEST(Lockstep, TwoRunsAtOnceAreIsolatedAndEachMatchesItsOwnReference) {
    const plant::Scenario a = shortScenario();
    const plant::Scenario b = shortScenario(3.0, 0.01, "0.8");  // a milder fault: a different trajectory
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
    const plant::Scenario sc = shortScenario();
    const std::string partition = "t-garbage";
    std::atomic<bool> done{false};
    std::atomic<int> injected{0};
    // An intruder in the same partition: for every plant state it sees, it
    // sends an answer from another run, one from an unknown stabilizer (NaN),
    // one for a step long gone and one for a step far ahead.
    std::thread intruder([&] {
        services::dds::Participant p(local(partition), "intruder");
        services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states(p, topic::kPlantState, "step_reader");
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
        states_(participant_, topic::kPlantState, "step_reader"),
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
    const plant::Scenario sc = shortScenario(3.0, 0.01, nullptr, "0.5");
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
