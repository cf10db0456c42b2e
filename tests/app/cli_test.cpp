// The command line (app/), end to end: its printed and written values
// checked against independent figures, not only their presence.
//   - `stabnet modal --json`: the electromechanical mode against the ringdown
//     of a simulated small disturbance (matrix pencil);
//   - a bad scenario: the exit code and a message naming file, line, field and why;
//   - COMTRADE: `simulate --comtrade` and `export-comtrade` write files the
//     checking reader accepts, with the trace's samples and the line frequency asked for;
//   - the shipped experiment (`stabnet run`, ctest cli_run_default_experiment
//     writes it; these tests read it): outcomes, metrics recomputed from the
//     traces, and report.md against metrics.json.
// The ctest entries run these tests by name (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <sys/wait.h>

#include "analysis/ringdown.h"
#include "formats/comtrade.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kSource = STABNET_SOURCE_DIR;

struct Ran {
    int exitCode = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs stabnet with these arguments (already quoted), capturing both streams.
Ran runStabnet(const std::string& args, const fs::path& work) {
    fs::create_directories(work);
    const fs::path out = work / "stdout", err = work / "stderr";
    const std::string cmd = std::string("'") + STABNET_EXE + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Ran r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

fs::path workDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("stabnet_cli_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    return d;
}

// A trace CSV (plant/trace_csv.h) as columns by name.
std::map<std::string, std::vector<double>> readTrace(const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    {
        std::stringstream s(line);
        for (std::string c; std::getline(s, c, ',');) names.push_back(c);
    }
    std::map<std::string, std::vector<double>> cols;
    while (std::getline(in, line)) {
        std::stringstream s(line);
        std::size_t i = 0;
        for (std::string c; std::getline(s, c, ',') && i < names.size(); ++i) cols[names[i]].push_back(std::stod(c));
    }
    return cols;
}

}  // namespace

// ---------------------------------------------------------------- bound

// stabnet bound: its reference is the scenario's CPSS run sampled at the
// exchange step (the trajectory `stabnet run --mode direct` gives), and the
// optimised correction lowers the ITAE it reports, which is the ITAE of the
// trajectory it writes.
TEST(Cli, BoundStartsFromTheCpssRunAndLowersTheItaeOfTheTrajectoryItWrites) {
    const fs::path work = workDir("bound");
    const std::string scenario = kSource + "/scenarios/cosim_cpss_a.yaml";
    const Ran b = runStabnet("bound '" + scenario + "' --block 1 --iterations 3 --out '" + (work / "bound").string() + "'", work);
    ASSERT_EQ(b.exitCode, 0) << b.err;
    const Ran r = runStabnet("run '" + scenario + "' --mode direct --out '" + (work / "run").string() + "'", work / "r");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto bound = readTrace(work / "bound" / "cosim_cpss_a_bound.csv");
    auto direct = readTrace(work / "run" / "cosim_cpss_a.csv");
    ASSERT_EQ(bound["time_s"].size(), direct["time_s"].size());
    for (std::size_t k = 0; k < direct["time_s"].size(); ++k) {
        ASSERT_EQ(bound["dw_reference_pu"][k], direct["dw_pu"][k]) << "row " << k;
        ASSERT_EQ(bound["upss_reference_pu"][k], direct["upss_pu"][k]) << "row " << k;
    }
    std::ifstream jf(work / "bound" / "cosim_cpss_a_bound.json");
    const auto j = nlohmann::json::parse(jf);
    const double reference = j["reference"]["itae"], optimised = j["optimised"]["itae"];
    EXPECT_LT(optimised, reference);
    EXPECT_GE(j["iterations"].get<int>(), 1);
    // The ITAE of the written trajectory, from t0 = the first disturbance (0.2 s).
    const auto& t = bound["time_s"];
    const auto& dw = bound["dw_optimised_pu"];
    double itae = 0.0;
    for (std::size_t k = 0; k + 1 < t.size(); ++k)
        if (t[k] >= 0.2 - 1e-9) itae += (t[k] - 0.2) * std::abs(dw[k]) * (t[k + 1] - t[k]);
    EXPECT_NEAR(itae, optimised, 1e-12 + 1e-9 * optimised);
    for (double u : bound["upss_optimised_pu"]) ASSERT_LE(std::abs(u), 0.1 + 1e-15);
    fs::remove_all(work);
}

// ---------------------------------------------------------------- modal

TEST(Cli, ModalJsonElectromechanicalModeAgreesWithASimulatedRingdown) {
    const fs::path work = workDir("modal");
    const std::string scenario = kSource + "/scenarios/kundur_ex12_4.yaml";
    const Ran modal = runStabnet("modal '" + scenario + "' --json", work / "modal");
    ASSERT_EQ(modal.exitCode, 0) << modal.err;
    const json m = json::parse(modal.out);
    EXPECT_EQ(m["scenario"], "kundur_ex12_4");
    // The electromechanical mode: the one in which the speed participates most.
    const json* em = nullptr;
    for (const auto& mode : m["modes"])
        if (!em || mode["participation"]["dw"].get<double>() > (*em)["participation"]["dw"].get<double>()) em = &mode;
    ASSERT_NE(em, nullptr);
    const double re = (*em)["re"], im = (*em)["im"], f = (*em)["frequency_Hz"], zeta = (*em)["damping_ratio"];
    // The printed figures agree with each other: f = im / 2 pi, zeta = -re / |lambda|.
    EXPECT_NEAR(f, im / (2.0 * M_PI), 1e-12);
    EXPECT_NEAR(zeta, -re / std::hypot(re, im), 1e-12);
    // A rotor mode of a large machine on a 0.65 pu line lies between 0.5 and 2 Hz (Kundur sec. 12.1).
    EXPECT_GT(f, 0.5);
    EXPECT_LT(f, 2.0);

    // The ringdown of a small disturbance from the same operating point:
    // the scenario with its Pm step made a 0.1 s pulse, so that dw rings
    // down around the point that was linearised (a step would move it).
    // From the pulse's end, dw is a free response, a sum of the system's
    // modes; its matrix-pencil fit must hold the modal mode within 1 % in
    // frequency and damping ratio (docs/MODELS.md's bound). With KA = 200
    // the rotor mode is unstable (Kundur's point in Ex. 12.4): it grows, but
    // stays small over the 10 s.
    std::string text = slurp(scenario);
    const std::string step = "  - {t: 1.0, type: pm_step, dP: 0.01}";
    ASSERT_NE(text.find(step), std::string::npos);
    text.replace(text.find(step), step.size(), "  - {t: 1.0, type: pm_step, dP: 0.01}\n  - {t: 1.1, type: pm_step, dP: -0.01}");
    fs::create_directories(work / "sim");
    std::ofstream(work / "pulse.yaml") << text;
    const Ran sim = runStabnet("simulate '" + (work / "pulse.yaml").string() + "' --out '" + (work / "sim").string() + "'", work / "sim");
    ASSERT_EQ(sim.exitCode, 0) << sim.err;
    const auto trace = readTrace(work / "sim" / "kundur_ex12_4.csv");
    std::vector<double> ringdown;
    for (std::size_t k = 0; k < trace.at("time_s").size(); ++k)
        if (trace.at("time_s")[k] >= 1.1 + 1e-9) ringdown.push_back(trace.at("dw_pu")[k]);
    ASSERT_EQ(ringdown.size(), 890u);  // 1.11 .. 10 s every 10 ms
    const auto fit = stabnet::analysis::matrixPencil(ringdown, 0.01, 12, 1e-9);
    EXPECT_LT(fit.relativeError, 0.01);  // the fit describes the response (a bad fit would make the comparison moot)
    const std::complex<double> lambda(re, im);
    const stabnet::analysis::FittedMode* best = nullptr;
    for (const auto& fm : fit.modes)
        if (fm.frequencyHz > 0.1 && (!best || std::abs(fm.lambda - lambda) < std::abs(best->lambda - lambda))) best = &fm;
    ASSERT_NE(best, nullptr);
    EXPECT_NEAR(best->frequencyHz / f, 1.0, 0.01);
    EXPECT_NEAR(best->dampingRatio / zeta, 1.0, 0.01) << "fitted " << best->dampingRatio << ", modal " << zeta;
    fs::remove_all(work);
}

// ---------------------------------------------------------- bad scenario

TEST(Cli, AnUnknownKeyFailsWithExitCode1NamingFileLineFieldAndWhy) {
    const fs::path work = workDir("bad");
    const std::string file = kSource + "/tests/plant/data/unknown_key.yaml";
    const Ran r = runStabnet("simulate '" + file + "' --out '" + work.string() + "'", work);
    EXPECT_EQ(r.exitCode, 1);  // app/main.cpp: any error is exit code 1 with "error: " on stderr
    // The file's line 17, column 3 holds `Hh: 3` under `machine:` (by reading the file).
    EXPECT_TRUE(std::regex_search(r.err, std::regex("^error: .*unknown_key\\.yaml:17:3: machine\\.Hh: unknown key")))
        << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(work / "kundur_ex12_3.csv"));  // nothing was simulated
    fs::remove_all(work);
}

