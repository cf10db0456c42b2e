#include "services/stabilizer_service.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "services/idl_bounds.h"
#include "services/protocol_time.h"
#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/registry.h"

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

namespace {
// How long a run waits without a state from a plant whose heartbeat lease ran
// out before it ends. The lease (100 ms) says a plant may be gone, not that it
// is: on a loaded machine a live plant's heartbeat lapsed for 0.9 s (ctest
// scale_out_work_queue under -j2), and a stabilizer that ended its run then
// left the plant waiting for an answer that never came (aborted after
// cosim.timeout). A live plant repeats an unanswered state within
// cosim.retransmit_after, so 3 s of silence (Fast DDS's participant lease in
// services/dds/stabnet_qos.xml: the time after which DDS itself takes a
// participant for dead) means it is gone.
constexpr std::chrono::seconds kPlantSilentLimit{3};
}  // namespace

StabilizerService::StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId,
                                     const std::string& kind,
                                     std::shared_ptr<const stabilizers::ann::AnnModel> annModel)
    : ServiceBase(settings, serviceId, "stabilizer", kind),
      annModel_(std::move(annModel)),
      states_(participant_, topic::kPlantState, settings.lockstepReaderProfile()),
      outputs_(participant_, topic::kStabilizerOutput, "step_writer"),
      results_(participant_, topic::kRunResult, "state_reader"),
      events_(participant_, topic::kStabilizerEvent, "state_writer") {
    const auto kinds = stabilizers::availableKinds();
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
        throw std::invalid_argument("unknown stabilizer kind '" + kind + "'");
    // Controllers wait for this service's stabilizer_event sample after a
    // run (a third-party stabilizer without it is not waited for).
    capabilities_.push_back("stabilizer_events");
    // A neural stabilizer serves the model it was started with, or the one a
    // run names from the model_parameters topic.
    // It also publishes what it learnt in a training episode, and trains
    // identifiers in a worker of its own.
    if (kind == "ann") {
        models_ = std::make_unique<dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType>>(
            participant_, topic::kModelParameters, "state_reader");
        trained_ = std::make_unique<dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType>>(
            participant_, topic::kModelParameters, "state_writer");
        trainingLog_ = std::make_unique<dds::Writer<cosim::TrainingLog, cosim::TrainingLogPubSubType>>(
            participant_, topic::kTrainingLog, "state_writer");
        jobs_ = std::make_unique<dds::Reader<cosim::TrainingJob, cosim::TrainingJobPubSubType>>(participant_, topic::kTrainingJob,
                                                                                              "state_reader");
        capabilities_.push_back("training_job");
        jobWorker_ = std::make_unique<Worker>([this](const std::atomic<bool>& stop) { serveTrainingJobs(stop); });
    }
}

StabilizerService::~StabilizerService() {
    jobWorker_.reset();  // before anything it uses goes
}

void StabilizerService::idle() {
    // While idle, drop the plant states of other runs in the partition: a
    // full KEEP_ALL reader stops acknowledging and would stall their plant.
    cosim::PlantState discard;
    while (states_.take(discard)) {
    }
}

void StabilizerService::prepare(const cosim::RunControl& command) {
    const std::string runId = command.run_id().to_string();
    run_.reset();
    const config::Scenario sc = config::parseScenario(scenarioText(command), "run " + runId + " scenario");
    if (sc.cosim.stabilizer.kind != kind_)
        throw std::invalid_argument("the run asks for stabilizer kind '" + sc.cosim.stabilizer.kind + "', this service is '" +
                                    kind_ + "'");
    std::shared_ptr<const stabilizers::ann::AnnModel> ann = annModel_;
    if (kind_ == "ann" && !sc.cosim.stabilizer.annModelId.empty()) ann = publishedModel(sc.cosim.stabilizer.annModelId);
    if (kind_ == "ann" && !ann)
        throw std::invalid_argument("this ann service has no model: start it with --model DIR, or name a published "
                                    "model in cosim.stabilizer.model_id");
    auto run = std::make_unique<ActiveRun>();
    run->runId = runId;
    run->model = stabilizers::makeStabilizer(sc.cosim.stabilizer, command.exchange_step_s(), ann.get());
    run->config = sc.cosim.stabilizer;
    run->exchangeStepS = command.exchange_step_s();
    // What an operator (or a fault test) looks for: which run this service took.
    if (runLog_)
        *runLog_ << "run " << runId << ": prepared (" << kind_ << (run->config.onlineTraining ? ", training episode" : "") << ")"
                 << std::endl;
    run_ = std::move(run);
}

