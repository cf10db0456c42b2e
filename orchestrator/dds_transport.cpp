#include "orchestrator/dds_transport.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <random>

#include "common/ids.h"
#include "services/plant_service.h"
#include "services/stabilizer_service.h"
#include "services/topics.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
namespace ann = stabilizers::ann;
using nlohmann::json;

// The model_parameters and training_job topics of one partition: models
// published for the stabilizers (transient-local, so a stabilizer that joins
// later still receives them), jobs submitted, results collected.
class DdsTransport::ModelChannel {
public:
    // `collect`: also read results (worker 0's partition, where the phases run).
    ModelChannel(const services::dds::ConnectionSettings& s, bool collect)
        : participant_(s, "stabnet-orchestrator-models"), writer_(participant_, services::topic::kModelParameters, "state_writer") {
        if (collect) collector_.emplace(s);
    }

    void publish(const std::string& id, const json& doc) {
        cosim::ModelParameters m = services::modelSample(id, "ann", doc);
        writer_.write(m);
    }
    void submit(cosim::TrainingJob& job) {
        if (!jobs_) jobs_.emplace(participant_, services::topic::kTrainingJob, "state_writer");
        jobs_->write(job);
    }
    // The model `id` (a job's or an episode's result) and its weights
    // sequence; throws after `timeout`.
    std::pair<json, std::vector<double>> wait(const std::string& id, std::chrono::seconds timeout) {
        if (!collector_) throw std::logic_error("this partition's model channel does not collect results");
        return collector_->wait(id, timeout);
    }

private:
    class Collector {
    public:
        explicit Collector(const services::dds::ConnectionSettings& s)
            : participant_(s, "stabnet-orchestrator-collector"), reader_(participant_, services::topic::kModelParameters, "state_reader") {}
        std::pair<json, std::vector<double>> wait(const std::string& id, std::chrono::seconds timeout) {
            const auto deadline = std::chrono::steady_clock::now() + timeout;
            cosim::ModelParameters m;
            while (std::chrono::steady_clock::now() < deadline) {
                while (reader_.take(m)) {
                    if (m.model_id().to_string() != id) continue;
                    const std::string text(m.metadata_json().begin(), m.metadata_json().end());
                    try {
                        return {json::parse(text), std::vector<double>(m.weights().begin(), m.weights().end())};
                    } catch (const json::parse_error& e) {
                        throw ann::ModelFileError("model '" + id + "' from " + services::topic::kModelParameters +
                                                  ": not valid JSON (" + e.what() + ")");
                    }
                }
                reader_.wait(std::chrono::milliseconds(50));
            }
            throw std::runtime_error("model '" + id + "' was not published on " + services::topic::kModelParameters + " within " +
                                     std::to_string(timeout.count()) + " s (the neural stabilizer service that was to train it)");
        }

    private:
        services::dds::Participant participant_;
        services::dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType> reader_;
    };

    services::dds::Participant participant_;
    services::dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType> writer_;
    std::optional<services::dds::Writer<cosim::TrainingJob, cosim::TrainingJobPubSubType>> jobs_;
    std::optional<Collector> collector_;
};

DdsTransport::DdsTransport(const OrchestratorOptions& o, const std::vector<std::string>& kinds,
                           std::vector<std::string> validationKinds, const ProgressSink& progress)
    : mode_(o.mode == OrchestratorOptions::Mode::Embedded ? "dds-embedded" : "dds-external"),
      progress_(progress),
      session_(services::uniqueTag()),
      validationKinds_(std::move(validationKinds)) {
    const bool embedded = o.mode == OrchestratorOptions::Mode::Embedded;
    const int workers = embedded ? std::max(1, o.jobs) : 1;
    services::dds::ConnectionSettings base = o.dds;
    if (embedded) {
        base.localOnly = true;  // everything is in this process
        base.partition = "stabnet-orch-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
    }
    // One partition per worker: its own plant and stabilizers, so two
    // workers never pick the same idle service.
    for (int w = 0; w < workers; ++w) {
        auto ps = base;
        if (embedded) ps.partition += "-w" + std::to_string(w);
        partitions_.push_back(ps);
        models_.push_back(std::make_unique<ModelChannel>(ps, w == 0));
    }
    if (progress)
        progress("services", std::to_string(workers) + " worker(s) over DDS" +
                                 (embedded ? ", services in this process" : ", external services") + ", partition " +
                                 partitions_.front().partition,
                 -1.0);
    if (embedded) {
        for (int w = 0; w < workers; ++w) {
            const std::string tag = "w" + std::to_string(w);
            services_.push_back(std::make_unique<services::PlantService>(partitions_[w], "orch-plant-" + tag));
            for (const auto& k : kinds)
                services_.push_back(std::make_unique<services::StabilizerService>(partitions_[w], "orch-" + k + "-" + tag, k));
        }
        for (auto& svc : services_) {
            services::ServiceBase* ptr = svc.get();
            serviceThreads_.emplace_back([this, ptr] {
                try {
                    if (auto* p = dynamic_cast<services::PlantService*>(ptr)) p->serve(false);
                    else if (auto* st = dynamic_cast<services::StabilizerService*>(ptr)) st->serve(false);
                } catch (...) {
                    std::lock_guard<std::mutex> lock(serviceErrorMutex_);
                    if (!serviceError_) serviceError_ = std::current_exception();
                }
            });
        }
    }
    controllers_.resize(static_cast<std::size_t>(workers));
    try {
        controllers_[0] = std::make_unique<services::RunController>(partitions_[0], "orchestrator-phases");
        controllers_[0]->requireServices(kinds, std::chrono::seconds(10));
    } catch (...) {
        stopServices();
        throw;
    }
}

