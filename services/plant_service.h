// The plant service: the time master of the lockstep. It waits for a run
// addressed to it, builds the plant from the scenario carried by the run
// control, and for k = 0, 1, ... publishes the state for step k, collects
// u(k) from every stabilizer of the run, and advances holding u(k - d).
#pragma once

#include "services/service_base.h"

namespace stabnet::services {

class PlantService : public ServiceBase {
public:
    PlantService(const dds::ConnectionSettings& settings, const std::string& serviceId);
    // Serves runs until stopRequested() or, with once, after one run.
    void serve(bool once);

private:
    void runLockstep(const cosim::RunControl& command);
    void publishResult(const std::string& runId, const std::string& outcome, const std::string& reason,
                       const LockstepPlant* plant, const SampleCounters& counters, double lockstepWallS = 0.0);
    bool waitForPeers(std::size_t stabilizers, std::chrono::seconds timeout);

    dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType> state_;
    dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    dds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType> record_;
    dds::Writer<cosim::RunResult, cosim::RunResultPubSubType> results_;
};

}  // namespace stabnet::services
