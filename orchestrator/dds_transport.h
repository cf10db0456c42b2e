// The orchestrator's runs over DDS: a plant service runs every scenario, a
// stabilizer service of the scenario's kind answers it, a neural stabilizer
// service trains the identifier (a training job) and learns the controllers
// online (training episodes). In embedded mode the services are started
// here, one set per worker, each set in a DDS partition of its own; in
// external mode they are other processes on the options' domain and
// partition, on any number of hosts, and the workers (--jobs) share them as
// a work queue (services::ServiceClaims).
#pragma once

#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "orchestrator/orchestrator.h"
#include "orchestrator/transport.h"
#include "services/run_controller.h"
#include "services/service.h"
#include "services/training_client.h"

namespace stabnet::orchestrator {

class DdsTransport : public Transport {
public:
    // `kinds`: the stabilizer kinds the phases and the validation runs need
    // (a service of each must be there; embedded mode starts one of each per
    // worker, so every worker can run every phase).
    DdsTransport(const OrchestratorOptions& options, const std::vector<std::string>& kinds, const ProgressSink& progress);
    ~DdsTransport() override;  // stops and joins the services it started

    std::string where() const override { return "over DDS"; }
    int workers() const override { return static_cast<int>(partitions_.size()); }
    RunOutcome run(const config::Scenario& scenario, const std::string& runName, const StateSink& sink,
                   int worker = 0) override;
    TrainedIdentifier trainIdentifier(const stabilizers::ann::Dataset& record,
                                      const stabilizers::ann::IdentifierTrainingSettings& settings, const std::string& jobName,
                                      const std::function<void(int epoch)>& onEpoch, int worker = 0) override;
    EpisodeOutcome trainingEpisode(const stabilizers::ann::AnnModel& start, const config::Scenario& scenario,
                                   const stabilizers::ann::ControllerTrainingSettings& training, const std::string& episodeName,
                                   const StateSink& sink, int worker = 0) override;
    std::string publishModel(const std::string& modelName, const std::string& modelDir) override;
    void finish() override;

private:
    // This session's id for a model or job name: services that outlive a
    // session still hold the last one's models and jobs under the old ids.
    std::string sessionId(const std::string& name, std::size_t maxSize) const;
    services::RunController& controller(int worker);
    std::unique_ptr<services::RunController> connectController(const services::dds::ConnectionSettings& s,
                                                               const std::string& name,
                                                               const std::vector<std::string>& kinds);
    void stopServices();

    const std::string mode_;  // "dds-embedded" or "dds-external"
    const ProgressSink progress_;
    const std::string session_;
    // Every kind a worker's services include: in embedded mode each worker
    // has them all, so any worker can run any phase.
    std::vector<std::string> kinds_;
    std::vector<services::dds::ConnectionSettings> partitions_;
    std::vector<std::unique_ptr<services::TrainingClient>> training_;  // one per partition (worker)
    std::vector<std::unique_ptr<services::Service>> services_;
    std::vector<std::thread> serviceThreads_;
    std::mutex serviceErrorMutex_;
    std::exception_ptr serviceError_;
    // Worker 0's controller runs the phases and goes on into validation:
    // replacing it would leave the plant's record writer matched to a reader
    // that is going (it waits for its acknowledgments) and not yet to the new
    // one (a lost record; seen in about one run in three before). The other
    // workers' controllers are made by their own thread when it starts.
    std::vector<std::unique_ptr<services::RunController>> controllers_;
    std::mutex controllersMutex_;
    std::shared_ptr<services::ServiceClaims> claims_;  // external mode: the workers' work queue
};

}  // namespace stabnet::orchestrator
