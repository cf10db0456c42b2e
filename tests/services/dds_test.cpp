// Lockstep over Fast DDS, all on this host (shared memory and 127.0.0.1):
// every mode gives the reference trajectory to the last bit; runs are
// isolated by partition; garbage on the step topics is dropped and counted;
// a silent stabilizer ends the run; a missing kind fails fast.
//
// Two test suites at once on one host (two CI jobs, two users) never meet:
// every partition here is this process's own (its pid and a random number).
// No thread is ever destroyed joinable (std::terminate): they are all in a
// TestThreads, which on the way out of a test (a failed ASSERT_*, an
// exception, a timeout) tells them to stop and joins them, so the test fails
// with its message.
#include <gtest/gtest.h>

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "services/liveliness.h"
#include "services/plant_service.h"
#include "services/run_controller.h"
#include "services/stabilizer_service.h"
#include "services/training_client.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/registry.h"
#include "tests/services/reordering_transport.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <random>
#include <set>

using namespace stabnet;
using namespace stabnet::services;

namespace {

constexpr int kTestDomain = 17;

// The partition `name` of this test process: the same name gives the same
// partition within the process, never the one of another process (another
// test suite running at the same time on this host).
std::string processPartition(const std::string& name) {
    static const std::string suffix = "-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
    return name + suffix;
}

services::dds::ConnectionSettings local(const std::string& partition) {
    services::dds::ConnectionSettings s;
    s.domainId = kTestDomain;
    s.partition = processPartition(partition);
    s.localOnly = true;
    return s;
}

// stopRequested() (process wide, watched by the services, the controller,
// the training client and this file's loops) for as long as one of these
// lives; two at once (two runs at once) do not clear each other's.
class StopRequest {
public:
    StopRequest() {
        std::lock_guard<std::mutex> lock(mutex());
        if (count()++ == 0) stopRequested() = true;
    }
    ~StopRequest() {
        std::lock_guard<std::mutex> lock(mutex());
        if (--count() == 0) stopRequested() = false;
    }
    StopRequest(const StopRequest&) = delete;
    StopRequest& operator=(const StopRequest&) = delete;

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& count() {
        static int n = 0;
        return n;
    }
};

// Threads of a test, never destroyed joinable. join() is the normal end:
// each must end by itself within the limit (a once-service after its run),
// else the test fails and they are told to stop. The destructor (an ASSERT_*
// returned early, an exception) tells those still running to stop and joins
// them. An exception out of a thread's body fails the test with its message.
class TestThreads {
public:
    TestThreads() = default;
    TestThreads(const TestThreads&) = delete;
    TestThreads& operator=(const TestThreads&) = delete;
    ~TestThreads() { stop(); }

    template <class F>
    void start(const std::string& name, F body) {
        workers_.push_back(std::make_unique<Worker>());
        Worker* w = workers_.back().get();
        w->name = name;
        w->thread = std::thread([w, body = std::move(body)]() mutable {
            std::string error;
            try {
                body();
            } catch (const std::exception& e) {
                error = e.what();
            } catch (...) {
                error = "an exception of unknown type";
            }
            std::lock_guard<std::mutex> lock(w->mutex);
            w->error = error;
            w->ended = true;
            w->cv.notify_all();
        });
    }

    void join(std::chrono::seconds limit) {
        const auto deadline = std::chrono::steady_clock::now() + limit;
        for (auto& w : workers_) {
            if (!w->thread.joinable()) continue;
            bool ended;
            {
                std::unique_lock<std::mutex> lock(w->mutex);
                ended = w->cv.wait_until(lock, deadline, [&] { return w->ended; });
            }
            if (!ended) {
                ADD_FAILURE() << w->name << " still running after " << limit.count() << " s: told to stop";
                stop();
                return;
            }
            finish(*w);
        }
    }

    void stop() {
        if (std::none_of(workers_.begin(), workers_.end(), [](const auto& w) { return w->thread.joinable(); })) return;
        const StopRequest request;
        for (auto& w : workers_)
            if (w->thread.joinable()) finish(*w);
    }

private:
    struct Worker {
        std::string name;
        std::thread thread;
        std::mutex mutex;
        std::condition_variable cv;
        bool ended = false;
        std::string error;
    };
    static void finish(Worker& w) {
        w.thread.join();
        if (!w.error.empty()) ADD_FAILURE() << w.name << " failed: " << w.error;
    }
    std::vector<std::unique_ptr<Worker>> workers_;
};

// How long a service has, after its run's result, to end by itself.
constexpr std::chrono::seconds kServiceEnds{60};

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
    // Whoever runs services needs only the Service interface.
    std::unique_ptr<Service> plantService = std::make_unique<PlantService>(s, "plant-" + tag);
    std::unique_ptr<Service> stabilizerService = std::make_unique<StabilizerService>(s, "stabilizer-" + tag, sc.cosim.stabilizer.kind);
    TestThreads services;  // an exception from the controller: stopped and joined
    services.start("plant-" + tag, [&] { plantService->serve(true); });
    services.start("stabilizer-" + tag, [&] { stabilizerService->serve(true); });
    DdsRun run;
    RunController controller(s, "controller-" + tag);
    run.report = controller.execute(sc, "run-" + tag, [&](const StepState& st) { run.states.push_back(st); });
    services.join(kServiceEnds);
    return run;
}

}  // namespace

