// The orchestrator end to end on a shortened experiment, in-process: every
// phase runs, its files hold the columns, rows and values they should, the
// figures are real PNG/SVG, the CPSS beats no PSS on every scenario, the
// neural models come from this run's training; a re-run skips finished
// phases, and a changed setting re-runs its phase and those after it; bad
// experiments and corrupt models fail with a reason.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "orchestrator/direct_transport.h"
#include "orchestrator/orchestrator.h"
#include "orchestrator/phases.h"
#include "orchestrator/pipeline.h"
#include "tests/orchestrator/losing_transport.h"
#include "services/service_lost.h"
#include "stabilizers/ann/dataset_csv.h"
#include "stabilizers/ann/model_file.h"

using namespace stabnet;
using namespace stabnet::orchestrator;
using namespace stabnet::config;
namespace fs = std::filesystem;

namespace {

const std::string kScenarios = STABNET_SOURCE_DIR "/scenarios/";

std::string writeExperiment(const fs::path& dir, const std::string& extra = "",
                            const std::string& stabilizers = "") {
    fs::create_directories(dir);
    const fs::path p = dir / "short.yaml";
    std::ofstream(p) << "experiment: short\n"
                        "description: shortened study for the tests\n"
                        "identification: {scenario: " << kScenarios << "kharrazi2015_identification.yaml}\n"
                        "identifier: {max_epochs: 30}\n"
                        "controller:\n  training: [" << kScenarios << "kharrazi2015_training.yaml]\n  episodes: 1\n"
                        "  variants:\n    - {name: n1, horizon: 1}\n    - {name: n10, horizon: 10, effort_weight: 0.1}\n"
                        "validation:\n  scenarios: [" << kScenarios << "kharrazi2015_a.yaml, " << kScenarios << "kharrazi2015_c.yaml]\n"
                        "  stabilizers:\n    - {name: none, kind: none}\n"
                        "    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}\n"
                        "    - {name: n1, kind: ann, variant: n1}\n    - {name: n10, kind: ann, variant: n10}\n"
                     << stabilizers << "seeds: [7]\n" << extra;
    return p.string();
}

std::string readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A numeric CSV file: its header and its columns.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<double>> cols;
    std::size_t rows() const { return cols.empty() ? 0 : cols[0].size(); }
};
Csv readCsv(const fs::path& p) {
    std::ifstream in(p);
    Csv c;
    std::string line;
    std::getline(in, line);
    std::stringstream h(line);
    for (std::string f; std::getline(h, f, ',');) c.header.push_back(f);
    c.cols.resize(c.header.size());
    while (std::getline(in, line)) {
        std::stringstream s(line);
        std::size_t i = 0;
        for (std::string f; std::getline(s, f, ',') && i < c.cols.size(); ++i) c.cols[i].push_back(std::stod(f));
        EXPECT_EQ(i, c.cols.size()) << p << ": a short row";
    }
    return c;
}
void expectUniformTime(const Csv& c, std::size_t col, double h, const char* what) {
    ASSERT_FALSE(c.cols[col].empty()) << what;
    EXPECT_EQ(c.cols[col][0], 0.0) << what;
    for (std::size_t k = 1; k < c.rows(); ++k) ASSERT_NEAR(c.cols[col][k] - c.cols[col][k - 1], h, 1e-9) << what << " row " << k;
}

nlohmann::json readJson(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

}  // namespace

