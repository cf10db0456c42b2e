#include "services/stabilizer_service.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "stabilizers/registry.h"

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

StabilizerService::StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId,
                                     const std::string& kind,
                                     std::shared_ptr<const stabilizers::ann::AnnModel> annModel)
    : ServiceBase(settings, serviceId, "stabilizer", kind),
      annModel_(std::move(annModel)),
      states_(participant_, topic::kPlantState, "step_reader"),
      outputs_(participant_, topic::kStabilizerOutput, "step_writer") {
    const auto kinds = stabilizers::availableKinds();
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
        throw std::invalid_argument("unknown stabilizer kind '" + kind + "'");
    if (kind == "ann" && !annModel_) throw std::invalid_argument("a stabilizer service of kind ann needs a trained model (--model DIR)");
}

void StabilizerService::serve(bool once) {
    announce(cosim::SERVICE_IDLE);
    cosim::RunControl command;
    while (!stopRequested()) {
        if (!nextCommand(command, std::chrono::milliseconds(100))) continue;
        if (command.command() != cosim::RUN_PREPARE || !addressedToMe(command)) continue;
        const std::string runId = command.run_id().to_string();
        finishedRuns_.insert(runId);
        std::unique_ptr<stabilizers::Stabilizer> model;
        try {
            const plant::Scenario sc = plant::parseScenario(scenarioText(command), "run " + runId + " scenario");
            if (sc.cosim.stabilizer.kind != kind_)
                throw std::invalid_argument("the run asks for stabilizer kind '" + sc.cosim.stabilizer.kind +
                                            "', this service is '" + kind_ + "'");
            model = stabilizers::makeStabilizer(sc.cosim.stabilizer, command.exchange_step_s(), annModel_.get());
        } catch (const std::exception& e) {
            announce(cosim::SERVICE_IDLE, runId, e.what());
            continue;
        }
        // Ready only once the step topics are matched, so no step is missed.
        const auto deadline = Clock::now() + std::chrono::seconds(10);
        while ((states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1) && Clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        if (states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1) {
            announce(cosim::SERVICE_IDLE, runId, "no plant matched on the step topics within 10 s");
            continue;
        }
        announce(cosim::SERVICE_READY, runId);
        serveRun(runId, *model);
        announce(cosim::SERVICE_IDLE);
        if (once) break;
    }
}

void StabilizerService::serveRun(const std::string& runId, stabilizers::Stabilizer& model) {
    cosim::PlantState state;
    cosim::StabilizerOutput out;
    out.run_id(runId.c_str());
    out.stabilizer_id(id_.c_str());
    std::uint64_t expected = 0;
    bool busy = false;
    cosim::RunControl command;
    auto lastActivity = Clock::now();
    while (!stopRequested()) {
        while (states_.take(state)) {
            if (state.run_id().to_string() != runId || state.step() < expected) continue;  // another run, or old
            if (!busy) {
                announce(cosim::SERVICE_BUSY, runId);
                busy = true;
            }
            lastActivity = Clock::now();
            if (state.final_step()) return;
            expected = state.step() + 1;
            const stabilizers::StabilizerInput in{state.step(), state.time_s(), state.dw_pu(), state.pe_pu(), state.vt_pu()};
            out.step(state.step());
            out.time_s(state.time_s());
            out.upss_pu(model.step(in));
            outputs_.write(out);
        }
        if (nextCommand(command, std::chrono::milliseconds(0)) && command.run_id().to_string() == runId &&
            command.command() == cosim::RUN_STOP)
            return;
        // A plant that vanished must not keep this service busy forever.
        if (Clock::now() - lastActivity > std::chrono::seconds(60)) return;
        states_.wait(std::chrono::milliseconds(100));
    }
}

}  // namespace stabnet::services
