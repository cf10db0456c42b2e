#include "app/cosim_commands.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "app/formats_commands.h"
#include "plant/trace_csv.h"
#include "services/dds/security.h"
#include "services/plant_service.h"
#include "services/run_controller.h"
#include "services/stabilizer_service.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace stabnet::app {

namespace {

extern "C" void onSignal(int) { services::stopRequested() = true; }

json countersJson(const services::SampleCounters& c) {
    return {{"dropped_other_run", c.droppedOtherRun}, {"dropped_stale", c.droppedStale},
            {"dropped_future", c.droppedFuture},      {"dropped_duplicate", c.droppedDuplicate},
            {"dropped_unknown_sender", c.droppedUnknownSender},
            {"dropped_inconsistent", c.droppedInconsistent}, {"bad_values", c.badValues},
            {"retransmitted_states", c.retransmittedStates},
            {"deadline_misses", c.deadlineMisses}, {"slowest_answer_s", c.slowestAnswerS}};
}

const char* modeName(RunMode m) {
    switch (m) {
        case RunMode::Embedded: return "embedded";
        case RunMode::Direct: return "direct";
        case RunMode::External: return "external";
    }
    return "?";
}

}  // namespace

void installSignalHandlers() {
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
}

int runCommand(const RunOptions& o) {
    const config::Scenario sc = config::loadScenario(o.scenarioFile);
    fs::create_directories(o.outDir);
    const std::string csvPath = (fs::path(o.outDir) / (sc.name + ".csv")).string();
    plant::TraceCsv csv(csvPath);
    auto sink = [&](const services::StepState& s) { csv.write(s.outputs); };
    const std::string runId = o.runId.empty() ? sc.name : o.runId;

    json summary = {{"scenario", sc.name}, {"mode", modeName(o.mode)}, {"run_id", runId},
                    {"stabilizer_kind", sc.cosim.stabilizer.kind}, {"exchange_step_s", sc.cosim.exchangeStepS},
                    {"computation_delay_steps", sc.cosim.computationDelaySteps}, {"trace_csv", csvPath}};
    std::string outcome, reason;
    if (o.mode == RunMode::Direct) {
        const auto r = services::runDirect(sc, sink);
        outcome = plant::toString(r.summary.outcome);
        reason = r.summary.reason;
        summary["peak_abs_dw_pu"] = r.summary.peakAbsDwPu;
        summary["samples"] = countersJson(r.counters);
        summary["stabilizer_events"] = r.stabilizerEvents;
        for (const auto& e : r.stabilizerEvents) std::cout << "stabilizer " << e << "\n";
    } else {
        services::dds::ConnectionSettings dds = o.dds;
        std::unique_ptr<services::PlantService> plantService;
        std::unique_ptr<services::StabilizerService> stabilizerService;
        std::thread plantThread, stabilizerThread;
        std::exception_ptr serviceError;
        std::mutex serviceErrorMutex;
        if (o.mode == RunMode::Embedded) {
            services::dds::refuseSecurityInProcess(dds.securityDir, "the plant and the stabilizer");
            dds.localOnly = true;   // everything is in this process: nothing needs to leave the host
            dds.heartbeat = false;  // and dies with it (ConnectionSettings::heartbeat)
            // A private partition unless one was given: concurrent embedded
            // runs on one machine never see each other.
            if (!o.partitionGiven) {
                std::random_device rd;
                dds.partition = "stabnet-embedded-" + std::to_string(::getpid()) + "-" + std::to_string(rd());
            }
            plantService = std::make_unique<services::PlantService>(dds, "embedded-plant");
            std::shared_ptr<const stabilizers::ann::AnnModel> annModel;
            if (sc.cosim.stabilizer.kind == "ann") {
                if (sc.cosim.stabilizer.annModelDir.empty())
                    throw std::invalid_argument(o.scenarioFile + ": cosim.stabilizer.model: an ann stabilizer needs its model directory");
                annModel = std::make_shared<const stabilizers::ann::AnnModel>(
                    stabilizers::ann::loadModelDirectory(sc.cosim.stabilizer.annModelDir));
            }
            stabilizerService = std::make_unique<services::StabilizerService>(
                dds, "embedded-stabilizer-" + sc.cosim.stabilizer.kind, sc.cosim.stabilizer.kind, annModel);
            auto guard = [&serviceError, &serviceErrorMutex](auto&& f) {
                return [&serviceError, &serviceErrorMutex, f] {
                    try {
                        f();
                    } catch (...) {
                        std::lock_guard<std::mutex> lock(serviceErrorMutex);  // both threads may throw
                        if (!serviceError) serviceError = std::current_exception();
                        services::stopRequested() = true;
                    }
                };
            };
            plantThread = std::thread(guard([&] { plantService->serve(true); }));
            stabilizerThread = std::thread(guard([&] { stabilizerService->serve(true); }));
        }
        auto joinAll = [&] {
            if (plantThread.joinable()) plantThread.join();
            if (stabilizerThread.joinable()) stabilizerThread.join();
        };
        services::RunReport report;
        try {
            services::RunController controller(dds);
            report = controller.execute(sc, runId, sink);
        } catch (...) {
            services::stopRequested() = true;
            joinAll();
            throw;
        }
        joinAll();
        if (serviceError) std::rethrow_exception(serviceError);
        outcome = report.outcome;
        reason = report.reason;
        summary["dds_run_id"] = report.runId;  // the name and this run's own tag
        summary["plant_id"] = report.plantId;
        summary["stabilizer_id"] = report.stabilizerId;
        summary["peak_abs_dw_pu"] = report.peakAbsDwPu;
        summary["steps"] = report.steps;
        summary["lockstep_wall_s"] = report.lockstepWallS;  // the plant's clock, state 0 to the final state
        summary["samples"] = countersJson(report.counters);
        summary["flagged"] = report.flagged;
        summary["stabilizer_events"] = report.stabilizerEvents;
        for (const auto& e : report.stabilizerEvents) std::cout << "stabilizer " << e << "\n";
        std::cout << "answers    " << report.counters.deadlineMisses << " of " << report.steps
                  << " steps later than the deadline (" << 1e3 * sc.cosim.effectiveAnswerDeadlineS() << " ms), the slowest "
                  << 1e3 * report.counters.slowestAnswerS << " ms\n";
        summary["answer_deadline_s"] = sc.cosim.effectiveAnswerDeadlineS();
        summary["domain"] = dds.domainId;
        summary["partition"] = dds.partition;
    }
    summary["outcome"] = outcome;
    summary["reason"] = reason;
    csv.close();
    formats::ComtradeFiles comtradeFiles;
    if (o.comtrade) {
        comtradeFiles = writeComtradeBeside(csvPath, sc);
        summary["comtrade_cfg"] = comtradeFiles.cfg;
        summary["comtrade_dat"] = comtradeFiles.dat;
    }
    const std::string summaryPath = (fs::path(o.outDir) / (sc.name + "_summary.json")).string();
    std::ofstream(summaryPath) << std::setw(2) << summary << "\n";
    std::cout << "run        " << runId << " (" << modeName(o.mode) << ", stabilizer " << sc.cosim.stabilizer.kind
              << ", h = " << sc.cosim.exchangeStepS << " s)\n"
              << "outcome    " << outcome << (reason.empty() ? "" : ": " + reason) << "\n"
              << "trace CSV  " << csvPath << "\n";
    if (o.comtrade) std::cout << "COMTRADE   " << comtradeFiles.cfg << ", " << comtradeFiles.dat << "\n";
    std::cout << "summary    " << summaryPath << "\n";
    return outcome == "aborted" ? 2 : 0;
}

