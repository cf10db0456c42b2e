#include "app/ann_commands.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "orchestrator/direct_transport.h"
#include "orchestrator/phases.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/registry.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace stabnet::app {

namespace ann = stabilizers::ann;

namespace {

struct IdentifyOptions {
    std::string scenario, out = "out/identification.csv", signal = "multisine";
    orchestrator::IdentificationSignal spec;
};

struct TrainIdOptions {
    std::string data, out = "out/model/identifier.json", validate, test, predictions;
    ann::IdentifierTrainingSettings settings;
    bool quiet = false;
};

struct TrainNcOptions {
    std::string identifier, out = "out/model";
    std::vector<std::string> scenarios;
    orchestrator::ControllerTrainingPlan plan;
};

json errorJson(const ann::PredictionError& e) {
    return {{"nrmse", e.nrmse}, {"rmse_pu", e.rmsePu}, {"max_abs_pu", e.maxAbsPu},
            {"persistence_nrmse", e.persistenceNrmse}, {"samples", e.samples}, {"diverged", e.diverged}};
}

int identify(const IdentifyOptions& o) {
    const config::Scenario sc = config::loadScenario(o.scenario);
    orchestrator::IdentificationSignal spec = o.spec;
    spec.kind = o.signal == "prbs" ? orchestrator::IdentificationSignal::Kind::Prbs
                                   : orchestrator::IdentificationSignal::Kind::Multisine;
    spec.prbs.levelMinPu = spec.multisine.levelMinPu;
    spec.prbs.levelMaxPu = spec.multisine.levelMaxPu;
    std::vector<double> lines;
    orchestrator::RunOutcome outcome;
    orchestrator::DirectTransport inProcess;
    const ann::Dataset d = orchestrator::runIdentification(inProcess, sc, spec, "identify", &lines, &outcome);
    if (fs::path(o.out).has_parent_path()) fs::create_directories(fs::path(o.out).parent_path());
    ann::writeDatasetCsv(o.out, d);
    std::cout << "identification " << sc.name << ": " << d.size() << " samples at " << d.sampleTimeS << " s, "
              << o.signal;
    if (!lines.empty()) std::cout << " with " << lines.size() << " lines " << lines.front() << "-" << lines.back() << " Hz";
    std::cout << ", UPSS in [" << spec.multisine.levelMinPu << ", " << spec.multisine.levelMaxPu << "] pu\n"
              << "outcome  " << outcome.outcome << ", peak |dw| " << outcome.peakAbsDwPu << " pu\n"
              << "data CSV " << o.out << "\n";
    return 0;
}

// The trained model's one-step prediction of every sample of the record, with
// the block (train, validation, test) that the sample's target belongs to,
// so that another tool can be compared on exactly the same split and error.
void writeOneStepPredictions(const std::string& path, const ann::Dataset& d, const ann::NarxIdentifier& id,
                             const ann::IdentifierTrainingSettings& s) {
    const std::size_t n = d.size();
    const ann::BlockDivision blocks = ann::divideBlocks(n, s);  // the division the training used
    const std::size_t nTrain = blocks.train, nVal = blocks.validation;
    const std::vector<double> p = id.oneStepPrediction(d);
    if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
    std::ofstream f(path);
    if (!f) throw std::runtime_error(path + ": cannot write the predictions");
    f << "time_s,upss_pu,omega_pu,one_step_omega_pu,block\n" << std::setprecision(17);
    for (std::size_t k = 0; k < n; ++k) {
        const char* block = k < nTrain ? "train" : k < nTrain + nVal ? "validation" : "test";
        f << d.timeS[k] << ',' << d.upssPu[k] << ',' << d.omegaPu[k] << ',';
        if (std::isfinite(p[k])) f << p[k];
        f << ',' << block << '\n';
    }
    if (!f) throw std::runtime_error(path + ": write failed");
}

int trainIdentifier(const TrainIdOptions& o) {
    const ann::Dataset d = ann::readDatasetCsv(o.data);
    ann::IdentifierTrainingReport rep;
    int lastPrinted = 0;
    const ann::NarxIdentifier id = ann::trainIdentifier(d, o.settings, rep, [&](int restart, const ann::LmEpoch& e) {
        if (o.quiet || (e.epoch - lastPrinted < 10 && e.epoch > 1)) return;
        lastPrinted = e.epoch;
        std::printf("  run %d epoch %4d  train mse %.3e  validation mse %.3e  mu %.1e  |g| %.2e\n", restart + 1, e.epoch,
                    e.trainMse, e.validationMse, e.mu, e.gradientNorm);
    });
    json training = {{"algorithm", "levenberg-marquardt"},
                     {"data", o.data},
                     {"samples", d.size()},
                     {"division", {{"train", rep.trainSamples}, {"validation", rep.validationSamples}, {"test", rep.testSamples}}},
                     {"seed", rep.keptSeed},
                     {"restarts", rep.restarts},
                     {"epochs", rep.lm.epochs},
                     {"best_epoch", rep.lm.bestEpoch},
                     {"stop_reason", rep.lm.stopReason},
                     {"mse_normalised", {{"train", rep.lm.trainMse}, {"validation", rep.lm.validationMse}, {"test", rep.lm.testMse}}},
                     {"one_step_test", errorJson(rep.oneStepTest)},
                     {"free_run_test", errorJson(rep.freeRunTest)},
                     {"wall_s", rep.wallS}};
    std::printf("identifier: %d epochs (best %d), %s, %.2f s\n", rep.lm.epochs, rep.lm.bestEpoch, rep.lm.stopReason.c_str(),
                rep.wallS);
    std::printf("  test block: one-step NRMSE %.4g (persistence w^(k+1) = w(k): %.4g), free-run NRMSE %.4g%s; residual sigma %.3g pu\n",
                rep.oneStepTest.nrmse, rep.oneStepTest.persistenceNrmse, rep.freeRunTest.nrmse,
                rep.freeRunTest.diverged ? " (diverged)" : "", id.residualSigmaPu);
    if (!o.test.empty()) {
        const ann::Dataset t = ann::readDatasetCsv(o.test);
        const auto oneStep = id.oneStepError(t);
        const auto freeRun = id.freeRunError(t);
        training["test_record"] = {{"data", o.test}, {"one_step", errorJson(oneStep)}, {"free_run", errorJson(freeRun)}};
        std::printf("  test record %s: one-step NRMSE %.4g (persistence %.4g), free-run NRMSE %.4g%s\n", o.test.c_str(),
                    oneStep.nrmse, oneStep.persistenceNrmse, freeRun.nrmse, freeRun.diverged ? " (diverged)" : "");
    }
    if (!o.validate.empty()) {
        // The validation disturbance, with the stabilizer its cosim section names driving UPSS.
        const config::Scenario sc = config::loadScenario(o.validate);
        orchestrator::DirectTransport inProcess;
        const ann::Dataset v = orchestrator::recordRun(inProcess, sc, "validate", "the validation run");
        const auto oneStep = id.oneStepError(v);
        const auto freeRun = id.freeRunError(v);
        training["validation_run"] = {{"scenario", o.validate}, {"stabilizer", sc.cosim.stabilizer.kind},
                                      {"one_step", errorJson(oneStep)}, {"free_run", errorJson(freeRun)}};
        std::printf("  validation run %s (UPSS from %s): one-step NRMSE %.4g (persistence %.4g), free-run NRMSE %.4g%s\n",
                    sc.name.c_str(), sc.cosim.stabilizer.kind.c_str(), oneStep.nrmse, oneStep.persistenceNrmse, freeRun.nrmse,
                    freeRun.diverged ? " (diverged)" : "");
    }
    ann::saveModel(o.out, ann::toJson(id, training));
    std::cout << "model    " << o.out << "\n";
    if (!o.predictions.empty()) {
        writeOneStepPredictions(o.predictions, d, id, o.settings);
        std::cout << "one-step predictions " << o.predictions << "\n";
    }
    return 0;
}

int trainController(const TrainNcOptions& o) {
    const ann::NarxIdentifier id = ann::loadIdentifier(o.identifier);
    orchestrator::ControllerTrainingPlan plan = o.plan;
    for (const auto& f : o.scenarios) plan.disturbances.push_back(config::loadScenario(f));
    std::vector<orchestrator::EpisodeResult> episodes;
    std::vector<orchestrator::TrainingLogRow> log;
    orchestrator::DirectTransport inProcess;
    const ann::NeuralController nc = orchestrator::trainController(inProcess, id, plan, episodes, &log, [](const orchestrator::EpisodeResult& r) {
        std::printf("  episode %d %-28s mean J %.4e  ITAE %.4e  peak |dw| %.4e  %s\n", r.episode, r.scenario.c_str(), r.meanCost,
                    r.itae, r.peakAbsDwPu, r.outcome.c_str());
    });
    fs::create_directories(o.out);
    json training = {{"algorithm", plan.training.horizon == 1 ? "online gradient descent through the NI, 1-step (published)"
                                                              : "online gradient descent through the NI, N-step BPTT"},
                     {"identifier", o.identifier},
                     {"horizon", plan.training.horizon},
                     {"learning_rate", plan.training.learningRate},
                     {"effort_weight", plan.training.effortWeight},
                     {"omega_ref_pu", plan.training.omegaRefPu},
                     {"gradient_clip", plan.training.gradientClip},
                     {"seed", plan.seed},
                     {"episodes", orchestrator::episodesJson(episodes)}};
    const std::string ncPath = (fs::path(o.out) / "controller.json").string();
    ann::saveModel(ncPath, ann::toJson(nc, training));
    const std::string idPath = (fs::path(o.out) / "identifier.json").string();
    if (fs::absolute(idPath) != fs::absolute(o.identifier)) ann::saveModel(idPath, ann::readModel(o.identifier));
    const std::string logPath = (fs::path(o.out) / "controller_training.csv").string();
    orchestrator::writeTrainingLogCsv(logPath, log);
    std::cout << "model dir " << o.out << " (identifier.json, controller.json)\n"
              << "training  " << logPath << "\n";
    return 0;
}

}  // namespace

