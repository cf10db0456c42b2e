#include "orchestrator/horizon_phase.h"
#include "orchestrator/imitation_choice.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/ids.h"
#include "common/text_file.h"
#include "config/sampled_modal.h"
#include "orchestrator/metrics.h"
#include "orchestrator/phases.h"
#include "orchestrator/run_attempts.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/free_run_training.h"
#include "stabilizers/ann/horizon_training.h"
#include "stabilizers/ann/model_file.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
namespace ann = stabilizers::ann;
using nlohmann::json;

namespace {

std::string exact(double v) { return exactText(v); }

// Where a record of `scenario` is free of unmodelled dynamics: between its
// events, each segment starting one sample after its event, the fault-on
// intervals left out (a fault is not an input of the identifier).
std::vector<ann::Segment> recordSegments(const config::Scenario& sc, const ann::Dataset& d) {
    std::vector<plant::Event> ev = sc.events;
    std::sort(ev.begin(), ev.end(), [](const plant::Event& a, const plant::Event& b) { return a.tS < b.tS; });
    std::vector<double> times;
    for (const auto& e : ev) times.push_back(e.tS);
    const double t0 = d.timeS.empty() ? 0.0 : d.timeS.front();
    std::vector<ann::Segment> all = ann::segmentsBetweenEvents(d.size(), t0, d.sampleTimeS, times, 1);
    std::vector<ann::Segment> out;
    for (const auto& s : all) {
        // The event just before this segment's first sample.
        const double ts = t0 + static_cast<double>(s.first) * d.sampleTimeS;
        const plant::Event* before = nullptr;
        for (const auto& e : ev)
            if (e.tS <= ts + 1e-9) before = &e;
        if (before && before->type == plant::Event::Type::Fault) continue;
        out.push_back(s);
    }
    return out;
}

RunTrace traceOf(const std::vector<services::StepState>& states) {
    RunTrace t;
    for (const auto& s : states) {
        if (s.finalStep) break;
        t.tS.push_back(s.outputs.tS);
        t.dwPu.push_back(s.outputs.dwPu);
        t.deltaDeg.push_back(s.outputs.deltaRad * 180.0 / M_PI);
        t.upssPu.push_back(s.outputs.upssPu);
    }
    return t;
}

// The model file's record of an error, and the samples it was measured on.
json errorJson(const ann::PredictionError& e) {
    json j = ann::toJson(e);
    j["samples"] = e.samples;
    return j;
}

json lmJson(const ann::LmResult& r) {
    return {{"epochs", r.epochs}, {"best_epoch", r.bestEpoch}, {"stop", r.stopReason}, {"train_mse", r.trainMse},
            {"validation_mse", r.validationMse}};
}

}  // namespace

HorizonControllerPhase::HorizonControllerPhase(const PipelineContext& ctx, SeedArtifacts& seed,
                                               const config::ControllerVariant& variant,
                                               std::optional<control::LeadLagPssParams> imitated)
    : ctx_(ctx),
      art_(seed),
      variant_(variant),
      h_(*variant.horizonMethod),
      imitated_(imitated),
      dir_(fs::path(seed.dir) / variant.name) {
    const config::Experiment& x = ctx.experiment;
    std::vector<std::string> parts = {"horizon-v2", readTextFile(x.identificationScenario), std::to_string(seed.seed),
                                      exact(h_.sampleTimeS), exact(x.upssLimitPu)};
    for (auto c : h_.identifier.structure.channels) parts.push_back(ann::toString(c));
    for (double v : {double(h_.imitationRestarts), double(h_.refitIdentifier), double(h_.identifyWithTeacher), h_.minDampingRatio, h_.horizon.trustRatio, double(h_.horizon.timeWeighted), double(h_.identifier.structure.increments), double(h_.identifier.structure.delays),
                     double(h_.identifier.structure.hiddenNeurons), double(h_.identifier.lm.maxEpochs),
                     double(h_.identifier.freeRun.enabled), double(h_.identifier.freeRun.windowSteps),
                     double(h_.identifier.freeRun.windowStride), double(h_.identifier.freeRun.lm.maxEpochs),
                     double(h_.horizon.horizon), h_.horizon.discount, h_.horizon.effortWeight, double(h_.horizon.lm.maxEpochs),
                     double(h_.rounds), double(h_.backtracks), h_.dwScalePu, h_.speedWashoutS, double(h_.imitateOnTrainingRuns), double(h_.imitationLowestItae),
                     double(h_.controllerSpeedDelays), double(h_.controllerOutputDelays), double(h_.imitationSwings), x.signal.bandLowHz, x.signal.bandHighHz,
                     x.signal.multisine.levelMinPu, x.signal.multisine.levelMaxPu, double(x.signal.multisine.sinusoids),
                     double(x.signal.multisine.trials)})
        parts.push_back(exact(v));
    if (h_.horizon.gradient == ann::HorizonSettings::Gradient::PlantTrajectory)
        parts.insert(parts.end(), {"plant_trajectory", exact(h_.horizon.trajectoryDamping), exact(h_.horizon.itaeFloorPu),
                                   h_.horizon.backtrackByDamping ? "damp" : "halve"});
    if (h_.horizon.trajectoryWindow > 0) parts.push_back("window=" + std::to_string(h_.horizon.trajectoryWindow));
    if (std::isfinite(h_.imitationMaxUNrmse)) parts.push_back("imitation_max_u_nrmse=" + exact(h_.imitationMaxUNrmse));
    if (h_.powerDelays >= 0)
        parts.push_back("power=" + std::to_string(h_.powerDelays) + "," + exact(h_.powerWashoutS) + "," + exact(h_.powerScalePu));
    for (const auto& f : x.trainingScenarios) parts.push_back(readTextFile(f));
    for (const auto& p : x.trainingPoints)
        for (const auto& [k, v] : p.set) parts.push_back(k + "=" + exact(v));
    if (!x.validationScenarios.empty()) parts.push_back(readTextFile(x.validationScenarios.front()));
    if (imitated_)
        for (double v : {imitated_->gain, imitated_->tWashoutS, imitated_->t1S, imitated_->t2S, imitated_->t3S, imitated_->t4S,
                         imitated_->vsMaxPu, imitated_->vsMinPu})
            parts.push_back("imitate " + exact(v));
    key_ = phaseKey(parts);
    va_.name = variant.name;
    va_.modelDir = dir_.string();
    va_.trainingCsv = (dir_ / "controller_training.csv").string();
}