// The orchestrator's work queue: a plant and a stabilizer are claimed
// together or not at all, so two workers never share one; released ids are
// free again. (The claims across hosts: ctest scale_out_work_queue.)
TEST(ServiceClaims, ClaimAllOrNoneAndReleaseFreesThem) {
    services::ServiceClaims claims;
    EXPECT_TRUE(claims.claim({"w1-plant", "w1-cpss"}));
    EXPECT_FALSE(claims.claim({"w2-plant", "w1-cpss"}));  // the stabilizer is held: neither is taken
    EXPECT_FALSE(claims.held("w2-plant"));
    EXPECT_TRUE(claims.claim({"w2-plant", "w2-cpss"}));
    claims.release({"w1-plant", "w1-cpss"});
    EXPECT_FALSE(claims.held("w1-cpss"));
    EXPECT_TRUE(claims.held("w2-cpss"));
    EXPECT_TRUE(claims.claim({"w1-plant", "w1-cpss"}));
}

// A heartbeat that lapses (a starved or paused process) and then comes
// again: the watch must say "lost" while it is out, and "alive" once it is
// back. A watch that kept it lost would make the orchestrator find no idle
// service beside one that its statuses call idle, as a secure run across
// namespace hosts once did (2026-12-18: "no idle plant found within 15 s",
// which, as that error was worded then, may have meant the stabilizer).
TEST(ServiceLiveliness, AHeartbeatThatLapsesIsLostAndWhenItComesAgainItIsAliveAgain) {
    const auto settings = local("liveliness-regain");
    services::dds::Participant watcherParticipant(settings, "watcher");
    ServiceLiveliness watch(watcherParticipant);
    services::dds::Participant serviceParticipant(settings, "paused-service");
    services::dds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> heartbeat(
        serviceParticipant, topic::kServiceHeartbeat, "heartbeat_writer");
    cosim::ServiceStatus status;
    status.service_id("paused-1");
    heartbeat.write(status);
    const auto lease = heartbeat.livelinessLease();
    ASSERT_LT(lease, std::chrono::seconds(1));
    // The service's heartbeat thread, as ServiceBase runs it: an assertion
    // every tenth of the lease, for `d`.
    auto assertFor = [&](std::chrono::milliseconds d) {
        const auto end = std::chrono::steady_clock::now() + d;
        while (std::chrono::steady_clock::now() < end) {
            heartbeat.assertLiveliness();
            std::this_thread::sleep_for(lease / 10);
        }
    };
    assertFor(std::chrono::milliseconds(1500));  // discovered, matched, its sample taken
    EXPECT_FALSE(watch.lost("paused-1"));
    std::this_thread::sleep_for(4 * lease);  // paused: no assertion
    EXPECT_TRUE(watch.lost("paused-1")) << "a lease run out for " << 4 * lease.count() / 1000000 << " ms is not seen";
    bool back = false;
    for (int i = 0; i < 30 && !back; ++i) {  // at most 3 s
        assertFor(std::chrono::milliseconds(100));
        back = !watch.lost("paused-1");
    }
    EXPECT_TRUE(back) << "a heartbeat asserted again for 3 s is still lost";
}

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
    TestThreads runs;
    runs.start("run iso1", [&] { guarded([&] { runA = runOverDds(a, "t-iso-1", "iso1"); }, errA); });
    runs.start("run iso2", [&] { guarded([&] { runB = runOverDds(b, "t-iso-2", "iso2"); }, errB); });
    runs.join(std::chrono::seconds(100));
    ASSERT_EQ(errA + errB, "");
    ASSERT_GT(runA.states.size(), 100u);
    ASSERT_GT(runB.states.size(), 100u);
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
    TestThreads intruder;
    intruder.start("intruder", [&] {
        services::dds::Participant p(local(partition), "intruder");
        services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states(p, topic::kPlantState, "lockstep_reader");
        services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> out(p, topic::kStabilizerOutput,
                                                                                  "step_writer");
        cosim::PlantState st;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (!done && !stopRequested() && std::chrono::steady_clock::now() < deadline) {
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
    intruder.join(std::chrono::seconds(10));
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
// Says READY for every run it is asked to join and then never answers; its
// run ends with the run's result (or after 30 s).
class SilentStabilizer : public ServiceBase {
public:
    SilentStabilizer(const services::dds::ConnectionSettings& s, const std::string& id) : ServiceBase(s, id, "stabilizer", "cpss"),
        states_(participant_, topic::kPlantState, "lockstep_reader"),
        outputs_(participant_, topic::kStabilizerOutput, "step_writer"),
        results_(participant_, topic::kRunResult, "state_reader") {}

private:
    void prepare(const cosim::RunControl&) override {}
    void serveRun(const cosim::RunControl& c) override {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        cosim::RunResult r;
        while (std::chrono::steady_clock::now() < deadline && !stopRequested()) {
            while (results_.take(r))
                if (r.run_id() == c.run_id()) return;
            results_.wait(std::chrono::milliseconds(50));
        }
    }
    services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    services::dds::Reader<cosim::RunResult, cosim::RunResultPubSubType> results_;
};
}  // namespace

TEST(Lockstep, ASilentStabilizerEndsTheRunWithAReason) {
    const config::Scenario sc = shortScenario(3.0, 0.01, nullptr, "0.5");
    const auto s = local("t-silent");
    PlantService plantService(s, "plant-silent");
    SilentStabilizer silent(s, "stabilizer-silent");
    TestThreads services;
    services.start("plant-silent", [&] { plantService.serve(true); });
    services.start("stabilizer-silent", [&] { silent.serve(true); });
    RunController controller(s, "controller-silent");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-silent", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(r.outcome, "aborted");
    EXPECT_NE(r.reason.find("stabilizer silent"), std::string::npos) << r.reason;
    ASSERT_FALSE(states.empty());
    EXPECT_TRUE(states.back().finalStep);
}

// Every controller in a partition reads every run's record (the plant's
// record topic is one for all runs). A controller that sits idle while
// another runs (a worker of the orchestrator between its runs) must not hold
// those chunks: its reader is reliable and KEEP_ALL, and once it is full
// (256 chunks of 256 states) it stops acknowledging, the plant's writer
// blocks and the other controller's run aborts after 10 s ("a recorder on
// stabnet/plant_record stopped acknowledging"; seen across namespace hosts
// with DDS Security, where runs overlap longer). The plant's writer holds 64
// more: 100,000 steps are 391 chunks.
TEST(Lockstep, AnIdleControllerDoesNotHoldUpAnotherControllersRunWithTheRecordsItDoesNotRead) {
    const config::Scenario longRun = shortScenario(1000.0);
    // As between processes: within one, Fast DDS hands a sample to a reader
    // directly, and a full reader then holds nobody up.
    const services::testing::NoIntraprocessDelivery overTheWire;
    const auto s = local("t-idle-recorder");
    RunController idle(s, "controller-idle");
    std::uint64_t recorded = 0, nextStep = 0;
    bool contiguous = true;
    RunReport r;
    {
        PlantService plantService(s, "plant-long");
        StabilizerService stabilizerService(s, "stabilizer-long", longRun.cosim.stabilizer.kind);
        TestThreads services;
        services.start("plant-long", [&] { plantService.serve(true); });
        services.start("stabilizer-long", [&] { stabilizerService.serve(true); });
        RunController busy(s, "controller-busy-recorder");
        r = busy.execute(longRun, "run-long", [&](const StepState& st) {
            contiguous = contiguous && (st.step == nextStep || (st.finalStep && st.step + 1 == nextStep));
            nextStep = st.step + 1;
            ++recorded;
        });
        services.join(kServiceEnds);
    }
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    EXPECT_EQ(r.steps, 100000u);
    EXPECT_TRUE(contiguous);
    EXPECT_GE(recorded, 100000u);
    // The idle controller's own next run is whole and has nothing of the other one's.
    const config::Scenario sc = shortScenario();
    PlantService plantService(s, "plant-after");
    StabilizerService stabilizerService(s, "stabilizer-after", sc.cosim.stabilizer.kind);
    TestThreads services;
    services.start("plant-after", [&] { plantService.serve(true); });
    services.start("stabilizer-after", [&] { stabilizerService.serve(true); });
    std::vector<StepState> states;
    const RunReport own = idle.execute(sc, "run-after", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(own.outcome, "stable");
    expectIdentical(states, direct(sc));
}

// STABNET_DDS_DISCOVERY_LOG: a line per participant discovered and gone,
// naming it, from the participant that saw it (docs/DEPLOY.md); without DDS
// Security no handshake is ever reported unfinished.
TEST(DiscoveryLog, EachParticipantLogsThePeersItDiscoversAndThoseThatLeave) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("stabnet_discovery_" + std::to_string(::getpid()) + ".log")).string();
    std::filesystem::remove(path);
    auto contents = [&] {
        std::ifstream in(path);
        std::stringstream text;
        text << in.rdbuf();
        return text.str();
    };
    auto waitFor = [&](const std::string& what) {
        for (int i = 0; i < 200 && contents().find(what) == std::string::npos; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return contents().find(what) != std::string::npos;
    };
    ASSERT_EQ(::setenv("STABNET_DDS_DISCOVERY_LOG", path.c_str(), 1), 0);
    auto a = std::make_unique<services::dds::Participant>(local("t-discovery"), "discovery-a");
    auto b = std::make_unique<services::dds::Participant>(local("t-discovery"), "discovery-b");
    ::unsetenv("STABNET_DDS_DISCOVERY_LOG");
    EXPECT_TRUE(waitFor("discovery-a: participant discovered")) << contents();
    EXPECT_TRUE(waitFor("'discovery-b'")) << contents();
    EXPECT_TRUE(waitFor("discovery-b: participant discovered")) << contents();
    EXPECT_EQ(a->unfinishedHandshakes(), "");
    b.reset();
    EXPECT_TRUE(waitFor("discovery-a: participant removed (it left)")) << contents();
    a.reset();
    std::filesystem::remove(path);
}

TEST(Lockstep, AKindThatNoServiceOffersFailsFastListingWhatIsThere) {
    const auto s = local("t-missing");
    PlantService plantService(s, "plant-lonely");
    TestThreads services;  // serves until stopped
    services.start("plant-lonely", [&] { plantService.serve(true); });
    RunController controller(s, "controller-missing");
    try {
        controller.execute(shortScenario(), "run-missing", nullptr, std::chrono::seconds(2));
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("stabilizer of kind 'cpss'"), std::string::npos) << what;
        EXPECT_NE(what.find("plant-lonely (plant"), std::string::npos) << what;
    }
    // With claims shared between workers (the orchestrator's), a missing
    // stabilizer was reported as "no idle plant" (the plant found, the pair
    // not claimed): it must still name the stabilizer.
    RunController withClaims(s, "controller-missing-claims");
    withClaims.shareClaims(std::make_shared<ServiceClaims>());
    try {
        withClaims.execute(shortScenario(), "run-missing-claims", nullptr, std::chrono::seconds(2));
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no idle stabilizer of kind 'cpss' found"), std::string::npos) << what;
    }
    services.stop();
}

namespace {
// A stabilizer behind a lossy link: the first copy of every `period`-th
// plant state never reaches it. Otherwise it follows the protocol
// (docs/PROTOCOL.md), including its rule for a repeated state. It counts the
// lost states and those of them a later copy reached.
class LossyStabilizer : public ServiceBase {
public:
    // late: the first copy is not lost but answered 3 ms late (a slow or
    // busy stabilizer), by then the plant has sent it again.
    LossyStabilizer(const services::dds::ConnectionSettings& s, const std::string& id, std::uint64_t period = 7, bool late = false)
        : ServiceBase(s, id, "stabilizer", "cpss"),
          states_(participant_, topic::kPlantState, "lockstep_reader"),
          outputs_(participant_, topic::kStabilizerOutput, "step_writer"),
          period_(period),
          late_(late) {}
    int lost = 0, recovered = 0, repeatsAnswered = 0;

private:
    void prepare(const cosim::RunControl& c) override {
        const config::Scenario sc = config::parseScenario(scenarioText(c), "lossy run");
        model_ = stabilizers::makeStabilizer(sc.cosim.stabilizer, c.exchange_step_s());
    }
    // Its answers on this thread, from a wait on the reader (not the handler).
    void serveRun(const cosim::RunControl& c) override {
        const std::string runId = c.run_id().to_string();
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        cosim::PlantState st;
        cosim::StabilizerOutput out;
        out.run_id(runId.c_str());
        out.stabilizer_id(id_.c_str());
        std::uint64_t expected = 0;
        std::set<std::uint64_t> seen;
        while (std::chrono::steady_clock::now() < deadline && !stopRequested()) {
            states_.wait(std::chrono::milliseconds(50));
            while (states_.take(st)) {
                if (st.run_id().to_string() != runId) continue;
                if (st.final_step()) return;
                if (st.step() % period_ == 3 % period_) {
                    if (late_ && seen.insert(st.step()).second) {
                        ++lost;  // counted as affected; answered below, late
                        ++recovered;
                        std::this_thread::sleep_for(std::chrono::milliseconds(3));
                    } else if (!late_ && seen.insert(st.step()).second) {
                        ++lost;  // the first copy is lost on the way
                        continue;
                    }
                    if (st.step() == expected) ++recovered;  // the first copy of it that arrives
                }
                if (expected > 0 && st.step() + 1 == expected) {
                    outputs_.write(out);  // repeated state: the same answer
                    ++repeatsAnswered;
                    continue;
                }
                if (st.step() < expected) continue;
                expected = st.step() + 1;
                out.step(st.step());
                out.time_s(st.time_s());
                out.upss_pu(model_->step({st.step(), st.time_s(), st.dw_pu(), st.pe_pu(), st.vt_pu()}));
                outputs_.write(out);
            }
        }
    }

    std::unique_ptr<stabilizers::Stabilizer> model_;
    services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    const std::uint64_t period_;
    const bool late_;
};
}  // namespace

TEST(Lockstep, ALostStateIsSentAgainAndTheTrajectoryIsUnchanged) {
    const config::Scenario sc = shortScenario(1.0);
    const auto s = local("t-lossy");
    PlantService plantService(s, "plant-lossy");
    LossyStabilizer lossy(s, "stabilizer-lossy");
    TestThreads services;
    services.start("plant-lossy", [&] { plantService.serve(true); });
    services.start("stabilizer-lossy", [&] { lossy.serve(true); });
    RunController controller(s, "controller-lossy");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-lossy", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    expectIdentical(states, direct(sc));
    ASSERT_GT(lossy.lost, 10);
    // Every lost state was sent again (retransmitted, or, once the plant
    // sees repeats in 8 of 64 steps, as a copy sent at once: a loaded
    // machine's slow answers can add enough repeats to 1 in 7 lost).
    EXPECT_EQ(lossy.recovered, lossy.lost);
    EXPECT_GT(r.counters.retransmittedStates, 0u);
    // A second answer to a state sent again (or in copies) is counted apart,
    // never as a drop.
    EXPECT_LE(r.counters.droppedDuplicate + r.counters.droppedStale, r.counters.retransmittedStates);
    EXPECT_EQ(r.counters.droppedOtherRun + r.counters.droppedFuture + r.counters.droppedUnknownSender + r.counters.badValues, 0u);
}

// On a link that loses a third of the states, the plant sends each state in
// copies at once (2, then 3): most lost states are answered through a copy
// without waiting for a retransmission, every second answer is counted as
// an answer to a repeat, the run's record says how many copies went out,
// and the trajectory is unchanged.
TEST(Lockstep, OnALossyLinkStatesGoInCopiesAndTheTrajectoryIsUnchanged) {
    const config::Scenario sc = shortScenario(3.0);
    const auto s = local("t-copies");
    PlantService plantService(s, "plant-copies");
    LossyStabilizer lossy(s, "stabilizer-copies", 3);
    TestThreads services;
    services.start("plant-copies", [&] { plantService.serve(true); });
    services.start("stabilizer-copies", [&] { lossy.serve(true); });
    RunController controller(s, "controller-copies");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-copies", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    expectIdentical(states, direct(sc));
    ASSERT_GT(lossy.lost, 90);
    EXPECT_EQ(lossy.recovered, lossy.lost);
    EXPECT_LT(r.counters.retransmittedStates, static_cast<std::uint32_t>(lossy.lost) / 2)
        << "the copies, not retransmissions, recover most lost states";
    EXPECT_GT(lossy.repeatsAnswered, 100) << "states arrived in copies, each answered (their second answers are not drops)";
    EXPECT_EQ(r.counters.droppedDuplicate + r.counters.droppedStale, 0u);
    EXPECT_NE(r.reason.find("extra copies of states sent"), std::string::npos) << r.reason;
}

// A stabilizer that answers every third state 3 ms late (not lost): the
// plant sends those states again and gets two answers for each; that is
// lateness, not loss, and no copies go out (they would only add load to a
// slow stabilizer). Fails with the late answers counted as loss (checked).
TEST(Lockstep, LateAnswersAreNotTakenForLossNoCopiesGoOut) {
    const config::Scenario sc = shortScenario(3.0);
    const auto s = local("t-late");
    PlantService plantService(s, "plant-late");
    LossyStabilizer late(s, "stabilizer-late", 3, true);
    TestThreads services;
    services.start("plant-late", [&] { plantService.serve(true); });
    services.start("stabilizer-late", [&] { late.serve(true); });
    RunController controller(s, "controller-late");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-late", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    expectIdentical(states, direct(sc));
    ASSERT_GT(late.lost, 90);
    EXPECT_GT(r.counters.retransmittedStates, static_cast<std::uint32_t>(late.lost) / 2) << "the late states were sent again";
    EXPECT_EQ(r.reason.find("extra copies"), std::string::npos) << r.reason;
}

// Datagrams reordered on the way (tests/services/reordering_transport.h:
// every 5th datagram a channel receives is delivered after the next one),
// between a real plant service and a real CPSS service over UDP on the
// loopback: nothing is applied twice, the answers that arrive late or twice
// are counted apart from the drops, and the trajectory is unchanged.
TEST(Lockstep, ReorderedDatagramsAreNeverAppliedTwiceAndTheTrajectoryIsUnchanged) {
    const config::Scenario sc = shortScenario(2.0);
    const services::testing::NoIntraprocessDelivery overTheWire;
    auto s = local("t-reorder");
    const auto counters = std::make_shared<services::testing::ReorderCounters>();
    s.adjustParticipantQos = services::testing::reorderingTransport(counters, 5);
    PlantService plantService(s, "plant-reorder");
    StabilizerService stabilizer(s, "stabilizer-reorder", "cpss");
    TestThreads services;
    services.start("plant-reorder", [&] { plantService.serve(true); });
    services.start("stabilizer-reorder", [&] { stabilizer.serve(true); });
    RunController controller(s, "controller-reorder");
    std::vector<StepState> states;
    const RunReport r = controller.execute(sc, "run-reorder", [&](const StepState& st) { states.push_back(st); });
    services.join(kServiceEnds);
    EXPECT_EQ(r.outcome, "stable") << r.reason;
    expectIdentical(states, direct(sc));
    EXPECT_GT(counters->swapped.load(), 100u) << "of " << counters->received.load() << " datagrams";
    // A held answer comes after the state was sent again: the second answer
    // is an answer to a repeat (counted apart), never a second step.
    EXPECT_GT(r.counters.retransmittedStates, 0u);
    EXPECT_LE(r.counters.droppedDuplicate + r.counters.droppedStale, r.counters.retransmittedStates);
    EXPECT_EQ(r.counters.droppedOtherRun + r.counters.droppedFuture + r.counters.droppedUnknownSender + r.counters.badValues +
                  r.counters.droppedInconsistent,
              0u);
}

// Also: a state whose time is not k h (what a PlantState of another layout
// looks like) is not answered, the model is not stepped by it, and the
// stabilizer's events of the run say so.
TEST(Lockstep, AStabilizerAnswersARepeatedStateWithTheSameOutputWithoutSteppingAgainAndEndsOnTheResult) {
    // This test plays the plant: PREPARE to a real cpss service, states 0..5
    // with step 3 sent twice, and the answers compared with the CPSS stepped
    // once per step in process.
    const config::Scenario sc = shortScenario(1.0);
    const auto s = local("t-repeat");
    StabilizerService service(s, "stabilizer-repeat", "cpss");
    TestThreads serving;  // a failed ASSERT below: the service is stopped and joined
    serving.start("stabilizer-repeat", [&] { service.serve(true); });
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
        {
            // Step 6 with another field's value where time_s should be.
            cosim::PlantState m;
            m.run_id("run-repeat");
            m.step(6);
            m.time_s(0.0312);
            m.dw_pu(5.0);  // would move the CPSS a lot, if it were taken
            m.pe_pu(0.9);
            m.vt_pu(1.0);
            states.write(m);
            cosim::StabilizerOutput o;
            const auto quiet = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
            while (std::chrono::steady_clock::now() < quiet) {
                outputs.wait(std::chrono::milliseconds(20));
                while (outputs.take(o)) ADD_FAILURE() << "answered a state whose time is not k h (step " << o.step() << ")";
            }
            m.time_s(0.06);
            m.dw_pu(1e-6 * 7.0);
            states.write(m);
            bool got = false;
            while (!got && std::chrono::steady_clock::now() < deadline) {
                outputs.wait(std::chrono::milliseconds(20));
                while (outputs.take(o)) {
                    EXPECT_EQ(o.step(), 6u);
                    EXPECT_EQ(o.time_s(), 0.06);  // its state's time, echoed
                    answers.push_back(o.upss_pu());
                    got = true;
                }
            }
            ASSERT_TRUE(got) << "no answer for the right step 6";
        }
        services::dds::Reader<cosim::StabilizerEvents, cosim::StabilizerEventsPubSubType> events(p, topic::kStabilizerEvent,
                                                                                                 "state_reader");
        // The final state "is lost" (never sent): the run's result, which is
        // reliable, ends the service's run all the same, well within the 60 s
        // it would otherwise wait for a silent plant.
        services::dds::Writer<cosim::RunResult, cosim::RunResultPubSubType> results(p, topic::kRunResult, "state_writer");
        cosim::RunResult result;
        result.run_id("run-repeat");
        result.outcome("stable");
        const auto ended = std::chrono::steady_clock::now();
        results.write(result);
        serving.join(std::chrono::seconds(30));
        EXPECT_LT(std::chrono::steady_clock::now() - ended, std::chrono::seconds(10));
        cosim::StabilizerEvents e;
        std::vector<std::string> texts;
        const auto eventsDeadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (texts.empty() && std::chrono::steady_clock::now() < eventsDeadline) {
            events.wait(std::chrono::milliseconds(50));
            while (events.take(e))
                if (e.run_id().to_string() == "run-repeat") texts = eventTexts(e);
        }
        ASSERT_EQ(texts.size(), 1u);
        EXPECT_NE(texts[0].find("plant state of step 6 has time_s = 0.031200 s, not k h = 0.060000 s: not answered"),
                  std::string::npos)
            << texts[0];
    }
    auto reference = stabilizers::makeStabilizer(sc.cosim.stabilizer, sc.cosim.exchangeStepS);
    std::vector<double> want;
    for (std::uint64_t k = 0; k <= 6; ++k)
        want.push_back(reference->step({k, 0.01 * static_cast<double>(k), 1e-6 * static_cast<double>(k + 1), 0.9, 1.0}));
    ASSERT_EQ(answers.size(), 8u);
    EXPECT_EQ(answers[3], want[3]);
    EXPECT_EQ(answers[4], want[3]);  // the repeat: same bits
    EXPECT_EQ(answers[5], want[4]);  // and the model was not stepped twice
    EXPECT_EQ(answers[6], want[5]);
    EXPECT_EQ(answers[7], want[6]);  // the state with the wrong time did not step the model
    EXPECT_NE(want[4], want[3]);
}

