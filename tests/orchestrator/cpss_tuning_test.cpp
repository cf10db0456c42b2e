// The tuned CPSS baseline on the plant: the tuning lands on the optimum an
// exhaustive grid finds, respects the damping constraint, evaluates the
// damping as `stabnet modal --stabilizer cpss` does, gives the same result
// in process and over DDS; the tuning phase is reused or re-run as its key
// says; `stabnet tune-cpss` writes a file that loads back; bad input names
// file and field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>

#include "common/text_file.h"
#include "config/sampled_modal.h"
#include "config/stabilizer_file.h"
#include "orchestrator/direct_transport.h"
#include "orchestrator/orchestrator.h"
#include "orchestrator/pipeline.h"
#include "services/service_lost.h"
#include "tests/orchestrator/losing_transport.h"

using namespace stabnet;
using namespace stabnet::orchestrator;
using namespace stabnet::config;
namespace fs = std::filesystem;

namespace {

const std::string kTuningScenarios = STABNET_SOURCE_DIR "/scenarios/";

fs::path testDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("stabnet_tune_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// The training disturbance shortened to `tEnd` s (a 300 ms fault at 0.5 s,
// the load step at 6 s only if tEnd > 6): fewer steps per candidate.
std::string shortTraining(const fs::path& dir, double tEnd) {
    std::string text = readTextFile(kTuningScenarios + "kharrazi2015_training.yaml");
    text = std::regex_replace(text, std::regex("t_end: 12"), "t_end: " + std::to_string(tEnd));
    const fs::path p = dir / "training_short.yaml";
    std::ofstream(p) << text;
    return p.string();
}

std::string writeTuningExperiment(const fs::path& dir, const std::string& training, const std::string& tunedEntry) {
    const fs::path p = dir / "tune.yaml";
    std::ofstream(p) << "experiment: tune\n"
                        "identification: {scenario: " << kTuningScenarios << "kharrazi2015_identification.yaml}\n"
                        "controller:\n  training: [" << training << "]\n  variants:\n    - {name: n1, horizon: 1}\n"
                        "validation:\n  scenarios: [" << kTuningScenarios << "kharrazi2015_a.yaml]\n"
                        "  stabilizers:\n    - {name: none, kind: none}\n"
                        "    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}\n"
                     << tunedEntry << "seeds: [1]\n";
    return p.string();
}

const CpssTuning& tuningOf(const Experiment& x, const std::string& name = "cpss_tuned") { return x.cpssTunings.at(name); }

StabilizerEntry tunedEntry(const Experiment& x, const std::string& name = "cpss_tuned") {
    for (const auto& e : x.stabilizers)
        if (e.name == name) return e;
    throw std::runtime_error("no entry " + name);
}

}  // namespace

// Known answer by an independent method: every point of a 5 x 5 x 5 grid
// (log-spaced over the bounds) run on the plant through the same
// evaluator; the grid's best point is the answer to within the grid's
// spacing. The optimiser, started from Kundur's settings with a budget of 50
// evaluations (fewer than half the grid's 125), must land within one grid
// step of it (in each ln parameter) with a cost no worse than the grid's best.
TEST(CpssTuningOnThePlant, LandsOnTheOptimumAnExhaustiveGridFinds) {
    const fs::path dir = testDir("grid");
    const std::string training = shortTraining(dir, 5.0);
    const Experiment x = loadExperiment(writeTuningExperiment(
        dir, training, "    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, min_damping: 0, max_evaluations: 50, "
                       "bounds: {K: [2, 60], T1: [0.03, 1.0], T2: [0.01, 0.3]}}}\n"));
    const StabilizerEntry e = tunedEntry(x);
    DirectTransport transport(2);
    CpssTransportEvaluator evaluate(transport, cpssTrainingRuns(x.trainingScenarios, {SweepPoint{}}, *e.leadLag), "grid");
    const auto& s = tuningOf(x).settings;
    auto grid = [](const analysis::Bounds& b, int i) { return b.lower * std::pow(b.upper / b.lower, i / 4.0); };
    double bestCost = INFINITY;
    int bi = -1, bj = -1, bk = -1;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 5; ++k) {
                control::LeadLagPssParams p = *e.leadLag;
                p.gain = grid(s.gain, i);
                p.t1S = grid(s.t1S, j);
                p.t2S = grid(s.t2S, k);
                const auto c = evaluate(p);
                if (c.synchronism && c.cost < bestCost) bestCost = c.cost, bi = i, bj = j, bk = k;
            }
    ASSERT_GE(bi, 0);
    const auto r = tuneCpssOnTransport(transport, e, tuningOf(x), x.trainingScenarios, {SweepPoint{}}, "tune");
    const auto& b = r.result.best;
    std::printf("grid best K %.4g T1 %.4g T2 %.4g ITAE %.6g; tuned K %.4g T1 %.4g T2 %.4g ITAE %.6g (%zu evaluations)\n",
                grid(s.gain, bi), grid(s.t1S, bj), grid(s.t2S, bk), bestCost, b.params.gain, b.params.t1S, b.params.t2S,
                b.candidate.cost, r.result.evaluations.size());
    ASSERT_TRUE(b.feasible);
    EXPECT_LE(b.candidate.cost, bestCost);
    auto step = [](const analysis::Bounds& bd) { return std::log(bd.upper / bd.lower) / 4.0; };
    EXPECT_LE(std::abs(std::log(b.params.gain / grid(s.gain, bi))), step(s.gain) * 1.0001);
    EXPECT_LE(std::abs(std::log(b.params.t1S / grid(s.t1S, bj))), step(s.t1S) * 1.0001);
    EXPECT_LE(std::abs(std::log(b.params.t2S / grid(s.t2S, bk))), step(s.t2S) * 1.0001);
    EXPECT_LE(r.result.evaluations.size(), 50u);
    // And better than where it started.
    EXPECT_LT(b.candidate.cost, r.result.start.candidate.cost);
}