std::string StabilizerService::awaitPeers(const cosim::RunControl&) {
    // Ready only once the step topics are matched, so no step is missed.
    const auto deadline = Clock::now() + kStepTopicMatchTimeout;
    while ((states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1) && Clock::now() < deadline && !stopRequested())
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1)
        return "no plant matched on the step topics within " + std::to_string(kStepTopicMatchTimeout.count()) + " s";
    return "";
}

void StabilizerService::arm(const std::string& runId) {
    // The handler is in place before READY: the plant publishes step 0 only
    // after it, so every state of this run is answered on the delivering
    // thread (in one process, inside the plant's own write()).
    ActiveRun& run = *run_;
    run.lastActivity = Clock::now();
    run.out.run_id(runId.c_str());
    run.out.stabilizer_id(id_.c_str());
    cosim::RunResult result;
    while (results_.take(result)) {  // results of runs before this one
    }
    states_.setHandler([this, &run] { answer(run); });
}

std::string StabilizerService::runInProgress() {
    // Many old runs' commands may come at once: look once a second at most.
    if (Clock::now() - liveRunCheckedAt_ < std::chrono::seconds(1)) return liveRun_;
    liveRun_.clear();
    // A plant waiting for an answer sends its state again every
    // cosim.retransmit_after (20 ms): within a second of matching it, one
    // arrives. States of a run that ended (final_step) do not count.
    const auto deadline = Clock::now() + std::chrono::seconds(1);
    cosim::PlantState state;
    while (liveRun_.empty() && Clock::now() < deadline && !stopRequested()) {
        while (states_.take(state))
            if (!state.final_step()) liveRun_ = state.run_id().to_string();
        if (liveRun_.empty()) states_.wait(std::chrono::milliseconds(20));
    }
    liveRunCheckedAt_ = Clock::now();
    return liveRun_;
}

void StabilizerService::finish(const std::string& runId) {
    outputs_.waitForAcknowledgments(std::chrono::seconds(2));
    if (run_->config.onlineTraining) publishTrained(run_->config.publishModelId, runId, *run_->model);
    // What happened inside (hand-overs) goes to the controller before IDLE.
    std::vector<std::string> events = run_->model->eventLog();
    events.insert(events.end(), run_->serviceEvents.begin(), run_->serviceEvents.end());
    if (run_->inconsistentStates > 1)
        events.push_back(std::to_string(run_->inconsistentStates) + " plant states in all were not answered: their time "
                         "was not their step's");
    cosim::StabilizerEvents e = eventsSample(runId, id_, events);
    events_.write(e);
    // Transient-local, so a controller that matches later still gets it,
    // but only while this process lives (ServiceBase::waitForMatchedReader).
    waitForMatchedReader(events_, std::chrono::seconds(10));
    events_.waitForAcknowledgments(std::chrono::seconds(5));
    if (runLog_) *runLog_ << "run " << runId << ": finished" << std::endl;
    run_.reset();
}

std::shared_ptr<const stabilizers::ann::AnnModel> StabilizerService::publishedModel(const std::string& modelId) {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    cosim::ModelParameters m;
    while (true) {
        while (models_->take(m))
            modelTexts_[m.model_id().to_string()] = std::string(m.metadata_json().begin(), m.metadata_json().end());
        if (modelTexts_.count(modelId)) break;
        if (Clock::now() > deadline || stopRequested())
            throw std::invalid_argument("model '" + modelId + "' was not published on " + topic::kModelParameters + " within 10 s");
        models_->wait(std::chrono::milliseconds(50));
    }
    const std::string source = "model '" + modelId + "' from " + topic::kModelParameters;
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(modelTexts_[modelId]);
    } catch (const nlohmann::json::parse_error& e) {
        throw stabilizers::ann::ModelFileError(source + ": not valid JSON (" + e.what() + ")");
    }
    if (!j.is_object() || !j.contains("identifier") || !j.contains("controller"))
        throw stabilizers::ann::ModelFileError(source + ": needs an identifier and a controller document");
    return std::make_shared<const stabilizers::ann::AnnModel>(stabilizers::ann::AnnModel{
        stabilizers::ann::identifierFromJson(j["identifier"], source + " identifier"),
        stabilizers::ann::controllerFromJson(j["controller"], source + " controller")});
}

namespace {
// Thrown from the training's epoch callback when the service stops.
struct JobCancelled : std::runtime_error {
    JobCancelled() : std::runtime_error("the service stopped before the job was trained") {}
};
}  // namespace

