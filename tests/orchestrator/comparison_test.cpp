// The comparison the report draws (orchestrator/comparison.h, damping.h) and
// the experiment's split of validation into the study's scenarios and the
// held-out cases (config/experiment.h): ratios and targets from hand-made
// RunRecords, each expected figure worked out by hand from the records;
// the loader's disjointness errors; metrics.json's roles; the damping table.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "config/sampled_modal.h"
#include "orchestrator/comparison.h"
#include "orchestrator/damping.h"
#include "orchestrator/report.h"

using namespace stabnet;
using namespace stabnet::orchestrator;
using namespace stabnet::config;
namespace fs = std::filesystem;

namespace {

const std::string kScenarioDir = STABNET_SOURCE_DIR "/scenarios/";
const double kNotSettledHere = std::nan("");

Experiment ratioExperiment(bool withTuned = true) {
    Experiment x;
    x.name = "ratios";
    x.sourceFile = "ratios.yaml";
    x.seeds = {1, 2, 3};
    x.stabilizers = {StabilizerEntry{"cpss", "cpss", stabilizers::LeadLagPssParams{}, "", {}}};
    if (withTuned) x.stabilizers.push_back(StabilizerEntry{"tuned", "cpss", stabilizers::LeadLagPssParams{}, "", {}});
    x.stabilizers.push_back(StabilizerEntry{"nn", "ann", stabilizers::LeadLagPssParams{}, "v", {}});
    x.report.baseline = "cpss";
    x.report.tunedBaseline = "tuned";
    x.report.candidate = "nn";
    return x;
}

RunRecord record(const std::string& scenario, const std::string& role, const std::string& stabilizer, std::uint64_t seed,
              double settle2S, double itae, const std::string& outcome = "stable", int handOvers = 0) {
    RunRecord r;
    r.name = scenario + "_" + stabilizer + "_" + std::to_string(seed);
    r.point = "nominal";
    r.scenario = scenario;
    r.role = role;
    r.stabilizer = stabilizer;
    r.kind = stabilizer == "nn" ? "ann" : "cpss";
    r.seed = seed;
    r.outcome = outcome;
    r.metrics.afterLast.settle2S = settle2S;
    r.metrics.itae = itae;
    for (int i = 0; i < handOvers; ++i) r.events.push_back("hand-over " + std::to_string(i));
    return r;
}

// Study scenarios a and b, held-out h1 and h2; the candidate's figures chosen
// so every ratio is a round number against the CPSS's.
std::vector<RunRecord> goodRuns() {
    std::vector<RunRecord> v = {record("a", kRoleStudy, "cpss", 0, 2.0, 0.010), record("b", kRoleStudy, "cpss", 0, 4.0, 0.020),
                                record("a", kRoleStudy, "tuned", 0, 1.6, 0.008), record("b", kRoleStudy, "tuned", 0, 3.2, 0.016),
                                record("h1", kRoleHeldOut, "cpss", 0, 3.0, 0.030), record("h2", kRoleHeldOut, "cpss", 0, 3.0, 0.050),
                                record("h1", kRoleHeldOut, "tuned", 0, 3.0, 0.020), record("h2", kRoleHeldOut, "tuned", 0, 3.0, 0.040)};
    // nn on a: settling 1.0, 1.1, 0.9 s (ratios 0.5, 0.55, 0.45); ITAE 0.004, 0.003, 0.002 (0.4, 0.3, 0.2).
    const double sa[] = {1.0, 1.1, 0.9}, ia[] = {0.004, 0.003, 0.002};
    // on b: settling 2.0 s every seed (0.5); ITAE 0.008 (0.4).
    // held out: h1 0.01, h2 0.03 -> mean 0.02 per seed, tuned's mean 0.03.
    for (std::uint64_t s = 1; s <= 3; ++s) {
        v.push_back(record("a", kRoleStudy, "nn", s, sa[s - 1], ia[s - 1]));
        v.push_back(record("b", kRoleStudy, "nn", s, 2.0, 0.008));
        v.push_back(record("h1", kRoleHeldOut, "nn", s, 2.0, 0.01));
        v.push_back(record("h2", kRoleHeldOut, "nn", s, 2.0, 0.03));
    }
    return v;
}

RunRecord& findRun(std::vector<RunRecord>& v, const std::string& scenario, const std::string& st, std::uint64_t seed) {
    for (auto& r : v)
        if (r.scenario == scenario && r.stabilizer == st && r.seed == seed) return r;
    throw std::runtime_error("no run " + scenario + " " + st);
}

const Target& targetContaining(const std::vector<Target>& ts, const std::string& text) {
    for (const auto& t : ts)
        if (t.what.find(text) != std::string::npos) return t;
    throw std::runtime_error("no target with '" + text + "'");
}

}  // namespace