// The damping the tuning constrains is the one `stabnet modal --stabilizer
// cpss` prints for the training scenario with that CPSS; with a minimum
// above what the ITAE optimum has, the answer meets it and cheaper
// candidates that did not were seen and refused.
TEST(CpssTuningOnThePlant, TheDampingIsTheSampledModalOnesAndTheConstraintHolds) {
    const fs::path dir = testDir("damping");
    const std::string training = shortTraining(dir, 5.0);
    const std::string entry = "    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, min_damping: 0, max_evaluations: 40}}\n";
    const Experiment x = loadExperiment(writeTuningExperiment(dir, training, entry));
    const StabilizerEntry e = tunedEntry(x);
    DirectTransport transport(1);
    const auto runs = cpssTrainingRuns(x.trainingScenarios, {SweepPoint{}}, *e.leadLag);
    CpssTransportEvaluator evaluate(transport, runs, "modal");
    control::LeadLagPssParams p = *e.leadLag;
    p.gain = 25.0;
    p.t1S = 0.3;
    Scenario sc = runs.front().scenario;
    sc.cosim.stabilizer.leadLag = p;
    const auto m = analyseSampledStabilizer(sc, "cpss");
    ASSERT_NE(plant::dominantMode(m), nullptr);
    EXPECT_EQ(evaluate.minDampingRatio(p), plant::dominantMode(m)->dampingRatio);

    CpssTuning t = tuningOf(x);
    const auto free = tuneCpssOnTransport(transport, e, t, x.trainingScenarios, {SweepPoint{}}, "free");
    const double unconstrainedZeta = free.result.best.candidate.minDampingRatio;
    t.settings.minDampingRatio = unconstrainedZeta + 0.01;
    t.settings.maxEvaluations = 60;
    ASSERT_LT(t.settings.minDampingRatio, 1.0);
    const auto constrained = tuneCpssOnTransport(transport, e, t, x.trainingScenarios, {SweepPoint{}}, "constrained");
    std::printf("unconstrained: ITAE %.6g, damping %.4f; constrained (>= %.4f): ITAE %.6g, damping %.4f\n",
                free.result.best.candidate.cost, unconstrainedZeta, t.settings.minDampingRatio,
                constrained.result.best.candidate.cost, constrained.result.best.candidate.minDampingRatio);
    ASSERT_TRUE(constrained.result.best.feasible);
    EXPECT_GE(constrained.result.best.candidate.minDampingRatio, t.settings.minDampingRatio);
    EXPECT_GT(constrained.result.best.candidate.cost, free.result.best.candidate.cost);
    bool refused = false;
    for (const auto& ev : constrained.result.evaluations)
        refused = refused || (ev.candidate.synchronism && !ev.feasible && ev.candidate.cost < constrained.result.best.candidate.cost);
    EXPECT_TRUE(refused);
}