std::string HorizonControllerPhase::label() const { return "controller " + variant_.name + " seed " + std::to_string(art_.seed); }
std::string HorizonControllerPhase::markerPath() const { return (dir_ / ".controller.done").string(); }
bool HorizonControllerPhase::outputsPresent() const {
    return fs::exists(dir_ / "controller.json") && fs::exists(dir_ / "identifier.json") && fs::exists(va_.trainingCsv);
}

void HorizonControllerPhase::reuse() {
    ctx_.say("controller", variant_.name + " seed " + std::to_string(art_.seed) + ": trained in an earlier run, loaded");
    ann::loadModelDirectory(dir_.string());
    va_.training = ann::readModel((dir_ / "controller.json").string())["training"];
    art_.variants.push_back(va_);
}

void HorizonControllerPhase::run() {
    const auto t0 = std::chrono::steady_clock::now();
    const config::Experiment& x = ctx_.experiment;
    Transport& transport = ctx_.transport;
    fs::create_directories(dir_);
    const std::string seedS = std::to_string(art_.seed);
    const std::string what = variant_.name + " seed " + seedS;
    int runCount = 0;
    auto runName = [&](const std::string& tag) {
        return boundedId("hz-" + seedS + "-" + variant_.name + "-" + tag + "-" + std::to_string(++runCount), 64);
    };

    // The identification scenario's CPSS: the record's, the one imitated.
    const config::Scenario idScenario = config::loadScenario(x.identificationScenario);
    if (idScenario.cosim.stabilizer.kind != "cpss" || !idScenario.cosim.stabilizer.leadLag)
        throw std::invalid_argument(x.identificationScenario + ": cosim.stabilizer: the horizon method needs kind cpss (the "
                                    "identification runs in closed loop with it, and the controller starts by imitating it)");
    const control::LeadLagPssParams cpss = *idScenario.cosim.stabilizer.leadLag;
    const double h = idScenario.cosim.exchangeStepS;
    const double Ts = h_.sampleTimeS;
    const auto factor = static_cast<std::size_t>(std::llround(Ts / h));
    if (factor < 1 || std::abs(static_cast<double>(factor) * h - Ts) > 1e-9 * Ts)
        throw std::invalid_argument(x.sourceFile + ": controller.variants " + variant_.name + ": sample_time (" + exact(Ts) +
                                    " s) must be a whole multiple of the exchange step (" + exact(h) + " s)");

    // A scenario's run with the CPSS held over Ts, recorded at Ts.
    auto heldCpssRecord = [&](config::Scenario sc, const std::string& tag, std::optional<ann::ExcitationSignal> signal,
                              std::vector<ann::Segment>& segments, const control::LeadLagPssParams& with) {
        stabilizers::StabilizerConfig st;
        st.kind = "cpss";
        st.leadLag = with;
        st.sampleTimeS = Ts;
        st.excitation = signal;
        sc = config::withStabilizer(sc, st, "(CPSS held over " + exact(Ts) + " s)");
        RunOutcome outcome;
        const std::string name = runName(tag);
        const ann::Dataset full = recordRun(transport, sc, name, tag + " run", &outcome, ctx_.runRetry("controller", name));
        const ann::Dataset d = full.decimated(factor);
        segments = recordSegments(sc, d);
        return d;
    };

    // 1. Identification at Ts, at every training operating point (the
    // identifier must know the plant wherever the controller trains).
    ann::ExcitationSignal signal = x.signal;
    signal.multisine.seed = art_.seed;
    std::vector<ann::Dataset> idRecords;
    std::vector<std::vector<ann::Segment>> idSegments;
    for (const auto& point : x.trainingPoints) {
        ctx_.say("controller", what + ": identification at Ts = " + exact(Ts) + " s, " + point.label + " " + transport.where());
        const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
        config::Scenario sc = config::composeScenario(x.identificationScenario, point, "ident", &none);
        std::vector<ann::Segment> segs;
        idRecords.push_back(heldCpssRecord(sc, "ident", signal, segs, cpss));
        idSegments.push_back(segs);
        ann::writeDatasetCsv((dir_ / ("identification_" + std::to_string(idRecords.size()) + ".csv")).string(), idRecords.back());
    }
    const config::Scenario idPlain = config::loadScenario(x.identificationScenario);

    // 2. The identifier, and its checks. Fitted on the records of the CPSS
    // loop (one per training point) and, when refitted, also on those of
    // the imitated controller's loop: `cpssRecords` of `records` are the
    // CPSS's, the ones its closed-loop check can replay.
    ann::PlantModelTrainingSettings ids = h_.identifier;
    ids.seed = art_.seed;
    ann::NarxIdentifier model;
    json idTraining;
    // What the checks replay, recorded once (a refit checks again on the same
    // records): the first validation scenario with the CPSS held over Ts
    // (never trained on), and a 0.001 pu Vref step at rest without a PSS (it
    // enters the AVR's summing point, as UPSS does).
    std::optional<ann::HorizonRecord> check;
    if (!x.validationScenarios.empty()) {
        const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
        check.emplace();
        check->data = heldCpssRecord(config::composeScenario(x.validationScenarios.front(), config::SweepPoint{}, "idcheck", &none),
                                     "check", std::nullopt, check->segments, cpss);
    }
    const ann::Dataset stepRecord = [&] {
        config::Scenario step = idPlain;
        step.events.clear();
        plant::Event e;
        e.tS = 1.0;
        e.type = plant::Event::Type::VoltageReferenceStep;
        e.deltaPu = 0.001;
        step.events.push_back(e);
        step.simulation.tEndS = 1.0 + 8 * Ts + 2 * h;
        step = config::withStabilizer(step, stabilizers::StabilizerConfig{}, "(Vref step for the sensitivity check)");
        const std::string name = runName("sens");
        return recordRun(transport, step, name, "sensitivity run", nullptr, ctx_.runRetry("controller", name)).decimated(factor);
    }();
    auto fitIdentifier = [&](const std::vector<ann::Dataset>& records, const std::vector<std::vector<ann::Segment>>& recordSegs,
                             std::size_t cpssRecords, const std::string& stage) {
        ann::PlantModelTrainingReport idr;
        ctx_.say("controller", what + ": identifier (series-parallel, then free run), " + stage);
        model = ann::trainPlantModel(records, ids, idr, recordSegs);
        // Its checks: closed loop with the CPSS on each CPSS record's test
        // block and on the first validation scenario.
        json closedTests = json::array();
        double worstClosedTest = 0.0;
        for (std::size_t r = 0; r < cpssRecords; ++r) {
            const std::size_t n = records[r].size();
            const auto testFrom = static_cast<std::size_t>(std::floor((ids.trainFraction + ids.validationFraction) * static_cast<double>(n)));
            std::vector<ann::Segment> testSegs;
            for (const auto& sg : recordSegs[r]) {
                const std::size_t a = std::max(sg.first, testFrom);
                if (sg.last > a) testSegs.push_back({a, sg.last});
            }
            const ann::PredictionError e = ann::closedLoopFreeRunError(model, records[r], cpss, testSegs);
            worstClosedTest = std::max(worstClosedTest, e.nrmse);
            json j = errorJson(e);
            j["point"] = x.trainingPoints[r].label;
            closedTests.push_back(j);
        }
        json validationCheck = json::object();
        if (check) {
            const std::string& vf = x.validationScenarios.front();
            const ann::Dataset& vd = check->data;
            const std::vector<ann::Segment>& vs = check->segments;
            std::vector<double> free;
            const ann::PredictionError closed = ann::closedLoopFreeRunError(model, vd, cpss, vs, &free);
            const ann::PredictionError windows = ann::windowedFreeRunError(model, vd, vs, ids.freeRun.windowSteps, ids.freeRun.windowSteps);
            validationCheck = {{"scenario", fs::path(vf).filename().string()},
                               {"closed_loop_free_run", errorJson(closed)},
                               {"windowed_free_run", errorJson(windows)},
                               {"one_step", errorJson(model.oneStepError(vd))}};
            std::FILE* f = std::fopen((dir_ / "identifier_validation.csv").c_str(), "w");
            if (f) {
                std::fprintf(f, "time_s,omega_pu,omega_closed_loop_free_run_pu\n");
                for (std::size_t k = 0; k < vd.size(); ++k) std::fprintf(f, "%.17g,%.17g,%.17g\n", vd.timeS[k], vd.omegaPu[k], free[k]);
                std::fclose(f);
            }
        }
        // Its input sensitivity against the plant's (the Vref step above).
        json sensitivity;
        {
            const ann::Dataset& sd = stepRecord;
            std::size_t at = 0;
            while (at < sd.size() && sd.timeS[at] < 1.0 - 1e-9) ++at;
            std::vector<double> plantResp, rest;
            for (int j = 1; j <= 6 && at + static_cast<std::size_t>(j) < sd.size(); ++j)
                plantResp.push_back((sd.omegaPu[at + static_cast<std::size_t>(j)] - sd.omegaPu[at]) / 0.001);
            for (auto c : model.structure().channels) rest.push_back(sd.channel(c)[at]);
            std::vector<double> modelResp = ann::modelStepResponse(model, rest, 0.001, static_cast<int>(plantResp.size()));
            for (double& v : modelResp) v /= 0.001;
            const double p = plantResp.empty() ? 0.0 : plantResp.back(), m = modelResp.empty() ? 0.0 : modelResp.back();
            sensitivity = {{"samples_after_step", plantResp.size()},
                           {"plant_dw_per_du", plantResp},
                           {"model_dw_per_du", modelResp},
                           {"sign_agrees", p * m > 0.0},
                           {"size_ratio", p != 0.0 ? m / p : 0.0}};
        }
        idTraining = {{"method", "series-parallel then free run (Levenberg-Marquardt)"},
                      {"fitted_on", stage},
                      {"records", records.size()},
                      {"sample_time_s", Ts},
                      {"seed", idr.keptSeed},
                      {"samples", {{"train", idr.trainSamples}, {"validation", idr.validationSamples}, {"test", idr.testSamples}}},
                      {"series_parallel", lmJson(idr.seriesParallel)},
                      {"free_run", lmJson(idr.freeRun)},
                      {"free_run_validation_nrmse_before", idr.freeRunValidationBefore},
                      {"free_run_validation_nrmse_after", idr.freeRunValidationAfter},
                      {"one_step_test", errorJson(idr.oneStepTest)},
                      {"windowed_free_run_test", errorJson(idr.windowedFreeRunTest)},
                      {"closed_loop_free_run_test", closedTests},
                      {"closed_loop_free_run_test_worst_nrmse", worstClosedTest},
                      {"validation_check", validationCheck},
                      {"sensitivity", sensitivity},
                      {"wall_s", idr.wallS}};
        ann::saveModel((dir_ / "identifier.json").string(), ann::toJson(model, idTraining));
    };
    // The records of the imitated CPSS's loop (identify_with_teacher): the
    // identification scenario again, the CPSS the controller imitates in the
    // loop and a multisine of another realisation added, at every training
    // point. The controller's imitation and the identifier then see the
    // states that loop visits, which the identification CPSS's loop does not
    // (a CPSS tuned to a gain 5 times Kundur's moves the electromechanical
    // mode to 4.6 Hz).
    const control::LeadLagPssParams teacher = imitated_.value_or(cpss);
    std::vector<ann::Dataset> fitRecords = idRecords;
    std::vector<std::vector<ann::Segment>> fitSegments = idSegments;
    std::string fitStage = "records of the CPSS loop";
    if (h_.identifyWithTeacher && imitated_) {
        ann::ExcitationSignal teacherSignal = x.signal;
        teacherSignal.multisine.seed = art_.seed + 500;
        for (const auto& point : x.trainingPoints) {
            ctx_.say("controller", what + ": identification in the imitated CPSS's loop, " + point.label + " " + transport.where());
            const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
            std::vector<ann::Segment> segs;
            fitRecords.push_back(heldCpssRecord(config::composeScenario(x.identificationScenario, point, "teacher", &none), "teacher",
                                                teacherSignal, segs, teacher));
            fitSegments.push_back(segs);
            ann::writeDatasetCsv((dir_ / ("identification_teacher_loop_" + std::to_string(fitRecords.size() - idRecords.size()) + ".csv")).string(),
                                 fitRecords.back());
        }
        fitStage = "records of the CPSS loop and of the imitated CPSS's loop";
    }
    fitIdentifier(fitRecords, fitSegments, idRecords.size(), fitStage);

    // 3. The controller: imitation of the CPSS (below, once the plant can judge it).
    ann::ControllerStructure ncStructure;
    ncStructure.speedWashoutS = h_.speedWashoutS;
    ncStructure.speedDelays = h_.controllerSpeedDelays;
    ncStructure.outputDelays = h_.controllerOutputDelays;
    ncStructure.powerDelays = h_.powerDelays;
    ncStructure.powerWashoutS = h_.powerWashoutS;
    ncStructure.powerScalePu = h_.powerScalePu;
    ann::NeuralController nc(ncStructure, Ts, h_.dwScalePu, -x.upssLimitPu, x.upssLimitPu);
    ann::LmSettings imitationLm;
    imitationLm.maxEpochs = 200;
    // What the imitation fits: the identification records and, with
    // imitate_on_training_runs, the imitated CPSS's own responses (held over
    // Ts) to the training disturbances at every training point: the swings
    // that drive a CPSS into its limits, which a multisine record hardly has.
    std::vector<ann::Dataset> imitationRecords = fitRecords;
    if (h_.imitateOnTrainingRuns) {
        const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
        for (const auto& point : x.trainingPoints)
            for (const auto& f : x.trainingScenarios) {
                std::vector<ann::Segment> segs;
                imitationRecords.push_back(
                    heldCpssRecord(config::composeScenario(f, point, "teach", &none), "teach", std::nullopt, segs, teacher));
                ann::writeDatasetCsv((dir_ / ("imitation_record_" + std::to_string(imitationRecords.size() - fitRecords.size()) + ".csv")).string(),
                                     imitationRecords.back());
            }
    }
    // Synthetic swings (imitation_swings), up to twice the largest speed
    // deviation of the records above, in the electromechanical part of the
    // identification band: the CPSS's map from speed to output sampled where
    // the plant's records are thin.
    double swingPeakPu = 0.0;
    const std::size_t plantImitationRecords = imitationRecords.size();
    if (h_.imitationSwings > 0) {
        for (const auto& d : imitationRecords)
            for (double w : d.omegaPu) swingPeakPu = std::max(swingPeakPu, 2.0 * std::abs(w - 1.0));
        const double low = std::max(0.5, x.signal.bandLowHz), high = std::max(low, std::min(3.0, x.signal.bandHighHz));
        imitationRecords.push_back(ann::swingRecord(Ts, h_.imitationSwings, 8.0, swingPeakPu, low, high, art_.seed + 4242));
    }

    // The training set: its disturbances at its operating points.
    const std::vector<std::string>& files = x.trainingScenarios;
    config::StabilizerEntry learner{variant_.name, "ann", cpss, variant_.name, {}};
    learner.assurance.supervisorEnabled = false;  // the controller itself is judged, not its fallback
    int candidate = 0;
    struct PlantCost {
        double itae = 0.0;
        bool feasible = true;
        double minDamping = std::numeric_limits<double>::infinity();  // of the loop's oscillatory modes
        std::vector<ann::HorizonRecord> records;
        json runs = json::array();
    };
    // checkDamping false: the starting point (its records are the first
    // round's start states whatever its damping).
    // A candidate's model directory (the current identifier and controller
    // c), published to the transport's services under an id.
    auto publish = [&](const ann::NeuralController& c, const std::string& tag) {
        const fs::path cdir = dir_ / "candidates" / tag;
        ann::saveModel((cdir / "identifier.json").string(), ann::toJson(model, idTraining));
        ann::saveModel((cdir / "controller.json").string(), ann::toJson(c));
        return std::make_pair(cdir, transport.publishModel(x.name + "/seed" + seedS + "/" + variant_.name + "/" + tag, cdir.string()));
    };
    auto evaluate = [&](const ann::NeuralController& c, const std::string& tag, bool checkDamping) {
        const auto [cdir, id] = publish(c, tag);
        PlantCost pc;
        // The small-signal check first: every oscillatory mode of the loop
        // linearised at rest at each training point (stabnet modal --stabilizer).
        for (const auto& point : x.trainingPoints) {
            const config::Scenario sc = config::composeScenario(files.front(), point, "modal", &learner, cdir.string());
            double least = std::numeric_limits<double>::infinity();
            try {
                for (const auto& mode : config::analyseSampledStabilizer(sc, "ann").modes)
                    if (!mode.deadbeat) least = std::min(least, mode.dampingRatio);  // real z > 0: 1
            } catch (const std::exception& e) {
                least = -std::numeric_limits<double>::infinity();
            }
            pc.minDamping = std::min(pc.minDamping, least);
        }
        if (checkDamping && !(pc.minDamping >= h_.minDampingRatio)) {
            pc.feasible = false;
            pc.itae = std::numeric_limits<double>::infinity();
            return pc;
        }
        for (const auto& point : x.trainingPoints)
            for (const auto& f : files) {
                const config::Scenario sc = config::composeScenario(f, point, runName(tag), &learner, cdir.string(), id);
                std::vector<services::StepState> states;
                // Aborted (the co-simulation failed, not the loop) or lost:
                // run again, so that no decision rests on half a run.
                const RunOutcome r = runWithAttempts(
                    x.runAttempts,
                    [&](int) {
                        states.clear();
                        return transport.run(sc, sc.name, [&](const services::StepState& s) { states.push_back(s); });
                    },
                    [&](const std::string& why, int next) {
                        ctx_.say("controller", sc.name + ": " + why + "; run again (attempt " + std::to_string(next) + " of " +
                                                   std::to_string(x.runAttempts) + ")");
                    },
                    nullptr);
                // The ITAE as validation and the CPSS tuning measure it.
                const RunMetrics m = computeMetrics(traceOf(states), metricsSettingsFor(sc, x.upssLimitPu));
                const bool ok = r.outcome == "stable";
                pc.feasible = pc.feasible && ok;
                pc.itae += m.itae;
                pc.runs.push_back({{"scenario", fs::path(f).stem().string()}, {"point", point.label}, {"itae", m.itae},
                                   {"outcome", r.outcome}});
                ann::HorizonRecord rec;
                rec.data = datasetFromTrace(states, sc.cosim.exchangeStepS).decimated(factor);
                rec.segments = recordSegments(sc, rec.data);
                rec.itaeFromS = metricsSettingsFor(sc, x.upssLimitPu).windowStartS;
                pc.records.push_back(std::move(rec));
            }
        if (!pc.feasible) pc.itae = std::numeric_limits<double>::infinity();
        return pc;
    };

    // The imitation, tried again from other initial weights while its loop,
    // linearised at rest at a training point, has a mode damped below
    // min_damping, a training run loses synchronism, or (imitation_max_u_nrmse)
    // its fit is poor: the fit is teacher forced (u(k) on the CPSS's own past
    // outputs), so nothing in it sees the network's recursion on its own
    // outputs (seed 2 of the shipped run deployed a 25 Hz mode damped 0.03
    // before this check). Where no attempt passes, the nearest to passing is
    // the start (orchestrator/imitation_choice.h).
    ann::ImitationReport imitation;
    PlantCost current;
    json imitationAttempts = json::array();
    int chosenAttempt = -1;
    const ImitationRule rule{h_.minDampingRatio, h_.imitationMaxUNrmse, h_.imitationLowestItae};
    ImitationAttempt chosen;
    {
        for (int attempt = 0; attempt <= h_.imitationRestarts; ++attempt) {
            // With a power input (power_delays), the power is among the
            // inputs of the fit too (docs/ANN.md "A power input": a start
            // with its weights at zero trained worse).
            ann::NeuralController c = nc;
            c.network().initialise(art_.seed + 7919ULL * static_cast<std::uint64_t>(attempt));
            const ann::ImitationReport rep = ann::imitateLeadLag(c, imitationRecords, teacher, imitationLm);
            PlantCost pc = evaluate(c, "imitation" + std::to_string(attempt), false);
            const ImitationAttempt a{pc.feasible, pc.minDamping, pc.itae, rep.heldOutNrmse};
            const bool ok = passes(a, rule);
            imitationAttempts.push_back({{"attempt", attempt},
                                         {"held_out_u_nrmse", rep.heldOutNrmse},
                                         {"min_damping", std::isfinite(pc.minDamping) ? json(pc.minDamping) : json(nullptr)},
                                         {"plant_itae", std::isfinite(pc.itae) ? json(pc.itae) : json(nullptr)},
                                         {"passes", ok}});
            std::string why;
            if (!dampedAndStable(a, rule))
                why = " (below min_damping " + exact(h_.minDampingRatio) + " or unstable)";
            else if (!ok)
                why = " (fit above imitation_max_u_nrmse " + exact(h_.imitationMaxUNrmse) + ")";
            ctx_.say("controller", what + ": imitation of the CPSS " + (h_.imitate.empty() ? "of the identification run" : h_.imitate) +
                                       " (attempt " + std::to_string(attempt + 1) + "): held-out u NRMSE " + exact(rep.heldOutNrmse) +
                                       ", least damping " + exact(pc.minDamping) + ", training-set ITAE " + exact(pc.itae) + why);
            // The first that passes (imitation_choice: first_passing) or the
            // passing one of the lowest training-set ITAE on the plant
            // (lowest_itae: every attempt is made); until one passes, the
            // nearest to passing (orchestrator/imitation_choice.h).
            if (betterStart(a, chosenAttempt >= 0 ? &chosen : nullptr, rule)) {
                nc = c;
                imitation = rep;
                current = std::move(pc);
                chosenAttempt = attempt;
                chosen = a;
            }
            if (stopAfter(a, rule)) break;
        }
    }

    // 3b. The identifier refitted on the loop it is used in: the horizon
    // training runs the identifier with the controller from the imitated
    // controller's closed-loop states, which the CPSS-loop records did not
    // visit (seed 1 of the shipped run: 454 of 574 start states untrusted).
    // The identification scenario is run again with the imitated controller
    // and a multisine of another realisation added to its output, at every
    // training point, and the identifier fitted on both loops' records.
    json refit = json::object();
    if (h_.refitIdentifier) {
        // How many of the imitation's start states the identifier, run with
        // the controller, reproduces (HorizonTrainer's trust test).
        auto trust = [&]() -> json {
            try {
                ann::NeuralController probe = nc;
                const ann::HorizonTrainer t(model, probe, h_.horizon, current.records);
                return {{"trusted", t.starts()}, {"untrusted", t.untrustedStarts()}};
            } catch (const std::invalid_argument& e) {
                return {{"error", e.what()}};
            }
        };
        const json before = trust();
        const auto [cdir, id] = publish(nc, "refit");
        ann::ExcitationSignal refitSignal = x.signal;
        refitSignal.multisine.seed = art_.seed + 1000;
        std::vector<ann::Dataset> records = fitRecords;
        std::vector<std::vector<ann::Segment>> segs = fitSegments;
        for (const auto& point : x.trainingPoints) {
            ctx_.say("controller", what + ": identification in the imitated controller's loop, " + point.label + " " + transport.where());
            const config::StabilizerEntry none{"none", "none", std::nullopt, "", {}};
            stabilizers::StabilizerConfig st = learner.stabilizerConfig(cdir.string(), id);
            st.excitation = refitSignal;
            const config::Scenario sc = config::withStabilizer(config::composeScenario(x.identificationScenario, point, "refit", &none),
                                                               st, "(imitated controller and multisine)");
            const std::string name = runName("refit");
            const ann::Dataset d = recordRun(transport, sc, name, "identification run in the controller's loop", nullptr,
                                             ctx_.runRetry("controller", name))
                                       .decimated(factor);
            segs.push_back(recordSegments(sc, d));
            records.push_back(d);
            ann::writeDatasetCsv(
                (dir_ / ("identification_controller_loop_" + std::to_string(records.size() - fitRecords.size()) + ".csv")).string(), d);
        }
        fitIdentifier(records, segs, idRecords.size(), fitStage + " and of the imitated controller's loop");
        const json after = trust();
        refit = {{"records", records.size() - fitRecords.size()}, {"starts_before", before}, {"starts_after", after}};
        auto text = [](const json& j) {
            return j.contains("error") ? "none trusted (" + j["error"].get<std::string>() + ")"
                                       : j["untrusted"].dump() + " of " +
                                             std::to_string(j["trusted"].get<std::size_t>() + j["untrusted"].get<std::size_t>()) + " untrusted";
        };
        ctx_.say("controller", what + ": identifier refitted: start states " + text(before) + " before, " + text(after) + " after");
    }

    // The imitation's closed-loop records at Ts: the first round's start states.
    for (std::size_t i = 0; i < current.records.size(); ++i)
        ann::writeDatasetCsv((dir_ / ("training_record_" + std::to_string(i + 1) + ".csv")).string(), current.records[i].data);
    ann::KeepIfBetter keep(nc.network().weights(), current.itae);
    json rounds = json::array();
    rounds.push_back({{"round", 0},
                      {"step", "imitation"},
                      {"plant_itae", std::isfinite(current.itae) ? json(current.itae) : json(nullptr)},
                      {"min_damping", std::isfinite(current.minDamping) ? json(current.minDamping) : json(nullptr)},
                      {"kept", true},
                      {"runs", current.runs}});
    std::vector<std::string> logLines;
    const bool onTrajectories = h_.horizon.gradient == ann::HorizonSettings::Gradient::PlantTrajectory;
    for (int r = 1; r <= h_.rounds; ++r) {
        ann::NeuralController trial = nc;
        trial.network().setWeights(keep.best());
        ann::HorizonReport hr;
        std::optional<ann::HorizonTrainer> trainer;
        try {
            trainer.emplace(model, trial, h_.horizon, current.records);
            hr = trainer->train();
        } catch (const std::invalid_argument& e) {
            rounds.push_back({{"round", r}, {"step", "horizon"}, {"error", e.what()}});
            break;
        }
        Eigen::VectorXd proposed = trial.network().weights();
        bool kept = false;
        // A refused update is tried again shorter: halved along its direction,
        // or (plant_trajectory, trajectory_backtrack: damp) solved again with 4 x
        // the damping from the same records.
        const bool byDamping = onTrajectories && h_.horizon.backtrackByDamping;
        double scale = 1.0, dampingFactor = 1.0;
        for (int b = 0; b <= h_.backtracks && !kept; ++b) {
            if (b > 0 && byDamping) {
                dampingFactor *= 4.0;
                trial.network().setWeights(keep.best());
                hr = trainer->train(dampingFactor);
                proposed = trial.network().weights();
            } else if (b > 0) {
                scale *= 0.5;
            }
            ann::NeuralController c = nc;
            c.network().setWeights(keep.best() + scale * (proposed - keep.best()));
            PlantCost pc = evaluate(c, "r" + std::to_string(r) + "b" + std::to_string(b), true);
            kept = keep.offer(c.network().weights(), pc.itae);
            rounds.push_back({{"round", r},
                              {"step", scale},
                              {"damping_factor", dampingFactor},
                              {"model_cost_before", hr.costBefore},
                              {"model_cost_after", hr.costAfter},
                              {"starts", hr.starts},
                              {"untrusted_starts", hr.untrustedStarts},
                              {"lm", lmJson(hr.lm)},
                              {"plant_itae", std::isfinite(pc.itae) ? json(pc.itae) : json(nullptr)},
                              {"min_damping", std::isfinite(pc.minDamping) ? json(pc.minDamping) : json(nullptr)},
                              {"kept", kept},
                              {"runs", pc.runs}});
            char line[280];
            if (onTrajectories)
                std::snprintf(line, sizeof line, "%s: round %d step %.3g: gradient along %zu recorded samples (%s, damping x%.3g), their ITAE %.5g -> %.5g predicted, least damping %.3g, training-set ITAE %.5g (%s; best %.5g)",
                              what.c_str(), r, scale, hr.starts, hr.lm.stopReason.c_str(), dampingFactor, hr.costBefore, hr.costAfter, pc.minDamping, pc.itae, kept ? "kept" : "rejected", keep.bestCost());
            else
                std::snprintf(line, sizeof line, "%s: round %d step %.3g: %zu starts (%zu untrusted), model cost %.4g -> %.4g, least damping %.3g, training-set ITAE %.5g (%s; best %.5g)",
                              what.c_str(), r, scale, hr.starts, hr.untrustedStarts, hr.costBefore, hr.costAfter, pc.minDamping, pc.itae, kept ? "kept" : "rejected", keep.bestCost());
            ctx_.say("controller", line, static_cast<double>(r) / h_.rounds);
            logLines.push_back(line);
            if (kept) current = std::move(pc);
            ++candidate;
        }
        if (!kept) break;  // no step along this direction helps on the plant: stop
    }
    nc.network().setWeights(keep.best());
    fs::remove_all(dir_ / "candidates");
    va_.training = {{"variant", variant_.name},
                    {"method", "horizon"},
                    {"identifier", idTraining},
                    {"min_damping_required", h_.minDampingRatio},
                    // the last kept candidate's (or the imitation's) least damped mode
                    {"deployed_min_damping", std::isfinite(current.minDamping) ? json(current.minDamping) : json(nullptr)},
                    {"sample_time_s", Ts},
                    {"seed", art_.seed},
                    {"gradient", onTrajectories ? "plant_trajectory" : "identifier_rollout"},
                    {"horizon", h_.horizon.horizon},
                    {"discount", h_.horizon.discount},
                    {"effort_weight", h_.horizon.effortWeight},
                    {"imitation", {{"teacher", h_.imitate.empty() ? "the identification scenario's CPSS" : h_.imitate},
                                   {"teacher_params", {{"K", teacher.gain}, {"Tw", teacher.tWashoutS}, {"T1", teacher.t1S},
                                                       {"T2", teacher.t2S}, {"T3", teacher.t3S}, {"T4", teacher.t4S}}},
                                   {"held_out_u_nrmse", imitation.heldOutNrmse}, {"samples", imitation.samples}, {"lm", lmJson(imitation.lm)},
                                   {"attempts", imitationAttempts}, {"chosen_attempt", chosenAttempt},
                                   {"choice", h_.imitationLowestItae ? "lowest_itae" : "first_passing"},
                                   {"max_u_nrmse", std::isfinite(h_.imitationMaxUNrmse) ? json(h_.imitationMaxUNrmse) : json(nullptr)},
                                   {"records", {{"identification", fitRecords.size()},
                                                {"teacher_training_runs", plantImitationRecords - fitRecords.size()},
                                                {"synthetic_swings", h_.imitationSwings},
                                                {"synthetic_swing_peak_pu", swingPeakPu}}}}},
                    {"controller_speed_washout_s", h_.speedWashoutS},
                    {"controller_power_input", h_.powerDelays < 0 ? json(nullptr)
                                                                  : json{{"delays", h_.powerDelays},
                                                                         {"washout_s", h_.powerWashoutS},
                                                                         {"scale_pu", h_.powerScalePu}}},
                    {"identifier_refit", refit},
                    {"training_set_itae_start", rounds.front()["plant_itae"]},
                    {"training_set_itae_final", keep.bestCost()},
                    {"updates_kept", keep.accepted()},
                    {"updates_rejected", keep.rejected()},
                    {"rounds", rounds},
                    {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    if (onTrajectories) va_.training["trajectory_window_samples"] = h_.horizon.trajectoryWindow;  // 0: the whole segment
    ann::saveModel((dir_ / "controller.json").string(), ann::toJson(nc, va_.training));
    {
        std::ofstream csv(va_.trainingCsv);
        csv << "round,step,model_cost_before,model_cost_after,plant_itae,kept\n";
        for (const auto& r : rounds) {
            if (!r.contains("plant_itae")) continue;
            csv << r["round"] << "," << (r["step"].is_number() ? r["step"].dump() : "0") << ","
                << (r.contains("model_cost_before") ? r["model_cost_before"].dump() : "") << ","
                << (r.contains("model_cost_after") ? r["model_cost_after"].dump() : "") << "," << r["plant_itae"].dump() << ","
                << (r["kept"].get<bool>() ? 1 : 0) << "\n";
        }
    }
    art_.variants.push_back(va_);
}

}  // namespace stabnet::orchestrator
