#include "services/plant_service.h"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>
#include <thread>

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

namespace {

// Runs one lockstep from whichever thread has news. The service thread
// publishes step 0 and then only watches the clock (a silent stabilizer, a
// stop request); the outputs reader's handler takes the answers and, once
// step k is complete, advances the plant and publishes step k + 1. Between
// processes that is Fast DDS's receive thread; in one process the answer is
// delivered inside the stabilizer's write(), which the plant's own write()
// called, so the whole run turns in one thread without a context switch.
// One thread drives at a time; a call that finds another driving (or itself,
// re-entered from inside its write) only hands its samples to the gate.
// The step readers are best effort: the protocol is its own reliability. A
// state whose answers are missing after cosim.retransmit_after (default
// 20 ms) is published again (a stabilizer answers a repeated state with the
// same u(k), without stepping its model), until the run's stabilizer
// timeout ends the run.
Clock::duration clockDuration(double seconds) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

class LockstepDriver {
public:
    using StateWriter = dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType>;
    using OutputReader = dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType>;
    using RecordWriter = dds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType>;
    // A record chunk goes out when it holds this many rows or is this old.
    static constexpr std::size_t kRecordRows = 256;
    static constexpr Clock::duration kRecordMaxAge = std::chrono::milliseconds(50);

    LockstepDriver(const std::string& runId, LockstepPlant& plant, OutputGate& gate, StateWriter& states,
                   OutputReader& outputs, RecordWriter& record)
        : runId_(runId), plant_(plant), gate_(gate), states_(states), outputs_(outputs), record_(record),
          timeout_(clockDuration(plant.scenario().cosim.stabilizerTimeoutS)),
          retransmitAfter_(clockDuration(plant.scenario().cosim.retransmitAfterS)) {
        chunk_.run_id(runId_.c_str());
        chunk_.rows().reserve(kRecordRows);
    }

    // Wall time from state 0 to the final state.
    double wallSeconds() const { return std::chrono::duration<double>(finished_ - started_).count(); }

    ~LockstepDriver() { outputs_.setHandler({}); }

    // Returns when the final state is published.
    void run() {
        outputs_.setHandler([this] { onOutputs(); });  // before m_: see onOutputs
        std::unique_lock<std::mutex> lock(m_);
        driving_ = true;
        started_ = Clock::now();
        publishLocked(lock, plant_.state());
        driveLocked(lock);
        while (!done_) {
            cv_.wait_for(lock, std::chrono::milliseconds(5));
            if (done_ || driving_) continue;  // a driver busy integrating is not a silent stabilizer
            const bool stop = stopRequested();
            const auto now = Clock::now();
            if (!stop && now - lastSent_ < retransmitAfter_) continue;
            if (!stop && now - stepStarted_ <= timeout_) {
                // Take whatever is there even if no handler ran (a missed
                // notification), then, if an answer is still missing, publish
                // state k again: the step readers are best effort, so a lost
                // sample costs one retransmission, never the run.
                lock.unlock();
                onOutputs();
                lock.lock();
                if (done_ || driving_ || gate_.complete()) continue;
                driving_ = true;
                gate_.countRetransmission();
                lastSent_ = Clock::now();
                lock.unlock();
                states_.write(message_);
                lock.lock();
                driveLocked(lock);  // the answer may have come inside write()
                continue;
            }
            plant_.abort(stop ? "plant service stopped"
                              : "stabilizer silent for " + std::to_string(plant_.scenario().cosim.stabilizerTimeoutS) +
                                    " s at step " + std::to_string(plant_.state().step));
            StepState last = plant_.state();
            last.finalStep = true;
            driving_ = true;
            publishLocked(lock, last);
            driving_ = false;
        }
        lock.unlock();
        outputs_.setHandler({});  // waits for a handler still running
    }

private:
    // Lock order: the reader's own lock (held by Fast DDS around the
    // handler, and taken inside take()) before m_, never the other way
    // round. So samples are taken before m_ is locked, into a buffer of the
    // calling thread, and nothing is taken while m_ is held.
    void onOutputs() {
        thread_local std::vector<cosim::StabilizerOutput> taken;
        thread_local cosim::StabilizerOutput sample;
        taken.clear();
        while (outputs_.take(sample)) taken.push_back(sample);
        std::unique_lock<std::mutex> lock(m_);
        for (const auto& o : taken)
            gate_.offer(o.run_id().c_str(), o.stabilizer_id().c_str(), o.step(), o.upss_pu());
        if (!driving_) {
            driving_ = true;
            driveLocked(lock);
        }
    }

    // Called with driving_ set; clears it on return.
    void driveLocked(std::unique_lock<std::mutex>& lock) {
        while (!done_ && gate_.complete()) {
            plant_.advance(gate_.combined());
            StepState s = plant_.state();
            if (stopRequested() && !s.finalStep) {
                plant_.abort("plant service stopped");
                s.finalStep = true;
            }
            publishLocked(lock, s);
        }
        driving_ = false;
        if (done_) cv_.notify_all();
    }

    // The gate moves to step k before the write: the answer may arrive, and
    // be offered, before write() returns. The lock is released around the
    // write so that such an answer can be taken.
    // Every published state also goes into the record, once.
    void publishLocked(std::unique_lock<std::mutex>& lock, const StepState& s) {
        if (s.finalStep) done_ = true;
        else gate_.beginStep(s.step);
        stepStarted_ = lastSent_ = Clock::now();
        if (s.finalStep) finished_ = stepStarted_;
        message_ = toIdl(runId_, s);
        lock.unlock();
        states_.write(message_);
        record(s);
        lock.lock();
    }