TEST(Comparison, RatiosAreTheSeedsValuesOverTheReferencesWithMeanAndRange) {
    const Experiment x = ratioExperiment();
    const auto rows = ratioRows(x, goodRuns(), "cpss");
    ASSERT_EQ(rows.size(), 2u);  // nn on a and on b; the CPSS entries are not ratioed
    EXPECT_EQ(rows[0].scenario, "a");
    EXPECT_EQ(rows[0].stabilizer, "nn");
    ASSERT_EQ(rows[0].settling2.values.size(), 3u);
    EXPECT_NEAR(rows[0].settling2.mean(), 0.5, 1e-12);
    EXPECT_NEAR(rows[0].settling2.min(), 0.45, 1e-12);
    EXPECT_NEAR(rows[0].settling2.max(), 0.55, 1e-12);
    EXPECT_NEAR(rows[0].itae.mean(), 0.3, 1e-12);
    EXPECT_NEAR(rows[0].itae.min(), 0.2, 1e-12);
    EXPECT_NEAR(rows[0].itae.max(), 0.4, 1e-12);
    // Over the tuned CPSS: 1.0 / 1.6 etc.
    const auto tuned = ratioRows(x, goodRuns(), "tuned");
    ASSERT_EQ(tuned.size(), 2u);
    EXPECT_NEAR(tuned[0].settling2.mean(), (1.0 + 1.1 + 0.9) / 3.0 / 1.6, 1e-12);
    EXPECT_NEAR(tuned[1].itae.max(), 0.008 / 0.016, 1e-12);
}

TEST(Comparison, ASeedThatLosesSynchronismOrDoesNotSettleHasNoRatioAndIsNamed) {
    auto runs = goodRuns();
    findRun(runs, "a", "nn", 2).outcome = "pole_slip";
    findRun(runs, "a", "nn", 3).metrics.afterLast.settle2S = kNotSettledHere;
    const auto rows = ratioRows(ratioExperiment(), runs, "cpss");
    const RatioStat& s = rows[0].settling2;
    ASSERT_EQ(s.values.size(), 1u);
    EXPECT_NEAR(s.mean(), 0.5, 1e-12);
    ASSERT_EQ(s.undefined.size(), 2u);
    EXPECT_EQ(s.undefined[0], "seed 2: pole_slip");
    EXPECT_EQ(s.undefined[1], "seed 3: not settled");
    EXPECT_EQ(rows[0].itae.values.size(), 2u);  // the unsettled seed still has an ITAE
}

TEST(Comparison, AReferenceThatIsNotInTheExperimentGivesNoRatios) {
    const Experiment x = ratioExperiment(false);
    std::vector<RunRecord> runs;
    for (const auto& r : goodRuns())
        if (r.stabilizer != "tuned") runs.push_back(r);
    EXPECT_TRUE(ratioRows(x, runs, "tuned").empty());
    EXPECT_TRUE(ratioRows(x, runs, "").empty());
    // The held-out target is then not evaluated, and says why.
    const auto ts = candidateTargets(x, runs);
    const Target& h = targetContaining(ts, "held-out");
    EXPECT_EQ(h.status, Target::Status::NotEvaluated);
    EXPECT_NE(h.measured.find("no runs of tuned"), std::string::npos) << h.measured;
}

TEST(Comparison, EveryTargetIsMetWhenTheFiguresAreWithinTheThresholds) {
    const auto ts = candidateTargets(ratioExperiment(), goodRuns());
    ASSERT_EQ(ts.size(), 2u + 2u * 2u + 1u);  // synchronism, hand-overs, (settling, ITAE) x (a, b), held out
    for (const auto& t : ts) EXPECT_EQ(t.status, Target::Status::Met) << t.what << ": " << t.measured;
    EXPECT_NE(targetContaining(ts, "settling into 2 % <= 0.6 x cpss's on a").measured.find("max 0.55"), std::string::npos);
    EXPECT_NE(targetContaining(ts, "held-out").measured.find("seed 1 0.02"), std::string::npos)
        << targetContaining(ts, "held-out").measured;
    EXPECT_NE(targetContaining(ts, "held-out").measured.find("tuned's 0.03"), std::string::npos);
}