TEST(Orchestrator, RunsEveryPhaseAndWritesTheReport) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_orch_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const Experiment x = loadExperiment(writeExperiment(dir));
    OrchestratorOptions o;  // validation over DDS, services in this process (the default)
    o.runDir = (dir / "run").string();
    o.dds.domainId = 25;
    std::vector<std::string> phases, identificationNotes;
    const auto r = orchestrate(x, o, [&](const std::string& phase, const std::string& detail, double) {
        if (phases.empty() || phases.back() != phase) phases.push_back(phase);
        if (phase == "identification") identificationNotes.push_back(detail);
    });
    EXPECT_EQ(phases,
              (std::vector<std::string>{"services", "identification", "identifier", "controller", "validation", "report"}));

    // Phases 1-3 ran on the services over DDS: the identification record,
    // the identifier's validation record and the training episodes came back
    // over DDS, the controllers were learnt inside the neural stabilizer
    // service and published on model_parameters. The same experiment with
    // every phase in process (direct) gives the same files, byte for byte.
    ASSERT_FALSE(identificationNotes.empty());
    EXPECT_NE(identificationNotes.front().find("over DDS"), std::string::npos) << identificationNotes.front();
    {
        OrchestratorOptions inProcess = o;
        inProcess.mode = OrchestratorOptions::Mode::Direct;
        inProcess.figures = false;
        inProcess.runDir = (dir / "in_process").string();
        orchestrate(x, inProcess, {});
        auto bytes = [](const fs::path& p) {
            std::ifstream in(p);
            return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        };
        for (const char* f : {"identification.csv", "identifier_validation.csv", "n1/controller.json", "n1/controller_training.csv",
                              "n10/controller.json"}) {
            const std::string a = bytes(dir / "run" / "seed_7" / f), b = bytes(dir / "in_process" / "seed_7" / f);
            EXPECT_FALSE(a.empty()) << f;
            EXPECT_EQ(a, b) << f;
        }
        // The identifier was trained by the neural stabilizer service (a
        // training job over DDS), not in this thread.
        EXPECT_EQ(readJson(dir / "run" / "seed_7" / "identifier.json")["training"]["trained_by"].get<std::string>().rfind("orch-ann-", 0),
                  0u);
        // identifier.json records its training wall time, so compare the network.
        EXPECT_EQ(readJson(dir / "run" / "seed_7" / "identifier.json")["network"],
                  readJson(dir / "in_process" / "seed_7" / "identifier.json")["network"]);
    }
    // The phases' files hold what they say: their columns, a (UPSS, speed)
    // row per exchange step of their scenario (t_end / 0.01 s: the state at
    // t_end has no UPSS after it), sane values.
    const fs::path sd = dir / "run" / "seed_7";
    {
        const Csv c = readCsv(sd / "identification.csv");
        EXPECT_EQ(c.header, (std::vector<std::string>{"time_s", "upss_pu", "omega_pu", "pe_pu", "vt_pu"}));
        EXPECT_EQ(c.rows(), 20000u);  // kharrazi2015_identification.yaml: t_end 200 s
        expectUniformTime(c, 0, 0.01, "identification.csv");
        for (double w : c.cols[2]) ASSERT_TRUE(w > 0.95 && w < 1.05) << "omega " << w;
        const auto [lo, hi] = std::minmax_element(c.cols[1].begin(), c.cols[1].end());
        EXPECT_GT(*hi - *lo, 0.05) << "the identification signal excites the plant";
    }
    {
        const Csv c = readCsv(sd / "identifier_validation.csv");
        EXPECT_EQ(c.header, (std::vector<std::string>{"time_s", "omega_pu", "one_step_pu", "free_run_pu", "upss_pu"}));
        EXPECT_EQ(c.rows(), 1500u);  // the first validation scenario, kharrazi2015_a.yaml: t_end 15 s
        expectUniformTime(c, 0, 0.01, "identifier_validation.csv");
        // The one-step prediction follows the plant within 1e-3 pu (a
        // fault swing peaks near 1e-2 pu) from the NARX delays on.
        for (std::size_t k = 5; k < c.rows(); ++k) ASSERT_NEAR(c.cols[2][k], c.cols[1][k], 1e-3) << "row " << k;
    }
    for (const char* v : {"n1", "n10"}) {
        const Csv c = readCsv(sd / v / "controller_training.csv");
        EXPECT_EQ(c.header, (std::vector<std::string>{"episode", "step_time_s", "upss_pu", "predicted_omega_pu", "error_pu",
                                                      "backpropagated_error", "cost"}));
        ASSERT_GT(c.rows(), 100u) << v;
        // One episode on kharrazi2015_training.yaml (12 s): times increase within it, up to 12 s.
        for (std::size_t k = 0; k < c.rows(); ++k) {
            ASSERT_EQ(c.cols[0][k], c.cols[0][0]) << v << " row " << k;
            if (k) {
                ASSERT_GT(c.cols[1][k], c.cols[1][k - 1]) << v << " row " << k;
            }
            ASSERT_LE(std::abs(c.cols[2][k]), 0.1 + 1e-12) << v << " row " << k;  // the experiment's umax (default 0.1)
        }
        EXPECT_LE(c.cols[1].back(), 12.0) << v;
    }
    // Figures: real PNG and SVG files, and the HTML report holds the SVGs inline.
    int figures = 0;
    for (const char* fig : {"speed_kharrazi2015_a", "speed_kharrazi2015_c", "identifier_validation", "identification_signal",
                            "controller_training_n1", "controller_training_n10"}) {
        const std::string png = readBytes(dir / "run" / "figures" / (std::string(fig) + ".png"));
        EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << fig;
        const std::string svg = readBytes(dir / "run" / "figures" / (std::string(fig) + ".svg"));
        EXPECT_NE(svg.find("<svg"), std::string::npos) << fig;
        EXPECT_NE(svg.find("</svg>"), std::string::npos) << fig;
        ++figures;
    }
    {
        const std::string html = readBytes(r.reportHtml), md = readBytes(r.reportMarkdown);
        EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
        std::size_t inlined = 0;
        for (std::size_t p = 0; (p = html.find("<figure><svg", p)) != std::string::npos; ++p) ++inlined;
        EXPECT_EQ(inlined, static_cast<std::size_t>(figures));
        for (const char* h : {"# stabnet report: short", "## Neural identifier", "## Neural controller training",
                              "### kharrazi2015_a", "### kharrazi2015_c", "8 closed-loop runs"})
            EXPECT_NE(md.find(h), std::string::npos) << h;
    }

    // The CPSS strictly beats no PSS on every scenario (ITAE).
    const auto m = readJson(r.metricsJson);
    std::map<std::string, double> itae;
    for (const auto& run : m["runs"])
        if (run["seed"] == 0) itae[run["scenario"].get<std::string>() + "/" + run["stabilizer"].get<std::string>()] =
            run["metrics"]["itae_pus2"].get<double>();
    for (const char* sc : {"kharrazi2015_a", "kharrazi2015_c"})
        EXPECT_LT(itae.at(std::string(sc) + "/cpss"), itae.at(std::string(sc) + "/none")) << sc;

    // The neural runs used the models trained here: the model directory's
    // controller is this run's training result, and its runs name it.
    const fs::path model = dir / "run" / "seed_7" / "n1";
    const auto nc = readJson(model / "controller.json");
    EXPECT_EQ(nc["training"]["seed"], 7);
    EXPECT_EQ(nc["training"]["episodes"].size(), 1u);
    EXPECT_NO_THROW(stabilizers::ann::loadModelDirectory(model.string()));
    int neuralRuns = 0;
    for (const auto& run : m["runs"]) neuralRuns += run["kind"] == "ann";
    EXPECT_EQ(neuralRuns, 4);
    EXPECT_EQ(m["verdicts"].size(), 4u);  // two neural variants x two scenarios

    for (const auto& run : m["runs"]) EXPECT_EQ(run["via"].get<std::string>().rfind("dds-embedded", 0), 0u) << run["via"];

    // A re-run skips the finished phases; its validation runs in-process
    // without DDS (direct) and gives the same traces to the last bit.
    OrchestratorOptions direct = o;
    direct.mode = OrchestratorOptions::Mode::Direct;
    direct.figures = false;
    fs::rename(dir / "run" / "traces", dir / "dds_traces");
    const auto again = orchestrate(x, direct, {});
    EXPECT_EQ(again.phasesSkipped.size(), 4u);  // identification, identifier, two controllers
    const auto m2 = readJson(again.metricsJson);
    ASSERT_EQ(m2["runs"].size(), m["runs"].size());
    for (std::size_t i = 0; i < m["runs"].size(); ++i) {
        EXPECT_EQ(m2["runs"][i]["metrics"], m["runs"][i]["metrics"]) << m["runs"][i]["run"];
        EXPECT_EQ(m2["runs"][i]["supervisor_hand_overs"], m["runs"][i]["supervisor_hand_overs"]);
        EXPECT_EQ(m2["runs"][i]["stabilizer_events"], m["runs"][i]["stabilizer_events"]) << m["runs"][i]["run"];
        const std::string name = m["runs"][i]["run"].get<std::string>() + ".csv";
        std::ifstream a(dir / "dds_traces" / name), b(dir / "run" / "traces" / name);
        const std::string ta((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
        const std::string tb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
        EXPECT_FALSE(ta.empty());
        EXPECT_EQ(ta, tb) << name;
    }

    // A corrupt saved model: a clear error naming the file and the field.
    {
        auto id = readJson(dir / "run" / "seed_7" / "identifier.json");
        id["network"]["weights"].erase(0);
        std::ofstream(dir / "run" / "seed_7" / "identifier.json") << id.dump();
    }
    try {
        orchestrate(x, direct, {});
        ADD_FAILURE() << "a corrupt model was accepted";
    } catch (const stabilizers::ann::ModelFileError& e) {
        EXPECT_NE(std::string(e.what()).find("identifier.json: network.weights"), std::string::npos) << e.what();
    }
    fs::remove_all(dir);
}

// The seeds train at once, one per worker, each on its own worker's services
// (its identifier trained by that worker's neural service); the models are
// those of one seed after the other in this process, byte for byte.
TEST(Orchestrator, SeedsTrainOnEveryWorkerAndGiveTheModelsOfASequentialRun) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_orch_seeds_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    std::string text = readBytes(writeExperiment(dir));
    text.replace(text.find("seeds: [7]"), 10, "seeds: [7, 8]");
    std::ofstream(dir / "short.yaml") << text;
    const Experiment x = loadExperiment((dir / "short.yaml").string());
    OrchestratorOptions o;
    o.runDir = (dir / "parallel").string();
    o.dds.domainId = 26;
    o.jobs = 2;
    o.figures = false;
    orchestrate(x, o, {});
    OrchestratorOptions one = o;
    one.mode = OrchestratorOptions::Mode::Direct;
    one.jobs = 1;
    one.runDir = (dir / "sequential").string();
    orchestrate(x, one, {});
    std::set<std::string> trainedBy;
    for (const char* seed : {"seed_7", "seed_8"}) {
        for (const char* f : {"identification.csv", "identifier_validation.csv", "n1/controller.json", "n10/controller.json"}) {
            const std::string a = readBytes(dir / "parallel" / seed / f), b = readBytes(dir / "sequential" / seed / f);
            EXPECT_FALSE(a.empty()) << seed << "/" << f;
            EXPECT_EQ(a, b) << seed << "/" << f;
        }
        const auto id = readJson(dir / "parallel" / seed / "identifier.json");
        EXPECT_EQ(id["network"], readJson(dir / "sequential" / seed / "identifier.json")["network"]) << seed;
        trainedBy.insert(id["training"]["trained_by"].get<std::string>());
    }
    EXPECT_EQ(trainedBy, (std::set<std::string>{"orch-ann-w0", "orch-ann-w1"}));
    fs::remove_all(dir);
}