// --- The neural service: events, training jobs, training logs -------------

namespace {

namespace ann = stabilizers::ann;

// A record a NARX identifier can learn: a lightly damped second-order speed
// response to a sum of sines, with a little noise (seeded).
ann::Dataset syntheticRecord(std::size_t n, std::uint64_t seed = 3) {
    ann::Dataset d;
    d.sampleTimeS = 0.01;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1e-6);
    double x1 = 0.0, x2 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        const double t = 0.01 * static_cast<double>(k);
        const double u = 0.05 * std::sin(2 * M_PI * 0.7 * t) + 0.03 * std::sin(2 * M_PI * 2.3 * t + 1.0);
        d.timeS.push_back(t);
        d.upssPu.push_back(u);
        d.omegaPu.push_back(1.0 + x1 + noise(rng));
        const double x1n = 1.9 * x1 - 0.93 * x2 + 0.002 * u;
        x2 = x1;
        x1 = x1n;
    }
    return d;
}

ann::IdentifierTrainingSettings identifierSettings(int epochs) {
    ann::IdentifierTrainingSettings s;
    s.seed = 5;
    s.lm.maxEpochs = epochs;
    s.lm.minGradient = 0.0;  // it trains all its epochs: the test knows how long it takes
    s.lm.maxValidationFailures = epochs;
    return s;
}

