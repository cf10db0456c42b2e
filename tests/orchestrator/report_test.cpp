// The report's verdicts (orchestrator/report.cpp), one case per branch of
// "does the neural PSS settle faster than the CPSS?", from hand-made runs:
// each expected sentence and flag follows from the runs' numbers by hand.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "orchestrator/report.h"

using namespace stabnet;
using namespace stabnet::orchestrator;
using namespace stabnet::config;
namespace fs = std::filesystem;

namespace {

const double kNotSettled = std::nan("");

Experiment experiment() {
    Experiment x;
    x.name = "verdicts";
    x.sourceFile = "verdicts.yaml";
    x.description = "hand-made runs";
    x.seeds = {1, 2};
    x.stabilizers = {StabilizerEntry{"none", "none", std::nullopt, "", {}},
                     StabilizerEntry{"cpss", "cpss", stabilizers::LeadLagPssParams{}, "", {}},
                     StabilizerEntry{"nn", "ann", stabilizers::LeadLagPssParams{}, "n1", {}}};
    return x;
}

RunRecord run(const std::string& stabilizer, const std::string& kind, std::uint64_t seed, const std::string& outcome,
              double settle2S, int handOvers = 0) {
    RunRecord r;
    r.name = "sc_" + stabilizer + "_" + std::to_string(seed);
    r.point = "nominal";
    r.scenario = "sc";
    r.stabilizer = stabilizer;
    r.kind = kind;
    r.seed = seed;
    r.outcome = outcome;
    r.metrics.afterLast.settle2S = settle2S;
    for (int i = 0; i < handOvers; ++i) r.events.push_back("t=" + std::to_string(i + 1) + " s: hand-over to the fallback");
    return r;
}

struct Written {
    nlohmann::json metrics;
    std::string markdown;
};

// The report of: no PSS (settles at 9 s), the CPSS in `cpss` and the neural
// PSS's two seeds in `neural`.
Written report(const std::vector<RunRecord>& cpss, const std::vector<RunRecord>& neural) {
    static int count = 0;
    const fs::path dir = fs::temp_directory_path() / ("stabnet_report_" + std::to_string(::getpid()) + "_" + std::to_string(++count));
    fs::remove_all(dir);
    const Experiment x = experiment();
    ReportData d;
    d.experiment = &x;
    d.runDir = dir.string();
    d.runs.push_back(run("none", "none", 0, "stable", 9.0));
    for (const auto& r : cpss) d.runs.push_back(r);
    for (const auto& r : neural) d.runs.push_back(r);
    std::string metricsPath, markdownPath, htmlPath;
    writeReport(d, false, metricsPath, markdownPath, htmlPath);
    Written w;
    std::ifstream m(metricsPath);
    w.metrics = nlohmann::json::parse(m);
    std::ifstream md(markdownPath);
    w.markdown.assign(std::istreambuf_iterator<char>(md), std::istreambuf_iterator<char>());
    fs::remove_all(dir);
    return w;
}

}  // namespace

// A named namespace, not the anonymous one: gtest derives the test class
// from the fixture, and in the unity build a base of internal linkage in
// another file's translation unit is an error (-Wsubobject-linkage).
namespace report_test {

struct VerdictCase {
    const char* label;
    std::vector<RunRecord> cpss, neural;
    std::string text;
    bool faster;
    int handOvers;
};
void PrintTo(const VerdictCase& c, std::ostream* os) { *os << c.label; }

class Verdict : public ::testing::TestWithParam<VerdictCase> {};

}  // namespace report_test

using report_test::Verdict;
using report_test::VerdictCase;

TEST_P(Verdict, SaysWhatTheRunsShow) {
    const VerdictCase& c = GetParam();
    const Written w = report(c.cpss, c.neural);
    // One verdict: for the one neural PSS against the CPSS (none gets none).
    ASSERT_EQ(w.metrics["verdicts"].size(), 1u);
    const auto& v = w.metrics["verdicts"][0];
    EXPECT_EQ(v["neural"], "nn");
    EXPECT_EQ(v["cpss"], "cpss");
    EXPECT_EQ(v["scenario"], "sc");
    EXPECT_EQ(v["text"].get<std::string>(), c.text);
    EXPECT_EQ(v["settles_faster"].get<bool>(), c.faster);
    EXPECT_EQ(v["hand_overs"].get<int>(), c.handOvers);
    // report.md states the same sentence.
    EXPECT_NE(w.markdown.find("**Verdict, nn vs cpss**: does the neural PSS settle faster? " + c.text + "."), std::string::npos)
        << w.markdown;
}

