// The plant service: the time master of the lockstep. It waits for a run
// addressed to it, builds the plant from the scenario carried by the run
// control, and for k = 0, 1, ... publishes the state for step k, collects
// u(k) from every stabilizer of the run, and advances holding u(k - d).
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "services/service_base.h"

namespace stabnet::services {

class PlantService : public ServiceBase {
public:
    PlantService(const dds::ConnectionSettings& settings, const std::string& serviceId);
    ~PlantService() override;
    // One line per finished run (id, outcome, reason, steps) to `log`: the
    // standalone service's log (stabnet plant); nullptr, the default, says
    // nothing (services inside a controller's process).
    void logRunsTo(std::ostream* log) { runLog_ = log; }

private:
    // The lifecycle's hooks (ServiceBase): the plant from the scenario; a
    // refused run still gets an (aborted) result; the run waits for START,
    // then for its stabilizers on the step topics, then turns the lockstep;
    // its result goes out at the end.
    void prepare(const cosim::RunControl& command) override;
    void refused(const std::string& runId, const std::string& why) override;
    void serveRun(const cosim::RunControl& command) override;
    void finish(const std::string& runId) override;

    void setResult(const std::string& runId, const std::string& outcome, const std::string& reason,
                   const LockstepPlant* plant, const SampleCounters& counters, double lockstepWallS = 0.0);
    void publishResult();
    bool waitForPeers(std::size_t stabilizers, std::chrono::seconds timeout);

    dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType> state_;
    dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    dds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType> record_;
    dds::Writer<cosim::RunResult, cosim::RunResultPubSubType> results_;
    // The run being served: prepared, run, finished.
    std::unique_ptr<LockstepPlant> plant_;
    std::vector<std::string> stabilizerIds_;
    cosim::RunResult result_;
    std::ostream* runLog_ = nullptr;
};

}  // namespace stabnet::services