namespace {
using test_support::LosingTransport;

struct ValidationWith {
    std::vector<RunRecord> records;
    std::map<std::string, int> starts;
};
ValidationWith validateWith(const fs::path& dir, const std::string& extra, LosingTransport& transport) {
    fs::remove_all(dir);
    const Experiment x = loadExperiment(writeExperiment(dir, extra));
    fs::create_directories(dir / "run" / "traces");
    OrchestratorResult result;
    const PipelineContext ctx{x, transport, dir / "run", {}, result};
    const std::vector<SeedArtifacts> noSeeds;  // the none and cpss entries only
    ValidationPhase phase(ctx, noSeeds);
    phase.run();
    return {phase.records(), transport.starts()};
}
}  // namespace

// A validation run whose service is lost is started again from scratch, up
// to validation.run_attempts starts: its record says why, and its trace is
// the whole run, nothing of the lost start in it; with run_attempts 1 the
// loss fails the validation.
TEST(Validation, ARunWhoseServiceIsLostRunsAgainUpToRunAttemptsAndItsTraceIsWhole) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_requeue_" + std::to_string(::getpid()));
    LosingTransport lossy("kharrazi2015_a__cpss", 2);
    const ValidationWith v = validateWith(dir, "", lossy);
    EXPECT_EQ(v.starts.at("kharrazi2015_a__cpss"), 3);
    const RunRecord* lost = nullptr;
    for (const auto& r : v.records)
        if (r.name == "kharrazi2015_a__cpss") lost = &r;
        else EXPECT_TRUE(r.requeued.empty()) << r.name;
    ASSERT_NE(lost, nullptr);
    EXPECT_EQ(lost->outcome, "stable");
    ASSERT_EQ(lost->requeued.size(), 2u);
    EXPECT_NE(lost->requeued[0].find("lost at step 299"), std::string::npos) << lost->requeued[0];
    // The same trace as a run that lost nothing.
    LosingTransport none("no run has this name", 0);
    const fs::path clean = fs::temp_directory_path() / ("stabnet_requeue_clean_" + std::to_string(::getpid()));
    const ValidationWith c = validateWith(clean, "", none);
    for (const auto& r : c.records)
        if (r.name == lost->name) {
            EXPECT_EQ(r.metrics.itae, lost->metrics.itae);  // the metrics too are of the whole run alone
            EXPECT_EQ(r.metrics.peakAbsDwPu, lost->metrics.peakAbsDwPu);
        }
    const std::string want = readBytes(clean / "run" / "traces" / "kharrazi2015_a__cpss.csv");
    EXPECT_FALSE(want.empty());
    EXPECT_EQ(readBytes(dir / "run" / "traces" / "kharrazi2015_a__cpss.csv"), want);

    // Three losses are one too many for the default 3 starts, and one for run_attempts 1.
    LosingTransport lossier("kharrazi2015_a__cpss", 3);
    EXPECT_THROW(validateWith(dir, "", lossier), services::ServiceLost);
    LosingTransport once("kharrazi2015_a__cpss", 1);
    std::string text = readBytes(writeExperiment(dir));
    text.replace(text.find("validation:\n"), 12, "validation:\n  run_attempts: 1\n");
    std::ofstream(dir / "short.yaml") << text;
    {
        const Experiment x = loadExperiment((dir / "short.yaml").string());
        OrchestratorResult result;
        const PipelineContext ctx{x, once, dir / "run", {}, result};
        const std::vector<SeedArtifacts> noSeeds;
        ValidationPhase phase(ctx, noSeeds);
        EXPECT_THROW(phase.run(), services::ServiceLost);
        EXPECT_EQ(once.starts("kharrazi2015_a__cpss"), 1);
    }
    fs::remove_all(dir);
    fs::remove_all(clean);
}

