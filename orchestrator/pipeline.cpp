#include "orchestrator/pipeline.h"

#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "common/ids.h"
#include "common/text_file.h"
#include "config/stabilizer_file.h"
#include "orchestrator/phases.h"
#include "orchestrator/run_attempts.h"
#include "plant/trace_csv.h"
#include "services/service_lost.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/model_file.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
namespace ann = stabilizers::ann;
using nlohmann::json;

std::string phaseKey(const std::vector<std::string>& parts) {
    std::string k;
    for (const auto& p : parts) k += p + "\n--\n";
    return std::to_string(std::hash<std::string>{}(k));
}

std::string exactText(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

namespace {

std::string keyOf(const std::vector<std::string>& parts) { return phaseKey(parts); }
std::string fmt(double v) { return exactText(v); }

std::string seedText(std::uint64_t seed) { return std::to_string(seed); }

}  // namespace

void runOrReuse(Phase& phase, const PipelineContext& ctx) {
    const std::string marker = phase.markerPath();
    const std::string key = phase.settingsKey();
    if (!marker.empty() && fs::exists(marker) && readTextFile(marker) == key && phase.outputsPresent()) {
        ctx.result.phasesSkipped.push_back(phase.label());
        phase.reuse();
        return;
    }
    phase.run();
    if (!marker.empty()) std::ofstream(marker) << key;
}

// 1. Identification -------------------------------------------------------

IdentificationPhase::IdentificationPhase(const PipelineContext& ctx, SeedArtifacts& seed) : ctx_(ctx), art_(seed) {
    const config::Experiment& x = ctx.experiment;
    signal_ = x.signal;
    signal_.multisine.seed = seed.seed;
    key_ = keyOf({readTextFile(x.identificationScenario), fmt(signal_.bandLowHz), fmt(signal_.bandHighHz),
                  fmt(signal_.multisine.levelMinPu), fmt(signal_.multisine.levelMaxPu), std::to_string(signal_.multisine.sinusoids),
                  std::to_string(signal_.multisine.trials), std::to_string(static_cast<int>(signal_.kind)), seedText(seed.seed)});
    art_.identificationCsv = (fs::path(art_.dir) / "identification.csv").string();
}

std::string IdentificationPhase::label() const { return "identification seed " + seedText(art_.seed); }
std::string IdentificationPhase::markerPath() const { return (fs::path(art_.dir) / ".identification.done").string(); }
bool IdentificationPhase::outputsPresent() const { return fs::exists(art_.identificationCsv); }

void IdentificationPhase::reuse() {
    ctx_.say("identification", "seed " + seedText(art_.seed) + ": done in an earlier run, skipped");
    art_.linesHz = excitationLinesHz(config::loadScenario(ctx_.experiment.identificationScenario), signal_);
}

void IdentificationPhase::run() {
    const std::string& file = ctx_.experiment.identificationScenario;
    ctx_.say("identification", "seed " + seedText(art_.seed) + ": " + fs::path(file).filename().string() + " " + ctx_.transport.where());
    // The plant service runs it, the stabilizer plays the signal (it travels
    // in the scenario); the record streams back.
    const std::string name = "identification-seed" + seedText(art_.seed);
    const ann::Dataset d = runIdentification(ctx_.transport, config::loadScenario(file), signal_, name, &art_.linesHz, nullptr,
                                             ctx_.runRetry("identification", name));
    ann::writeDatasetCsv(art_.identificationCsv, d);
}

// 2. Identifier training and validation ------------------------------------

IdentifierPhase::IdentifierPhase(const PipelineContext& ctx, SeedArtifacts& seed, const std::string& identificationKey)
    : ctx_(ctx), art_(seed) {
    const auto& s = ctx.experiment.identifier;
    key_ = keyOf({identificationKey, std::to_string(s.structure.delays), std::to_string(s.structure.hiddenNeurons),
                  std::to_string(s.restarts), std::to_string(s.lm.maxEpochs)});
    art_.identifierValidationCsv = (fs::path(art_.dir) / "identifier_validation.csv").string();
}

std::string IdentifierPhase::label() const { return "identifier seed " + seedText(art_.seed); }
std::string IdentifierPhase::markerPath() const { return (fs::path(art_.dir) / ".identifier.done").string(); }
std::string IdentifierPhase::modelPath() const { return (fs::path(art_.dir) / "identifier.json").string(); }
bool IdentifierPhase::outputsPresent() const { return fs::exists(modelPath()); }

void IdentifierPhase::reuse() {
    ctx_.say("identifier", "seed " + seedText(art_.seed) + ": trained in an earlier run, loaded");
    identifier_ = ann::loadIdentifier(modelPath());  // a corrupt file stops here with its path and field
    art_.identifierTraining = ann::readModel(modelPath())["training"];
}

void IdentifierPhase::run() {
    const config::Experiment& x = ctx_.experiment;
    const std::string seed = seedText(art_.seed);
    const ann::Dataset d = ann::readDatasetCsv(art_.identificationCsv);
    ann::IdentifierTrainingSettings ts = x.identifier;
    ts.seed = art_.seed;
    ctx_.say("identifier", "seed " + seed + ": training " + ctx_.transport.where());
    TrainedIdentifier t = ctx_.transport.trainIdentifier(d, ts, x.name + "/seed" + seed + "/identifier", [&](int epoch) {
        if (epoch % 10 == 0) ctx_.say("identifier", "seed " + seed + " epoch " + std::to_string(epoch),
                                      static_cast<double>(epoch) / ts.lm.maxEpochs);
    });
    identifier_ = std::move(t.identifier);
    art_.identifierTraining = std::move(t.training);
    // Validation on the first validation scenario, its UPSS from the CPSS when
    // the experiment has one (the study's interface), else none.
    config::StabilizerEntry driver{"none", "none", std::nullopt, "", {}};
    for (const auto& e : x.stabilizers)
        if (e.kind == "cpss") driver = e;
    const config::Scenario vsc = config::composeScenario(x.validationScenarios.front(), config::SweepPoint{}, "ni_validation", &driver);
    const std::string vName = "ni-validation-seed" + seed;
    const ann::Dataset v = recordRun(ctx_.transport, vsc, vName, "the identifier's validation run", nullptr,
                                     ctx_.runRetry("identifier", vName));
    std::vector<double> freeRun;
    const auto oneStep = identifier_.oneStepError(v);
    const auto free = identifier_.freeRunError(v, &freeRun);
    const auto oneStepSeries = identifier_.oneStepPrediction(v);
    {
        std::ofstream f(art_.identifierValidationCsv);
        f.precision(17);
        f << "time_s,omega_pu,one_step_pu,free_run_pu,upss_pu\n";
        for (std::size_t k = 0; k < v.size(); ++k)
            f << v.timeS[k] << ',' << v.omegaPu[k] << ',' << oneStepSeries[k] << ',' << freeRun[k] << ',' << v.upssPu[k] << '\n';
    }
    art_.identifierTraining["validation_scenario"] = x.validationScenarios.front();
    art_.identifierTraining["validation_one_step"] = ann::toJson(oneStep);
    art_.identifierTraining["validation_free_run"] = ann::toJson(free);
    ann::saveModel(modelPath(), ann::toJson(identifier_, art_.identifierTraining));
}

// 3. Controller training, per variant --------------------------------------

ControllerPhase::ControllerPhase(const PipelineContext& ctx, SeedArtifacts& seed, const config::ControllerVariant& variant,
                                 const IdentifierPhase& identifier)
    : ctx_(ctx), art_(seed), variant_(variant), identifier_(identifier), dir_(fs::path(seed.dir) / variant.name) {
    const config::Experiment& x = ctx.experiment;
    std::string trainingFiles;
    for (const auto& f : x.trainingScenarios) trainingFiles += readTextFile(f);
    key_ = keyOf({identifier.settingsKey(), std::to_string(variant.training.horizon), fmt(variant.training.learningRate),
                  fmt(variant.training.effortWeight), fmt(variant.training.gradientClip), std::to_string(x.episodes),
                  fmt(x.upssLimitPu), trainingFiles});
    va_.name = variant.name;
    va_.modelDir = dir_.string();
    va_.trainingCsv = (dir_ / "controller_training.csv").string();
}

std::string ControllerPhase::label() const { return "controller " + variant_.name + " seed " + seedText(art_.seed); }
std::string ControllerPhase::markerPath() const { return (dir_ / ".controller.done").string(); }
bool ControllerPhase::outputsPresent() const { return fs::exists(dir_ / "controller.json"); }

void ControllerPhase::reuse() {
    ctx_.say("controller", variant_.name + " seed " + seedText(art_.seed) + ": trained in an earlier run, loaded");
    ann::loadModelDirectory(dir_.string());  // fails clearly when corrupt
    va_.training = ann::readModel((dir_ / "controller.json").string())["training"];
    art_.variants.push_back(va_);
}

void ControllerPhase::run() {
    const config::Experiment& x = ctx_.experiment;
    fs::create_directories(dir_);
    ControllerTrainingPlan plan;
    const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
    for (const auto& f : x.trainingScenarios)
        plan.disturbances.push_back(config::composeScenario(f, config::SweepPoint{}, fs::path(f).stem().string(), &none));
    plan.episodes = x.episodes;
    plan.training = variant_.training;
    plan.upssMinPu = -x.upssLimitPu;
    plan.upssMaxPu = x.upssLimitPu;
    plan.seed = art_.seed;
    plan.name = variant_.name;
    plan.runAttempts = x.runAttempts;
    plan.onRequeue = [&](const std::string& why, int attempt) {
        ctx_.say("controller", variant_.name + " seed " + std::to_string(art_.seed) + ": " + why + "; episode run again (attempt " +
                                   std::to_string(attempt) + " of " + std::to_string(x.runAttempts) + ")");
    };
    std::vector<EpisodeResult> episodes;
    std::vector<TrainingLogRow> log;
    int done = 0;
    const int total = plan.episodes * static_cast<int>(plan.disturbances.size());
    const ann::NeuralController nc =
        trainController(ctx_.transport, identifier_.identifier(), plan, episodes, &log, [&](const EpisodeResult& r) {
            char line[200];
            std::snprintf(line, sizeof line, "%s seed %llu episode %d %s: mean J %.3g, ITAE %.3g, %s (%s)", variant_.name.c_str(),
                          static_cast<unsigned long long>(art_.seed), r.episode, r.scenario.c_str(), r.meanCost, r.itae,
                          r.outcome.c_str(), ctx_.transport.where().c_str());
            ctx_.say("controller", line, static_cast<double>(++done) / total);
        });
    va_.training = {{"variant", variant_.name},
                    {"horizon", variant_.training.horizon},
                    {"learning_rate", variant_.training.learningRate},
                    {"effort_weight", variant_.training.effortWeight},
                    {"seed", art_.seed},
                    {"episodes", episodesJson(episodes)}};
    ann::saveModel((dir_ / "controller.json").string(), ann::toJson(nc, va_.training));
    ann::saveModel((dir_ / "identifier.json").string(), ann::readModel((fs::path(art_.dir) / "identifier.json").string()));
    writeTrainingLogCsv(va_.trainingCsv, log);
    art_.variants.push_back(va_);
}

// 4. The tuned CPSS baseline --------------------------------------------------

CpssTuningPhase::CpssTuningPhase(const PipelineContext& ctx, const config::StabilizerEntry& entry, const config::CpssTuning& tuning)
    : ctx_(ctx), entry_(entry), tuning_(tuning) {
    if (!entry.leadLag) throw std::invalid_argument("cpss tuning: entry '" + entry.name + "' has no parameters to start from");
    std::vector<std::string> parts;
    for (const auto& f : ctx.experiment.trainingScenarios) parts.push_back(f + "\n" + readTextFile(f));
    for (const auto& pt : ctx.experiment.trainingPoints)
        for (const auto& [k, v] : pt.set) parts.push_back(pt.label + ":" + k + "=" + fmt(v));
    const control::LeadLagPssParams& p = *entry.leadLag;
    for (double v : {p.gain, p.tWashoutS, p.t1S, p.t2S, p.t3S, p.t4S, p.vsMaxPu, p.vsMinPu}) parts.push_back(fmt(v));
    const analysis::CpssTuningSettings& t = tuning.settings;
    for (double v : {t.minDampingRatio, t.gain.lower, t.gain.upper, t.t1S.lower, t.t1S.upper, t.t2S.lower, t.t2S.upper,
                     t.penaltyWeight, t.initialStepLog})
        parts.push_back(fmt(v));
    parts.push_back(std::to_string(t.maxEvaluations));
    key_ = keyOf(parts);
}

std::string CpssTuningPhase::filePath() const { return (ctx_.runDir / (entry_.name + ".yaml")).string(); }
std::string CpssTuningPhase::markerPath() const { return (ctx_.runDir / ("." + entry_.name + ".tuning.done")).string(); }
bool CpssTuningPhase::outputsPresent() const { return fs::exists(filePath()); }

void CpssTuningPhase::reuse() {
    ctx_.say("cpss tuning", entry_.name + ": tuned in an earlier run, loaded");
    tuned_ = config::loadCpssStabilizerFile(filePath()).leadLag;  // a corrupt file stops here with its path and field
}

void CpssTuningPhase::run() {
    const config::Experiment& x = ctx_.experiment;
    const int budget = tuning_.settings.maxEvaluations;
    ctx_.say("cpss tuning", entry_.name + ": from " + tuning_.from + " on " + std::to_string(x.trainingScenarios.size()) +
                                " training scenario(s) " + ctx_.transport.where());
    const CpssTuningOutcome o = tuneCpssOnTransport(
        ctx_.transport, entry_, tuning_, x.trainingScenarios, x.trainingPoints, boundedId(x.name + "__" + entry_.name, 40),
        [&](const analysis::CpssEvaluation& e, int i) {
            char line[200];
            std::snprintf(line, sizeof line, "%s evaluation %d: K %.4g T1 %.4g T2 %.4g: ITAE %.4g, min damping %.4f%s",
                          entry_.name.c_str(), i + 1, e.params.gain, e.params.t1S, e.params.t2S, e.candidate.cost,
                          e.candidate.minDampingRatio, e.feasible ? "" : " (infeasible)");
            ctx_.say("cpss tuning", line, static_cast<double>(i + 1) / budget);
        },
        ctx_.runRetry("cpss tuning", entry_.name));
    tuned_ = o.result.best.params;
    std::ofstream(filePath()) << config::cpssStabilizerFileText(tuned_, tuningRecord(o, tuning_));
    char line[240];
    std::snprintf(line, sizeof line, "%s: K %.4g T1 %.4g T2 %.4g, ITAE %.4g -> %.4g, min damping %.4f -> %.4f, %zu evaluations, %.1f s%s",
                  entry_.name.c_str(), tuned_.gain, tuned_.t1S, tuned_.t2S, o.result.start.candidate.cost,
                  o.result.best.candidate.cost, o.result.start.candidate.minDampingRatio,
                  o.result.best.candidate.minDampingRatio, o.result.evaluations.size(), o.wallS,
                  o.result.best.feasible ? "" : " (NO FEASIBLE POINT FOUND)");
    ctx_.say("cpss tuning", line);
}

// 5. Closed-loop validation: a work queue of runs ---------------------------

namespace {

double limitOf(const config::StabilizerEntry& e, double annLimit) {
    if (e.kind == "cpss") return std::max(std::abs(e.leadLag->vsMaxPu), std::abs(e.leadLag->vsMinPu));
    if (e.kind == "ann") return annLimit;
    if (e.standardPss) return control::outputLimitOf(*e.standardPss);
    return 0.0;
}

struct ValidationJob {
    RunRecord record;
    config::Scenario scenario;
};

}  // namespace

void ValidationPhase::run() {
    const config::Experiment& x = ctx_.experiment;
    // The trained models, where the runs' stabilizers can read them.
    std::map<std::pair<std::uint64_t, std::string>, std::string> modelIds;
    for (const auto& art : seeds_)
        for (const auto& va : art.variants)
            modelIds[{art.seed, va.name}] =
                ctx_.transport.publishModel(x.name + "/seed" + seedText(art.seed) + "/" + va.name, va.modelDir);

    // The study's disturbances, then the held-out cases, each run marked with its role.
    std::vector<std::pair<std::string, const char*>> files;
    for (const auto& f : x.validationScenarios) files.emplace_back(f, config::kRoleStudy);
    for (const auto& f : x.heldOutScenarios) files.emplace_back(f, config::kRoleHeldOut);
    std::vector<ValidationJob> jobs;
    for (const auto& point : x.points)
        for (const auto& [file, role] : files)
            for (const auto& st : x.stabilizers) {
                const std::string base = fs::path(file).stem().string();
                auto add = [&](std::uint64_t seed, const std::string& modelDir, const std::string& modelId) {
                    RunRecord r;
                    r.point = point.label;
                    r.scenario = base;
                    r.role = role;
                    r.stabilizer = st.name;
                    r.kind = st.kind;
                    r.seed = seed;
                    r.name = boundedId(base + "__" + st.name + (seed ? "__seed" + seedText(seed) : "") +
                                           (x.points.size() > 1 ? "__p" + std::to_string(&point - x.points.data() + 1) : ""),
                                       64);
                    r.upssLimitPu = limitOf(st, x.upssLimitPu);
                    jobs.push_back({r, config::composeScenario(file, point, r.name, &st, modelDir, modelId)});
                };
                if (st.kind != "ann") {
                    add(0, "", "");
                    continue;
                }
                for (const auto& art : seeds_)
                    for (const auto& va : art.variants)
                        if (va.name == st.variant) add(art.seed, va.modelDir, modelIds.at({art.seed, va.name}));
            }

    std::atomic<std::size_t> next{0}, finished{0};
    std::mutex mu;
    std::exception_ptr failure;
    auto worker = [&](int w) {
        while (true) {
            const std::size_t i = next++;
            if (i >= jobs.size()) return;
            try {
                ValidationJob& job = jobs[i];
                RunTrace tr;
                const std::string csvPath = (ctx_.runDir / "traces" / (job.record.name + ".csv")).string();
                RunOutcome r;
                // A run whose plant or stabilizer process went away, or that
                // aborted, is run again from the start, on whatever services
                // are idle then (a work queue over the services found); its
                // trace starts afresh, and the record says why
                // (orchestrator/run_attempts.h).
                r = runWithAttempts(
                    ctx_.experiment.runAttempts,
                    [&](int) {
                        tr = RunTrace{};
                        plant::TraceCsv csv(csvPath);
                        return ctx_.transport.run(job.scenario, job.record.name, [&](const services::StepState& s) {
                            csv.write(s.outputs);
                            tr.tS.push_back(s.outputs.tS);
                            tr.dwPu.push_back(s.outputs.dwPu);
                            tr.deltaDeg.push_back(s.outputs.deltaRad * 180.0 / M_PI);
                            tr.upssPu.push_back(s.outputs.upssPu);
                        }, w);
                    },
                    [&](const std::string& why, int nextAttempt) {
                        std::lock_guard<std::mutex> lock(mu);
                        ctx_.say("validation", job.record.name + ": " + why + "; run again (attempt " + std::to_string(nextAttempt) +
                                                   " of " + std::to_string(ctx_.experiment.runAttempts) + ")");
                    },
                    &job.record.requeued);
                job.record.outcome = r.outcome;
                job.record.reason = r.reason;
                job.record.counters = r.counters;
                job.record.events = r.events;
                job.record.via = r.via;
                if (tr.tS.size() < 3)
                    throw std::runtime_error("run " + job.record.name + " (" + job.record.via + ") recorded " +
                                             std::to_string(tr.tS.size()) + " states: " + job.record.outcome + ", " +
                                             job.record.reason);
                job.record.metrics = computeMetrics(tr, metricsSettingsFor(job.scenario, job.record.upssLimitPu));
                job.record.tracePath = csvPath;
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
                next = jobs.size();  // the first failure ends the phase
            }
            const std::size_t f = ++finished;
            std::lock_guard<std::mutex> lock(mu);
            ctx_.say("validation", std::to_string(f) + "/" + std::to_string(jobs.size()) + " runs: " + jobs[i].record.name,
                     static_cast<double>(f) / static_cast<double>(jobs.size()));
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < ctx_.transport.workers(); ++t) pool.emplace_back(worker, t);
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
    for (auto& j : jobs) records_.push_back(std::move(j.record));
}

}  // namespace stabnet::orchestrator
