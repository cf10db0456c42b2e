// What every stabnet service has: a participant, the run-control reader, the
// status writer, and an explicit lifecycle announced on the status topic:
// IDLE -> READY (prepared for a run) -> BUSY -> IDLE ..., OFFLINE at the end.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "services/dds/participant.h"
#include "services/topics.h"

namespace stabnet::services {

class ServiceBase {
public:
    ServiceBase(const dds::ConnectionSettings& settings, std::string serviceId, std::string role, std::string kind);
    virtual ~ServiceBase();  // announces OFFLINE
    const std::string& id() const { return id_; }

protected:
    void announce(cosim::ServiceState state, const std::string& runId = "", const std::string& message = "");
    // Next run-control sample addressed to this service, waiting up to timeout.
    bool nextCommand(cosim::RunControl& command, std::chrono::milliseconds timeout);
    bool addressedToMe(const cosim::RunControl& c) const;
    static std::string scenarioText(const cosim::RunControl& c) {
        return std::string(c.scenario_yaml().begin(), c.scenario_yaml().end());
    }

    dds::Participant participant_;
    std::string id_, role_, kind_;
    std::set<std::string> finishedRuns_;  // transient-local commands of finished runs stay visible: ignore them

private:
    dds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> status_;
    dds::Reader<cosim::RunControl, cosim::RunControlPubSubType> control_;
};

}  // namespace stabnet::services