DdsTransport::~DdsTransport() { stopServices(); }

void DdsTransport::stopServices() {
    if (serviceThreads_.empty()) return;
    services::stopRequested() = true;
    for (auto& t : serviceThreads_) t.join();
    serviceThreads_.clear();
    services_.clear();
    services::stopRequested() = false;
}

void DdsTransport::finish() {
    stopServices();
    if (serviceError_) std::rethrow_exception(serviceError_);
}

std::string DdsTransport::sessionId(const std::string& name, std::size_t maxSize) const {
    return boundedId(name + session_, maxSize);
}

services::RunController& DdsTransport::controller(int worker) {
    std::lock_guard<std::mutex> lock(controllersMutex_);
    auto& c = controllers_.at(static_cast<std::size_t>(worker));
    if (!c) {
        c = std::make_unique<services::RunController>(partitions_[static_cast<std::size_t>(worker)],
                                                      "orchestrator-w" + std::to_string(worker));
        c->requireServices(validationKinds_, std::chrono::seconds(10));
    }
    return *c;
}

RunOutcome DdsTransport::run(const config::Scenario& scenario, const std::string& runName, const StateSink& sink, int worker) {
    const services::RunReport r = controller(worker).execute(scenario, runName, sink);
    RunOutcome o;
    o.outcome = r.outcome;
    o.reason = r.reason;
    o.counters = r.counters;
    o.eventCount = r.stabilizerEventCount;
    if (!r.stabilizerEventSummary.empty()) o.events = {r.stabilizerEventSummary};
    o.peakAbsDwPu = r.peakAbsDwPu;
    o.via = mode_ + " " + r.plantId + " + " + r.stabilizerId;
    return o;
}

TrainedIdentifier DdsTransport::trainIdentifier(const ann::Dataset& d, const ann::IdentifierTrainingSettings& settings,
                                                const std::string& jobName, const std::function<void(int)>&) {
    // On the neural service's host: the record and the settings travel in a
    // training job, the identifier comes back on model_parameters.
    const std::string service = controllers_[0]->idleStabilizer("ann", std::chrono::seconds(10));
    const std::string jobId = sessionId(jobName, 64);
    if (progress_) progress_("identifier", jobName + ": training on service " + service + " over DDS", -1.0);
    cosim::TrainingJob job;
    job.job_id(jobId.c_str());
    job.service_id(service.c_str());
    job.kind("identifier");
    job.sample_time_s(d.sampleTimeS);
    const std::string settingsText = ann::toJson(settings).dump();
    job.settings_json(std::vector<std::uint8_t>(settingsText.begin(), settingsText.end()));
    std::vector<double> rows;
    rows.reserve(3 * d.size());
    for (std::size_t k = 0; k < d.size(); ++k) rows.insert(rows.end(), {d.timeS[k], d.upssPu[k], d.omegaPu[k]});
    job.data(rows);
    models_.front()->submit(job);
    const json doc = models_.front()->wait(jobId, std::chrono::seconds(1800)).first;
    if (doc.contains("error"))
        throw std::runtime_error("identifier training on service " + service + " failed: " + doc["error"].get<std::string>());
    TrainedIdentifier t;
    t.identifier = ann::identifierFromJson(doc.at("identifier"), "identifier from service " + service);
    t.training = doc.at("identifier").at("training");
    return t;
}

EpisodeOutcome DdsTransport::trainingEpisode(const ann::AnnModel& start, const config::Scenario& scenario,
                                             const ann::ControllerTrainingSettings& training, const std::string& episodeName,
                                             const StateSink& sink) {
    // The episode runs on the plant service with a neural stabilizer service
    // that learns online: it starts from the model published here and
    // publishes what it learnt.
    const std::string modelIn = sessionId(episodeName + "/in", 64);
    const std::string modelOut = sessionId(episodeName + "/out", 64);
    models_.front()->publish(modelIn, {{"identifier", ann::toJson(start.identifier)}, {"controller", ann::toJson(start.controller)}});
    stabilizers::StabilizerConfig learner;
    learner.kind = "ann";
    learner.annModelId = modelIn;
    learner.assurance.supervisorEnabled = false;  // it learns unsupervised and unlimited, as in process
    learner.assurance.rateLimitPuPerS = 0.0;
    learner.onlineTraining = training;
    learner.publishModelId = modelOut;
    EpisodeOutcome e;
    e.run = run(config::withStabilizer(scenario, learner, "(training episode)"), episodeName, sink, 0);
    const auto [doc, weights] = models_.front()->wait(modelOut, std::chrono::seconds(30));
    e.controller = ann::controllerFromJson(doc.at("controller"), "model '" + modelOut + "' controller");
    for (std::size_t k = 0; k + 5 <= weights.size(); k += 5) {
        ann::TrainingStep t;
        t.upssPu = weights[k];
        t.predictedOmegaPu = weights[k + 1];
        t.errorPu = weights[k + 2];
        t.backpropagatedError = weights[k + 3];
        t.cost = weights[k + 4];
        e.log.push_back(t);
    }
    return e;
}

std::string DdsTransport::publishModel(const std::string& modelName, const std::string& modelDir) {
    const std::string id = sessionId(modelName, 64);
    const json doc = {{"identifier", ann::readModel((fs::path(modelDir) / "identifier.json").string())},
                      {"controller", ann::readModel((fs::path(modelDir) / "controller.json").string())}};
    for (auto& channel : models_) channel->publish(id, doc);
    return id;
}

}  // namespace stabnet::orchestrator