void StabilizerService::serveTrainingJobs(const std::atomic<bool>& stop) {
    // Every 100 ms at most it looks at the stop flags: a job in training
    // looks at them once per LM epoch.
    std::set<std::string> doneJobs;  // transient-local: a finished job stays visible
    cosim::TrainingJob job;
    while (!stop && !stopRequested()) {
        while (!stop && !stopRequested() && jobs_->take(job)) {
            const std::string jobId = job.job_id().to_string();
            if (job.service_id().to_string() != id_ || !doneJobs.insert(jobId).second) continue;
            const nlohmann::json doc = trainOne(job, stop);
            cosim::ModelParameters m = modelSample(jobId, "ann-identifier", doc);
            trained_->write(m);
            trained_->waitForAcknowledgments(std::chrono::seconds(5));
        }
        jobs_->wait(std::chrono::milliseconds(100));
    }
}

nlohmann::json StabilizerService::trainOne(const cosim::TrainingJob& job, const std::atomic<bool>& stop) {
    const std::string jobId = job.job_id().to_string();
    try {
        if (job.kind().to_string() != "identifier")
            throw std::invalid_argument("kind: unknown training job kind '" + job.kind().to_string() + "' (this service: identifier)");
        const std::string source = "training job '" + jobId + "'";
        if (const std::string why = beyondBounds(job); !why.empty()) throw std::invalid_argument(source + ": " + why);
        nlohmann::json settingsJson;
        try {
            settingsJson = nlohmann::json::parse(std::string(job.settings_json().begin(), job.settings_json().end()));
        } catch (const nlohmann::json::parse_error& e) {
            throw stabilizers::ann::ModelFileError(source + ": settings_json: not valid JSON (" + e.what() + ")");
        }
        const auto settings = stabilizers::ann::identifierSettingsFromJson(settingsJson, source + " settings_json");
        const auto& data = job.data();
        if (data.size() % 3 != 0 || data.size() < 30)
            throw std::invalid_argument(source + ": data must hold rows of (time_s, upss_pu, omega_pu), at least 10, got " +
                                        std::to_string(data.size()) + " numbers");
        if (!std::isfinite(job.sample_time_s()) || job.sample_time_s() <= 0.0)
            throw std::invalid_argument(source + ": sample_time_s must be a positive number of seconds, got " +
                                        std::to_string(job.sample_time_s()));
        stabilizers::ann::Dataset d;
        d.sampleTimeS = job.sample_time_s();
        for (std::size_t i = 0; i < data.size(); i += 3) {
            if (!std::isfinite(data[i]) || !std::isfinite(data[i + 1]) || !std::isfinite(data[i + 2]))
                throw std::invalid_argument(source + ": data row " + std::to_string(i / 3) + " is not finite");
            d.timeS.push_back(data[i]);
            d.upssPu.push_back(data[i + 1]);
            d.omegaPu.push_back(data[i + 2]);
        }
        stabilizers::ann::IdentifierTrainingReport rep;
        const auto identifier = stabilizers::ann::trainIdentifier(d, settings, rep, [&](int, const stabilizers::ann::LmEpoch&) {
            if (stop || stopRequested()) throw JobCancelled();
        });
        auto record = stabilizers::ann::trainingRecord(rep, settings.seed);
        record["trained_by"] = id_;
        return {{"identifier", stabilizers::ann::toJson(identifier, record)}};
    } catch (const std::exception& e) {
        return {{"error", e.what()}};
    }
}

void StabilizerService::publishTrained(const std::string& modelId, const std::string& runId,
                                       const stabilizers::Stabilizer& model) {
    const auto* learner = dynamic_cast<const stabilizers::ann::AnnStabilizer*>(&model);
    if (!learner) return;
    // The weights it learnt, with the identifier it learnt through, as one
    // model document; the episode's training log (the study's Fig. 13
    // quantities) on stabnet/training_log under the same model id.
    const auto& log = learner->trainingLog();
    double meanCost = 0.0;
    for (const auto& s : log) meanCost += s.cost;
    if (!log.empty()) meanCost /= static_cast<double>(log.size());
    const nlohmann::json doc = {{"identifier", stabilizers::ann::toJson(learner->identifier())},
                                {"controller", stabilizers::ann::toJson(learner->controller())},
                                {"episode", {{"run_id", runId}, {"steps", log.size()}, {"mean_cost", meanCost}}}};
    // The log first: whoever sees the model may look for its log at once.
    for (auto& chunk : trainingLogChunks(modelId, runId, log)) trainingLog_->write(chunk);
    cosim::ModelParameters m = modelSample(modelId, "ann", doc);
    trained_->write(m);
    trainingLog_->waitForAcknowledgments(std::chrono::seconds(5));
    trained_->waitForAcknowledgments(std::chrono::seconds(5));
}