TEST(Comparison, EachTargetIsMissedWhenItsFigureIsOutside) {
    auto runs = goodRuns();
    findRun(runs, "a", "nn", 2).metrics.afterLast.settle2S = 1.3;  // 0.65 > 0.6
    findRun(runs, "b", "nn", 1).metrics.itae = 0.011;              // 0.55 > 0.5
    findRun(runs, "b", "nn", 3).events = {"hand-over at 1 s"};
    findRun(runs, "h2", "nn", 1).outcome = "pole_slip";            // the CPSS keeps synchronism there
    findRun(runs, "h1", "nn", 3).metrics.itae = 0.05;              // seed 3's mean 0.04 > 0.03
    const auto ts = candidateTargets(ratioExperiment(), runs);
    const Target& sync = targetContaining(ts, "synchronism");
    EXPECT_EQ(sync.status, Target::Status::Missed);
    EXPECT_NE(sync.measured.find("1 of 12 runs"), std::string::npos) << sync.measured;
    EXPECT_NE(sync.measured.find("h2 seed 1 (pole_slip)"), std::string::npos) << sync.measured;
    const Target& ho = targetContaining(ts, "hand-over");
    EXPECT_EQ(ho.status, Target::Status::Missed);
    EXPECT_NE(ho.measured.find("1 of 6 study runs"), std::string::npos) << ho.measured;
    EXPECT_EQ(targetContaining(ts, "settling into 2 % <= 0.6 x cpss's on a").status, Target::Status::Missed);
    EXPECT_NE(targetContaining(ts, "settling into 2 % <= 0.6 x cpss's on a").measured.find("max 0.65"), std::string::npos);
    EXPECT_EQ(targetContaining(ts, "settling into 2 % <= 0.6 x cpss's on b").status, Target::Status::Met);
    EXPECT_EQ(targetContaining(ts, "ITAE <= 0.5 x cpss's on b").status, Target::Status::Missed);
    EXPECT_EQ(targetContaining(ts, "ITAE <= 0.5 x cpss's on a").status, Target::Status::Met);
    const Target& held = targetContaining(ts, "held-out");
    EXPECT_EQ(held.status, Target::Status::Missed);
    EXPECT_NE(held.measured.find("seed 1 h2: pole_slip"), std::string::npos) << held.measured;
    EXPECT_NE(held.measured.find("seed 3 0.04"), std::string::npos) << held.measured;
}

TEST(Comparison, WhereTheBaselineLosesSynchronismTheCandidateIsNotHeldToIt) {
    auto runs = goodRuns();
    findRun(runs, "h2", "cpss", 0).outcome = "pole_slip";
    findRun(runs, "h2", "nn", 1).outcome = "pole_slip";
    const auto ts = candidateTargets(ratioExperiment(), runs);
    const Target& sync = targetContaining(ts, "synchronism");
    EXPECT_EQ(sync.status, Target::Status::Met);
    EXPECT_NE(sync.measured.find("0 of 9 runs"), std::string::npos) << sync.measured;
}

TEST(Comparison, HeldOutItaeIsTheMeanOverTheCasesPerSeedThenOverTheSeeds) {
    auto runs = goodRuns();
    findRun(runs, "h1", "nn", 2).metrics.itae = 0.05;  // seed 2: (0.05 + 0.03) / 2 = 0.04
    const auto h = heldOutItae(ratioExperiment(), runs);
    ASSERT_EQ(h.size(), 3u);
    EXPECT_EQ(h[0].stabilizer, "cpss");
    EXPECT_NEAR(h[0].mean(), 0.04, 1e-12);
    EXPECT_EQ(h[2].stabilizer, "nn");
    ASSERT_EQ(h[2].meanItae.size(), 3u);
    EXPECT_NEAR(h[2].meanItae[1], 0.04, 1e-12);
    EXPECT_NEAR(h[2].mean(), (0.02 + 0.04 + 0.02) / 3.0, 1e-12);
    // No held-out runs: nothing.
    std::vector<RunRecord> study;
    for (const auto& r : runs)
        if (r.role == kRoleStudy) study.push_back(r);
    EXPECT_TRUE(heldOutItae(ratioExperiment(), study).empty());
}