TEST(Cli, AnOutOfRangeValueFailsNamingFileLineFieldAndTheRule) {
    const fs::path work = workDir("range");
    fs::create_directories(work);
    // Kundur Ex. 12.4 with H = -3.5 on its line 15.
    std::string text = slurp(kSource + "/scenarios/kundur_ex12_4.yaml");
    const std::string from = "  H: 3.5 ";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "  H: -3.5");
    std::ofstream(work / "negative_h.yaml") << text;
    const Ran r = runStabnet("simulate '" + (work / "negative_h.yaml").string() + "' --out '" + work.string() + "'", work / "run");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(std::regex_search(r.err, std::regex("^error: .*negative_h\\.yaml:15:[0-9]+: machine\\.H: must be > 0, got -3\\.5")))
        << r.err;
    fs::remove_all(work);
}

// ------------------------------------------------- the shipped experiment

namespace {

// Where ctest cli_run_default_experiment wrote it (passed by the ctest entry).
fs::path defaultExperimentDir() {
    const char* d = std::getenv("STABNET_DEFAULT_EXPERIMENT_DIR");
    return d ? fs::path(d) : fs::path();
}

}  // namespace

TEST(Cli, DefaultExperimentRunsHaveOutcomesAndMetricsThatTheirTracesConfirm) {
    const fs::path dir = defaultExperimentDir();
    if (dir.empty()) GTEST_SKIP() << "run by ctest cli_default_experiment_values after cli_run_default_experiment";
    const json m = json::parse(slurp(dir / "metrics.json"));
    EXPECT_EQ(m["experiment"], "kharrazi2015");
    // scenarios/kharrazi2015.yaml: (3 study + 5 held-out scenarios) x (none + CPSS + tuned CPSS + PSS2B + 2 neural
    // variants x 3 seeds) = 80 runs.
    ASSERT_EQ(m["runs"].size(), 80u);
    std::map<std::string, int> byRole;
    for (const auto& run : m["runs"]) {
        const std::string sc = run["scenario"];
        EXPECT_EQ(run["role"], sc.rfind("kharrazi2015_heldout_", 0) == 0 ? "held_out" : "study") << run["run"];
        ++byRole[run["role"]];
    }
    EXPECT_EQ(byRole["study"], 30);
    EXPECT_EQ(byRole["held_out"], 50);
    std::map<std::string, int> cpssStable;
    for (const auto& run : m["runs"]) {
        const std::string name = run["run"];
        const std::string outcome = run["outcome"];
        EXPECT_TRUE(outcome == "stable" || outcome == "pole_slip") << name << ": " << outcome << " " << run["reason"];
        // The study (and the scenarios' own notes): with Xf = 0.5 pu the CPSS
        // keeps synchronism on all three disturbances.
        if (run["stabilizer"] == "cpss") cpssStable[run["scenario"]] += outcome == "stable";
        const json& mt = run["metrics"];
        for (const char* k : {"peak_abs_dw_pu", "itae_pus2", "ise_pu2s", "iae_pus", "control_effort_pu2s", "max_abs_upss_pu"}) {
            ASSERT_TRUE(mt[k].is_number()) << name << " " << k;
            EXPECT_TRUE(std::isfinite(mt[k].get<double>()) && mt[k].get<double>() >= 0.0) << name << " " << k;
        }
        // Recomputed from the trace it names: peak |dw| exactly (17 digits in
        // the CSV), ITAE by the trapezoidal rule from the first disturbance
        // (0.2 s in every scenario, held-out ones included) within 1 % on stable runs (the program
        // uses rectangles).
        const auto trace = readTrace(run["trace_csv"].get<std::string>());
        const auto& t = trace.at("time_s");
        const auto& dw = trace.at("dw_pu");
        ASSERT_GT(t.size(), 2u) << name;  // a pole slip may end a run within the first second
        double peak = 0.0, itae = 0.0, maxU = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k) {
            peak = std::max(peak, std::abs(dw[k]));
            maxU = std::max(maxU, std::abs(trace.at("upss_pu")[k]));
            if (k > 0 && t[k - 1] >= 0.2 - 1e-9) {
                itae += 0.5 * ((t[k - 1] - 0.2) * std::abs(dw[k - 1]) + (t[k] - 0.2) * std::abs(dw[k])) * (t[k] - t[k - 1]);
            }
        }
        EXPECT_EQ(mt["peak_abs_dw_pu"].get<double>(), peak) << name;
        // A pole slip ends off the sample grid at a large |dw|, where the two
        // rules differ over the last interval: 5 % there.
        EXPECT_NEAR(mt["itae_pus2"].get<double>() / itae, 1.0, outcome == "stable" ? 0.01 : 0.05) << name;
        EXPECT_EQ(mt["max_abs_upss_pu"].get<double>(), maxU) << name;
        if (run["kind"] == "none") {
            EXPECT_EQ(maxU, 0.0) << name;
        } else {
            EXPECT_GT(maxU, 0.0) << name;
        }
    }
    // The held-out cases were chosen so that the sampled CPSS keeps it there too.
    for (const char* sc : {"kharrazi2015_a", "kharrazi2015_b", "kharrazi2015_c", "kharrazi2015_heldout_trip", "kharrazi2015_heldout_p07",
                           "kharrazi2015_heldout_p10", "kharrazi2015_heldout_weak", "kharrazi2015_heldout_vref"})
        EXPECT_EQ(cpssStable[sc], 1) << sc;
}