void StabilizerService::answer(ActiveRun& run) {
    // The answer is computed and written here, on the thread that delivers
    // the plant's state (see dds::DataSignal): no thread switch between the
    // plant's state and this stabilizer's output.
    std::lock_guard<std::mutex> lock(run.m);
    cosim::PlantState& state = run.state;
    cosim::StabilizerOutput& out = run.out;
    while (!run.finished && states_.take(state)) {
        if (run.runId != state.run_id().c_str()) continue;  // another run
        // The final state may carry the time the plant stopped inside a step
        // (a pole slip found by its root finder): it is not answered anyway.
        if (!state.final_step() && !stateTimeConsistent(state.step(), state.time_s(), run.exchangeStepS)) {
            // Not answered: a state whose fields may not be what their names
            // say must not drive a model (the plant times out and says so).
            if (run.inconsistentStates++ == 0)
                run.serviceEvents.push_back(
                    "plant state of step " + std::to_string(state.step()) + " has time_s = " +
                    std::to_string(state.time_s()) + " s, not k h = " +
                    std::to_string(static_cast<double>(state.step()) * run.exchangeStepS) +
                    " s: not answered, nor any such state after it. Its PlantState may have another layout under the "
                    "same type name (a plant of another stabnet version?)");
            continue;
        }
        run.lastActivity = Clock::now();  // any state of the run: its plant is there
        if (run.expected > 0 && state.step() + 1 == run.expected && !state.final_step()) {
            // The plant sent step k again: our answer was lost. The same
            // answer again; the model has already seen this step.
            outputs_.write(out);
            continue;
        }
        if (state.step() < run.expected) continue;  // old
        if (!run.busy) {
            announce(cosim::SERVICE_BUSY, run.runId);
            run.busy = true;
        }
        if (state.final_step()) {
            run.finished = true;
            run.cv.notify_all();
            break;
        }
        run.expected = state.step() + 1;
        const stabilizers::StabilizerInput in{state.step(), state.time_s(), state.dw_pu(), state.pe_pu(), state.vt_pu()};
        out.step(state.step());
        out.time_s(state.time_s());
        out.upss_pu(run.model->step(in));
        if (answerDelay_.count() > 0 && state.step() % slowEvery_ == 0) std::this_thread::sleep_for(answerDelay_);
        outputs_.write(out);
    }
}

void StabilizerService::serveRun(const cosim::RunControl& command) {
    // The states reader's handler answers (arm); this thread only waits for
    // the end, a STOP, or a plant that vanished.
    const std::string runId = command.run_id().to_string();
    const std::string plantId = command.plant_id().to_string();
    ActiveRun& run = *run_;
    cosim::RunControl next;
    cosim::RunResult result;
    while (!stopRequested()) {
        {
            std::unique_lock<std::mutex> lock(run.m);
            if (run.cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return run.finished; })) break;
            // A plant that vanished must not keep this service busy forever:
            // its heartbeat lease ran out and no state came for
            // kPlantSilentLimit, or a minute without a state from a plant
            // without a heartbeat.
            if (Clock::now() - run.lastActivity > std::chrono::seconds(60)) break;
            // Prepared for a controller that left before its plant sent a
            // state (killed between PREPARE and START): nobody will.
            if (run.expected == 0 && controllerGone()) {
                run.serviceEvents.push_back("the run's controller left before the first state: the run ended here");
                break;
            }
            if (Clock::now() - run.lastActivity > kPlantSilentLimit && liveliness_.lost(plantId)) {
                run.serviceEvents.push_back("plant " + plantId + " lost (its DDS heartbeat lease ran out) after step " +
                                            std::to_string(run.expected == 0 ? 0 : run.expected - 1) + ": the run ended here");
                break;
            }
        }
        if (nextCommand(next, std::chrono::milliseconds(0)) && next.run_id().to_string() == runId &&
            next.command() == cosim::RUN_STOP)
            break;
        // The final state travels best effort; the run's result is reliable
        // (and transient-local): if the final state was lost, this ends it.
        bool ended = false;
        while (results_.take(result)) ended = ended || result.run_id().to_string() == runId;
        if (ended) break;
    }
    states_.setHandler({});  // returns once no answer is being computed
}

}  // namespace stabnet::services
