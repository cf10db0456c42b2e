#include "services/training_client.h"

#include <filesystem>
#include <stdexcept>

#include "stabilizers/ann/model_file.h"

namespace stabnet::services {

namespace ann = stabilizers::ann;

TrainingClient::TrainingClient(const dds::ConnectionSettings& settings, const std::string& name)
    : participant_(settings, name),
      modelWriter_(participant_, topic::kModelParameters, "state_writer"),
      modelReader_(participant_, topic::kModelParameters, "state_reader"),
      jobs_(participant_, topic::kTrainingJob, "state_writer"),
      logs_(participant_, topic::kTrainingLog, "state_reader"),
      statuses_(participant_, topic::kServiceStatus, "state_reader"),
      liveliness_(participant_) {}

void TrainingClient::publishModel(const std::string& modelId, const nlohmann::json& doc) {
    checkId(modelId, "model id");
    cosim::ModelParameters m = modelSample(modelId, "ann", doc);
    if (m.metadata_json().size() > 262144)
        throw std::invalid_argument("model '" + modelId + "': its document is " + std::to_string(m.metadata_json().size()) +
                                    " bytes, over metadata_json's 262,144");
    std::lock_guard<std::mutex> lock(mutex_);
    published_.insert(modelId);
    modelWriter_.write(m);
}

void TrainingClient::publishModelDirectory(const std::string& modelId, const std::string& modelDir) {
    const std::filesystem::path dir(modelDir);
    publishModel(modelId, {{"identifier", ann::readModel((dir / "identifier.json").string())},
                           {"controller", ann::readModel((dir / "controller.json").string())}});
}

void TrainingClient::collect() {
    cosim::ModelParameters m;
    while (modelReader_.take(m)) {
        const std::string id = m.model_id().to_string();
        if (!published_.count(id)) models_[id] = std::string(m.metadata_json().begin(), m.metadata_json().end());
    }
    cosim::TrainingLog chunk;
    while (logs_.take(chunk)) logChunks_[chunk.model_id().to_string()].add(chunk);
    cosim::ServiceStatus s;
    while (statuses_.take(s)) states_[s.service_id().to_string()] = s.state();
}

nlohmann::json TrainingClient::trainIdentifier(const std::string& serviceId, const std::string& jobId,
                                               const ann::Dataset& data, const ann::IdentifierTrainingSettings& settings,
                                               std::chrono::seconds timeout) {
    checkId(serviceId, "service id");
    checkId(jobId, "job id");
    const std::string job = "identifier training job '" + jobId + "' on service " + serviceId;
    if (data.upssPu.size() != data.size() || data.omegaPu.size() != data.size())
        throw std::invalid_argument(job + ": the dataset's columns differ in length (time_s " + std::to_string(data.size()) +
                                    ", upss_pu " + std::to_string(data.upssPu.size()) + ", omega_pu " +
                                    std::to_string(data.omegaPu.size()) + ")");
    if (3 * data.size() > 3000000)
        throw std::invalid_argument(job + ": " + std::to_string(data.size()) +
                                    " rows, over the training_job data bound of 1,000,000 rows");
    cosim::TrainingJob j;
    j.job_id(jobId.c_str());
    j.service_id(serviceId.c_str());
    j.kind("identifier");
    j.sample_time_s(data.sampleTimeS);
    const std::string settingsText = ann::toJson(settings).dump();
    j.settings_json(std::vector<std::uint8_t>(settingsText.begin(), settingsText.end()));
    std::vector<double> rows;
    rows.reserve(3 * data.size());
    for (std::size_t k = 0; k < data.size(); ++k) rows.insert(rows.end(), {data.timeS[k], data.upssPu[k], data.omegaPu[k]});
    j.data(std::move(rows));
    {
        std::lock_guard<std::mutex> lock(mutex_);
        jobs_.write(j);
    }

    // The result comes on model_parameters under the job's id.
    const auto deadline = Clock::now() + timeout;
    while (true) {
        std::unique_lock<std::mutex> lock(mutex_);
        collect();
        if (const auto it = models_.find(jobId); it != models_.end()) {
            nlohmann::json doc;
            try {
                doc = nlohmann::json::parse(it->second);
            } catch (const nlohmann::json::parse_error& e) {
                throw std::runtime_error(job + ": the result on " + topic::kModelParameters + " is not valid JSON (" + e.what() + ")");
            }
            if (doc.contains("error") && doc["error"].is_string())
                throw std::runtime_error(job + " failed: " + doc["error"].get<std::string>());
            if (!doc.contains("identifier") || !doc["identifier"].is_object())
                throw std::runtime_error(job + ": the result holds neither an identifier nor an error");
            models_.erase(it);
            return doc["identifier"];
        }
        if (const auto it = states_.find(serviceId); it != states_.end() && it->second == cosim::SERVICE_OFFLINE)
            throw std::runtime_error(job + ": the service went offline before it answered");
        if (liveliness_.lost(serviceId))
            throw ServiceLost(job + ": the service was lost before it answered (its heartbeat lease ran out)", serviceId);
        if (Clock::now() > deadline)
            throw std::runtime_error(job + ": no result on " + topic::kModelParameters + " within " +
                                     std::to_string(timeout.count()) + " s");
        if (stopRequested()) throw std::runtime_error(job + ": stopped by signal");
        lock.unlock();
        modelReader_.wait(std::chrono::milliseconds(50));
    }
}

TrainingClient::EpisodeModel TrainingClient::waitEpisodeModel(const std::string& modelId, std::chrono::seconds timeout) {
    const std::string source = "model '" + modelId + "' from " + topic::kModelParameters;
    const auto deadline = Clock::now() + timeout;
    while (true) {
        std::unique_lock<std::mutex> lock(mutex_);
        collect();
        const auto model = models_.find(modelId);
        const auto log = logChunks_.find(modelId);
        if (model != models_.end() && log != logChunks_.end() && log->second.complete()) {
            EpisodeModel e;
            try {
                e.doc = nlohmann::json::parse(model->second);
            } catch (const nlohmann::json::parse_error& x) {
                throw ann::ModelFileError(source + ": not valid JSON (" + x.what() + ")");
            }
            e.log = log->second.steps("training log of " + source);
            models_.erase(model);
            logChunks_.erase(log);
            return e;
        }
        if (Clock::now() > deadline)
            throw std::runtime_error(std::string(model == models_.end() ? "model '" + modelId + "' was not published on " +
                                                                              topic::kModelParameters
                                                                        : "the training log of model '" + modelId +
                                                                              "' did not come whole on " + topic::kTrainingLog) +
                                     " within " + std::to_string(timeout.count()) +
                                     " s (the training episode's stabilizer service)");
        if (stopRequested()) throw std::runtime_error(source + ": stopped by signal");
        const bool modelIn = model != models_.end();  // read under the lock
        lock.unlock();
        // Wait on what is still missing: the log's chunks come on their own
        // topic, and a wait on the model's reader would sleep through them.
        if (!modelIn)
            modelReader_.wait(std::chrono::milliseconds(20));
        else
            logs_.wait(std::chrono::milliseconds(20));
    }
}

}  // namespace stabnet::services