TEST(Cli, DefaultExperimentReportSaysWhatMetricsJsonHolds) {
    const fs::path dir = defaultExperimentDir();
    if (dir.empty()) GTEST_SKIP() << "run by ctest cli_default_experiment_values after cli_run_default_experiment";
    const json m = json::parse(slurp(dir / "metrics.json"));
    const std::string md = slurp(dir / "report.md");
    EXPECT_NE(md.find(std::to_string(m["runs"].size()) + " closed-loop runs"), std::string::npos);
    // Two neural variants on eight scenarios (three study, five held out): 16 verdicts, each sentence in the report.
    ASSERT_EQ(m["verdicts"].size(), 16u);
    for (const auto& v : m["verdicts"]) {
        const std::string sentence = "**Verdict, " + v["neural"].get<std::string>() + " vs " + v["cpss"].get<std::string>() +
                                     "**: does the neural PSS settle faster? " + v["text"].get<std::string>() + ".";
        EXPECT_NE(md.find(sentence), std::string::npos) << sentence;
        // "yes" exactly when settles_faster.
        EXPECT_EQ(v["text"].get<std::string>().rfind("yes", 0) == 0, v["settles_faster"].get<bool>()) << v["text"];
    }
    // Each table row's outcome is the run's: the CPSS row of each scenario
    // says "stable" when its run in metrics.json did.
    for (const auto& run : m["runs"])
        if (run["stabilizer"] == "cpss" || run["stabilizer"] == "none") {
            const std::string section = "### " + run["scenario"].get<std::string>() + "\n";
            const auto at = md.find(section);
            ASSERT_NE(at, std::string::npos) << section;
            const std::string row = "| " + run["stabilizer"].get<std::string>() + " | " + run["outcome"].get<std::string>() + " |";
            EXPECT_NE(md.find(row, at), std::string::npos) << row;
            EXPECT_LT(md.find(row, at), md.find("\n### ", at + section.size())) << row << " is not in its scenario's table";
        }
}

