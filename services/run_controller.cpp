#include "services/run_controller.h"

#include "common/ids.h"
#include "services/idl_bounds.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <thread>

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

RunController::RunController(const dds::ConnectionSettings& settings, std::string controllerId)
    : participant_(settings, controllerId),
      statuses_(participant_, topic::kServiceStatus, "state_reader"),
      control_(participant_, topic::kRunControl, "state_writer"),
      record_(participant_, topic::kPlantRecord, "record_reader"),
      results_(participant_, topic::kRunResult, "state_reader"),
      events_(participant_, topic::kStabilizerEvent, "state_reader"),
      liveliness_(participant_) {
    // On Fast DDS's thread, at every chunk: dropped unless a run records.
    record_.setHandler([this] {
        std::unique_lock<std::mutex> idle(recording_, std::try_to_lock);
        if (!idle.owns_lock()) return;
        cosim::PlantRecord notOurs;
        while (record_.take(notOurs)) {
        }
    });
}

bool ServiceClaims::claim(const std::vector<std::string>& ids) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& id : ids)
        if (held_.count(id)) return false;
    held_.insert(ids.begin(), ids.end());
    return true;
}

void ServiceClaims::release(const std::vector<std::string>& ids) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& id : ids) held_.erase(id);
}

bool ServiceClaims::held(const std::string& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return held_.count(id) > 0;
}

void RunController::refreshStatuses() {
    cosim::ServiceStatus s;
    while (statuses_.take(s)) known_[s.service_id().to_string()] = s;
}

// A service of another protocol version cannot serve this controller's
// runs: it is never chosen, and when it is all there is, the error says so.
// A service whose process was lost (its heartbeat lease ran out) is not
// idle, whatever its last status said.
std::optional<std::string> RunController::findIdle(const std::string& role, const std::string& kind) {
    for (const auto& [id, s] : known_)
        if (s.role().to_string() == role && s.state() == cosim::SERVICE_IDLE &&
            (kind.empty() || s.kind().to_string() == kind) && s.version().to_string() == kStabnetVersion &&
            !(claims_ && claims_->held(id)) && !liveliness_.lost(id))
            return id;
    return std::nullopt;
}

std::string RunController::otherVersions(const std::string& role, const std::string& kind) const {
    std::string m;
    for (const auto& [id, s] : known_)
        if (s.role().to_string() == role && s.state() != cosim::SERVICE_OFFLINE &&
            (kind.empty() || s.kind().to_string() == kind) && s.version().to_string() != kStabnetVersion)
            m += "; service " + id + " runs stabnet " + s.version().to_string() + ", this controller " + kStabnetVersion +
                 ": the protocol may differ; use one version";
    return m;
}

std::string RunController::idleStabilizer(const std::string& kind, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline && !stopRequested()) {
        refreshStatuses();
        if (auto id = findIdle("stabilizer", kind))
            if (!claims_ || claims_->claim({*id})) return *id;
        statuses_.wait(std::chrono::milliseconds(50));
    }
    throw std::runtime_error("no idle stabilizer of kind '" + kind + "' within " + std::to_string(timeout.count()) +
                             " s; services seen: " + describeServices());
}

void RunController::requireServices(const std::vector<std::string>& kinds, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::vector<std::string> missing;
    while (true) {
        refreshStatuses();
        missing.clear();
        auto online = [&](const std::string& role, const std::string& kind) {
            for (const auto& [id, s] : known_)
                if (s.role().to_string() == role && s.state() != cosim::SERVICE_OFFLINE &&
                    (kind.empty() || s.kind().to_string() == kind))
                    return true;
            return false;
        };
        if (!online("plant", "")) missing.push_back("a plant");
        for (const auto& k : kinds)
            if (!online("stabilizer", k)) missing.push_back("a stabilizer of kind '" + k + "'");
        if (missing.empty() || Clock::now() > deadline || stopRequested()) break;
        statuses_.wait(std::chrono::milliseconds(100));
    }
    for (const auto& [id, s] : known_)
        if (s.state() != cosim::SERVICE_OFFLINE && s.version().to_string() != kStabnetVersion)
            throw std::runtime_error("service " + id + " runs stabnet " + s.version().to_string() + ", this controller " +
                                     kStabnetVersion + ": the protocol may differ; use one version");
    if (!missing.empty()) {
        std::string m;
        for (const auto& x : missing) m += (m.empty() ? "" : ", ") + x;
        throw std::runtime_error("missing on this domain and partition after " + std::to_string(timeout.count()) + " s: " + m +
                                 "; services seen: " + describeServices());
    }
}

