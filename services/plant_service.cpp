#include "services/plant_service.h"

#include <chrono>
#include <thread>

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

PlantService::PlantService(const dds::ConnectionSettings& settings, const std::string& serviceId)
    : ServiceBase(settings, serviceId, "plant", "SMIB"),
      state_(participant_, topic::kPlantState, "step_writer"),
      outputs_(participant_, topic::kStabilizerOutput, "step_reader"),
      results_(participant_, topic::kRunResult, "state_writer") {}

void PlantService::serve(bool once) {
    announce(cosim::SERVICE_IDLE);
    cosim::RunControl command;
    while (!stopRequested()) {
        if (!nextCommand(command, std::chrono::milliseconds(100))) continue;
        if (command.command() != cosim::RUN_PREPARE || !addressedToMe(command)) continue;
        runLockstep(command);
        announce(cosim::SERVICE_IDLE);
        if (once) break;
    }
}

bool PlantService::waitForPeers(std::size_t stabilizers, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline && !stopRequested()) {
        if (static_cast<std::size_t>(state_.matchedReaders()) >= stabilizers &&
            static_cast<std::size_t>(outputs_.matchedWriters()) >= stabilizers)
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
}

void PlantService::runLockstep(const cosim::RunControl& command) {
    const std::string runId = command.run_id().to_string();
    finishedRuns_.insert(runId);
    std::vector<std::string> stabilizerIds;
    for (const auto& s : command.stabilizer_ids()) stabilizerIds.push_back(s.to_string());
    SampleCounters none;

    // configure + initialise: a bad scenario is a result, not a crash.
    std::unique_ptr<LockstepPlant> plant;
    try {
        plant::Scenario sc = plant::parseScenario(scenarioText(command), "run " + runId + " scenario");
        sc.cosim.exchangeStepS = command.exchange_step_s();
        sc.cosim.computationDelaySteps = command.computation_delay_steps();
        plant = std::make_unique<LockstepPlant>(sc);
    } catch (const std::exception& e) {
        announce(cosim::SERVICE_IDLE, runId, e.what());
        publishResult(runId, "aborted", e.what(), nullptr, none);
        return;
    }
    announce(cosim::SERVICE_READY, runId);

    // Wait for the controller's START (or STOP) for this run.
    cosim::RunControl next;
    const auto startDeadline = Clock::now() + std::chrono::seconds(30);
    bool started = false;
    while (!started && Clock::now() < startDeadline && !stopRequested()) {
        if (!nextCommand(next, std::chrono::milliseconds(50))) continue;
        if (next.run_id().to_string() != runId) continue;
        if (next.command() == cosim::RUN_STOP) break;
        started = next.command() == cosim::RUN_START;
    }
    if (!started) {
        publishResult(runId, "aborted", "no START received for the run", plant.get(), none);
        return;
    }
    if (!waitForPeers(stabilizerIds.size(), std::chrono::seconds(10))) {
        publishResult(runId, "aborted", "stabilizers not matched on the step topics", plant.get(), none);
        return;
    }
    announce(cosim::SERVICE_BUSY, runId);

    // Leftovers from earlier runs are not this run's business.
    cosim::StabilizerOutput out;
    while (outputs_.take(out)) {
    }

    OutputGate gate(runId, stabilizerIds, plant->scenario().cosim);
    const auto timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(plant->scenario().cosim.stabilizerTimeoutS));
    while (true) {
        StepState s = plant->state();
        if (stopRequested()) {
            plant->abort("plant service stopped");
            s.finalStep = true;
        }
        cosim::PlantState msg = toIdl(runId, s);
        state_.write(msg);
        if (s.finalStep) break;
        gate.beginStep(s.step);
        const auto deadline = Clock::now() + timeout;
        while (!gate.complete()) {
            const auto left = deadline - Clock::now();
            if (left <= Clock::duration::zero() || stopRequested()) break;
            // Take whatever is there even if no wake-up came: a missed
            // notification must cost at most one wait, never the run.
            outputs_.wait(std::min<Clock::duration>(left, std::chrono::milliseconds(100)));
            while (outputs_.take(out))
                gate.offer(out.run_id().to_string(), out.stabilizer_id().to_string(), out.step(), out.upss_pu());
        }
        if (!gate.complete()) {
            plant->abort(stopRequested() ? "plant service stopped"
                                         : "stabilizer silent for " + std::to_string(plant->scenario().cosim.stabilizerTimeoutS) +
                                               " s at step " + std::to_string(s.step));
            StepState last = plant->state();
            last.finalStep = true;
            cosim::PlantState fin = toIdl(runId, last);
            state_.write(fin);
            break;
        }
        plant->advance(gate.combined());
    }
    const auto& summary = plant->summary();
    const std::string outcome = !plant->abortReason().empty() ? "aborted" : plant::toString(summary.outcome);
    publishResult(runId, outcome, !plant->abortReason().empty() ? plant->abortReason() : summary.reason, plant.get(),
                  gate.counters());
}

void PlantService::publishResult(const std::string& runId, const std::string& outcome, const std::string& reason,
                                 const LockstepPlant* plant, const SampleCounters& c) {
    // The last states must reach the recorders before the result says "done".
    state_.waitForAcknowledgments(std::chrono::seconds(5));
    cosim::PlantState key;
    key.run_id(runId.c_str());
    state_.unregister(key);  // the run's instance ends: a long-lived plant serves any number of runs
    cosim::RunResult r;
    r.run_id(runId.c_str());
    r.outcome(outcome.c_str());
    r.reason(reason.substr(0, 511).c_str());
    if (plant) {
        r.steps(plant->state().step);
        r.t_stop_s(plant->state().outputs.tS);
        r.peak_abs_dw_pu(plant->summary().peakAbsDwPu);
    }
    setCounters(r, c);
    results_.write(r);
    results_.waitForAcknowledgments(std::chrono::seconds(5));
}

}  // namespace stabnet::services