// A neural PSS that hands over to its fallback: an identifier of another
// system (so its residual is large) and an untrained controller.
nlohmann::json handOverModel() {
    ann::IdentifierTrainingReport rep;
    const ann::NarxIdentifier identifier = ann::trainIdentifier(syntheticRecord(600), identifierSettings(5), rep);
    ann::NeuralController controller(ann::ControllerStructure{}, 0.01, 0.01, -0.1, 0.1);
    controller.network().initialise(11);
    return {{"identifier", ann::toJson(identifier)}, {"controller", ann::toJson(controller)}};
}

// cosim_ann_a.yaml, shortened, its model from the model_parameters topic.
config::Scenario annScenario(const std::string& modelId, double tEnd = 3.0) {
    const config::Scenario base = config::loadScenario(STABNET_SOURCE_DIR "/scenarios/cosim_ann_a.yaml");
    YAML::Node y = YAML::Load(base.text);
    y["simulation"]["t_end"] = tEnd;
    y["cosim"]["stabilizer"].remove("model");
    y["cosim"]["stabilizer"]["model_id"] = modelId;
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << y;
    return config::parseScenario(out.c_str(), "variant of cosim_ann_a.yaml");
}

// The same run in process, with the same model.
DirectRunResult directAnn(const config::Scenario& sc, const nlohmann::json& model, std::vector<StepState>& states) {
    const ann::AnnModel m{ann::identifierFromJson(model["identifier"], "test identifier"),
                          ann::controllerFromJson(model["controller"], "test controller")};
    auto stabilizer = stabilizers::makeStabilizer(sc.cosim.stabilizer, sc.cosim.exchangeStepS, &m);
    return runDirect(sc, *stabilizer, [&](const StepState& s) { states.push_back(s); });
}