// `stabnet modal SCENARIO --stabilizer MODEL_DIR`: the trained neural PSS
// of the default experiment, linearised at rest, closes the loop at its own
// sample time; its electromechanical mode is the one the report's damping
// table holds for that model at the same operating point.
TEST(Cli, DefaultExperimentNeuralModalIsTheReportsDampingCell) {
    const fs::path dir = defaultExperimentDir();
    if (dir.empty()) GTEST_SKIP() << "run by ctest cli_default_experiment_values after cli_run_default_experiment";
    const json m = json::parse(slurp(dir / "metrics.json"));
    const fs::path model = dir / "seed_1" / "neural_horizon";
    ASSERT_TRUE(fs::exists(model / "controller.json"));
    const fs::path work = workDir("neural_modal");
    // cosim_cpss_a.yaml: the study plant at P = 0.9 pu with pss: none.
    const Ran r = runStabnet("modal '" + std::string(STABNET_SOURCE_DIR) + "/scenarios/cosim_cpss_a.yaml' --stabilizer '" +
                                 model.string() + "' --json",
                             work);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    const json controller = json::parse(slurp(model / "controller.json"));
    EXPECT_EQ(j["sample_time_s"], controller["controller"]["sample_time_s"]);
    // Its delays, and the washout on its speed input when it has one.
    const int washoutStates = controller["controller"].contains("speed_washout_s") ? 1 : 0;
    EXPECT_EQ(j["stabilizer_states"], controller["controller"]["speed_delays"].get<int>() +
                                          controller["controller"]["output_delays"].get<int>() + washoutStates);
    double zeta = std::nan("");
    for (const auto& mode : j["modes"])
        if (mode["electromechanical"].get<bool>()) zeta = mode["damping_ratio"];
    ASSERT_TRUE(std::isfinite(zeta));
    double cell = std::nan("");
    for (const auto& row : m["comparison"]["damping"]) {
        if (row["operating_point"].get<std::string>().rfind("P = 0.9 pu, Q = 0.3 pu, Et = 1 pu; circuits X 0.5, 0.93", 0) != 0) continue;
        for (const auto& c : row["cells"])
            if (c["stabilizer"] == "neural_horizon" && c["seed"] == 1 && c["available"].get<bool>()) cell = c["damping_ratio"];
    }
    ASSERT_TRUE(std::isfinite(cell)) << "the report's damping table has no cell for neural_horizon seed 1 at P = 0.9";
    EXPECT_NEAR(zeta, cell, 1e-9);
    fs::remove_all(work);
}

