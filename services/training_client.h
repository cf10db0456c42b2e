// The controller's side of training over DDS (the orchestrator's phases 2
// and 3): publishes models for neural stabilizer services, submits
// identifier training jobs and waits for their results, and collects the
// model and training log a training episode's stabilizer published. It owns
// its participant and every entity on it; whoever uses it holds no DDS
// entity of its own.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "services/dds/participant.h"
#include "services/liveliness.h"
#include "services/service_lost.h"
#include "services/topics.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/neural_controller.h"

namespace stabnet::services {

class TrainingClient {
public:
    explicit TrainingClient(const dds::ConnectionSettings& settings, const std::string& name = "stabnet-training-client");

    // A model document ({"identifier": ..., "controller": ...}) on
    // stabnet/model_parameters, transient-local: a stabilizer that joins
    // later still receives it. The id must be new for new content.
    void publishModel(const std::string& modelId, const nlohmann::json& doc);
    // The same for a model directory (identifier.json and controller.json).
    void publishModelDirectory(const std::string& modelId, const std::string& modelDir);

    // Has the ann service `serviceId` train an identifier on `data` with
    // `settings` (a stabnet/training_job under `jobId`, which must be new),
    // and returns the identifier document it trained (identifier.json's
    // content, with its "training" record). Throws std::invalid_argument for
    // data that cannot travel (columns of different lengths, over the IDL's
    // bound), std::runtime_error naming the service and its own reason when
    // the job failed there, when the service went offline, or after timeout;
    // ServiceLost when the service's heartbeat lease ran out before it
    // answered (killed, crashed, cut off): the job may go to another service.
    nlohmann::json trainIdentifier(const std::string& serviceId, const std::string& jobId,
                                   const stabilizers::ann::Dataset& data,
                                   const stabilizers::ann::IdentifierTrainingSettings& settings, std::chrono::seconds timeout);

    // What a training episode's stabilizer published as `modelId`: the model
    // document (identifier, controller, episode) and its training log
    // (stabnet/training_log), one entry per step. Throws std::runtime_error
    // naming what is missing after timeout.
    struct EpisodeModel {
        nlohmann::json doc;
        std::vector<stabilizers::ann::TrainingStep> log;
    };
    EpisodeModel waitEpisodeModel(const std::string& modelId, std::chrono::seconds timeout);

private:
    using Clock = std::chrono::steady_clock;
    // Takes what arrived on model_parameters and training_log into the maps below.
    void collect();

    // Held while the maps below or the writers are used: one thread waits
    // for its job's result while another publishes a model (the
    // orchestrator trains seeds on several threads).
    std::mutex mutex_;
    dds::Participant participant_;
    dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType> modelWriter_;
    dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType> modelReader_;
    dds::Writer<cosim::TrainingJob, cosim::TrainingJobPubSubType> jobs_;
    dds::Reader<cosim::TrainingLog, cosim::TrainingLogPubSubType> logs_;
    dds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> statuses_;
    ServiceLiveliness liveliness_;  // a killed service never says OFFLINE: its heartbeat lease says it
    std::set<std::string> published_;                // our own models: the reader sees them too
    std::map<std::string, std::string> models_;      // model id -> its document's text, as received
    std::map<std::string, TrainingLogAssembly> logChunks_;
    std::map<std::string, cosim::ServiceState> states_;  // service id -> its last announced state
};

}  // namespace stabnet::services