// An ann service and a plant in threads, stopped and joined on the way out.
struct AnnServices {
    explicit AnnServices(const services::dds::ConnectionSettings& s, const std::string& tag)
        : plant(std::make_unique<PlantService>(s, "plant-" + tag)),
          stabilizer(std::make_unique<StabilizerService>(s, "ann-" + tag, "ann")) {
        for (Service* svc : {plant.get(), stabilizer.get()})
            threads.start("service " + tag, [svc] { svc->serve(false); });
    }
    ~AnnServices() {
        const StopRequest request;
        threads.stop();
        stabilizer.reset();  // its training worker is joined here
        plant.reset();
    }
    std::unique_ptr<Service> plant, stabilizer;
    TestThreads threads;
};

}  // namespace

TEST(StabilizerEvents, AnAnnRunOverDdsReportsTheStabilizersEventsAsTheDirectRunHasThem) {
    const auto s = local("t-events");
    AnnServices running(s, "events");
    const nlohmann::json model = handOverModel();
    TrainingClient client(s, "client-events");
    client.publishModel("model-events", model);
    const config::Scenario sc = annScenario("model-events");
    std::vector<StepState> overDds, inProcess;
    RunController controller(s, "controller-events");
    const RunReport r = controller.execute(sc, "run-events", [&](const StepState& st) { overDds.push_back(st); });
    const DirectRunResult want = directAnn(sc, model, inProcess);
    ASSERT_EQ(r.outcome, plant::toString(want.summary.outcome)) << r.reason;
    expectIdentical(overDds, inProcess);
    ASSERT_FALSE(want.stabilizerEvents.empty()) << "the model was meant to hand over";
    EXPECT_NE(want.stabilizerEvents.front().find("hand-over to the fallback"), std::string::npos) << want.stabilizerEvents.front();
    EXPECT_EQ(r.stabilizerEvents, want.stabilizerEvents);
}