TEST(Report, MetricsJsonMarksEachRunStudyOrHeldOutAndHeldOutCasesHaveTheirSection) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_comparison_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const Experiment x = ratioExperiment();
    ReportData d;
    d.experiment = &x;
    d.runDir = dir.string();
    d.runs = goodRuns();
    d.damping = {DampingRow{"nominal", "P = 0.9 pu", {"a", "b"},
                            {DampingCell{"cpss", 0, true, 0.2346, 1.1, ""}, DampingCell{"tuned", 0, true, 0.3, 1.2, ""},
                             DampingCell{"nn", 1, false, 0, 0, "not available: kind ann has no small-signal model"},
                             DampingCell{"nn", 2, false, 0, 0, "not available: kind ann has no small-signal model"},
                             DampingCell{"nn", 3, true, 0.1, 1.0, ""}}}};
    std::string metricsPath, markdownPath, htmlPath;
    writeReport(d, false, metricsPath, markdownPath, htmlPath);
    std::ifstream m(metricsPath);
    const nlohmann::json j = nlohmann::json::parse(m);
    ASSERT_EQ(j["runs"].size(), d.runs.size());
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
        EXPECT_EQ(j["runs"][i]["scenario"], d.runs[i].scenario);
        EXPECT_EQ(j["runs"][i]["role"], d.runs[i].scenario[0] == 'h' ? "held_out" : "study") << d.runs[i].name;
    }
    EXPECT_EQ(j["comparison"]["targets"].size(), 7u);
    for (const auto& t : j["comparison"]["targets"]) EXPECT_EQ(t["status"], "met") << t;
    EXPECT_NEAR(j["comparison"]["ratios"][0]["settling_2pct"]["mean"].get<double>(), 0.5, 1e-12);
    const auto& cells = j["comparison"]["damping"][0]["cells"];
    ASSERT_EQ(cells.size(), 5u);
    EXPECT_DOUBLE_EQ(cells[0]["damping_ratio"].get<double>(), 0.2346);
    EXPECT_TRUE(cells[2]["damping_ratio"].is_null());
    std::ifstream mdf(markdownPath);
    const std::string md((std::istreambuf_iterator<char>(mdf)), std::istreambuf_iterator<char>());
    // The study's scenarios under validation, the held-out ones in their own section, after it.
    const auto study = md.find("## Closed-loop validation"), held = md.find("## Held-out cases");
    ASSERT_NE(study, std::string::npos);
    ASSERT_NE(held, std::string::npos);
    EXPECT_LT(md.find("### a\n"), held);
    EXPECT_GT(md.find("### h1\n"), held);
    // The damping table: a figure where the model is there, the note where not, per seed.
    EXPECT_NE(md.find("| P = 0.9 pu | a, b | 0.235 (1.1 Hz) | 0.3 (1.2 Hz) | seed 1: not available: kind ann has no small-signal "
                      "model; seed 2: not available: kind ann has no small-signal model; seed 3: 0.1 (1 Hz) |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| nn | a | 0.5 (0.45–0.55) | 0.3 (0.2–0.4) |"), std::string::npos) << md;
    EXPECT_NE(md.find("7 of 7 targets met"), std::string::npos);
    fs::remove_all(dir);
}

