#include "services/stabilizer_service.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/registry.h"

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

StabilizerService::StabilizerService(const dds::ConnectionSettings& settings, const std::string& serviceId,
                                     const std::string& kind,
                                     std::shared_ptr<const stabilizers::ann::AnnModel> annModel)
    : ServiceBase(settings, serviceId, "stabilizer", kind),
      annModel_(std::move(annModel)),
      states_(participant_, topic::kPlantState, settings.lockstepReaderProfile()),
      outputs_(participant_, topic::kStabilizerOutput, "step_writer"),
      results_(participant_, topic::kRunResult, "state_reader") {
    const auto kinds = stabilizers::availableKinds();
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
        throw std::invalid_argument("unknown stabilizer kind '" + kind + "'");
    // A neural stabilizer serves the model it was started with, or the one a
    // run names from the model_parameters topic.
    // It also publishes what it learnt in a training episode.
    if (kind == "ann") {
        models_ = std::make_unique<dds::Reader<cosim::ModelParameters, cosim::ModelParametersPubSubType>>(
            participant_, topic::kModelParameters, "state_reader");
        trained_ = std::make_unique<dds::Writer<cosim::ModelParameters, cosim::ModelParametersPubSubType>>(
            participant_, topic::kModelParameters, "state_writer");
        jobs_ = std::make_unique<dds::Reader<cosim::TrainingJob, cosim::TrainingJobPubSubType>>(participant_, topic::kTrainingJob,
                                                                                              "state_reader");
    }
}

