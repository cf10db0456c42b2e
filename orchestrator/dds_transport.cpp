#include "orchestrator/dds_transport.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>

#include "common/ids.h"
#include "services/dds/security.h"
#include "services/plant_service.h"
#include "services/stabilizer_service.h"
#include "services/topics.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
namespace ann = stabilizers::ann;
using nlohmann::json;

DdsTransport::DdsTransport(const OrchestratorOptions& o, const std::vector<std::string>& kinds, const ProgressSink& progress)
    : mode_(o.mode == OrchestratorOptions::Mode::Embedded ? "dds-embedded" : "dds-external"),
      progress_(progress),
      session_(services::uniqueTag()),
      kinds_(kinds) {
    const bool embedded = o.mode == OrchestratorOptions::Mode::Embedded;
    const int workers = std::max(1, o.jobs);
    services::dds::ConnectionSettings base = o.dds;
    if (embedded) {
        services::dds::refuseSecurityInProcess(base.securityDir, "every service");
        base.localOnly = true;   // everything is in this process
        base.heartbeat = false;  // and dies with it (ConnectionSettings::heartbeat)
        base.partition = "stabnet-orch-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
    }
    // Embedded: one partition per worker, its own plant and stabilizers.
    // External: every worker on the options' partition, a work queue over
    // all the services found there, on any number of hosts; the workers'
    // shared claims keep two of them off one service.
    if (!embedded) claims_ = std::make_shared<services::ServiceClaims>();
    for (int w = 0; w < workers; ++w) {
        auto ps = base;
        if (embedded) ps.partition += "-w" + std::to_string(w);
        partitions_.push_back(ps);
        training_.push_back(std::make_unique<services::TrainingClient>(ps, "stabnet-orchestrator-training"));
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
    }
    controllers_.resize(static_cast<std::size_t>(workers));
    try {
        // Inside the try: a thread that cannot be started must not leave the
        // ones already running joinable (std::terminate).
        for (auto& svc : services_) {
            services::Service* service = svc.get();
            serviceThreads_.emplace_back([this, service] {
                try {
                    service->serve(false);
                } catch (...) {
                    std::lock_guard<std::mutex> lock(serviceErrorMutex_);
                    if (!serviceError_) serviceError_ = std::current_exception();
                }
            });
        }
        controllers_[0] = connectController(partitions_[0], "orchestrator-phases", kinds);
    } catch (...) {
        stopServices();
        throw;
    }
}

// A controller that sees a plant and a stabilizer of every kind. Fast DDS
// 2.9.1 now and then leaves a DDS Security handshake unfinished for good
// when many secure participants start at once: across four namespace hosts
// with an identity per service, 3 of 8 starts of the shortened experiment
// missed a service; the two logged had one and two pairs (an orchestrator
// participant and the plant) discovered on both sides and never
// authenticated, while every other pair authenticated within 0.1-1.2 s
// (STABNET_DDS_DISCOVERY_LOG; docs/DEPLOY.md). Not found in Fast DDS's code. A participant of a new
// GUID handshakes anew with everyone, so a controller that misses a
// service it discovered but could not authenticate is made again, twice at
// most, with a warning that names the services.
std::unique_ptr<services::RunController> DdsTransport::connectController(const services::dds::ConnectionSettings& s,
                                                                         const std::string& name,
                                                                         const std::vector<std::string>& kinds) {
    constexpr int kAttempts = 3;
    for (int attempt = 1;; ++attempt) {
        auto c = std::make_unique<services::RunController>(s, name);
        c->shareClaims(claims_);
        try {
            c->requireServices(kinds, std::chrono::seconds(10));
            return c;
        } catch (const std::runtime_error& e) {
            const std::string unfinished = c->unfinishedHandshakes();
            if (attempt == kAttempts || unfinished.empty() || services::stopRequested()) throw;
            std::fprintf(stderr, "warning: %s: %s; joining the domain again with a new participant (attempt %d of %d)\n",
                         name.c_str(), unfinished.substr(2).c_str(), attempt + 1, kAttempts);
        }
    }
}

DdsTransport::~DdsTransport() { stopServices(); }

void DdsTransport::stopServices() {
    if (serviceThreads_.empty()) return;
    // The flag is the process's: a signal caught meanwhile must survive.
    const bool wasRequested = services::stopRequested().exchange(true);
    for (auto& t : serviceThreads_) t.join();
    serviceThreads_.clear();
    services_.clear();
    services::stopRequested() = wasRequested;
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
        c = connectController(partitions_[static_cast<std::size_t>(worker)], "orchestrator-w" + std::to_string(worker),
                              kinds_);
    }
    return *c;
}

