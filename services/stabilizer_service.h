// A stabilizer service: answers the plant's state at step k with u(k) from
// its stabilizer model, for the run it was prepared for.
#pragma once

#include "services/service_base.h"
#include <map>
#include <set>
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
    // Announces READY, then answers the run's states; returns when its final
    // state came, a STOP came, or the service stops.
    void serveRun(const std::string& runId, stabilizers::Stabilizer& model);

    // Identifier training jobs addressed to this service (kind ann): the
    // result, or the reason it failed, on model_parameters.
    void serveTrainingJobs();
    // After a training episode: the learnt model on model_parameters.
    void publishTrained(const std::string& modelId, const std::string& runId, const stabilizers::Stabilizer& model);

    // A model named by the run (cosim.stabilizer.model_id), from the
    // model_parameters topic; waits up to 10 s for it.
    std::shared_ptr<const stabilizers::ann::AnnModel> publishedModel(const std::string& modelId);

    std::shared_ptr<const stabilizers::ann::AnnModel> annModel_;
    std::map<std::string, std::string> modelTexts_;  // model id -> its JSON, as received
    dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    dds::Reader<cosim::RunResult, cosim::RunResultPubSubType> results_;
    std::unique_ptr<dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType>> models_;
    std::unique_ptr<dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType>> trained_;
    std::unique_ptr<dds::Reader<cosim::TrainingJob, cosim::TrainingJobPubSubType>> jobs_;
    std::set<std::string> doneJobs_;
};

}  // namespace stabnet::services