// An aborted validation run (the co-simulation failed: it is no result) is
// started again like a lost one: the kept record is the whole run's, its
// `requeued` says why; aborted at every start, it is kept as aborted.
TEST(Validation, AnAbortedRunRunsAgainAndItsTraceIsWhole) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_abort_" + std::to_string(::getpid()));
    LosingTransport aborting("kharrazi2015_a__cpss", 1, true);
    const ValidationWith v = validateWith(dir, "", aborting);
    EXPECT_EQ(v.starts.at("kharrazi2015_a__cpss"), 2);
    LosingTransport none("no run has this name", 0);
    const fs::path clean = fs::temp_directory_path() / ("stabnet_abort_clean_" + std::to_string(::getpid()));
    validateWith(clean, "", none);
    bool found = false;
    for (const auto& r : v.records)
        if (r.name == "kharrazi2015_a__cpss") {
            found = true;
            EXPECT_EQ(r.outcome, "stable");
            ASSERT_EQ(r.requeued.size(), 1u);
            EXPECT_EQ(r.requeued[0], "run aborted (stabilizer silent for 10 s at step 299)");
        }
    EXPECT_TRUE(found);
    const std::string want = readBytes(clean / "run" / "traces" / "kharrazi2015_a__cpss.csv");
    EXPECT_FALSE(want.empty());
    EXPECT_EQ(readBytes(dir / "run" / "traces" / "kharrazi2015_a__cpss.csv"), want);

    LosingTransport always("kharrazi2015_a__cpss", 3, true);
    const ValidationWith a = validateWith(dir, "", always);
    for (const auto& r : a.records)
        if (r.name == "kharrazi2015_a__cpss") {
            EXPECT_EQ(r.outcome, "aborted");
            EXPECT_EQ(r.requeued.size(), 2u);
        }
    fs::remove_all(dir);
    fs::remove_all(clean);
}