namespace {

// Serves with the service make() gives until it ends. One that returned to
// join the domain again (a DDS Security handshake stalled for good:
// services::ServiceBase) is made anew, with a new participant, up to
// kRejoins times; then the last one serves without that check.
template <class Make>
void serveRejoining(const Make& make, const std::string& what, bool once) {
    constexpr int kRejoins = 4;
    for (int rejoin = 1;; ++rejoin) {
        auto service = make();
        service->rejoinWhenStalled(rejoin <= kRejoins);
        service->serve(once);
        const std::string why = service->rejoinReason();
        if (why.empty()) return;
        std::fprintf(stderr, "warning: %s: %s; joining the domain again with a new participant (%d of %d)\n",
                     what.c_str(), why.c_str(), rejoin, kRejoins);
    }
}

}  // namespace

int plantCommand(const services::dds::ConnectionSettings& dds, const std::string& id, bool once) {
    std::cout << "plant service " << id << " on domain " << dds.domainId << ", partition " << dds.partition
              << " (QoS " << services::dds::qosFileInUse(dds) << ")" << std::endl;
    serveRejoining(
        [&] {
            auto service = std::make_unique<services::PlantService>(dds, id);
            service->logRunsTo(&std::cout);
            return service;
        },
        "plant service " + id, once);
    return 0;
}

int stabilizerCommand(const services::dds::ConnectionSettings& dds, const std::string& id, const std::string& kind,
                      const std::string& modelDir, bool once, double answerDelayMs, unsigned slowEvery) {
    std::shared_ptr<const stabilizers::ann::AnnModel> annModel;
    if (!modelDir.empty())
        annModel = std::make_shared<const stabilizers::ann::AnnModel>(stabilizers::ann::loadModelDirectory(modelDir));
    std::cout << "stabilizer service " << id << " (" << kind << ") on domain " << dds.domainId << ", partition "
              << dds.partition << std::endl;
    if (answerDelayMs > 0.0)
        std::cout << "fault injection: every " << slowEvery << ". step answered " << answerDelayMs << " ms late" << std::endl;
    serveRejoining(
        [&] {
            auto service = std::make_unique<services::StabilizerService>(dds, id, kind, annModel);
            service->logRunsTo(&std::cout);
            if (answerDelayMs > 0.0)
                service->slowAnswers(std::chrono::microseconds(std::llround(answerDelayMs * 1e3)), slowEvery);
            return service;
        },
        "stabilizer service " + id, once);
    return 0;
}

}  // namespace stabnet::app