// A tuning run that aborted or lost its service is no measurement of the
// candidate: it starts again (validation.run_attempts), and the candidate's
// cost is the one of runs that lost nothing; with a single start the abort
// makes the candidate infeasible and the loss stops the tuning.
TEST(CpssTuningOnThePlant, ARunThatAbortsOrLosesItsServiceRunsAgainAndTheCostIsUnchanged) {
    const fs::path dir = testDir("again");
    const std::string training = shortTraining(dir, 3.0);
    const Experiment x = loadExperiment(writeTuningExperiment(
        dir, training, "    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, min_damping: 0, max_evaluations: 5}}\n"));
    const StabilizerEntry e = tunedEntry(x);
    const std::vector<SweepPoint> points{SweepPoint{}, SweepPoint{"P0.8", {{"operating_point.P", 0.8}}}};
    DirectTransport clean(2);
    const auto want = CpssTransportEvaluator(clean, cpssTrainingRuns(x.trainingScenarios, points, *e.leadLag), "again")(*e.leadLag);
    ASSERT_TRUE(want.synchronism) << want.why;
    for (const bool lose : {false, true}) {
        test_support::LosingTransport flaky("", 1, !lose, 100, 2);  // every run's first start, 100 states in
        std::vector<std::string> told;
        std::mutex toldMu;
        RunRetry retry{3, [&](const std::string& why, int next) {
                           std::lock_guard<std::mutex> lock(toldMu);
                           told.push_back(why + " (start " + std::to_string(next) + ")");
                       }};
        CpssTransportEvaluator evaluate(flaky, cpssTrainingRuns(x.trainingScenarios, points, *e.leadLag), "again", retry);
        const auto got = evaluate(*e.leadLag);
        EXPECT_TRUE(got.synchronism) << got.why;
        EXPECT_EQ(got.cost, want.cost);  // bit for bit: the sum of the whole runs' ITAE
        ASSERT_EQ(told.size(), 2u);      // one restart per training run
        EXPECT_NE(told[0].find(lose ? "lost at step 99" : "run aborted (stabilizer silent for 10 s at step 99)"), std::string::npos)
            << told[0];
        const auto starts = flaky.starts();
        EXPECT_EQ(starts.size(), 2u);
        for (const auto& [name, n] : starts) EXPECT_EQ(n, 2) << name;

        test_support::LosingTransport once("", 1, !lose, 100, 2);
        CpssTransportEvaluator single(once, cpssTrainingRuns(x.trainingScenarios, points, *e.leadLag), "again");
        if (lose) {
            EXPECT_THROW(single(*e.leadLag), services::ServiceLost);
        } else {
            const auto c = single(*e.leadLag);
            EXPECT_FALSE(c.synchronism);
            EXPECT_NE(c.why.find("aborted"), std::string::npos) << c.why;
        }
    }
    fs::remove_all(dir);
}

TEST(CpssTuningOnThePlant, GivesTheSameEvaluationsInProcessAndOverDds) {
    const fs::path dir = testDir("dds");
    const std::string training = shortTraining(dir, 3.0);
    const Experiment x = loadExperiment(writeTuningExperiment(
        dir, training, "    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, max_evaluations: 8}}\n"));
    const StabilizerEntry e = tunedEntry(x);
    OrchestratorOptions o;
    o.jobs = 1;
    o.mode = OrchestratorOptions::Mode::Direct;
    const auto direct = tuneCpss(x, e, tuningOf(x), o, {});
    o.mode = OrchestratorOptions::Mode::Embedded;
    o.dds.domainId = 29;
    const auto dds = tuneCpss(x, e, tuningOf(x), o, {});
    ASSERT_EQ(direct.result.evaluations.size(), 8u);
    ASSERT_EQ(dds.result.evaluations.size(), direct.result.evaluations.size());
    for (std::size_t i = 0; i < direct.result.evaluations.size(); ++i) {
        EXPECT_EQ(dds.result.evaluations[i].params.gain, direct.result.evaluations[i].params.gain) << i;
        EXPECT_EQ(dds.result.evaluations[i].candidate.cost, direct.result.evaluations[i].candidate.cost) << i;
        EXPECT_EQ(dds.result.evaluations[i].candidate.minDampingRatio, direct.result.evaluations[i].candidate.minDampingRatio) << i;
    }
    EXPECT_EQ(emitYaml(tuningRecord(dds, tuningOf(x))), emitYaml(tuningRecord(direct, tuningOf(x))));
}