TEST(StabilizerEvents, ASampleBeyondTheBoundsSaysHowManyEventsWereLeftOut) {
    std::vector<std::string> events;
    for (int i = 0; i < 70; ++i) events.push_back("event " + std::to_string(i));
    const auto texts = eventTexts(eventsSample("run", "stabilizer", events));
    ASSERT_EQ(texts.size(), kMaxEventTexts);
    EXPECT_EQ(texts[62], "event 62");
    EXPECT_EQ(texts.back(), "7 more events not sent (the topic holds 64)");
    EXPECT_EQ(eventTexts(eventsSample("run", "stabilizer", {"a", "b"})), (std::vector<std::string>{"a", "b"}));
}

TEST(TrainingLog, ALogOfSeveralChunksComesBackWholeAndInOrderWhateverOrderTheChunksCameIn) {
    std::vector<ann::TrainingStep> log(2500);
    for (std::size_t k = 0; k < log.size(); ++k) {
        const double x = static_cast<double>(k);
        log[k] = {x, x + 0.1, x + 0.2, x + 0.3, x + 0.4, x + 0.5};
    }
    auto chunks = trainingLogChunks("model", "run", log);
    ASSERT_EQ(chunks.size(), 3u);
    EXPECT_TRUE(chunks.back().final_chunk());
    TrainingLogAssembly a;
    a.add(chunks[2]);
    a.add(chunks[0]);
    EXPECT_FALSE(a.complete());  // chunk 1 missing
    a.add(chunks[0]);            // a repeat changes nothing
    a.add(chunks[1]);
    ASSERT_TRUE(a.complete());
    const auto back = a.steps("test log");
    ASSERT_EQ(back.size(), log.size());
    for (std::size_t k = 0; k < log.size(); ++k) {
        EXPECT_EQ(back[k].upssPu, log[k].upssPu);
        EXPECT_EQ(back[k].predictedOmegaPu, log[k].predictedOmegaPu);
        EXPECT_EQ(back[k].errorPu, log[k].errorPu);
        EXPECT_EQ(back[k].backpropagatedError, log[k].backpropagatedError);
        EXPECT_EQ(back[k].cost, log[k].cost);
        ASSERT_EQ(back[k].gradientNorm, log[k].gradientNorm) << k;
    }
    // An empty log is one (final) empty chunk, so that "no steps" is said.
    auto empty = trainingLogChunks("model", "run", {});
    ASSERT_EQ(empty.size(), 1u);
    TrainingLogAssembly e;
    e.add(empty[0]);
    EXPECT_TRUE(e.complete());
    EXPECT_TRUE(e.steps("empty").empty());
}

