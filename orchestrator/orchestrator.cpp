#include "orchestrator/orchestrator.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <random>
#include <thread>
#include <unistd.h>

#include "orchestrator/report.h"
#include "plant/trace_csv.h"
#include "services/lockstep.h"
#include "services/plant_service.h"
#include "services/run_controller.h"
#include "services/stabilizer_service.h"
#include "services/topics.h"
#include "services/training_client.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/registry.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
namespace ann = stabilizers::ann;
using nlohmann::json;

namespace {

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// A phase is done when its marker holds the same settings key.
struct PhaseMarker {
    std::string path, key;
    bool done() const { return fs::exists(path) && readText(path) == key; }
    void mark() const { std::ofstream(path) << key; }
};

std::string keyOf(const std::vector<std::string>& parts) {
    std::string k;
    for (const auto& p : parts) k += p + "\n--\n";
    return std::to_string(std::hash<std::string>{}(k));
}

std::string fmt(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::vector<double> disturbanceTimes(const plant::Scenario& sc) {
    std::vector<double> t;
    for (const auto& e : sc.events)
        if (e.type != plant::Event::Type::ClearFault && (t.empty() || e.tS > t.back() + 1e-9)) t.push_back(e.tS);
    return t;
}

double limitOf(const StabilizerEntry& e, double annLimit) {
    if (e.kind == "cpss") return std::max(std::abs(e.leadLag->vsMaxPu), std::abs(e.leadLag->vsMinPu));
    if (e.kind == "ann") return annLimit;
    return 0.0;
}

std::mutex& serviceErrorMutex() {
    static std::mutex m;
    return m;
}

// An id of at most maxSize characters: a longer one is cut and ends with a
// hash of the whole (up to 12 characters, '#' included), so that ids which
// differ only at the end stay apart.
std::string boundedId(const std::string& id, std::size_t maxSize) {
    if (id.size() <= maxSize) return id;
    return id.substr(0, maxSize - 12) + "#" + std::to_string(std::hash<std::string>{}(id) % 100000000000ull);
}

// The id under which a trained model travels on the model_parameters topic:
// the experiment, seed and variant, then this session's tag (new models are
// never confused with an earlier session's, which long-lived services still
// hold). At most 48 characters, so that episode suffixes fit in the 64.
std::string modelIdOf(const Experiment& x, std::uint64_t seed, const std::string& variant, const std::string& session) {
    return boundedId(x.name + "/seed" + std::to_string(seed) + "/" + variant + session, 48);
}

// A model id per training episode, within the IDL's 64 characters.
std::string episodeModelId(const std::string& base, int n) {
    const std::string tail = "/e" + std::to_string(n);
    return base.substr(0, 64 - tail.size()) + tail;
}

// A training episode's scenario: the neural stabilizer learns online and
// publishes what it learnt as `publishId`.
plant::Scenario withTraining(const plant::Scenario& sc, const ann::ControllerTrainingSettings& t, const std::string& publishId) {
    YAML::Node root = YAML::Load(sc.text);
    YAML::Node n;
    n["horizon"] = t.horizon;
    n["learning_rate"] = t.learningRate;
    n["effort_weight"] = t.effortWeight;
    n["omega_ref"] = t.omegaRefPu;
    n["gradient_clip"] = t.gradientClip;
    n["publish_model_id"] = publishId;
    root["cosim"]["stabilizer"]["training"] = n;
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << root;
    return plant::parseScenario(out.c_str(), sc.sourceFile + " (training episode)");
}

}  // namespace

OrchestratorResult orchestrate(const Experiment& x, const OrchestratorOptions& o, const ProgressSink& progress) {
    auto say = [&](const std::string& phase, const std::string& detail, double f = -1.0) {
        if (progress) progress(phase, detail, f);
    };
    OrchestratorResult result;
    // This session's tag on the ids of training jobs and models (run ids get
    // their own from the run controller): services that outlive a session
    // still hold the last one's jobs and models under the old ids.
    const std::string session = services::uniqueTag();
    const fs::path dir(o.runDir);
    fs::create_directories(dir / "traces");
    std::ofstream(dir / "experiment.yaml") << x.text;
    ReportData report;
    report.experiment = &x;
    report.runDir = o.runDir;

    // The services, over DDS: one partition per worker (its own plant and
    // stabilizers, so two workers never pick the same idle service), and in
    // embedded mode the services started here. Phases 1-3 run on worker 0's
    // partition, phase 4 on all.
    const plant::Scenario identificationBase = plant::loadScenario(x.identificationScenario);
    std::vector<std::string> kinds{identificationBase.cosim.stabilizer.kind};
    if (!x.variants.empty() && kinds.front() != "ann") kinds.push_back("ann");  // the training episodes
    for (const auto& st : x.stabilizers)
        if (std::find(kinds.begin(), kinds.end(), st.kind) == kinds.end()) kinds.push_back(st.kind);
    const bool overDds = o.mode != OrchestratorOptions::Mode::Direct;
    const int workers = o.mode == OrchestratorOptions::Mode::External ? 1 : std::max(1, o.jobs);
    // DDS: one partition per worker (its own plant and stabilizers, so two
    // workers never pick the same idle service), the trained models published
    // in each, and in embedded mode the services started here.
    std::vector<services::dds::ConnectionSettings> partitions;
    std::vector<std::unique_ptr<services::TrainingClient>> publishers;
    std::vector<std::unique_ptr<services::Service>> services;
    std::vector<std::thread> serviceThreads;
    std::exception_ptr serviceError;
    auto stopServices = [&] {
        if (serviceThreads.empty()) return;
        services::stopRequested() = true;
        for (auto& t : serviceThreads) t.join();
        serviceThreads.clear();
        services.clear();
        services::stopRequested() = false;
    };
    // Whatever way this function leaves (a phase that fails throws), the
    // service threads are stopped and joined.
    struct StopOnExit {
        std::function<void()> stop;
        ~StopOnExit() { stop(); }
    } stopOnExit{stopServices};
    if (overDds) {
        services::dds::ConnectionSettings base = o.dds;
        if (o.mode == OrchestratorOptions::Mode::Embedded) {
            base.localOnly = true;  // everything is in this process
            base.partition = "stabnet-orch-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
        }
        for (int w = 0; w < workers; ++w) {
            auto ps = base;
            if (o.mode == OrchestratorOptions::Mode::Embedded) ps.partition += "-w" + std::to_string(w);
            partitions.push_back(ps);
            publishers.push_back(std::make_unique<services::TrainingClient>(ps, "stabnet-orchestrator-training"));
        }
        say("services", std::to_string(workers) + " worker(s) over DDS" +
                              (o.mode == OrchestratorOptions::Mode::Embedded ? ", services in this process" : ", external services") +
                              ", partition " + partitions.front().partition);
        if (o.mode == OrchestratorOptions::Mode::Embedded) {
            for (int w = 0; w < workers; ++w) {
                const std::string tag = "w" + std::to_string(w);
                services.push_back(std::make_unique<services::PlantService>(partitions[w], "orch-plant-" + tag));
                for (const auto& k : kinds)
                    services.push_back(std::make_unique<services::StabilizerService>(partitions[w], "orch-" + k + "-" + tag, k));
            }
            for (auto& svc : services) {
                services::Service* ptr = svc.get();
                serviceThreads.emplace_back([ptr, &serviceError, &mu = serviceErrorMutex()] {
                    try {
                        ptr->serve(false);
                    } catch (...) {
                        std::lock_guard<std::mutex> lock(mu);
                        if (!serviceError) serviceError = std::current_exception();
                    }
                });
            }
        }
    }

    std::optional<services::RunController> phaseController;  // phases 1-3; gone before phase 4
    if (overDds) {
        phaseController.emplace(partitions.front(), "orchestrator-phases");
        phaseController->requireServices(kinds, std::chrono::seconds(10));
    }

    // Phases 1-3, per seed.
    for (std::size_t si = 0; si < x.seeds.size(); ++si) {
        const std::uint64_t seed = x.seeds[si];
        const fs::path sd = dir / ("seed_" + std::to_string(seed));
        fs::create_directories(sd);
        SeedArtifacts art;
        art.seed = seed;
        art.dir = sd.string();

        // 1. Identification.
        const std::string dataPath = (sd / "identification.csv").string();
        IdentificationSignal signal = x.signal;
        signal.multisine.seed = seed;
        const PhaseMarker idMark{(sd / ".identification.done").string(),
                                 keyOf({readText(x.identificationScenario), fmt(signal.bandLowHz), fmt(signal.bandHighHz),
                                        fmt(signal.multisine.levelMinPu), fmt(signal.multisine.levelMaxPu),
                                        std::to_string(signal.multisine.sinusoids), std::to_string(signal.multisine.trials),
                                        std::to_string(static_cast<int>(signal.kind)), std::to_string(seed)})};
        if (idMark.done()) {
            say("identification", "seed " + std::to_string(seed) + ": done in an earlier run, skipped");
            result.phasesSkipped.push_back("identification seed " + std::to_string(seed));
        } else {
            say("identification", "seed " + std::to_string(seed) + ": " + fs::path(x.identificationScenario).filename().string() +
                                      (overDds ? " over DDS" : " in process"));
            ann::Dataset d;
            if (overDds) {
                // The plant service runs it, the stabilizer service plays the
                // signal (it travels in the scenario); the record streams back.
                const plant::Scenario sc = withExcitation(identificationBase, signal);
                std::vector<services::StepState> states;
                const auto r = phaseController->execute(sc, "identification-seed" + std::to_string(seed),
                                                        [&](const services::StepState& st) { states.push_back(st); });
                if (r.outcome == "aborted")
                    throw std::runtime_error(x.identificationScenario + ": the identification run aborted: " + r.reason);
                d = datasetFromTrace(states, sc.cosim.exchangeStepS);
            } else {
                d = runIdentification(identificationBase, signal);
            }
            art.linesHz = ann::makeExcitation(signal, static_cast<std::size_t>(std::llround(identificationBase.simulation.tEndS /
                                                                                             identificationBase.cosim.exchangeStepS)) + 1,
                                              identificationBase.cosim.exchangeStepS)
                              .frequenciesHz;
            ann::writeDatasetCsv(dataPath, d);
            idMark.mark();
        }
        art.identificationCsv = dataPath;

        // 2. Identifier training and validation.
        const std::string idPath = (sd / "identifier.json").string();
        const PhaseMarker niMark{(sd / ".identifier.done").string(),
                                 keyOf({idMark.key, std::to_string(x.identifier.structure.delays),
                                        std::to_string(x.identifier.structure.hiddenNeurons), std::to_string(x.identifier.restarts),
                                        std::to_string(x.identifier.lm.maxEpochs)})};
        ann::NarxIdentifier identifier;
        if (niMark.done() && fs::exists(idPath)) {
            say("identifier", "seed " + std::to_string(seed) + ": trained in an earlier run, loaded");
            result.phasesSkipped.push_back("identifier seed " + std::to_string(seed));
            identifier = ann::loadIdentifier(idPath);  // a corrupt file stops here with its path and field
            art.identifierTraining = ann::readModel(idPath)["training"];
        } else {
            const ann::Dataset d = ann::readDatasetCsv(dataPath);
            ann::IdentifierTrainingSettings ts = x.identifier;
            ts.seed = seed;
            if (overDds) {
                // On the neural service's host: the record and the settings
                // travel in a training job, the identifier comes back on
                // model_parameters.
                const std::string service = phaseController->idleStabilizer("ann", std::chrono::seconds(10));
                const std::string jobId = boundedId(x.name + "/seed" + std::to_string(seed) + "/identifier" + session, 64);
                say("identifier", "seed " + std::to_string(seed) + ": training on service " + service + " over DDS");
                const json trained = publishers.front()->trainIdentifier(service, jobId, d, ts, std::chrono::seconds(1800));
                identifier = ann::identifierFromJson(trained, "identifier from service " + service);
                art.identifierTraining = trained.at("training");
            } else {
                ann::IdentifierTrainingReport rep;
                identifier = ann::trainIdentifier(d, ts, rep, [&](int, const ann::LmEpoch& e) {
                    if (e.epoch % 10 == 0) say("identifier", "seed " + std::to_string(seed) + " epoch " + std::to_string(e.epoch),
                                               static_cast<double>(e.epoch) / ts.lm.maxEpochs);
                });
                art.identifierTraining = ann::trainingRecord(rep, seed);
            }
            // Validation on the first validation scenario, its UPSS from the CPSS when the
            // experiment has one (the study's interface), else none.
            StabilizerEntry driver{"none", "none", std::nullopt, "", {}};
            for (const auto& e : x.stabilizers)
                if (e.kind == "cpss") driver = e;
            const plant::Scenario vsc = composeScenario(x.validationScenarios.front(), OperatingPoint{}, "ni_validation", &driver);
            ann::Dataset v;
            if (overDds) {
                std::vector<services::StepState> states;
                const auto r = phaseController->execute(vsc, "ni-validation-seed" + std::to_string(seed),
                                                        [&](const services::StepState& s) { states.push_back(s); });
                if (r.outcome == "aborted")
                    throw std::runtime_error(x.validationScenarios.front() + ": the identifier's validation run aborted: " + r.reason);
                v = datasetFromTrace(states, vsc.cosim.exchangeStepS);
            } else {
                auto st = stabilizers::makeStabilizer(vsc.cosim.stabilizer, vsc.cosim.exchangeStepS);
                v = recordRun(vsc, *st);
            }
            std::vector<double> freeRun;
            const auto oneStep = identifier.oneStepError(v);
            const auto free = identifier.freeRunError(v, &freeRun);
            const auto oneStepSeries = identifier.oneStepPrediction(v);
            {
                std::ofstream f(sd / "identifier_validation.csv");
                f.precision(17);
                f << "time_s,omega_pu,one_step_pu,free_run_pu,upss_pu\n";
                for (std::size_t k = 0; k < v.size(); ++k)
                    f << v.timeS[k] << ',' << v.omegaPu[k] << ',' << oneStepSeries[k] << ',' << freeRun[k] << ',' << v.upssPu[k] << '\n';
            }
            art.identifierTraining["validation_scenario"] = x.validationScenarios.front();
            art.identifierTraining["validation_one_step"] = ann::toJson(oneStep);
            art.identifierTraining["validation_free_run"] = ann::toJson(free);
            ann::saveModel(idPath, ann::toJson(identifier, art.identifierTraining));
            niMark.mark();
        }
        art.identifierValidationCsv = (sd / "identifier_validation.csv").string();

        // 3. Controller training, per variant.
        for (const auto& v : x.variants) {
            const fs::path vd = sd / v.name;
            fs::create_directories(vd);
            const PhaseMarker ncMark{(vd / ".controller.done").string(),
                                     keyOf({niMark.key, std::to_string(v.training.horizon), fmt(v.training.learningRate),
                                            fmt(v.training.effortWeight), fmt(v.training.gradientClip), std::to_string(x.episodes),
                                            fmt(x.upssLimitPu), [&] {
                                                std::string t;
                                                for (const auto& f : x.trainingScenarios) t += readText(f);
                                                return t;
                                            }()})};
            VariantArtifacts va;
            va.name = v.name;
            va.modelDir = vd.string();
            va.trainingCsv = (vd / "controller_training.csv").string();
            if (ncMark.done() && fs::exists(vd / "controller.json")) {
                say("controller", v.name + " seed " + std::to_string(seed) + ": trained in an earlier run, loaded");
                result.phasesSkipped.push_back("controller " + v.name + " seed " + std::to_string(seed));
                ann::loadModelDirectory(vd.string());  // fails clearly when corrupt
                va.training = ann::readModel((vd / "controller.json").string())["training"];
            } else {
                ControllerTrainingPlan plan;
                StabilizerEntry none{"none", "none", std::nullopt, "", {}};
                for (const auto& f : x.trainingScenarios)
                    plan.disturbances.push_back(composeScenario(f, OperatingPoint{}, fs::path(f).stem().string(), &none));
                plan.episodes = x.episodes;
                plan.training = v.training;
                plan.upssMinPu = -x.upssLimitPu;
                plan.upssMaxPu = x.upssLimitPu;
                plan.seed = seed;
                std::vector<EpisodeResult> episodes;
                std::vector<TrainingLogRow> log;
                int done = 0;
                const int total = plan.episodes * static_cast<int>(plan.disturbances.size());
                auto onEpisode = [&](const EpisodeResult& r) {
                    ++done;
                    char line[200];
                    std::snprintf(line, sizeof line, "%s seed %llu episode %d %s: mean J %.3g, ITAE %.3g, %s%s", v.name.c_str(),
                                  static_cast<unsigned long long>(seed), r.episode, r.scenario.c_str(), r.meanCost, r.itae,
                                  r.outcome.c_str(), overDds ? " (over DDS)" : "");
                    say("controller", line, static_cast<double>(done) / total);
                };
                ann::NeuralController nc;
                if (overDds) {
                    // The episodes run on the plant service with a neural
                    // stabilizer service that learns online: each starts
                    // from the model the last one published and publishes
                    // its own. The first is this seed's initial controller.
                    ann::NeuralController start(plan.structure, identifier.sampleTimeS(), plan.dwScalePu, plan.upssMinPu,
                                                plan.upssMaxPu);
                    start.network().initialise(plan.seed);
                    const std::string base = modelIdOf(x, seed, v.name, session);
                    std::string modelIn = episodeModelId(base, 0);
                    publishers.front()->publishModel(modelIn, {{"identifier", ann::toJson(identifier)},
                                                               {"controller", ann::toJson(start)}});
                    StabilizerEntry learner{"ann", "ann", std::nullopt, "", {}};
                    learner.assurance.supervisorEnabled = false;  // it learns unsupervised and unlimited, as in process
                    learner.assurance.rateLimitPuPerS = 0.0;
                    int n = 0;
                    nc = start;
                    for (int ep = 1; ep <= plan.episodes; ++ep)
                        for (const auto& f : x.trainingScenarios) {
                            const std::string modelOut = episodeModelId(base, ++n);
                            const std::string runName = "train-" + std::to_string(seed) + "-" + v.name + "-" + std::to_string(n);
                            const plant::Scenario sc = withTraining(
                                composeScenario(f, OperatingPoint{}, fs::path(f).stem().string(), &learner, "", modelIn),
                                v.training, modelOut);
                            EpisodeResult r;
                            r.episode = ep;
                            r.scenario = fs::path(f).stem().string();
                            const double h = sc.cosim.exchangeStepS;
                            const auto run = phaseController->execute(sc, runName.substr(0, 64), [&](const services::StepState& s) {
                                if (!s.finalStep) r.itae += s.outputs.tS * std::abs(s.outputs.dwPu) * h;
                            });
                            const auto [doc, steps] = publishers.front()->waitEpisodeModel(modelOut, std::chrono::seconds(30));
                            nc = ann::controllerFromJson(doc.at("controller"), "model '" + modelOut + "' controller");
                            r.meanCost = doc.at("episode").at("mean_cost").get<double>();
                            r.steps = doc.at("episode").at("steps").get<std::size_t>();
                            r.outcome = run.outcome;
                            r.peakAbsDwPu = run.peakAbsDwPu;
                            for (std::size_t k = 0; k < steps.size(); ++k) log.push_back({ep, static_cast<double>(k) * h, steps[k]});
                            episodes.push_back(r);
                            onEpisode(r);
                            modelIn = modelOut;
                        }
                } else {
                    nc = trainController(identifier, plan, episodes, &log, onEpisode);
                }
                json eps = json::array();
                for (const auto& r : episodes)
                    eps.push_back({{"episode", r.episode}, {"scenario", r.scenario}, {"mean_cost", r.meanCost}, {"itae", r.itae},
                                   {"peak_abs_dw_pu", r.peakAbsDwPu}, {"outcome", r.outcome}});
                va.training = {{"variant", v.name},      {"horizon", v.training.horizon}, {"learning_rate", v.training.learningRate},
                               {"effort_weight", v.training.effortWeight}, {"seed", seed}, {"episodes", eps}};
                ann::saveModel((vd / "controller.json").string(), ann::toJson(nc, va.training));
                ann::saveModel((vd / "identifier.json").string(), ann::readModel(idPath));
                std::FILE* f = std::fopen(va.trainingCsv.c_str(), "w");
                if (!f) throw std::runtime_error(va.trainingCsv + ": cannot write");
                std::fprintf(f, "episode,step_time_s,upss_pu,predicted_omega_pu,error_pu,backpropagated_error,cost\n");
                for (const auto& r : log)
                    std::fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.episode, r.tS, r.step.upssPu,
                                 r.step.predictedOmegaPu, r.step.errorPu, r.step.backpropagatedError, r.step.cost);
                std::fclose(f);
                ncMark.mark();
            }
            art.variants.push_back(va);
        }
        report.seeds.push_back(art);
    }