// The damping table on the study's plant: the CPSS cell is what
// `stabnet modal --stabilizer cpss` computes on the same scenario, no PSS
// is the open loop (less damped), and a kind whose smallSignalModel() is
// none says "not available" until it gets one, which then fills the cell.
TEST(Damping, TheTableHoldsEachStabilizersModeAndSaysWhereAKindHasNoModel) {
    Experiment x;
    x.validationScenarios = {kScenarioDir + "kharrazi2015_a.yaml", kScenarioDir + "kharrazi2015_b.yaml"};
    x.heldOutScenarios = {kScenarioDir + "kharrazi2015_c.yaml"};
    const stabilizers::LeadLagPssParams kundur;  // the defaults are Kundur's settings, as in cosim_cpss_a.yaml
    x.stabilizers = {StabilizerEntry{"none", "none", std::nullopt, "", {}}, StabilizerEntry{"cpss", "cpss", kundur, "", {}}};
    const auto rows = closedLoopDamping(x, {});
    ASSERT_EQ(rows.size(), 2u);  // a and b share P = 0.9; c is at P = 1.0
    EXPECT_EQ(rows[0].scenarios, (std::vector<std::string>{"kharrazi2015_a", "kharrazi2015_b"}));
    EXPECT_EQ(rows[1].scenarios, (std::vector<std::string>{"kharrazi2015_c"}));
    EXPECT_NE(rows[1].operatingPoint.find("P = 1 pu"), std::string::npos) << rows[1].operatingPoint;
    // The CPSS cell against the sampled modal analysis of the cosim scenario (cosim_cpss_a.yaml: the same plant and CPSS).
    const auto direct = analyseSampledStabilizer(loadScenario(kScenarioDir + "cosim_cpss_a.yaml"), "cpss");
    const auto* em = plant::dominantMode(direct);
    ASSERT_NE(em, nullptr);
    ASSERT_EQ(rows[0].cells.size(), 2u);
    ASSERT_TRUE(rows[0].cells[1].available) << rows[0].cells[1].note;
    EXPECT_NEAR(rows[0].cells[1].dampingRatio, em->dampingRatio, 1e-9);
    EXPECT_NEAR(rows[0].cells[1].frequencyHz, em->frequencyHz, 1e-9);
    ASSERT_TRUE(rows[0].cells[0].available);
    EXPECT_LT(rows[0].cells[0].dampingRatio, rows[0].cells[1].dampingRatio);
    // A kind without a model, then the same kind once it has one.
    class NoModel : public stabilizers::NoStabilizer {
    public:
        std::optional<control::DiscreteStateSpace> smallSignalModel() const override { return std::nullopt; }
    };
    const auto noModel = closedLoopDamping(x, {}, [](const stabilizers::StabilizerConfig&, double) {
        return std::unique_ptr<stabilizers::Stabilizer>(new NoModel);
    });
    EXPECT_FALSE(noModel[0].cells[1].available);
    EXPECT_EQ(noModel[0].cells[1].note, "not available: kind cpss has no small-signal model");
    const auto withModel = closedLoopDamping(x, {}, [](const stabilizers::StabilizerConfig& c, double h) {
        return std::unique_ptr<stabilizers::Stabilizer>(new stabilizers::LeadLagStabilizer(*c.leadLag, h));
    });
    EXPECT_TRUE(withModel[1].cells[1].available);
    EXPECT_NEAR(withModel[0].cells[1].dampingRatio, em->dampingRatio, 1e-9);
}