std::function<int()> addAnnCommands(CLI::App& cli) {
    auto id = std::make_shared<IdentifyOptions>();
    auto* c1 = cli.add_subcommand("identify", "Identification run: the plant excited by a multisine or PRBS in place of UPSS");
    c1->add_option("scenario", id->scenario, "Scenario YAML (pss.model: none; its events are kept)")->required()->check(CLI::ExistingFile);
    c1->add_option("--out", id->out, "CSV to write (time_s, upss_pu, omega_pu)")->capture_default_str();
    c1->add_option("--signal", id->signal, "multisine or prbs")->check(CLI::IsMember({"multisine", "prbs"}))->capture_default_str();
    c1->add_option("--band-low", id->spec.bandLowHz, "Lowest frequency, Hz")->capture_default_str();
    c1->add_option("--band-high", id->spec.bandHighHz, "Highest frequency, Hz")->capture_default_str();
    c1->add_option("--min", id->spec.multisine.levelMinPu, "Lowest UPSS, pu")->capture_default_str();
    c1->add_option("--max", id->spec.multisine.levelMaxPu, "Highest UPSS, pu")->capture_default_str();
    c1->add_option("--sinusoids", id->spec.multisine.sinusoids, "Multisine lines")->capture_default_str();
    c1->add_option("--trials", id->spec.multisine.trials, "Multisine phase trials (lowest peak kept)")->capture_default_str();
    c1->add_option("--seed", id->spec.multisine.seed, "Seed of the phases")->capture_default_str();

    auto ti = std::make_shared<TrainIdOptions>();
    auto* c2 = cli.add_subcommand("train-identifier", "Train the NARX neural identifier with Levenberg-Marquardt");
    c2->add_option("--data", ti->data, "CSV of time, UPSS and speed (stabnet identify, or exported by a grid simulator)")
        ->required()
        ->check(CLI::ExistingFile);
    c2->add_option("--out", ti->out, "Model file to write")->capture_default_str();
    c2->add_option("--delays", ti->settings.structure.delays, "n: w(k..k-n), u(k..k-n)")->capture_default_str();
    c2->add_option("--hidden", ti->settings.structure.hiddenNeurons, "Hidden tanh neurons")->capture_default_str();
    c2->add_option("--seed", ti->settings.seed, "Seed of the initial weights")->capture_default_str();
    c2->add_option("--restarts", ti->settings.restarts, "Training runs from seed, seed+1, ...; the best validation error is kept")
        ->capture_default_str();
    c2->add_option("--max-epochs", ti->settings.lm.maxEpochs, "Levenberg-Marquardt epochs at most")->capture_default_str();
    c2->add_option("--min-gradient", ti->settings.lm.minGradient,
                   "Stop when the gradient of the training mean squared error (2 |J'e| / N, normalised units) is below this")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c2->add_option("--validate", ti->validate, "Scenario to validate on (one-step and free-run NRMSE)")->check(CLI::ExistingFile);
    c2->add_option("--test", ti->test, "Another record (CSV) to test on (one-step and free-run NRMSE)")->check(CLI::ExistingFile);
    c2->add_option("--predictions", ti->predictions,
                   "CSV to write: every sample's one-step prediction and the block (train, validation, test) of its target");
    c2->add_flag("--quiet", ti->quiet, "No per-epoch lines");

    auto tc = std::make_shared<TrainNcOptions>();
    auto* c3 = cli.add_subcommand("train-controller", "Train the neural controller online, in closed loop, through the identifier");
    c3->add_option("--identifier", tc->identifier, "Identifier model file")->required()->check(CLI::ExistingFile);
    c3->add_option("--scenario", tc->scenarios, "Training disturbance scenario (repeatable; pss.model: none)")
        ->required()
        ->check(CLI::ExistingFile);
    c3->add_option("--out", tc->out, "Model directory to write (identifier.json, controller.json)")->capture_default_str();
    c3->add_option("--episodes", tc->plan.episodes, "Passes over the training disturbances")->capture_default_str();
    c3->add_option("--horizon", tc->plan.training.horizon, "N: 1 is the published 1-step scheme")->capture_default_str();
    c3->add_option("--learning-rate", tc->plan.training.learningRate, "Gradient step")->capture_default_str();
    c3->add_option("--effort", tc->plan.training.effortWeight, "Control-effort weight lambda")->capture_default_str();
    c3->add_option("--clip", tc->plan.training.gradientClip, "Gradient norm clip (0: none)")->capture_default_str();
    c3->add_option("--seed", tc->plan.seed, "Seed of the initial weights")->capture_default_str();
    c3->add_option("--umax", tc->plan.upssMaxPu, "Output limit, pu (symmetric)")->capture_default_str();

    return [=]() -> int {
        if (*c1) return identify(*id);
        if (*c2) return trainIdentifier(*ti);
        if (*c3) {
            TrainNcOptions o = *tc;
            o.plan.upssMinPu = -o.plan.upssMaxPu;
            return trainController(o);
        }
        return -1;
    };
}

}  // namespace stabnet::app