    // Only the driver calls it (driving_ set), so the chunk needs no lock.
    void record(const StepState& s) {
        if (chunk_.rows().empty()) chunkStarted_ = stepStarted_;
        cosim::PlantRecordRow row;
        setStepFields(row, s);
        chunk_.rows().push_back(row);
        if (s.finalStep || chunk_.rows().size() >= kRecordRows || stepStarted_ - chunkStarted_ >= kRecordMaxAge) {
            chunk_.final_chunk(s.finalStep);
            record_.write(chunk_);
            chunk_.rows().clear();
        }
    }

    const std::string runId_;
    LockstepPlant& plant_;
    OutputGate& gate_;
    StateWriter& states_;
    OutputReader& outputs_;
    RecordWriter& record_;
    const Clock::duration timeout_;
    // An answer missing this long after the state was sent: send it again.
    // Loopback answers take tens of microseconds; a lost sample is rare.
    // Checked every 5 ms (the service thread's wait).
    const Clock::duration retransmitAfter_;
    std::mutex m_;
    std::condition_variable cv_;
    bool driving_ = false;
    bool done_ = false;
    Clock::time_point stepStarted_;  // state k first published
    Clock::time_point lastSent_;     // state k last published (retransmissions)
    cosim::PlantState message_;
    cosim::PlantRecord chunk_;
    Clock::time_point chunkStarted_, started_, finished_;
};

}  // namespace

PlantService::PlantService(const dds::ConnectionSettings& settings, const std::string& serviceId)
    : ServiceBase(settings, serviceId, "plant", "SMIB"),
      state_(participant_, topic::kPlantState, "step_writer"),
      outputs_(participant_, topic::kStabilizerOutput, settings.lockstepReaderProfile()),
      record_(participant_, topic::kPlantRecord, "record_writer"),
      results_(participant_, topic::kRunResult, "state_writer") {}

PlantService::~PlantService() = default;

bool PlantService::waitForPeers(std::size_t stabilizers, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline && !stopRequested()) {
        // ... and a recorder on plant_record: the record is volatile, so a
        // recorder this writer has not matched yet would miss the run's
        // first chunks (discovery matches the two sides at different times).
        if (static_cast<std::size_t>(state_.matchedReaders()) >= stabilizers &&
            static_cast<std::size_t>(outputs_.matchedWriters()) >= stabilizers && record_.matchedReaders() >= 1)
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
}

void PlantService::prepare(const cosim::RunControl& command) {
    // configure + initialise: a bad scenario is a result, not a crash.
    const std::string runId = command.run_id().to_string();
    plant_.reset();
    stabilizerIds_.clear();
    for (const auto& s : command.stabilizer_ids()) stabilizerIds_.push_back(s.to_string());
    config::Scenario sc = config::parseScenario(scenarioText(command), "run " + runId + " scenario");
    sc.cosim.exchangeStepS = command.exchange_step_s();
    sc.cosim.computationDelaySteps = command.computation_delay_steps();
    plant_ = std::make_unique<LockstepPlant>(sc);
}

void PlantService::refused(const std::string& runId, const std::string& why) {
    setResult(runId, "aborted", why, nullptr, SampleCounters{});
    publishResult();
}

void PlantService::serveRun(const cosim::RunControl& command) {
    const std::string runId = command.run_id().to_string();
    SampleCounters none;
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
        setResult(runId, "aborted", "no START received for the run", plant_.get(), none);
        return;
    }
    if (!waitForPeers(stabilizerIds_.size(), std::chrono::seconds(10))) {
        setResult(runId, "aborted", "stabilizers not matched on the step topics, or no recorder on " + topic::kPlantRecord,
                  plant_.get(), none);
        return;
    }
    announce(cosim::SERVICE_BUSY, runId);

    // Leftovers from earlier runs are not this run's business.
    cosim::StabilizerOutput out;
    while (outputs_.take(out)) {
    }

    OutputGate gate(runId, stabilizerIds_, plant_->scenario().cosim);
    LockstepDriver driver(runId, *plant_, gate, state_, outputs_, record_);
    driver.run();
    const auto& summary = plant_->summary();
    const std::string outcome = !plant_->abortReason().empty() ? "aborted" : plant::toString(summary.outcome);
    setResult(runId, outcome, !plant_->abortReason().empty() ? plant_->abortReason() : summary.reason, plant_.get(),
              gate.counters(), driver.wallSeconds());
}

void PlantService::finish(const std::string&) {
    publishResult();
    plant_.reset();
}

void PlantService::setResult(const std::string& runId, const std::string& outcome, const std::string& reason,
                             const LockstepPlant* plant, const SampleCounters& c, double lockstepWallS) {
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
    r.lockstep_wall_s(lockstepWallS);
    result_ = r;
}

void PlantService::publishResult() {
    // The record must reach the recorders before the result says "done".
    record_.waitForAcknowledgments(std::chrono::seconds(5));
    results_.write(result_);
    results_.waitForAcknowledgments(std::chrono::seconds(5));
}

}  // namespace stabnet::services
