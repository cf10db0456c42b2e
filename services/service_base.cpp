#include "services/service_base.h"

#include <algorithm>
#include <exception>

#include "services/idl_bounds.h"

namespace stabnet::services {

std::atomic<bool>& stopRequested() {
    static std::atomic<bool> flag{false};
    return flag;
}

ServiceBase::ServiceBase(const dds::ConnectionSettings& settings, std::string serviceId, std::string role,
                         std::string kind)
    : participant_(settings, serviceId),
      id_(std::move(serviceId)),
      role_(std::move(role)),
      kind_(std::move(kind)),
      status_(participant_, topic::kServiceStatus, "state_writer"),
      control_(participant_, topic::kRunControl, "state_reader") {
    checkId(id_, "service id");
    cosim::ServiceStatus s;
    s.service_id(id_.c_str());
    s.role(role_.c_str());
    s.kind(kind_.c_str());
    s.version(kStabnetVersion.c_str());
    if (!settings.heartbeat) return;
    heartbeat_ = std::make_unique<dds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType>>(
        participant_, topic::kServiceHeartbeat, "heartbeat_writer");
    heartbeat_->write(s);
    const auto lease = heartbeat_->livelinessLease();
    if (lease != std::chrono::nanoseconds::max()) {
        // Ten chances per lease: a live service is declared lost only if ten
        // heartbeats in a row are lost (at 30 % packet loss, measured, one
        // in four did not survive with four).
        const auto period = std::max<std::chrono::nanoseconds>(lease / 10, std::chrono::milliseconds(1));
        heartbeatThread_ = std::thread([this, period] {
            std::unique_lock<std::mutex> lock(heartbeatMutex_);
            while (!heartbeatStop_.wait_for(lock, period, [this] { return stopHeartbeat_; })) heartbeat_->assertLiveliness();
        });
    }
}

ServiceBase::~ServiceBase() {
    {
        std::lock_guard<std::mutex> lock(heartbeatMutex_);
        stopHeartbeat_ = true;
    }
    heartbeatStop_.notify_all();
    if (heartbeatThread_.joinable()) heartbeatThread_.join();
    try {
        announce(cosim::SERVICE_OFFLINE);
    } catch (...) {
        // Shutting down: nothing more can be said.
    }
}

void ServiceBase::announce(cosim::ServiceState state, const std::string& runId, const std::string& message) {
    cosim::ServiceStatus s;
    s.service_id(id_.c_str());
    s.role(role_.c_str());
    s.kind(kind_.c_str());
    s.version(kStabnetVersion.c_str());
    for (const auto& c : capabilities_) s.capabilities().push_back(c.c_str());
    s.state(state);
    s.run_id(runId.c_str());
    s.message(message.substr(0, 255).c_str());
    status_.write(s);
}

void ServiceBase::serve(bool once) {
    announce(cosim::SERVICE_IDLE);
    cosim::RunControl command;
    auto handshakesCheckedAt = std::chrono::steady_clock::now();
    while (!stopRequested()) {
        idle();
        // Fast DDS 2.9.1 leaves a DDS Security handshake unfinished for good
        // now and then when secure participants start at once: measured
        // across namespace hosts, a plant and a neural PSS service that never
        // authenticated each other, and the experiment's first training run
        // failed ("no plant matched on the step topics within 25 s";
        // docs/DEPLOY.md). A participant of a new GUID handshakes anew with
        // everyone, as the orchestrator's controllers already do. Only idle,
        // and checked once a second.
        if (rejoinWhenStalled_ && std::chrono::steady_clock::now() - handshakesCheckedAt >= std::chrono::seconds(1)) {
            handshakesCheckedAt = std::chrono::steady_clock::now();
            const std::string stalled = participant_.stalledHandshakes();
            if (!stalled.empty()) {
                rejoinReason_ = stalled.substr(2);  // without its leading "; "
                return;
            }
        }
        if (!nextCommand(command, std::chrono::milliseconds(100))) continue;
        if (!addressedToMe(command)) continue;
        const std::string runId = command.run_id().to_string();
        // The latest command of a run this service never prepared is START
        // when it was restarted mid-run: join it if that run is the one on
        // the wire (older runs' commands stay visible too: never those).
        const bool join = command.command() == cosim::RUN_START && runInProgress() == runId;
        if (command.command() != cosim::RUN_PREPARE && !join) continue;
        finishedRuns_.insert(runId);
        runController_ = lastCommandWriter_;
        // prepare: a bad scenario is an answer (IDLE with the reason), never a crash.
        std::string why = beyondBounds(command);
        try {
            if (why.empty()) {
                prepare(command);
                why = awaitPeers(command);
            }
        } catch (const std::exception& e) {
            why = e.what();
        }
        if (!why.empty()) {
            announce(cosim::SERVICE_IDLE, runId, why);
            refused(runId, why);
        } else {
            arm(runId);
            announce(cosim::SERVICE_READY, runId);
            serveRun(command);
            finish(runId);
            announce(cosim::SERVICE_IDLE, runId);
        }
        if (once) break;
    }
}

bool ServiceBase::nextCommand(cosim::RunControl& command, std::chrono::milliseconds timeout) {
    if (control_.take(command, lastCommandWriter_)) return true;
    if (!control_.wait(timeout)) return false;
    return control_.take(command, lastCommandWriter_);
}

bool ServiceBase::addressedToMe(const cosim::RunControl& c) const {
    if (finishedRuns_.count(c.run_id().to_string())) return false;
    if (c.plant_id().to_string() == id_) return true;
    const auto& ids = c.stabilizer_ids();
    return std::any_of(ids.begin(), ids.end(), [&](const auto& s) { return s.to_string() == id_; });
}

}  // namespace stabnet::services