void StabilizerService::serve(bool once) {
    announce(cosim::SERVICE_IDLE);
    cosim::RunControl command;
    cosim::PlantState discard;
    while (!stopRequested()) {
        // While idle, drop the plant states of other runs in the partition: a
        // full KEEP_ALL reader stops acknowledging and would stall their plant.
        while (states_.take(discard)) {
        }
        if (jobs_) serveTrainingJobs();
        if (!nextCommand(command, std::chrono::milliseconds(100))) continue;
        if (command.command() != cosim::RUN_PREPARE || !addressedToMe(command)) continue;
        const std::string runId = command.run_id().to_string();
        finishedRuns_.insert(runId);
        std::unique_ptr<stabilizers::Stabilizer> model;
        stabilizers::StabilizerConfig runConfig;
        try {
            const config::Scenario sc = config::parseScenario(scenarioText(command), "run " + runId + " scenario");
            if (sc.cosim.stabilizer.kind != kind_)
                throw std::invalid_argument("the run asks for stabilizer kind '" + sc.cosim.stabilizer.kind +
                                            "', this service is '" + kind_ + "'");
            std::shared_ptr<const stabilizers::ann::AnnModel> ann = annModel_;
            if (kind_ == "ann" && !sc.cosim.stabilizer.annModelId.empty()) ann = publishedModel(sc.cosim.stabilizer.annModelId);
            if (kind_ == "ann" && !ann)
                throw std::invalid_argument("this ann service has no model: start it with --model DIR, or name a published "
                                            "model in cosim.stabilizer.model_id");
            model = stabilizers::makeStabilizer(sc.cosim.stabilizer, command.exchange_step_s(), ann.get());
            runConfig = sc.cosim.stabilizer;
        } catch (const std::exception& e) {
            announce(cosim::SERVICE_IDLE, runId, e.what());
            continue;
        }
        // Ready only once the step topics are matched, so no step is missed.
        const auto deadline = Clock::now() + std::chrono::seconds(10);
        while ((states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1) && Clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        if (states_.matchedWriters() < 1 || outputs_.matchedReaders() < 1) {
            announce(cosim::SERVICE_IDLE, runId, "no plant matched on the step topics within 10 s");
            continue;
        }
        serveRun(runId, *model);
        outputs_.waitForAcknowledgments(std::chrono::seconds(2));
        if (runConfig.onlineTraining) publishTrained(runConfig.publishModelId, runId, *model);
        // What happened inside (hand-overs) goes to the controller with the run's id.
        const auto events = model->eventLog();
        std::string note = "events " + std::to_string(events.size());
        for (const auto& e : events) note += (note.size() < 20 ? ": " : "; ") + e;
        announce(cosim::SERVICE_IDLE, runId, note.substr(0, 255));
        if (once) break;
    }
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

void StabilizerService::serveTrainingJobs() {
    cosim::TrainingJob job;
    while (jobs_->take(job)) {
        const std::string jobId = job.job_id().to_string();
        if (job.service_id().to_string() != id_ || doneJobs_.count(jobId)) continue;
        doneJobs_.insert(jobId);  // transient-local: a finished job stays visible
        announce(cosim::SERVICE_BUSY, jobId, "training " + job.kind().to_string());
        nlohmann::json doc;
        try {
            if (job.kind().to_string() != "identifier")
                throw std::invalid_argument("unknown training job kind '" + job.kind().to_string() + "' (this service: identifier)");
            const std::string source = "training job '" + jobId + "'";
            nlohmann::json settingsJson;
            try {
                settingsJson = nlohmann::json::parse(std::string(job.settings_json().begin(), job.settings_json().end()));
            } catch (const nlohmann::json::parse_error& e) {
                throw stabilizers::ann::ModelFileError(source + ": settings_json: not valid JSON (" + e.what() + ")");
            }
            const auto settings = stabilizers::ann::identifierSettingsFromJson(settingsJson, source + " settings_json");
            const auto& data = job.data();
            if (data.size() % 3 != 0 || data.size() < 30)
                throw std::invalid_argument(source + ": data must hold rows of (time_s, upss_pu, omega_pu), got " +
                                            std::to_string(data.size()) + " numbers");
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
            const auto identifier = stabilizers::ann::trainIdentifier(d, settings, rep);
            auto record = stabilizers::ann::trainingRecord(rep, settings.seed);
            record["trained_by"] = id_;
            doc = {{"identifier", stabilizers::ann::toJson(identifier, record)}};
        } catch (const std::exception& e) {
            doc = {{"error", e.what()}};
        }
        cosim::ModelParameters m = modelSample(jobId, "ann-identifier", doc);
        trained_->write(m);
        trained_->waitForAcknowledgments(std::chrono::seconds(5));
        announce(cosim::SERVICE_IDLE, jobId, doc.contains("error") ? doc["error"].get<std::string>().substr(0, 250) : "trained");
    }
}

void StabilizerService::publishTrained(const std::string& modelId, const std::string& runId,
                                       const stabilizers::Stabilizer& model) {
    const auto* learner = dynamic_cast<const stabilizers::ann::AnnStabilizer*>(&model);
    if (!learner) return;
    // The weights it learnt, with the identifier it learnt through, as one
    // model document; the episode's training log (the study's Fig. 13
    // quantities) in `weights`, five numbers per step.
    const auto& log = learner->trainingLog();
    double meanCost = 0.0;
    for (const auto& s : log) meanCost += s.cost;
    if (!log.empty()) meanCost /= static_cast<double>(log.size());
    const nlohmann::json doc = {{"identifier", stabilizers::ann::toJson(learner->identifier())},
                                {"controller", stabilizers::ann::toJson(learner->controller())},
                                {"episode", {{"run_id", runId}, {"steps", log.size()}, {"mean_cost", meanCost},
                                             {"log_columns", {"upss_pu", "predicted_omega_pu", "error_pu",
                                                              "backpropagated_error", "cost"}}}}};
    std::vector<double> w;
    w.reserve(std::min<std::size_t>(log.size() * 5, 1000000));
    for (const auto& s : log) {
        if (w.size() + 5 > 1000000) break;  // the IDL bound; a longer log is cut, the model is whole
        w.insert(w.end(), {s.upssPu, s.predictedOmegaPu, s.errorPu, s.backpropagatedError, s.cost});
    }
    cosim::ModelParameters m = modelSample(modelId, "ann", doc, std::move(w));
    trained_->write(m);
    trained_->waitForAcknowledgments(std::chrono::seconds(5));
}

void StabilizerService::serveRun(const std::string& runId, stabilizers::Stabilizer& model) {
    // The answer is computed and written in the states reader's handler, on
    // the thread that delivers the plant's state (see dds::DataSignal): no
    // thread switch between the plant's state and this stabilizer's output.
    // This thread only waits for the end, a STOP, or a plant that vanished.
    std::mutex m;
    std::condition_variable cv;
    bool finished = false;
    bool busy = false;
    std::uint64_t expected = 0;
    auto lastActivity = Clock::now();
    cosim::PlantState state;
    cosim::StabilizerOutput out;
    out.run_id(runId.c_str());
    out.stabilizer_id(id_.c_str());
    auto answer = [&] {
        std::lock_guard<std::mutex> lock(m);
        while (!finished && states_.take(state)) {
            if (runId != state.run_id().c_str()) continue;  // another run
            if (expected > 0 && state.step() + 1 == expected && !state.final_step()) {
                // The plant sent step k again: our answer was lost. The same
                // answer again; the model has already seen this step.
                outputs_.write(out);
                continue;
            }
            if (state.step() < expected) continue;  // old
            lastActivity = Clock::now();
            if (!busy) {
                announce(cosim::SERVICE_BUSY, runId);
                busy = true;
            }
            if (state.final_step()) {
                finished = true;
                cv.notify_all();
                break;
            }
            expected = state.step() + 1;
            const stabilizers::StabilizerInput in{state.step(), state.time_s(), state.dw_pu(), state.pe_pu(), state.vt_pu()};
            out.step(state.step());
            out.time_s(state.time_s());
            out.upss_pu(model.step(in));
            outputs_.write(out);
        }
    };
    // The handler is in place before READY: the plant publishes step 0 only
    // after it, so every state of this run is answered on the delivering
    // thread (in one process, inside the plant's own write()).
    cosim::RunResult result;
    while (results_.take(result)) {  // results of runs before this one
    }
    states_.setHandler(answer);
    announce(cosim::SERVICE_READY, runId);
    cosim::RunControl command;
    while (!stopRequested()) {
        {
            std::unique_lock<std::mutex> lock(m);
            if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return finished; })) break;
            // A plant that vanished must not keep this service busy forever.
            if (Clock::now() - lastActivity > std::chrono::seconds(60)) break;
        }
        if (nextCommand(command, std::chrono::milliseconds(0)) && command.run_id().to_string() == runId &&
            command.command() == cosim::RUN_STOP)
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
