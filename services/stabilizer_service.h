// A stabilizer service: answers the plant's state at step k with u(k) from
// its stabilizer model, for the run it was prepared for.
#pragma once

#include "services/service_base.h"
#include <memory>

#include "stabilizers/ann/model_file.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::services {

class StabilizerService : public ServiceBase {
public:
    // annModel: the trained neural PSS this service runs (kind ann); a run's
    // scenario cannot override it, since its paths mean nothing on this host.
    StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId, const std::string& kind,
                      std::shared_ptr<const stabilizers::ann::AnnModel> annModel = nullptr);
    void serve(bool once);

private:
    // Returns when the run's final state was answered, a STOP came, or the service stops.
    void serveRun(const std::string& runId, stabilizers::Stabilizer& model);

    std::shared_ptr<const stabilizers::ann::AnnModel> annModel_;
    dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
};

}  // namespace stabnet::services