std::vector<std::string> RunController::stabilizerEvents(const std::string& runId, const std::string& stabilizerId,
                                                         std::chrono::seconds timeout) {
    const auto it = known_.find(stabilizerId);
    if (it == known_.end()) return {};
    const auto& caps = it->second.capabilities();
    if (std::none_of(caps.begin(), caps.end(), [](const auto& c) { return c.to_string() == "stabilizer_events"; })) return {};
    const auto deadline = Clock::now() + timeout;
    cosim::StabilizerEvents e;
    while (true) {
        // Transient-local and keyed by run and stabilizer: a sample written
        // before this reader matched the writer still comes.
        while (events_.take(e))
            if (e.run_id().to_string() == runId && e.stabilizer_id().to_string() == stabilizerId) return eventTexts(e);
        // Killed before it could write them (the plant's result says when).
        if (liveliness_.lost(stabilizerId))
            return {"none received: the process of " + stabilizerId + " was lost (DDS liveliness) before the run ended"};
        // What was seen tells a writer never matched (discovery) from a
        // stabilizer that never ended its run (still busy).
        if (Clock::now() > deadline) {
            refreshStatuses();
            throw std::runtime_error("run " + runId + ": stabilizer " + stabilizerId + " sent no events on " +
                                     topic::kStabilizerEvent + " within " + std::to_string(timeout.count()) +
                                     " s of the run's result (it announces stabilizer_events); this controller's events reader "
                                     "matched " + std::to_string(events_.matchedWriters()) + " writer(s); services seen: " +
                                     describeServices());
        }
        if (stopRequested()) throw std::runtime_error("run " + runId + " stopped by signal");
        events_.wait(std::chrono::milliseconds(20));
    }
}

std::string RunController::describeServices() {
    if (known_.empty()) return "no stabnet service answered on this domain and partition" + participant_.unfinishedHandshakes();
    static const char* states[] = {"idle", "ready", "busy", "offline"};
    std::string text;
    // Also why an idle one was not taken (findIdle): claimed by a worker of
    // this process (this one, in a run under way), or its heartbeat lease has
    // run out.
    for (const auto& [id, s] : known_)
        text += (text.empty() ? "" : ", ") + id + " (" + s.role().to_string() + ", kind " + s.kind().to_string() + ", " +
                states[std::min<unsigned>(s.state(), 3)] + (claims_ && claims_->held(id) ? ", claimed by a worker" : "") +
                (liveliness_.lost(id) ? ", heartbeat lost" : "") + ")";
    return text + participant_.unfinishedHandshakes();
}

void RunController::send(const config::Scenario& scenario, const std::string& runId, cosim::RunCommand command,
                         const std::string& plantId, const std::string& stabilizerId) {
    cosim::RunControl c;
    c.run_id(runId.c_str());
    c.command(command);
    c.plant_id(plantId.c_str());
    c.stabilizer_ids().push_back(stabilizerId.c_str());
    c.exchange_step_s(scenario.cosim.exchangeStepS);
    c.computation_delay_steps(scenario.cosim.computationDelaySteps);
    if (scenario.text.size() > kScenarioYamlBound)
        throw std::invalid_argument(scenario.sourceFile + ": " + std::to_string(scenario.text.size()) +
                                    " bytes, more than run_control.scenario_yaml's bound of " +
                                    std::to_string(kScenarioYamlBound) +
                                    " (idl/stabnet.idl): it cannot travel to the services (--mode direct runs it)");
    c.scenario_yaml().assign(scenario.text.begin(), scenario.text.end());
    control_.write(c);
}

std::string uniqueTag() {
    // 32 random bits: a clash between two runs of one name is improbable
    // enough for the lifetime of a partition.
    thread_local std::mt19937 rng{std::random_device{}()};
    char tag[10];
    std::snprintf(tag, sizeof(tag), "@%08x", static_cast<unsigned>(rng()));
    return tag;
}

std::string RunController::runIdFor(const std::string& runName) {
    checkId(runName, "run name");
    const std::string tag = uniqueTag();
    return boundedId(runName, 64 - tag.size()) + tag;
}