TEST(TrainingJobs, ARunOnAnAnnServiceCompletesWhileAnIdentifierJobTrainsThereAndTheJobIsUnchanged) {
    const auto s = local("t-train-while-run");
    AnnServices running(s, "busy");
    const nlohmann::json model = handOverModel();
    TrainingClient client(s, "client-busy"), jobs(s, "client-jobs");
    client.publishModel("model-busy", model);
    // Discovery done before the job starts: on a loaded machine it can take
    // seconds, which would say nothing about the service.
    RunController controller(s, "controller-busy");
    controller.requireServices({"ann"}, std::chrono::seconds(10));
    // About 3.6 s of training on this machine (600 epochs of 12,000 rows),
    // against a run of about 0.6 s.
    const ann::Dataset record = syntheticRecord(12000);
    const auto settings = identifierSettings(600);

    // The job, from another controller, in another thread.
    std::atomic<bool> jobDone{false};
    nlohmann::json trained;
    std::string jobError;
    TestThreads job;  // a failed ASSERT below: the job is stopped (stopRequested()) and joined
    job.start("job-busy", [&] {
        try {
            trained = jobs.trainIdentifier("ann-busy", "job-busy", record, settings, std::chrono::seconds(600));
        } catch (const std::exception& e) {
            jobError = e.what();
        }
        jobDone = true;
    });
    std::this_thread::sleep_for(std::chrono::seconds(1));  // the job is in training
    ASSERT_FALSE(jobDone) << "the job ended before the run began: make it longer. " << jobError;
    std::vector<StepState> states;
    const RunReport r = controller.execute(annScenario("model-busy"), "run-busy", [&](const StepState& st) { states.push_back(st); });
    const bool jobDoneWhenRunEnded = jobDone;
    job.join(std::chrono::seconds(120));
    EXPECT_FALSE(jobDoneWhenRunEnded) << "the run waited for the job";
    EXPECT_NE(r.outcome, "aborted") << r.reason;
    std::vector<StepState> inProcess;
    directAnn(annScenario("model-busy"), model, inProcess);
    expectIdentical(states, inProcess);

    // The identifier is the one trained alone, in process, to the last bit.
    ASSERT_EQ(jobError, "");
    ann::IdentifierTrainingReport rep;
    const auto alone = ann::toJson(ann::trainIdentifier(record, settings, rep));
    EXPECT_EQ(trained.at("network"), alone.at("network"));
    EXPECT_EQ(trained.at("training").at("trained_by"), "ann-busy");
}