TEST(CpssTuningPhase, IsReusedWhenItsSettingsAreTheSameAndReRunWhenTheyChange) {
    const fs::path dir = testDir("phase");
    const std::string training = shortTraining(dir, 3.0);
    auto experiment = [&](int evaluations) {
        return loadExperiment(writeTuningExperiment(dir, training, "    - {name: cpss_tuned, kind: cpss, tune: {from: cpss, max_evaluations: " +
                                                                 std::to_string(evaluations) + "}}\n"));
    };
    DirectTransport transport(1);
    auto runPhase = [&](const Experiment& x, OrchestratorResult& result) {
        const PipelineContext ctx{x, transport, dir / "run", {}, result};
        fs::create_directories(ctx.runDir);
        CpssTuningPhase phase(ctx, x.stabilizers.back(), tuningOf(x));
        runOrReuse(phase, ctx);
        return std::make_pair(phase.tuned(), phase.filePath());
    };
    const Experiment x6 = experiment(6);
    OrchestratorResult first, second, third;
    const auto [p1, file] = runPhase(x6, first);
    EXPECT_TRUE(first.phasesSkipped.empty());
    const auto saved = loadCpssStabilizerFile(file);
    EXPECT_EQ(saved.leadLag.gain, p1.gain);
    EXPECT_EQ(saved.tuning["evaluation_count"].as<int>(), 6);
    const auto p2 = runPhase(x6, second).first;
    EXPECT_EQ(second.phasesSkipped, std::vector<std::string>{"cpss tuning cpss_tuned"});
    EXPECT_EQ(p2.gain, p1.gain);
    EXPECT_EQ(p2.t1S, p1.t1S);
    EXPECT_EQ(p2.t2S, p1.t2S);
    const Experiment x9 = experiment(9);
    runPhase(x9, third);
    EXPECT_TRUE(third.phasesSkipped.empty());
    EXPECT_EQ(loadCpssStabilizerFile(file).tuning["evaluation_count"].as<int>(), 9);
}

