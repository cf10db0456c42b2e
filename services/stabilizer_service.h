// A stabilizer service: answers the plant's state at step k with u(k) from
// its stabilizer model, for the run it was prepared for. A neural (ann)
// service also trains identifiers on request (stabnet/training_job), in a
// worker thread of its own, so that it can serve runs while a job trains.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <set>
#include <string>
#include <thread>

#include "services/service_base.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::services {

class StabilizerService : public ServiceBase {
public:
    // annModel: the trained neural PSS this service runs (kind ann); a run's
    // scenario cannot override it, since its paths mean nothing on this host.
    StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId, const std::string& kind,
                      std::shared_ptr<const stabilizers::ann::AnnModel> annModel = nullptr);
    ~StabilizerService() override;

    // Fault injection, for tests and rehearsals of a deployment: the answer
    // to every `every`-th new step (step % every == 0) is written `delay`
    // late, as a stabilizer that is slow to compute would answer. Set before
    // serve(). The plant counts such answers as deadline misses.
    void slowAnswers(std::chrono::microseconds delay, unsigned every) {
        answerDelay_ = delay;
        slowEvery_ = every == 0 ? 1 : every;
    }

    // One line per run prepared and per run finished, to this stream (the
    // command line's: standard output); none by default.
    void logRunsTo(std::ostream* log) { runLog_ = log; }

private:
    std::ostream* runLog_ = nullptr;
    // The run being served: its model and the answer path's state, shared by
    // the service thread and the states reader's handler.
    struct ActiveRun {
        std::string runId;
        std::unique_ptr<stabilizers::Stabilizer> model;
        stabilizers::StabilizerConfig config;
        std::mutex m;
        std::condition_variable cv;
        bool finished = false;
        bool busy = false;
        std::uint64_t expected = 0;
        std::chrono::steady_clock::time_point lastActivity;
        cosim::PlantState state;
        cosim::StabilizerOutput out;
        std::vector<std::string> serviceEvents;  // the service's own (a lost plant), after the model's
        double exchangeStepS = 0.0;              // of the run (RunControl), for the states' time check
        std::uint32_t inconsistentStates = 0;    // states whose time was not k h: not answered
    };

    // The lifecycle's hooks (ServiceBase).
    void idle() override;
    void prepare(const cosim::RunControl& command) override;
    std::string awaitPeers(const cosim::RunControl& command) override;
    void arm(const std::string& runId) override;
    void serveRun(const cosim::RunControl& command) override;
    void finish(const std::string& runId) override;
    std::string runInProgress() override;

    // The states reader's handler: takes the run's states and answers each,
    // on the thread that delivered it.
    void answer(ActiveRun& run);
    std::chrono::microseconds answerDelay_{0};
    unsigned slowEvery_ = 1;

    // After a training episode: the learnt model on model_parameters and its
    // log on training_log.
    void publishTrained(const std::string& modelId, const std::string& runId, const stabilizers::Stabilizer& model);

    // A model named by the run (cosim.stabilizer.model_id), from the
    // model_parameters topic; waits up to 10 s for it.
    std::shared_ptr<const stabilizers::ann::AnnModel> publishedModel(const std::string& modelId);

    // Identifier training jobs addressed to this service (kind ann), one
    // after the other: the result, or the reason it failed, on
    // model_parameters. Runs in jobWorker_ until it stops.
    void serveTrainingJobs(const std::atomic<bool>& stop);
    nlohmann::json trainOne(const cosim::TrainingJob& job, const std::atomic<bool>& stop);

    // A thread that is told to stop and joined when it goes: declared last,
    // so it ends before the entities it uses.
    class Worker {
    public:
        Worker() = default;
        template <class F>
        explicit Worker(F f) : thread_([this, f] { f(stop_); }) {}
        Worker(const Worker&) = delete;
        Worker& operator=(const Worker&) = delete;
        ~Worker() {
            stop_ = true;
            if (thread_.joinable()) thread_.join();
        }

    private:
        std::atomic<bool> stop_{false};
        std::thread thread_;
    };

    std::shared_ptr<const stabilizers::ann::AnnModel> annModel_;
    std::map<std::string, std::string> modelTexts_;  // model id -> its JSON, as received
    dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states_;
    dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs_;
    dds::Reader<cosim::RunResult, cosim::RunResultPubSubType> results_;
    dds::Writer<cosim::StabilizerEvents, cosim::StabilizerEventsPubSubType> events_;
    std::unique_ptr<dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType>> models_;
    // Written by the service thread (trained models) and the job worker (identifiers).
    std::unique_ptr<dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType>> trained_;
    std::unique_ptr<dds::Writer<cosim::TrainingLog, cosim::TrainingLogPubSubType>> trainingLog_;
    std::unique_ptr<dds::Reader<cosim::TrainingJob, cosim::TrainingJobPubSubType>> jobs_;
    std::unique_ptr<ActiveRun> run_;
    // runInProgress(): the run whose states were last seen, and when it looked.
    std::string liveRun_;
    std::chrono::steady_clock::time_point liveRunCheckedAt_{};
    std::unique_ptr<Worker> jobWorker_;  // last: see Worker
};

}  // namespace stabnet::services