// The identification run (200 s, the longest run of an experiment) is
// started again, like a validation run, when its stabilizer is lost or it
// aborts: the record kept is the whole run's, byte for byte the record of a
// run that lost nothing, and the progress says why each start did not count;
// with one start too few the loss or the abort fails the phase.
TEST(Identification, ARunThatIsLostOrAbortsRunsAgainAndItsRecordIsWhole) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_ident_again_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const Experiment x = loadExperiment(writeExperiment(dir));
    auto identify = [&](Transport& transport, const std::string& sub, std::vector<std::string>* told) {
        fs::create_directories(dir / sub);
        OrchestratorResult result;
        const PipelineContext ctx{x, transport, dir / sub,
                                  [told](const std::string& phase, const std::string& detail, double) {
                                      if (told && detail.find("run again") != std::string::npos) told->push_back(phase + ": " + detail);
                                  },
                                  result};
        SeedArtifacts seed;
        seed.seed = 7;
        seed.dir = (dir / sub).string();
        IdentificationPhase phase(ctx, seed);
        phase.run();
        return readBytes(seed.identificationCsv);
    };
    LosingTransport clean("no run has this name", 0);
    const std::string want = identify(clean, "clean", nullptr);
    ASSERT_GT(want.size(), 100000u);
    for (const bool abort : {false, true}) {
        LosingTransport cut("identification-seed7", 2, abort);  // the default run_attempts: 3 starts
        std::vector<std::string> told;
        EXPECT_EQ(identify(cut, abort ? "aborted" : "lost", &told), want) << (abort ? "aborted" : "lost");
        EXPECT_EQ(cut.starts("identification-seed7"), 3);
        ASSERT_EQ(told.size(), 2u);
        EXPECT_NE(told[0].find(abort ? "run aborted (stabilizer silent for 10 s at step 299)" : "lost at step 299"), std::string::npos)
            << told[0];
        EXPECT_NE(told[1].find("attempt 3 of 3"), std::string::npos) << told[1];
        LosingTransport worse("identification-seed7", 3, abort);
        if (abort) {
            try {
                identify(worse, "worse", nullptr);
                ADD_FAILURE() << "an identification run aborted at every start was taken";
            } catch (const services::ServiceLost&) {
                ADD_FAILURE() << "an abort reported as a lost service";
            } catch (const std::runtime_error& e) {
                EXPECT_NE(std::string(e.what()).find("the identification run aborted"), std::string::npos) << e.what();
            }
        } else {
            EXPECT_THROW(identify(worse, "worse", nullptr), services::ServiceLost);
        }
    }
    fs::remove_all(dir);
}