RunReport RunController::execute(const config::Scenario& scenario, const std::string& runName,
                                 const std::function<void(const StepState&)>& sink,
                                 std::chrono::seconds discoveryTimeout) {
    const std::string runId = runIdFor(runName);
    RunReport report;
    report.runId = runId;
    const std::string kind = scenario.cosim.stabilizer.kind;

    // Discovery: an idle plant and an idle stabilizer of the right kind, and
    // with shared claims ones no other worker of this process holds (while
    // one does, its run will give it back: wait on, past the timeout).
    std::optional<std::string> plantId, stabilizerId;
    bool claimed = false;
    auto heldHere = [&](const std::string& role, const std::string& k) {
        if (!claims_) return false;
        for (const auto& [id, st] : known_)
            if (st.role().to_string() == role && (k.empty() || st.kind().to_string() == k) && claims_->held(id) &&
                !liveliness_.lost(id))
                return true;
        return false;
    };
    auto discoveryDeadline = Clock::now() + discoveryTimeout;
    while (Clock::now() < discoveryDeadline && !stopRequested()) {
        refreshStatuses();
        plantId = findIdle("plant", "");
        stabilizerId = findIdle("stabilizer", kind);
        if (plantId && stabilizerId && record_.matchedWriters() >= 1) {
            if (!claims_ || claims_->claim({*plantId, *stabilizerId})) {
                claimed = claims_ != nullptr;
                break;
            }
            plantId.reset();
        }
        if ((!plantId && heldHere("plant", "")) || (!stabilizerId && heldHere("stabilizer", kind)))
            discoveryDeadline = std::max(discoveryDeadline, Clock::now() + discoveryTimeout);
        statuses_.wait(std::chrono::milliseconds(50));
    }
    // Which one was missing at the end: the error used to say "no idle
    // plant" whenever a pair could not be claimed, also when the plant was
    // idle and the stabilizer was not.
    const bool plantSeen = plantId.has_value(), stabilizerSeen = stabilizerId.has_value();
    if (claims_ && !claimed) plantId.reset();  // the time ran out before a pair could be claimed: not found
    if (!plantId || !stabilizerId)
        throw std::runtime_error("no idle " +
                                 std::string(!plantSeen        ? "plant"
                                             : !stabilizerSeen ? "stabilizer of kind '" + kind + "'"
                                                               : "plant and stabilizer of kind '" + kind +
                                                                     "' that no other worker holds") +
                                 " found within " + std::to_string(discoveryTimeout.count()) +
                                 " s; services seen: " + describeServices() +
                                 (record_.matchedWriters() < 1 ? "; this controller's reader of " + topic::kPlantRecord +
                                                                     " matched no writer (a plant is taken only then)"
                                                               : "") +
                                 (!plantSeen ? otherVersions("plant", "") : otherVersions("stabilizer", kind)));
    report.plantId = *plantId;
    report.stabilizerId = *stabilizerId;
    // Given back on every way out of the run.
    struct Release {
        std::shared_ptr<ServiceClaims> claims;
        std::vector<std::string> ids;
        ~Release() {
            if (claims) claims->release(ids);
        }
    } release{claimed ? claims_ : nullptr, {*plantId, *stabilizerId}};

    // From here to the end of the run this controller takes the record
    // itself (the reader's handler drops chunks only between runs).
    const std::lock_guard<std::mutex> recordingThisRun(recording_);
    // Leftover records of earlier runs are not this run's.
    cosim::PlantRecord leftover;
    while (record_.take(leftover)) {
    }

    send(scenario, runId, cosim::RUN_PREPARE, *plantId, *stabilizerId);
    const auto readyDeadline = Clock::now() + std::chrono::seconds(30);
    auto isReady = [&](const std::string& id) {
        const auto it = known_.find(id);
        return it != known_.end() && it->second.run_id().to_string() == runId &&
               it->second.state() == cosim::SERVICE_READY;
    };
    auto failedPrepare = [&](const std::string& id) -> std::string {
        const auto it = known_.find(id);
        if (it != known_.end() && it->second.run_id().to_string() == runId &&
            it->second.state() == cosim::SERVICE_IDLE && !it->second.message().to_string().empty())
            return id + ": " + it->second.message().to_string();
        return "";
    };
    std::map<std::string, Clock::time_point> lostSince;
    while (true) {
        // Checked right after the statuses are read: the READY just taken
        // may be the last sample to come, and waiting first would sleep the
        // whole timeout on it (50 ms per run, measured).
        refreshStatuses();
        if (isReady(*plantId) && isReady(*stabilizerId)) break;
        for (const auto& id : {*plantId, *stabilizerId})
            if (const std::string why = failedPrepare(id); !why.empty()) {
                send(scenario, runId, cosim::RUN_STOP, *plantId, *stabilizerId);
                throw std::runtime_error("run " + runId + " could not be prepared: " + why);
            }
        // Lost for a second on end (a heartbeat late under load is not a
        // death: the lease is 100 ms), and not ready: it will not be.
        for (const auto& id : {*plantId, *stabilizerId}) {
            if (!liveliness_.lost(id)) {
                lostSince.erase(id);
                continue;
            }
            const auto since = lostSince.emplace(id, Clock::now()).first->second;
            if (!isReady(id) && Clock::now() - since > std::chrono::seconds(1)) {
                send(scenario, runId, cosim::RUN_STOP, *plantId, *stabilizerId);
                throw ServiceLost("run " + runId + ": " + id + " lost (its DDS heartbeat lease ran out) before the run started", id);
            }
        }
        if (Clock::now() > readyDeadline || stopRequested()) {
            send(scenario, runId, cosim::RUN_STOP, *plantId, *stabilizerId);
            throw std::runtime_error("run " + runId + ": services not ready within 30 s: " + describeServices());
        }
        statuses_.wait(std::chrono::milliseconds(50));
    }
    send(scenario, runId, cosim::RUN_START, *plantId, *stabilizerId);

    // Record until the final state and the result are both in.
    bool finalSeen = false, resultSeen = false;
    cosim::RunResult result;
    auto lastProgress = Clock::now();
    Clock::time_point resultTime{};
    std::uint64_t nextStep = 0;
    cosim::PlantRecord chunk;
    while (!(finalSeen && resultSeen)) {
        while (!finalSeen && record_.take(chunk)) {
            if (chunk.run_id().to_string() != runId) continue;
            for (const auto& row : chunk.rows()) {
                const StepState s = stepFields(row);
                // The record is reliable and in order; a hole would be a
                // broken plant, and is an error of the run, never a silent
                // gap in its trace. The final state may repeat the last step
                // (a run that ended early).
                const bool inOrder = s.step == nextStep || (s.finalStep && s.step + 1 == nextStep);
                if (!inOrder)
                    throw std::runtime_error("run " + runId + ": the plant's record jumps from step " +
                                             std::to_string(nextStep) + " to " + std::to_string(s.step));
                nextStep = s.step + 1;
                if (sink) sink(s);
                finalSeen = finalSeen || s.finalStep;
            }
            lastProgress = Clock::now();
        }
        while (!resultSeen && results_.take(result))
            if (result.run_id().to_string() == runId) {
                resultSeen = true;
                resultTime = Clock::now();
            }
        // A run that ended before its first step (peers never matched) has a
        // result but no final state: the two topics are not ordered, so give
        // the final state a moment to arrive, then stop waiting for it.
        if (resultSeen && !finalSeen && Clock::now() - resultTime > std::chrono::seconds(2)) break;
        if (stopRequested()) {
            send(scenario, runId, cosim::RUN_STOP, *plantId, *stabilizerId);
            throw std::runtime_error("run " + runId + " stopped by signal");
        }
        // Lost, and no record for a second (a live plant's record comes every
        // 50 ms, repaired within a few heartbeats under packet loss): failing
        // a run is not undone, so a heartbeat lost by chance must not do it.
        if (Clock::now() - lastProgress > std::chrono::seconds(1) && !resultSeen && liveliness_.lost(*plantId))
            throw ServiceLost("run " + runId + ": plant " + *plantId + " lost (its DDS heartbeat lease ran out) after step " +
                                  std::to_string(nextStep == 0 ? 0 : nextStep - 1) + " of its record",
                              *plantId);
        if (Clock::now() - lastProgress > std::chrono::seconds(60)) {
            // What was in, so that a run that stalls says where.
            refreshStatuses();
            throw std::runtime_error("run " + runId + ": no progress from the plant for 60 s (record " +
                                     (nextStep == 0 ? std::string("empty") : "up to step " + std::to_string(nextStep - 1)) +
                                     (finalSeen ? ", final state in" : ", no final state") + (resultSeen ? ", result in" : ", no result") +
                                     "; plant " + (liveliness_.lost(*plantId) ? "lost" : "alive") + "; services seen: " + describeServices() + ")");
        }
        // Wait on the topic still to come: the result arrives on its own
        // reader, so waiting on the record after its final state slept the
        // whole 20 ms (measured: 12-20 ms per run).
        if (!(finalSeen && resultSeen)) {
            if (finalSeen)
                results_.wait(std::chrono::milliseconds(20));
            else
                record_.wait(std::chrono::milliseconds(20));
        }
    }
    report.outcome = result.outcome().to_string();
    report.reason = result.reason().to_string();
    report.steps = result.steps();
    report.peakAbsDwPu = result.peak_abs_dw_pu();
    report.counters = countersOf(result);
    report.flagged = result.flagged();
    report.lockstepWallS = result.lockstep_wall_s();
    if (report.outcome == "aborted" && liveliness_.lost(*stabilizerId)) report.lostStabilizer = *stabilizerId;
    // The stabilizer writes what happened inside it before its IDLE.
    report.stabilizerEvents = stabilizerEvents(runId, *stabilizerId, std::chrono::seconds(15));
    return report;
}

}  // namespace stabnet::services