INSTANTIATE_TEST_SUITE_P(
    EveryBranch, Verdict,
    ::testing::Values(
        // Mean of 1.0 and 2.0 s is 1.5 s, against the CPSS's 2.5 s.
        VerdictCase{"neural_faster",
                    {run("cpss", "cpss", 0, "stable", 2.5)},
                    {run("nn", "ann", 1, "stable", 1.0), run("nn", "ann", 2, "stable", 2.0)},
                    "yes: 1.5 s against 2.5 s", true, 0},
        // Mean of 3.0 and 4.0 s is 3.5 s: slower than 2.5 s.
        VerdictCase{"neural_slower",
                    {run("cpss", "cpss", 0, "stable", 2.5)},
                    {run("nn", "ann", 1, "stable", 3.0), run("nn", "ann", 2, "stable", 4.0)},
                    "no: 3.5 s against 2.5 s", false, 0},
        // One seed of two slips: no, whatever the other seed did.
        VerdictCase{"neural_slips",
                    {run("cpss", "cpss", 0, "stable", 2.5)},
                    {run("nn", "ann", 1, "pole_slip", 0.5), run("nn", "ann", 2, "stable", 1.0)},
                    "no: 1 of 2 runs of the neural PSS lose synchronism", false, 0},
        VerdictCase{"cpss_slips",
                    {run("cpss", "cpss", 0, "pole_slip", 1.0)},
                    {run("nn", "ann", 1, "stable", 3.0), run("nn", "ann", 2, "stable", 4.0)},
                    "the CPSS loses synchronism here; the neural PSS does not", false, 0},
        VerdictCase{"neither_settles",
                    {run("cpss", "cpss", 0, "stable", kNotSettled)},
                    {run("nn", "ann", 1, "stable", kNotSettled), run("nn", "ann", 2, "stable", kNotSettled)},
                    "neither settles into 2 % within the run", false, 0},
        VerdictCase{"neural_does_not_settle_in_one_seed",
                    {run("cpss", "cpss", 0, "stable", 2.5)},
                    {run("nn", "ann", 1, "stable", 1.0), run("nn", "ann", 2, "stable", kNotSettled)},
                    "no: the neural PSS does not settle in 1 of 2 seeds", false, 0},
        VerdictCase{"only_neural_settles",
                    {run("cpss", "cpss", 0, "stable", kNotSettled)},
                    {run("nn", "ann", 1, "stable", 5.0), run("nn", "ann", 2, "stable", 6.0)},
                    "yes: the CPSS does not settle, the neural PSS does", true, 0},
        // Hand-overs in 1 + 2 runs: 3, appended to the verdict.
        VerdictCase{"faster_but_handed_over",
                    {run("cpss", "cpss", 0, "stable", 2.5)},
                    {run("nn", "ann", 1, "stable", 1.0, 1), run("nn", "ann", 2, "stable", 2.0, 2)},
                    "yes: 1.5 s against 2.5 s; but the supervisor handed over to the CPSS in 3 run(s), so those results are "
                    "partly the CPSS's",
                    true, 3}),
    [](const auto& testInfo) { return std::string(testInfo.param.label); });

TEST(Report, MetricsJsonHoldsEveryRunWithItsOutcomeAndSettling) {
    const Written w = report({run("cpss", "cpss", 0, "stable", 2.5)},
                             {run("nn", "ann", 1, "pole_slip", 0.5), run("nn", "ann", 2, "stable", kNotSettled)});
    ASSERT_EQ(w.metrics["runs"].size(), 4u);
    std::map<std::string, nlohmann::json> byName;
    for (const auto& r : w.metrics["runs"]) byName[r["run"].get<std::string>()] = r;
    EXPECT_EQ(byName.at("sc_cpss_0")["outcome"], "stable");
    EXPECT_EQ(byName.at("sc_cpss_0")["metrics"]["settling_2pct_after_last_s"].get<double>(), 2.5);
    EXPECT_EQ(byName.at("sc_nn_1")["outcome"], "pole_slip");
    EXPECT_TRUE(byName.at("sc_nn_2")["metrics"]["settling_2pct_after_last_s"].is_null());  // NaN: not settled
    EXPECT_EQ(byName.at("sc_nn_2")["seed"], 2);
    // The table shows the settling over the stable runs only: the stable
    // seed did not settle, the slipped one is not counted.
    EXPECT_NE(w.markdown.find("| nn | pole_slip 1, stable 1 | not settled |"), std::string::npos) << w.markdown;
    EXPECT_NE(w.markdown.find("| cpss | stable | 2.5 |"), std::string::npos) << w.markdown;
}