// A training episode of the 1-step controller that aborted or lost its
// service learnt on half a run: it is run again from the weights it started
// from (controller.training run_attempts), and the controller at the end is,
// weight for weight, the one of a training that lost nothing; the episode's
// record says why. With one start, the abort is kept and the loss thrown.
TEST(ControllerTraining, AnEpisodeThatAbortsOrIsLostRunsAgainFromItsStartingWeights) {
    namespace ann = stabilizers::ann;
    ann::NarxIdentifier identifier(ann::NarxStructure{}, 0.01, ann::MinMax{0.99, 1.01}, ann::MinMax{-0.1, 0.1});
    identifier.network().initialise(3);
    const StabilizerEntry none{"none", "none", std::nullopt, "", {}};
    ControllerTrainingPlan plan;
    plan.disturbances.push_back(composeScenario(kScenarios + "kharrazi2015_training.yaml", SweepPoint{}, "train", &none));
    plan.episodes = 2;
    plan.seed = 5;
    plan.name = "again";
    plan.runAttempts = 3;
    std::vector<std::string> told;
    plan.onRequeue = [&](const std::string& why, int attempt) { told.push_back(why + " (attempt " + std::to_string(attempt) + ")"); };
    test_support::LosingTransport clean("no run has this name", 0);
    std::vector<EpisodeResult> cleanEpisodes;
    const ann::NeuralController want = trainController(clean, identifier, plan, cleanEpisodes);
    ASSERT_EQ(cleanEpisodes.size(), 2u);
    for (const bool abort : {true, false}) {
        told.clear();
        test_support::LosingTransport cut("again-2", 2, abort, 300, 1, true);  // the second episode's first two starts
        std::vector<EpisodeResult> episodes;
        const ann::NeuralController got = trainController(cut, identifier, plan, episodes);
        EXPECT_EQ(got.network().weights(), want.network().weights()) << (abort ? "aborted" : "lost");
        ASSERT_EQ(episodes.size(), 2u);
        EXPECT_TRUE(episodes[0].requeued.empty());
        ASSERT_EQ(episodes[1].requeued.size(), 2u);
        EXPECT_EQ(episodes[1].requeued[0],
                  abort ? "run aborted (stabilizer silent for 10 s at step 299)" : "stabilizer lost-1 lost at step 299");
        EXPECT_EQ(episodes[1].outcome, cleanEpisodes[1].outcome);
        EXPECT_EQ(episodes[1].itae, cleanEpisodes[1].itae);  // of the whole episode alone
        EXPECT_EQ(told.size(), 2u);
        EXPECT_EQ(cut.starts("train-5-again-2"), 1);  // a name per attempt: no late sample of one is taken for another's
        EXPECT_EQ(cut.starts("train-5-again-2-a3"), 1);
    }
    plan.runAttempts = 1;
    test_support::LosingTransport abortOnce("again-1", 1, true);
    std::vector<EpisodeResult> kept;
    trainController(abortOnce, identifier, plan, kept);
    ASSERT_FALSE(kept.empty());
    EXPECT_EQ(kept[0].outcome, "aborted");
    test_support::LosingTransport loseOnce("again-1", 1, false);
    std::vector<EpisodeResult> lost;
    EXPECT_THROW(trainController(loseOnce, identifier, plan, lost), services::ServiceLost);
}