TEST(TrainingJobs, ABadJobFailsNamingTheServiceAndTheReasonAndTheServiceServesTheNextJob) {
    const auto s = local("t-bad-jobs");
    AnnServices running(s, "jobs");
    TrainingClient client(s, "client-bad-jobs");
    const auto settings = identifierSettings(3);
    auto expectFailure = [&](const ann::Dataset& d, const std::string& jobId, const std::string& reason) {
        try {
            client.trainIdentifier("ann-jobs", jobId, d, settings, std::chrono::seconds(60));
            ADD_FAILURE() << jobId << ": no error";
        } catch (const std::runtime_error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("on service ann-jobs failed"), std::string::npos) << what;
            EXPECT_NE(what.find(reason), std::string::npos) << what;
        }
    };
    ann::Dataset nan = syntheticRecord(200);
    nan.omegaPu[17] = std::nan("");
    expectFailure(nan, "job-nan", "data row 17 is not finite");
    ann::Dataset tiny = syntheticRecord(9);
    expectFailure(tiny, "job-tiny", "at least 10, got 27 numbers");
    ann::Dataset zeroStep = syntheticRecord(200);
    zeroStep.sampleTimeS = 0.0;
    expectFailure(zeroStep, "job-step", "sample_time_s must be a positive number of seconds");

    // What the client would never send, written by hand: the service says why.
    {
        services::dds::Participant p(s, "hand-written-jobs");
        services::dds::Writer<cosim::TrainingJob, cosim::TrainingJobPubSubType> jobs(p, topic::kTrainingJob, "state_writer");
        services::dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType> results(p, topic::kModelParameters,
                                                                                                "state_reader");
        auto errorOf = [&](cosim::TrainingJob& j) -> std::string {
            j.service_id("ann-jobs");
            if (j.settings_json().empty()) {
                const std::string settingsText = ann::toJson(settings).dump();
                j.settings_json(std::vector<std::uint8_t>(settingsText.begin(), settingsText.end()));
            }
            j.sample_time_s(0.01);
            jobs.write(j);
            const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
            cosim::ModelParameters m;
            while (std::chrono::steady_clock::now() < deadline) {
                while (results.take(m))
                    if (m.model_id().to_string() == j.job_id().to_string())
                        return nlohmann::json::parse(std::string(m.metadata_json().begin(), m.metadata_json().end())).value("error", "");
                results.wait(std::chrono::milliseconds(50));
            }
            return "no answer";
        };
        cosim::TrainingJob ragged;
        ragged.job_id("job-ragged");
        ragged.kind("identifier");
        ragged.data(std::vector<double>(31, 1.0));
        EXPECT_NE(errorOf(ragged).find("data must hold rows of (time_s, upss_pu, omega_pu), at least 10, got 31 numbers"),
                  std::string::npos);
        cosim::TrainingJob unknown;
        unknown.job_id("job-unknown");
        unknown.kind("controller");
        EXPECT_NE(errorOf(unknown).find("kind: unknown training job kind 'controller' (this service: identifier)"), std::string::npos);
        // Beyond the IDL's bound (262,144): Fast DDS delivers it all the same.
        cosim::TrainingJob oversized;
        oversized.job_id("job-oversized");
        oversized.kind("identifier");
        oversized.data(std::vector<double>(300, 1.0));
        oversized.settings_json(std::vector<std::uint8_t>(262145, ' '));
        EXPECT_NE(errorOf(oversized).find("training_job.settings_json: 262145 bytes, more than the protocol's bound of 262144"),
                  std::string::npos);
    }
    // What the senders' own checks keep from leaving: a record over the
    // job's bound, a model document over metadata_json's.
    {
        ann::Dataset huge;
        huge.sampleTimeS = 0.01;
        huge.timeS.assign(1000001, 0.0);
        huge.upssPu.assign(1000001, 0.0);
        huge.omegaPu.assign(1000001, 1.0);
        try {
            client.trainIdentifier("ann-jobs", "job-huge", huge, settings, std::chrono::seconds(5));
            ADD_FAILURE() << "a record of 1,000,001 rows was sent";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("1000001 rows, over the training_job data bound of 1,000,000 rows"),
                      std::string::npos)
                << e.what();
        }
        try {
            client.publishModel("model-huge", nlohmann::json{{"padding", std::string(262144, 'x')}});
            ADD_FAILURE() << "a model document over 262,144 bytes was published";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("over metadata_json's 262,144"), std::string::npos) << e.what();
        }
    }
    // Columns of different lengths never leave the client.
    ann::Dataset ragged = syntheticRecord(100);
    ragged.upssPu.pop_back();
    EXPECT_THROW(client.trainIdentifier("ann-jobs", "job-columns", ragged, settings, std::chrono::seconds(5)), std::invalid_argument);

    // The service is alive and trains the next job as if nothing had happened.
    const ann::Dataset good = syntheticRecord(300);
    const nlohmann::json trained = client.trainIdentifier("ann-jobs", "job-good", good, settings, std::chrono::seconds(120));
    ann::IdentifierTrainingReport rep;
    EXPECT_EQ(trained.at("network"), ann::toJson(ann::trainIdentifier(good, settings, rep)).at("network"));
}