    // Worker 0 goes on with the phases' controller: replacing it here would
    // leave the plant's record writer matched to a reader that is going (it
    // waits for its acknowledgments) and not yet to the new one (a lost
    // record; seen in about one run in three before this).
    for (auto& publisher : publishers)
        for (const auto& art : report.seeds)
            for (const auto& va : art.variants) publisher->publishModelDirectory(modelIdOf(x, art.seed, va.name, session), va.modelDir);

    // 4. Closed-loop validation: one job per run.
    struct Job {
        RunRecord record;
        plant::Scenario scenario;
    };
    std::vector<Job> jobs;
    for (const auto& point : x.points)
        for (const auto& file : x.validationScenarios)
            for (const auto& st : x.stabilizers) {
                const std::string base = fs::path(file).stem().string();
                auto add = [&](std::uint64_t seed, const std::string& modelDir) {
                    RunRecord r;
                    r.point = point.label;
                    r.scenario = base;
                    r.stabilizer = st.name;
                    r.kind = st.kind;
                    r.seed = seed;
                    r.name = base + "__" + st.name + (seed ? "__seed" + std::to_string(seed) : "") +
                             (x.points.size() > 1 ? "__p" + std::to_string(&point - x.points.data() + 1) : "");
                    if (r.name.size() > 64) r.name = r.name.substr(0, 47) + "_" + std::to_string(std::hash<std::string>{}(r.name) % 10000000000000000ull);
                    r.upssLimitPu = limitOf(st, x.upssLimitPu);
                    const std::string modelId = seed && o.mode != OrchestratorOptions::Mode::Direct ? modelIdOf(x, seed, st.variant, session) : "";
                    jobs.push_back({r, composeScenario(file, point, r.name, &st, modelDir, modelId)});
                };
                if (st.kind != "ann") {
                    add(0, "");
                    continue;
                }
                for (const auto& art : report.seeds)
                    for (const auto& va : art.variants)
                        if (va.name == st.variant) add(art.seed, va.modelDir);
            }
    std::atomic<std::size_t> next{0}, finished{0};
    std::mutex mu;
    std::exception_ptr failure;
    auto worker = [&](int w) {
        std::unique_ptr<services::RunController> own;
        services::RunController* controller = nullptr;
        if (overDds) {
            try {
                if (w == 0 && phaseController) {
                    controller = &*phaseController;
                } else {
                    own = std::make_unique<services::RunController>(partitions[static_cast<std::size_t>(w)],
                                                                    "orchestrator-w" + std::to_string(w));
                    controller = own.get();
                }
                std::vector<std::string> validationKinds;
                for (const auto& st : x.stabilizers)
                    if (std::find(validationKinds.begin(), validationKinds.end(), st.kind) == validationKinds.end())
                        validationKinds.push_back(st.kind);
                controller->requireServices(validationKinds, std::chrono::seconds(10));
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
                next = jobs.size();
                return;
            }
        }
        while (true) {
            const std::size_t i = next++;
            if (i >= jobs.size()) return;
            try {
                Job& job = jobs[i];
                RunTrace tr;
                const std::string csvPath = (dir / "traces" / (job.record.name + ".csv")).string();
                plant::TraceCsv csv(csvPath);
                auto sink = [&](const services::StepState& s) {
                    csv.write(s.outputs);
                    tr.tS.push_back(s.outputs.tS);
                    tr.dwPu.push_back(s.outputs.dwPu);
                    tr.deltaDeg.push_back(s.outputs.deltaRad * 180.0 / M_PI);
                    tr.upssPu.push_back(s.outputs.upssPu);
                };
                if (overDds) {
                    const auto r = controller->execute(job.scenario, job.record.name, sink);
                    job.record.outcome = r.outcome;
                    job.record.reason = r.reason;
                    job.record.counters = r.counters;
                    job.record.events = r.stabilizerEvents;
                    job.record.eventCount = static_cast<int>(r.stabilizerEvents.size());
                    job.record.via = (o.mode == OrchestratorOptions::Mode::Embedded ? "dds-embedded " : "dds-external ") +
                                     r.plantId + " + " + r.stabilizerId;
                } else {
                    const auto r = services::runDirect(job.scenario, sink);
                    job.record.outcome = plant::toString(r.summary.outcome);
                    job.record.reason = r.summary.reason;
                    job.record.events = r.stabilizerEvents;
                    job.record.eventCount = static_cast<int>(r.stabilizerEvents.size());
                    job.record.counters = r.counters;
                    job.record.via = "direct";
                }
                if (tr.tS.size() < 3)
                    throw std::runtime_error("run " + job.record.name + " (" + job.record.via + ") recorded " +
                                             std::to_string(tr.tS.size()) + " states: " + job.record.outcome + ", " +
                                             job.record.reason);
                MetricsSettings ms;
                ms.disturbanceTimesS = disturbanceTimes(job.scenario);
                ms.windowStartS = ms.disturbanceTimesS.empty() ? 0.0 : ms.disturbanceTimesS.front();
                ms.upssLimitPu = job.record.upssLimitPu;
                job.record.metrics = computeMetrics(tr, ms);
                job.record.tracePath = csvPath;
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
                next = jobs.size();  // the first failure ends the phase
            }
            const std::size_t f = ++finished;
            std::lock_guard<std::mutex> lock(mu);
            say("validation", std::to_string(f) + "/" + std::to_string(jobs.size()) + " runs: " + jobs[i].record.name,
                static_cast<double>(f) / static_cast<double>(jobs.size()));
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < workers; ++t) pool.emplace_back(worker, t);
    for (auto& t : pool) t.join();
    stopServices();
    if (serviceError) std::rethrow_exception(serviceError);
    if (failure) std::rethrow_exception(failure);
    for (auto& j : jobs) report.runs.push_back(std::move(j.record));
    result.runs = static_cast<int>(report.runs.size());

    say("report", "metrics, figures, report");
    writeReport(report, o.figures, result.metricsJson, result.reportMarkdown, result.reportHtml);
    return result;
}

}  // namespace stabnet::orchestrator