// The shipped neural PSS as trained: every seed's imitation chose an attempt
// whose loop passes the damping check when one did, the deployed
// controller's least damping is at least the required one then, and the
// report's row for that seed says what controller.json holds.
TEST(Cli, DefaultExperimentHorizonTrainingIsInTheReportAndDeploysNoPoorlyDampedLoop) {
    const fs::path dir = defaultExperimentDir();
    if (dir.empty()) GTEST_SKIP() << "run by ctest cli_default_experiment_values after cli_run_default_experiment";
    const std::string md = slurp(dir / "report.md");
    ASSERT_NE(md.find("## Neural PSS trained over a horizon"), std::string::npos);
    int seeds = 0;
    for (const auto& seedDir : fs::directory_iterator(dir)) {
        const fs::path model = seedDir.path() / "neural_horizon" / "controller.json";
        if (!fs::exists(model)) continue;
        ++seeds;
        const json t = json::parse(slurp(model))["training"];
        const std::string seed = std::to_string(t["seed"].get<int>());
        const json& attempts = t["imitation"]["attempts"];
        ASSERT_FALSE(attempts.empty());
        bool anyPassed = false;
        for (const auto& a : attempts) anyPassed = anyPassed || a["passes"].get<bool>();
        const double required = t["min_damping_required"], deployed = t["deployed_min_damping"];
        const int chosen = t["imitation"]["chosen_attempt"];
        const bool firstPassing = t["imitation"]["choice"] == "first_passing";
        if (anyPassed && firstPassing) {
            EXPECT_TRUE(attempts.back()["passes"].get<bool>()) << "seed " << seed << ": the attempts stop at the first that passes";
            EXPECT_EQ(chosen, attempts.back()["attempt"].get<int>()) << "seed " << seed;
            EXPECT_GE(deployed, required) << "seed " << seed;
        } else if (!anyPassed) {
            // None passed: the start is the best damped attempt.
            const double best = attempts.at(static_cast<std::size_t>(chosen))["min_damping"].get<double>();
            for (const auto& a : attempts) {
                if (!a["min_damping"].is_number()) continue;
                EXPECT_LE(a["min_damping"].get<double>(), best)
                    << "seed " << seed << ": attempt " << a["attempt"] << " was better damped than the one chosen";
            }
        }
        int passed = 0;
        for (const auto& a : attempts) passed += a["passes"].get<bool>() ? 1 : 0;
        // The deployed controller takes the speed input its record names.
        const json doc = json::parse(slurp(model));
        const double washout = t["controller_speed_washout_s"];
        EXPECT_EQ(doc["controller"].value("speed_washout_s", 0.0), washout) << "seed " << seed;
        const std::string speedInput = washout > 0.0 ? "dw through a washout, Tw " : "dw";
        const json& records = t["imitation"]["records"];
        const std::string row = "| neural_horizon | " + seed + " | " + speedInput;
        // Where its updates came from, as the record says.
        std::string from = t.value("gradient", std::string()) == "plant_trajectory"
                               ? "the plant's recorded trajectories, the identifier's derivatives"
                               : "the identifier's free runs";
        // And the sensitivity window, as the experiment file sets it.
        const std::string experimentText = slurp(dir / "experiment.yaml");
        const std::size_t windowKey = experimentText.find("trajectory_window: ");
        const int window = windowKey == std::string::npos ? 0 : std::stoi(experimentText.substr(windowKey + 19));
        EXPECT_EQ(t.value("trajectory_window_samples", -1), t.value("gradient", std::string()) == "plant_trajectory" ? window : -1)
            << "seed " << seed;
        if (window > 0) from += ", sensitivities restarted every " + std::to_string(window) + " samples";
        // The experiment run (its copy beside the report) names the shipped method.
        const bool onTrajectories = slurp(dir / "experiment.yaml").find("gradient: plant_trajectory") != std::string::npos;
        EXPECT_EQ(t.value("gradient", std::string()), onTrajectories ? "plant_trajectory" : "identifier_rollout") << "seed " << seed;
        const std::string rest = " | " + from + " | " + records["identification"].dump() + " identification, " + records["teacher_training_runs"].dump() +
                                 " teacher training runs | " + std::to_string(attempts.size()) + " (" + std::to_string(passed) + " passed) | ";
        ASSERT_NE(md.find(row), std::string::npos) << row;
        EXPECT_NE(md.find(rest, md.find(row)), std::string::npos) << rest;
        EXPECT_NE(md.find(row), std::string::npos) << row;
        const std::string kept = t["updates_kept"].dump() + " / " + t["updates_rejected"].dump();
        EXPECT_NE(md.find(kept, md.find(row)), std::string::npos) << kept;
        // The identifier's acceptance record travels with the controller's.
        EXPECT_TRUE(t["identifier"]["sensitivity"].contains("sign_agrees")) << "seed " << seed;
    }
    EXPECT_EQ(seeds, 3);
}

