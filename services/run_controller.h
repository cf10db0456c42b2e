// Drives one run over DDS: finds an idle plant and an idle stabilizer of the
// scenario's kind on the domain and partition, sends PREPARE, waits for both
// to be READY, sends START, records every plant state of the run and waits
// for the run's result. The orchestrator builds on this.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "services/dds/participant.h"
#include "services/liveliness.h"
#include "services/service_lost.h"
#include "services/topics.h"

namespace stabnet::services {

// The services held by the controllers of one process (an orchestrator's
// workers on one domain and partition, a work queue over every plant and
// stabilizer service found): a run claims its plant and stabilizer before
// PREPARE and releases them when it is over, so two workers never pick the
// same idle service. (Services know nothing of it: two orchestrators on one
// partition are not coordinated; give each its own partition.)
class ServiceClaims {
public:
    bool claim(const std::vector<std::string>& ids);  // all of them, or none (false)
    void release(const std::vector<std::string>& ids);
    bool held(const std::string& id) const;

private:
    mutable std::mutex mutex_;
    std::set<std::string> held_;
};

struct RunReport {
    std::string runId;  // on the wire: the run's name, '@' and a tag of its own (RunController::runIdFor)
    std::string plantId;
    std::string stabilizerId;
    std::string outcome;  // stable, pole_slip, aborted
    std::string reason;
    std::uint64_t steps = 0;
    double peakAbsDwPu = 0.0;
    SampleCounters counters;
    bool flagged = false;
    double lockstepWallS = 0.0;  // the plant's wall clock from state 0 to the final state
    // What happened inside the stabilizer (a neural PSS's hand-overs), each
    // text as its Stabilizer::eventLog() gave it, from stabnet/stabilizer_event.
    // Empty also for a stabilizer that does not announce "stabilizer_events".
    std::vector<std::string> stabilizerEvents;
    // The stabilizer, when the plant aborted the run because it lost it (a
    // lost plant throws ServiceLost).
    std::string lostStabilizer;
};

// '@' and 8 random hex digits: appended to the ids of runs, training jobs
// and models, it makes them new for every run and every experiment session.
// Commands, results and models are transient-local, so a service that lives
// across sessions still holds the last session's samples under the old ids;
// a reused id would bring those back (docs/PROTOCOL.md). Drawn per thread
// (controllers run in parallel in the orchestrator).
std::string uniqueTag();

class RunController {
public:
    explicit RunController(const dds::ConnectionSettings& settings, std::string controllerId = "stabnet-controller");

    // Throws std::runtime_error when no suitable service appears within
    // discoveryTimeout, naming what is available, or when the result or
    // (from a stabilizer that announces them) the stabilizer's events of the
    // run do not come: execute() returns with both in. The run goes out under
    // runIdFor(runName): running the same name again (the same scenario
    // twice against long-lived services) is a new run, never the old one.
    RunReport execute(const config::Scenario& scenario, const std::string& runName,
                      const std::function<void(const StepState&)>& sink,
                      std::chrono::seconds discoveryTimeout = std::chrono::seconds(15));

    // The run id on the wire for a run called runName (1 to 64 characters):
    // the name (boundedId to 55 characters), '@', 8 random hex digits. A run id
    // must be new for every run: services ignore the commands of runs they
    // have finished (run control is transient-local, so old commands come
    // back to late joiners), the plant's result of an old run is still
    // readable (transient-local), and the lockstep drops samples by run id.
    static std::string runIdFor(const std::string& runName);

    // Waits up to `timeout` until a plant and a stabilizer of every kind in
    // `kinds` are online (any state but offline) and run this stabnet
    // version; throws std::runtime_error naming what is missing or
    // mismatched and listing every service seen. The orchestrator calls it
    // before its first run, so a missing kind fails fast.
    void requireServices(const std::vector<std::string>& kinds, std::chrono::seconds timeout);

    // The id of an idle stabilizer service of `kind` (for work that is not a
    // run: a training job); throws, listing the services seen, after timeout.
    // With shared claims it is one no other worker holds, and it is claimed
    // for the caller (release it with claims()->release).
    std::string idleStabilizer(const std::string& kind, std::chrono::seconds timeout);

    // With DDS Security: the remote participants this controller discovered
    // whose authentication handshake has not completed after 3 s, as
    // "; with DDS Security, discovered but never authenticated ...: 'id', ...";
    // "" if none (or no security).
    std::string unfinishedHandshakes() const { return participant_.unfinishedHandshakes(); }

    // Share the claims of the other controllers of this process (nullptr:
    // none; a controller alone needs none).
    void shareClaims(std::shared_ptr<ServiceClaims> claims) { claims_ = std::move(claims); }
    const std::shared_ptr<ServiceClaims>& claims() const { return claims_; }

private:
    void refreshStatuses();
    // The run's events from the stabilizer (if it announces them), waiting up to timeout.
    std::vector<std::string> stabilizerEvents(const std::string& runId, const std::string& stabilizerId,
                                              std::chrono::seconds timeout);
    std::optional<std::string> findIdle(const std::string& role, const std::string& kind);
    // "; service X runs stabnet A, this controller B: ..." for each such service of the role and kind, or "".
    std::string otherVersions(const std::string& role, const std::string& kind) const;
    std::string describeServices();
    void send(const config::Scenario& scenario, const std::string& runId, cosim::RunCommand command,
              const std::string& plantId, const std::string& stabilizerId);

    // Held by execute() for the whole run. Between runs the record reader's
    // handler holds it and drops every chunk that comes: the record topic
    // carries all runs of the partition, and a reliable KEEP_ALL reader
    // that is never taken from fills (256 chunks), stops acknowledging and
    // blocks the plant's writer, so a controller idle beside another's long
    // run (a worker of the orchestrator between its runs) aborted that run.
    // Declared before the readers: their handlers use it until they go.
    std::mutex recording_;
    dds::Participant participant_;
    dds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> statuses_;
    dds::Writer<cosim::RunControl, cosim::RunControlPubSubType> control_;
    dds::Reader<cosim::PlantRecord, cosim::PlantRecordPubSubType> record_;
    dds::Reader<cosim::RunResult, cosim::RunResultPubSubType> results_;
    dds::Reader<cosim::StabilizerEvents, cosim::StabilizerEventsPubSubType> events_;
    ServiceLiveliness liveliness_;  // a lost stabilizer sends no events: do not wait for them
    std::map<std::string, cosim::ServiceStatus> known_;
    std::shared_ptr<ServiceClaims> claims_;
};

}  // namespace stabnet::services