namespace {

// An experiment file with the given validation section (the rest fixed).
std::string splitExperimentFile(const fs::path& dir, const std::string& validation, const std::string& extra = "") {
    fs::create_directories(dir);
    const fs::path p = dir / "split.yaml";
    std::ofstream(p) << "experiment: split\n"
                        "identification: {scenario: " << kScenarioDir << "kharrazi2015_identification.yaml}\n"
                        "controller:\n  training: [" << kScenarioDir << "kharrazi2015_training.yaml]\n"
                        "  variants:\n    - {name: n1, horizon: 1}\n"
                        "validation:\n" << validation
                     << "  stabilizers:\n    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}\n"
                        "    - {name: n1, kind: ann, variant: n1}\n"
                     << extra;
    return p.string();
}

std::string loadErrorOf(const std::string& file) {
    try {
        loadExperiment(file);
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Experiment, HeldOutCasesAndReportKeysAreReadAndTheOldKeysStillWork) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_split_" + std::to_string(::getpid()));
    const Experiment old = loadExperiment(splitExperimentFile(dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n"));
    EXPECT_EQ(old.validationScenarios.size(), 1u);
    EXPECT_TRUE(old.heldOutScenarios.empty());
    EXPECT_TRUE(old.report.baseline.empty());
    EXPECT_DOUBLE_EQ(old.report.settlingRatioMax, 0.6);
    const Experiment x = loadExperiment(splitExperimentFile(
        dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n  held_out: [" + kScenarioDir + "kharrazi2015_heldout_vref.yaml, " +
                 kScenarioDir + "kharrazi2015_heldout_trip.yaml]\n",
        "report: {baseline: cpss, tuned_baseline: cpss_tuned, candidate: n1, itae_ratio_max: 0.4}\n"));
    ASSERT_EQ(x.heldOutScenarios.size(), 2u);
    EXPECT_EQ(fs::path(x.heldOutScenarios[1]).filename(), "kharrazi2015_heldout_trip.yaml");
    EXPECT_EQ(x.report.baseline, "cpss");
    EXPECT_EQ(x.report.tunedBaseline, "cpss_tuned");  // not among the stabilizers: the report omits its columns
    EXPECT_EQ(x.report.candidate, "n1");
    EXPECT_DOUBLE_EQ(x.report.itaeRatioMax, 0.4);
    EXPECT_DOUBLE_EQ(x.report.settlingRatioMax, 0.6);
    const std::string bad = loadErrorOf(splitExperimentFile(dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n", "report: {basline: cpss}\n"));
    EXPECT_NE(bad.find("report.basline"), std::string::npos) << bad;
    fs::remove_all(dir);
}

TEST(Experiment, AValidationOrHeldOutFileThatIsATrainingOrIdentificationFileIsAnError) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_split2_" + std::to_string(::getpid()));
    // A held-out case that is the training file, written another way (through ../scenarios/).
    const std::string training = kScenarioDir + "../scenarios/kharrazi2015_training.yaml";
    std::string e = loadErrorOf(splitExperimentFile(
        dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n  held_out: [" + kScenarioDir + "kharrazi2015_heldout_vref.yaml, " +
                 training + "]\n"));
    EXPECT_NE(e.find("split.yaml:"), std::string::npos) << e;
    EXPECT_NE(e.find("validation.held_out: kharrazi2015_training.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("(controller.training)"), std::string::npos) << e;
    // A study scenario that is the identification file.
    e = loadErrorOf(splitExperimentFile(dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_identification.yaml]\n"));
    EXPECT_NE(e.find("validation.scenarios: kharrazi2015_identification.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("(identification.scenario)"), std::string::npos) << e;
    // A file both the study's and held out.
    e = loadErrorOf(splitExperimentFile(dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n  held_out: [" + kScenarioDir +
                                          "kharrazi2015_a.yaml]\n"));
    EXPECT_NE(e.find("validation.held_out: kharrazi2015_a.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("also listed in validation.scenarios"), std::string::npos) << e;
    // The same check passes for disjoint files (the message is not there by accident).
    EXPECT_EQ(loadErrorOf(splitExperimentFile(dir, "  scenarios: [" + kScenarioDir + "kharrazi2015_a.yaml]\n  held_out: [" + kScenarioDir +
                                                "kharrazi2015_heldout_p07.yaml]\n")),
              "");
    fs::remove_all(dir);
}

TEST(Experiment, TheShippedExperimentSplitsTheStudyFromTheHeldOutCases) {
    const Experiment x = loadExperiment(kScenarioDir + "kharrazi2015.yaml");
    EXPECT_EQ(x.validationScenarios.size(), 3u);
    EXPECT_EQ(x.heldOutScenarios.size(), 5u);
    EXPECT_EQ(x.report.baseline, "cpss");
    for (const auto& f : x.heldOutScenarios) {
        // Each held-out case's events differ from every training, identification and study file's.
        const Scenario h = loadScenario(f);
        std::vector<std::string> others = x.trainingScenarios;
        others.push_back(x.identificationScenario);
        others.insert(others.end(), x.validationScenarios.begin(), x.validationScenarios.end());
        for (const auto& o : others) {
            Scenario s = loadScenario(o);
            const bool sameOp = s.operatingPoint.pPu == h.operatingPoint.pPu;
            const bool sameNetwork = s.network.circuits.size() == h.network.circuits.size() &&
                                     s.network.circuits[0].x == h.network.circuits[0].x;
            bool sameEvents = s.events.size() == h.events.size();
            for (std::size_t i = 0; sameEvents && i < s.events.size(); ++i)
                sameEvents = s.events[i].type == h.events[i].type && s.events[i].tS == h.events[i].tS;
            EXPECT_FALSE(sameOp && sameNetwork && sameEvents) << f << " repeats " << o;
        }
        EXPECT_LE(h.simulation.tEndS, 15.0) << f;
    }
}
