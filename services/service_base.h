// What every stabnet service has: a participant, the run-control reader, the
// status writer, and one lifecycle, announced on the status topic and run by
// serve() for every service alike:
//
//   configure  the constructor: the service's DDS entities            (OFFLINE -> IDLE)
//   prepare    a PREPARE addressed to it: build the run's model;      (IDLE, or IDLE + the
//              a bad scenario throws, announced with its message       reason when refused)
//   match      the run's peers are matched on the step topics
//   arm        what must be in place before READY                     (READY)
//   step       serveRun(): the run itself (the answers are computed    (BUSY)
//              in the step reader's handler, on the delivering thread)
//   finish     what goes out once the run has ended (results, events)
//   idle       back to IDLE with the run id                           (IDLE)
//   offline    the destructor                                          (OFFLINE)
//
// The hooks are the service's own; the order is here, once.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <set>
#include <string>
#include <vector>

#include "services/dds/participant.h"
#include "services/liveliness.h"
#include "services/service.h"
#include "services/topics.h"

namespace stabnet::services {

// How long a service waits for a run's peers to be matched on the step
// topics (the stabilizer before READY, the plant after START). On one host
// they match within milliseconds; on a lossy network a lost discovery
// message (SEDP) is repaired only at Fast DDS's builtin heartbeat (every
// 3 s), so at 30 % loss 10 s was sometimes too short ("no plant matched on
// the step topics within 10 s": 2 of 5 packet-loss runs, 2026-12-18).
// Below the run controller's 30 s for READY, so that a refusal still
// reaches it with its reason.
inline constexpr std::chrono::seconds kStepTopicMatchTimeout{25};

class ServiceBase : public Service {
public:
    ServiceBase(const dds::ConnectionSettings& settings, std::string serviceId, std::string role, std::string kind);
    ~ServiceBase() override;  // announces OFFLINE
    const std::string& id() const final { return id_; }
    // The lifecycle above, run after run.
    void serve(bool once) final;
    std::string rejoinReason() const final { return rejoinReason_; }
    // Whether serve() returns, idle, when a DDS Security handshake stalled
    // (rejoinReason): for a process that then makes the service anew. Off
    // by default (services in the orchestrator's threads).
    void rejoinWhenStalled(bool on) { rejoinWhenStalled_ = on; }

protected:
    // Between runs, every 100 ms at most.
    virtual void idle() {}
    // Builds what the run needs from its command; throws std::exception with
    // the reason when the run cannot be served (announced with IDLE).
    virtual void prepare(const cosim::RunControl& command) = 0;
    // After a refused PREPARE, once IDLE is announced with the reason.
    virtual void refused(const std::string& /*runId*/, const std::string& /*why*/) {}
    // Waits until the run's peers are matched; the reason if they are not.
    virtual std::string awaitPeers(const cosim::RunControl& /*command*/) { return ""; }
    // Last thing before READY: from READY on, the run's samples may come.
    virtual void arm(const std::string& /*runId*/) {}
    // Serves the prepared run; returns when it has ended for this service.
    virtual void serveRun(const cosim::RunControl& command) = 0;
    // Publishes what the run left behind; the run's model may go after it.
    virtual void finish(const std::string& /*runId*/) {}
    // A service restarted while a run it belongs to goes on (its plant waits
    // for it: cosim.on_stabilizer_lost: wait) may join that run at the step
    // the plant is at. The id of the run whose states are on the wire now,
    // or "" (the default: this service never joins a run under way).
    virtual std::string runInProgress() { return ""; }

    void announce(cosim::ServiceState state, const std::string& runId = "", const std::string& message = "");
    // Next run-control sample addressed to this service, waiting up to timeout.
    bool nextCommand(cosim::RunControl& command, std::chrono::milliseconds timeout);
    bool addressedToMe(const cosim::RunControl& c) const;
    // Whether the controller whose PREPARE (or START, joining) began the
    // current run has left the domain: its participant was removed or its
    // lease ran out (a controller killed between PREPARE and START would
    // otherwise leave the service READY for nobody).
    bool controllerGone() const { return participant_.writerParticipantGone(runController_); }
    // Blocks, at most `limit`, until `writer` has a matched reader, unless
    // the run's controller has left or a stop is asked. What a --once service
    // writes last (a transient-local result or events sample) reaches a
    // reader that matches later only while the writer lives, and
    // wait_for_acknowledgments returns at once while no reader is matched: at
    // 1 % loss between hosts a controller's reader had not matched yet when
    // the stabilizer's events (ctest packet_loss_between_namespace_hosts) and
    // then the plant's result (packet_loss_keeps_the_trace) were written, and
    // the service left with them. A matched reader may be another
    // controller's (Fast DDS 2.9 has no get_matched_subscriptions); the cases
    // seen had none at all.
    template <class Writer>
    void waitForMatchedReader(const Writer& writer, std::chrono::milliseconds limit) const {
        const auto deadline = std::chrono::steady_clock::now() + limit;
        while (writer.matchedReaders() == 0 && std::chrono::steady_clock::now() < deadline && !controllerGone() && !stopRequested())
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    static std::string scenarioText(const cosim::RunControl& c) {
        return std::string(c.scenario_yaml().begin(), c.scenario_yaml().end());
    }

    dds::Participant participant_;
    std::string id_, role_, kind_;
    // Which other services' processes are still there (their heartbeats).
    ServiceLiveliness liveliness_{participant_};
    // Announced in the status: what a controller may expect of this service.
    std::vector<std::string> capabilities_{"lockstep", "computation_delay"};
    std::set<std::string> finishedRuns_;  // transient-local commands of finished runs stay visible: ignore them
    std::string rejoinReason_;
    bool rejoinWhenStalled_ = false;

private:
    dds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> status_;
    // One sample; its writer's liveliness lease says this process is alive,
    // renewed by heartbeatThread_ every tenth of the lease.
    std::unique_ptr<dds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType>> heartbeat_;  // null: settings.heartbeat off
    std::mutex heartbeatMutex_;
    std::condition_variable heartbeatStop_;
    bool stopHeartbeat_ = false;
    std::thread heartbeatThread_;
    dds::Reader<cosim::RunControl, cosim::RunControlPubSubType> control_;
    eprosima::fastdds::dds::InstanceHandle_t lastCommandWriter_;  // of the last command taken
    eprosima::fastdds::dds::InstanceHandle_t runController_;      // of the current run's PREPARE
};

}  // namespace stabnet::services