// `simulate --comtrade` writes the record beside the trace, from the scenario
// (60 Hz, trigger at the fault); `export-comtrade` writes the same trace
// again at another stem with the frequency asked for, and refuses to guess one.
TEST(Cli, ComtradeBesideASimulationAndFromAnExistingTrace) {
    const fs::path work = workDir("comtrade");
    const Ran sim = runStabnet("simulate '" + kSource + "/scenarios/kharrazi2015_b.yaml' --out '" + (work / "b").string() +
                                   "' --comtrade",
                               work);
    ASSERT_EQ(sim.exitCode, 0) << sim.err;
    const fs::path stem = work / "b" / "kharrazi2015_b";
    EXPECT_NE(sim.out.find("COMTRADE   " + stem.string() + ".cfg, " + stem.string() + ".dat"), std::string::npos) << sim.out;
    const json summary = json::parse(slurp(work / "b" / "kharrazi2015_b_summary.json"));
    EXPECT_EQ(summary["comtrade_cfg"], stem.string() + ".cfg");
    const auto beside = stabnet::formats::readComtrade(stem.string() + ".cfg", stem.string() + ".dat");
    EXPECT_EQ(beside.lineFrequencyHz, 60.0);
    EXPECT_EQ(beside.deviceId, "kharrazi2015_b");
    EXPECT_EQ(beside.trigger, "01/01/1970,00:00:00.200000");  // the scenario's fault at t = 0.2 s
    // One sample per trace row (the header aside).
    std::size_t rows = 0;
    {
        std::ifstream csv(stem.string() + ".csv");
        for (std::string l; std::getline(csv, l);) ++rows;
    }
    EXPECT_EQ(beside.sampleNumbers.size(), rows - 1);

    const Ran ex = runStabnet("export-comtrade '" + stem.string() + ".csv' --frequency 50 --out '" + (work / "again").string() + "'",
                              work);
    ASSERT_EQ(ex.exitCode, 0) << ex.err;
    const auto again = stabnet::formats::readComtrade((work / "again.cfg").string(), (work / "again.dat").string());
    EXPECT_EQ(again.lineFrequencyHz, 50.0);
    EXPECT_EQ(again.trigger, again.start);  // no scenario: the first sample
    ASSERT_EQ(again.analog.size(), beside.analog.size());
    for (std::size_t c = 0; c < again.analog.size(); ++c) EXPECT_EQ(again.analog[c].raw, beside.analog[c].raw) << again.analog[c].id;

    const Ran guess = runStabnet("export-comtrade '" + stem.string() + ".csv' --out '" + (work / "x").string() + "'", work);
    EXPECT_EQ(guess.exitCode, 1);
    EXPECT_NE(guess.err.find("give --frequency 50|60 or --scenario FILE"), std::string::npos) << guess.err;
    fs::remove_all(work);
}