TEST(Experiment, AnUnknownStabilizerKindFailsFastListingWhatIsAvailable) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_exp_" + std::to_string(::getpid()));
    const std::string f = writeExperiment(dir, "", "    - {name: fuzzy, kind: fuzzy_logic}\n");
    try {
        loadExperiment(f);
        ADD_FAILURE();
    } catch (const config::ScenarioError& e) {
        const std::string w = e.what();
        EXPECT_NE(w.find("short.yaml:"), std::string::npos) << w;
        EXPECT_NE(w.find("validation.stabilizers[5].kind"), std::string::npos) << w;
        EXPECT_NE(w.find("available: none, cpss, pss1a, pss2b, ieeest, ann"), std::string::npos) << w;
    }
    fs::remove_all(dir);
}

TEST(Experiment, ASweepPathThatDoesNotExistFailsBeforeAnyRun) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_exp2_" + std::to_string(::getpid()));
    const std::string f = writeExperiment(dir, "sweep:\n  grid: {exciter.KB: [100, 200]}\n");
    try {
        loadExperiment(f);
        ADD_FAILURE();
    } catch (const config::ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("exciter.KB"), std::string::npos) << e.what();
    }
    // A grid over real keys makes the Cartesian product of points.
    const auto x = loadExperiment(writeExperiment(dir, "sweep:\n  grid: {operating_point.P: [0.7, 0.9], exciter.KA: [100, 200]}\n"));
    EXPECT_EQ(x.points.size(), 4u);
    const auto sc = composeScenario(x.validationScenarios[0], x.points[0], "probe");
    EXPECT_DOUBLE_EQ(sc.operatingPoint.pPu, 0.7);
    fs::remove_all(dir);
}

TEST(Orchestrator, ASweepGivesATablePerPointASummaryAndAHeatMap) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_sweep_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const Experiment x = loadExperiment(writeExperiment(dir, "sweep:\n  points:\n    - {label: light, set: {operating_point.P: 0.7}}\n"
                                                             "    - {label: nominal}\n"));
    OrchestratorOptions o;
    o.runDir = (dir / "run").string();
    o.mode = OrchestratorOptions::Mode::Direct;
    const auto r = orchestrate(x, o, {});
    EXPECT_EQ(r.runs, 2 * 2 * 4);
    std::ifstream md(r.reportMarkdown);
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("Closed-loop validation: operating point light"), std::string::npos);
    EXPECT_NE(text.find("Closed-loop validation: operating point nominal"), std::string::npos);
    EXPECT_NE(text.find("Summary across operating points"), std::string::npos);
    EXPECT_GT(fs::file_size(dir / "run" / "figures" / "sweep_itae.png"), 1000u);
    // Every run of the light-load point is in the metrics.
    const auto m = readJson(r.metricsJson);
    int light = 0;
    for (const auto& run : m["runs"]) light += run["point"] == "light";
    EXPECT_EQ(light, 8);
    fs::remove_all(dir);
}

namespace {

// A smaller experiment for the re-run test: one variant, one validation scenario.
std::string writeSmallExperiment(const fs::path& dir, int identifierEpochs) {
    fs::create_directories(dir);
    const fs::path p = dir / "small.yaml";
    std::ofstream(p) << "experiment: small\n"
                        "description: re-run test\n"
                        "identification: {scenario: " << kScenarios << "kharrazi2015_identification.yaml}\n"
                        "identifier: {max_epochs: " << identifierEpochs << "}\n"
                        "controller:\n  training: [" << kScenarios << "kharrazi2015_training.yaml]\n  episodes: 1\n"
                        "  variants:\n    - {name: n1, horizon: 1}\n"
                        "validation:\n  scenarios: [" << kScenarios << "kharrazi2015_a.yaml]\n"
                        "  stabilizers:\n    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}\n"
                        "    - {name: n1, kind: ann, variant: n1}\n"
                        "seeds: [7]\n";
    return p.string();
}

// Which phases did work in a run (their progress lines say so) and which
// were skipped.
struct PhaseLog {
    std::set<std::string> worked;
    std::vector<std::string> skipped;
};
PhaseLog runLogged(const Experiment& x, const OrchestratorOptions& o) {
    PhaseLog log;
    const auto r = orchestrate(x, o, [&](const std::string& phase, const std::string& detail, double) {
        if (detail.find("earlier run") == std::string::npos) log.worked.insert(phase);
    });
    log.skipped = r.phasesSkipped;
    return log;
}

}  // namespace