TEST(TuneCpssCli, WritesAStabilizerFileThatLoadsBackAsTheSameParameters) {
    const fs::path dir = testDir("cli");
    const std::string training = shortTraining(dir, 3.0);
    const std::string xf = writeTuningExperiment(dir, training, "");
    const fs::path out = dir / "cpss_tuned.yaml";
    const std::string cmd = std::string(STABNET_EXE) + " tune-cpss " + xf + " --mode direct --max-evaluations 7 --min-damping 0.05 --out " +
                            out.string() + " > " + (dir / "log.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << readTextFile((dir / "log.txt").string());
    const auto f = loadCpssStabilizerFile(out.string());
    // The same tuning in this process: the file holds its best parameters exactly.
    const Experiment x = loadExperiment(xf);
    StabilizerEntry e;
    e.name = "cpss_tuned";
    e.kind = "cpss";
    e.leadLag = x.stabilizers[1].leadLag;
    CpssTuning t{"cpss", {}};
    t.settings.maxEvaluations = 7;
    t.settings.minDampingRatio = 0.05;
    OrchestratorOptions o;
    o.mode = OrchestratorOptions::Mode::Direct;
    const auto r = tuneCpss(x, e, t, o, {});
    EXPECT_EQ(f.leadLag.gain, r.result.best.params.gain);
    EXPECT_EQ(f.leadLag.t1S, r.result.best.params.t1S);
    EXPECT_EQ(f.leadLag.t2S, r.result.best.params.t2S);
    EXPECT_EQ(f.leadLag.tWashoutS, 1.4);
    EXPECT_EQ(f.leadLag.vsMaxPu, 0.1);
    EXPECT_EQ(f.tuning["after"]["cost"].as<double>(), r.result.best.candidate.cost);
    EXPECT_EQ(f.tuning["before"]["K"].as<double>(), 9.5);
    EXPECT_EQ(f.tuning["evaluations"].size(), 7u);
    // An experiment entry naming the file (relative to the experiment) gets those parameters.
    const Experiment y = loadExperiment(writeTuningExperiment(dir, training, "    - {name: cpss_tuned, kind: cpss, file: cpss_tuned.yaml}\n"));
    EXPECT_EQ(tunedEntry(y).leadLag->gain, f.leadLag.gain);
    EXPECT_EQ(tunedEntry(y).leadLag->t2S, f.leadLag.t2S);
}

namespace {

std::string loadError(const fs::path& dir, const std::string& entry) {
    const std::string training = kTuningScenarios + "kharrazi2015_training.yaml";
    try {
        loadExperiment(writeTuningExperiment(dir, training, entry));
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(CpssTuningInput, BadEntriesNameTheFileAndTheField) {
    const fs::path dir = testDir("bad");
    const std::string file = (dir / "tune.yaml").string();
    auto expectError = [&](const std::string& entry, const std::string& field, const std::string& why) {
        const std::string e = loadError(dir, entry);
        EXPECT_NE(e.find(file), std::string::npos) << e;
        EXPECT_NE(e.find(field), std::string::npos) << e;
        EXPECT_NE(e.find(why), std::string::npos) << e;
    };
    expectError("    - {name: t, kind: cpss, tune: {from: kundur}}\n", "validation.stabilizers[3].tune.from",
                "no cpss entry with its parameters named 'kundur' (cpss entries: cpss)");
    expectError("    - {name: t, kind: cpss, tune: {from: none}}\n", "tune.from", "no cpss entry");
    expectError("    - {name: t, kind: cpss, tune: {from: cpss, max_evals: 9}}\n", "validation.stabilizers[3].tune.max_evals",
                "unknown key");
    expectError("    - {name: t, kind: cpss, tune: {from: cpss, bounds: {K: [10, 5]}}}\n", "validation.stabilizers[3].tune.bounds",
                "K: upper bound must be > the lower bound");
    expectError("    - {name: t, kind: cpss, tune: {from: cpss, bounds: {T1: 0.5}}}\n", "tune.bounds.T1", "must be [lower, upper]");
    expectError("    - {name: t, kind: cpss, tune: {from: cpss, bounds: {T2: [0, 1]}}}\n", "tune.bounds", "T2: lower bound must be > 0");
    expectError("    - {name: t, kind: cpss, tune: {from: cpss, min_damping: 1.5}}\n", "tune.min_damping", "must be in [0, 1)");
    expectError("    - {name: t, kind: cpss, K: 3, tune: {from: cpss}}\n", "validation.stabilizers[3].K",
                "takes its parameters from the entry named by tune.from");
    expectError("    - {name: t, kind: cpss, file: missing.yaml}\n", "validation.stabilizers[3].file", "no such file");
    std::ofstream(dir / "ann.yaml") << "kind: ann\nK: 1\n";
    const std::string annFile = (dir / "ann.yaml").string();
    std::string e = loadError(dir, "    - {name: t, kind: cpss, file: ann.yaml}\n");
    EXPECT_NE(e.find(annFile + ":1:7: kind: a stabilizer file holds kind cpss"), std::string::npos) << e;
    std::ofstream(dir / "typo.yaml") << "kind: cpss\nK: 1\nTw: 1.4\nT1: 0.1\nT2: 0.05\nVSmax: 0.1\nVSmin: -0.1\nTT: 3\n";
    e = loadError(dir, "    - {name: t, kind: cpss, file: typo.yaml}\n");
    EXPECT_NE(e.find((dir / "typo.yaml").string() + ":8:1: TT: unknown key"), std::string::npos) << e;
}