RunOutcome DdsTransport::run(const config::Scenario& scenario, const std::string& runName, const StateSink& sink, int worker) {
    const services::RunReport r = controller(worker).execute(scenario, runName, sink);
    if (!r.lostStabilizer.empty())
        throw services::ServiceLost("run " + r.runId + " on plant " + r.plantId + " aborted: its stabilizer " + r.lostStabilizer +
                                        " was lost (" + r.reason + ")",
                                    r.lostStabilizer);
    RunOutcome o;
    o.outcome = r.outcome;
    o.reason = r.reason;
    o.counters = r.counters;
    o.events = r.stabilizerEvents;
    o.peakAbsDwPu = r.peakAbsDwPu;
    o.via = mode_ + " " + r.plantId + " + " + r.stabilizerId;
    return o;
}

TrainedIdentifier DdsTransport::trainIdentifier(const ann::Dataset& d, const ann::IdentifierTrainingSettings& settings,
                                                const std::string& jobName, const std::function<void(int)>&, int worker) {
    // On the neural service's host: the record and the settings travel in a
    // training job, the identifier comes back on model_parameters.
    // A service lost while it trains (killed, crashed, cut off: its
    // heartbeat lease ran out) gets the job re-queued on another idle ann
    // service, up to kTrainingAttempts in all; the identifier's training
    // record lists the services lost on the way. The training is the same
    // computation wherever it runs, so the result does not depend on where.
    constexpr int kTrainingAttempts = 3;
    services::RunController& c = controller(worker);
    // Claims taken here, released when this returns or throws. A lost
    // service stays claimed until then: this controller's own liveliness
    // watch may hear of the loss a moment after the training client did, and
    // must not hand the same dead service to the next attempt.
    struct Release {
        const std::shared_ptr<services::ServiceClaims>& claims;
        std::vector<std::string> ids;
        ~Release() {
            if (claims && !ids.empty()) claims->release(ids);
        }
    } release{c.claims(), {}};
    std::vector<std::string> lost;
    for (int attempt = 1;; ++attempt) {
        const std::string service = c.idleStabilizer("ann", std::chrono::seconds(10));  // claimed with shared claims
        release.ids.push_back(service);
        // A new job id per attempt: a late answer of the lost service is never taken for the new one's.
        const std::string jobId = sessionId(jobName + (attempt > 1 ? "-a" + std::to_string(attempt) : ""), 64);
        if (progress_) progress_("identifier", jobName + ": training on service " + service + " over DDS", -1.0);
        try {
            const json trained = training_.at(static_cast<std::size_t>(worker))
                                     ->trainIdentifier(service, jobId, d, settings, std::chrono::seconds(1800));
            TrainedIdentifier t;
            t.identifier = ann::identifierFromJson(trained, "identifier from service " + service);
            t.training = trained.at("training");
            if (!lost.empty()) t.training["requeued_after_lost"] = lost;
            return t;
        } catch (const services::ServiceLost& e) {
            lost.push_back(e.serviceId());
            if (attempt >= kTrainingAttempts) throw;
            if (progress_)
                progress_("identifier", jobName + ": " + e.what() + "; re-queued (attempt " + std::to_string(attempt + 1) +
                                            " of " + std::to_string(kTrainingAttempts) + ")",
                          -1.0);
        }
    }
}

EpisodeOutcome DdsTransport::trainingEpisode(const ann::AnnModel& start, const config::Scenario& scenario,
                                             const ann::ControllerTrainingSettings& training, const std::string& episodeName,
                                             const StateSink& sink, int worker) {
    // The episode runs on the plant service with a neural stabilizer service
    // that learns online: it starts from the model published here and
    // publishes what it learnt.
    const std::string modelIn = sessionId(episodeName + "/in", 64);
    const std::string modelOut = sessionId(episodeName + "/out", 64);
    services::TrainingClient& client = *training_.at(static_cast<std::size_t>(worker));
    client.publishModel(modelIn, {{"identifier", ann::toJson(start.identifier)}, {"controller", ann::toJson(start.controller)}});
    stabilizers::StabilizerConfig learner;
    learner.kind = "ann";
    learner.annModelId = modelIn;
    learner.assurance.supervisorEnabled = false;  // it learns unsupervised and unlimited, as in process
    learner.assurance.rateLimitPuPerS = 0.0;
    learner.onlineTraining = training;
    learner.publishModelId = modelOut;
    EpisodeOutcome e;
    e.run = run(config::withStabilizer(scenario, learner, "(training episode)"), episodeName, sink, worker);
    services::TrainingClient::EpisodeModel learnt = client.waitEpisodeModel(modelOut, std::chrono::seconds(30));
    e.controller = ann::controllerFromJson(learnt.doc.at("controller"), "model '" + modelOut + "' controller");
    e.log = std::move(learnt.log);
    return e;
}

std::string DdsTransport::publishModel(const std::string& modelName, const std::string& modelDir) {
    const std::string id = sessionId(modelName, 64);
    for (auto& client : training_) client->publishModelDirectory(id, modelDir);
    return id;
}

}  // namespace stabnet::orchestrator