TEST(Orchestrator, ASettingChangeReRunsItsPhaseAndTheOnesAfterIt) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_rerun_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    OrchestratorOptions o;
    o.runDir = (dir / "run").string();
    o.mode = OrchestratorOptions::Mode::Direct;
    o.figures = false;
    const fs::path seedDir = dir / "run" / "seed_7";

    const PhaseLog first = runLogged(loadExperiment(writeSmallExperiment(dir, 5)), o);
    EXPECT_TRUE(first.skipped.empty());
    // (The identifier's progress lines come every 10 epochs: its file tells.)
    for (const char* phase : {"identification", "controller", "validation"}) EXPECT_EQ(first.worked.count(phase), 1u) << phase;
    const std::string identifierBefore = readJson(seedDir / "identifier.json")["network"].dump();
    // Fewer epochs than LM needs to stop on its own (16 here): it stops at the limit.
    EXPECT_EQ(readJson(seedDir / "identifier.json")["training"]["epochs"].get<int>(), 5);

    // identifier.max_epochs is in the identifier's marker: identification is
    // skipped, the identifier and the controller trained on it run again.
    const PhaseLog second = runLogged(loadExperiment(writeSmallExperiment(dir, 8)), o);
    EXPECT_EQ(second.skipped, (std::vector<std::string>{"identification seed 7"}));
    EXPECT_EQ(second.worked.count("identification"), 0u);
    EXPECT_EQ(second.worked.count("controller"), 1u);
    // The identifier on disk is the new training's: more epochs, other weights.
    EXPECT_EQ(readJson(seedDir / "identifier.json")["training"]["epochs"].get<int>(), 8);
    EXPECT_TRUE(readJson(seedDir / "identifier.json")["network"].dump() != identifierBefore);

    // The same settings again: every training phase is skipped.
    const PhaseLog third = runLogged(loadExperiment(writeSmallExperiment(dir, 8)), o);
    EXPECT_EQ(third.skipped,
              (std::vector<std::string>{"identification seed 7", "identifier seed 7", "controller n1 seed 7"}));
    fs::remove_all(dir);
}

// validation.overlays: read and checked when the experiment loads, so a bad
// record fails before any run, naming the record's file, line and column.
TEST(Experiment, AnOverlayRecordIsCheckedWhenTheExperimentLoads) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_exp_overlay_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "pf_a.csv") << "b:tnow;s:speed\n0;1\n0.01;1.0001\n";
    const std::string ok = "  overlays:\n    - {scenario: kharrazi2015_a, stabilizer: cpss, file: pf_a.csv, label: PowerFactory}\n";
    const Experiment x = loadExperiment(writeExperiment(dir, "", ok));
    ASSERT_EQ(x.overlays.size(), 1u);
    EXPECT_EQ(x.overlays[0].file, (dir / "pf_a.csv").string());  // beside the experiment file
    EXPECT_EQ(x.overlays[0].point, "nominal");                    // the first point's
    EXPECT_EQ(x.overlays[0].label, "PowerFactory");
    auto overlayError = [&](const std::string& overlays) {
        try {
            loadExperiment(writeExperiment(dir, "", overlays));
        } catch (const config::ScenarioError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    std::ofstream(dir / "pf_bad.csv") << "b:tnow;s:speed\n0;1\n0.01;x\n";
    const std::string bad = overlayError("  overlays:\n    - {scenario: kharrazi2015_a, stabilizer: cpss, file: pf_bad.csv}\n");
    EXPECT_NE(bad.find("validation.overlays[1].file"), std::string::npos) << bad;
    EXPECT_NE(bad.find((dir / "pf_bad.csv").string() + ":3:2: column 's:speed': 'x' is not a number"), std::string::npos) << bad;
    const std::string missing = overlayError("  overlays:\n    - {scenario: kharrazi2015_a, stabilizer: cpss, file: nowhere.csv}\n");
    EXPECT_NE(missing.find("validation.overlays[1].file: no such file"), std::string::npos) << missing;
    const std::string scenario = overlayError("  overlays:\n    - {scenario: kharrazi2015_b, stabilizer: cpss, file: pf_a.csv}\n");
    EXPECT_NE(scenario.find("'kharrazi2015_b' is not a validation scenario (kharrazi2015_a, kharrazi2015_c)"), std::string::npos)
        << scenario;
    const std::string entry = overlayError("  overlays:\n    - {scenario: kharrazi2015_a, stabilizer: pss2b, file: pf_a.csv}\n");
    EXPECT_NE(entry.find("validation.overlays[1].stabilizer: no entry named 'pss2b'"), std::string::npos) << entry;
    const std::string point =
        overlayError("  overlays:\n    - {scenario: kharrazi2015_a, stabilizer: cpss, file: pf_a.csv, point: heavy}\n");
    EXPECT_NE(point.find("validation.overlays[1].point: no operating point labelled 'heavy' (nominal)"), std::string::npos)
        << point;
    fs::remove_all(dir);
}