// The round trip of a PSS/E file: `import-dyr` writes bus 1's models into a
// template (here the same models written by hand in YAML), and the imported
// scenario simulates to the same trace CSV, byte for byte. What the file
// cannot give is an error naming its line.
TEST(Cli, ImportDyrRoundTripGivesTheTraceOfTheSameModelsInYaml) {
    const fs::path work = workDir("import_dyr");
    const std::string data = kSource + "/tests/config/data/";
    const Ran imp = runStabnet("import-dyr '" + data + "smib_machines.dyr' --bus 1 --ra 0.003 --template '" + data +
                                   "smib_machines_bus1.yaml' --name smib_machines_bus1 --out '" + (work / "imported.yaml").string() + "'",
                               work);
    ASSERT_EQ(imp.exitCode, 0) << imp.err;
    EXPECT_NE(imp.out.find("X''q = X''d"), std::string::npos) << imp.out;
    EXPECT_NE(imp.out.find("reads back and initialises at P = 0.9 pu"), std::string::npos) << imp.out;
    const std::string written = slurp(work / "imported.yaml");
    EXPECT_NE(written.find("# Other machines' records left alone: "), std::string::npos) << written;
    EXPECT_NE(written.find("model: PSS2B"), std::string::npos) << written;

    const Ran a = runStabnet("simulate '" + (work / "imported.yaml").string() + "' --out '" + (work / "a").string() + "'", work);
    ASSERT_EQ(a.exitCode, 0) << a.err;
    const Ran b = runStabnet("simulate '" + data + "smib_machines_bus1.yaml' --out '" + (work / "b").string() + "'", work);
    ASSERT_EQ(b.exitCode, 0) << b.err;
    const std::string ta = slurp(work / "a" / "smib_machines_bus1.csv"), tb = slurp(work / "b" / "smib_machines_bus1.csv");
    ASSERT_GT(tb.size(), 10000u);
    EXPECT_TRUE(ta == tb) << "the imported scenario's trace differs from the hand-written one";

    // Without --ra the armature resistance is 0: a different machine, a different trace.
    const Ran noRa = runStabnet("import-dyr '" + data + "smib_machines.dyr' --bus 1 --template '" + data +
                                    "smib_machines_bus1.yaml' --name smib_machines_bus1 --out '" + (work / "no_ra.yaml").string() + "'",
                                work);
    ASSERT_EQ(noRa.exitCode, 0) << noRa.err;
    const Ran c = runStabnet("simulate '" + (work / "no_ra.yaml").string() + "' --out '" + (work / "c").string() + "'", work);
    ASSERT_EQ(c.exitCode, 0) << c.err;
    EXPECT_FALSE(slurp(work / "c" / "smib_machines_bus1.csv") == tb);

    // Bus 99 has a model stabnet does not have: an error at its line, nothing written.
    const Ran bad = runStabnet("import-dyr '" + data + "smib_machines.dyr' --bus 99 --out '" + (work / "bad.yaml").string() + "'", work);
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_NE(bad.err.find("smib_machines.dyr:24: 'HYGOV' at bus 99, id '1' (line 24): model HYGOV is not supported"),
              std::string::npos)
        << bad.err;
    EXPECT_FALSE(fs::exists(work / "bad.yaml"));
    fs::remove_all(work);
}
