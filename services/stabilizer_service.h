// A stabilizer service: answers the plant's state at step k with u(k) from
// its stabilizer model, for the run it was prepared for.
#pragma once

#include "services/service_base.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::services {

class StabilizerService : public ServiceBase {
public:
    StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId, const std::string& kind);
    void serve(bool once);

private:
    // Returns when the run's final state was answered, a STOP came, or the service stops.
    void serveRun(const std::string& runId, stabilizers::Stabilizer& model);

    dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
};

}  // namespace stabnet::services
