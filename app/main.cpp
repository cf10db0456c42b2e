// stabnet: design, train and compare power system stabilizers.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <unistd.h>

#include "app/ann_commands.h"
#include "common/heap_tuning.h"
#include "app/bench_cosim.h"
#include "app/formats_commands.h"
#include "app/orchestrate_command.h"
#include "app/bound_command.h"
#include "app/tune_cpss_command.h"
#include "config/experiment.h"
#include "app/cosim_commands.h"
#include "plant/trace_csv.h"
#include "config/scenario.h"
#include "config/sampled_modal.h"
#include "plant/modal.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace stabnet;

namespace {

json outputsJson(const plant::PlantOutputs& o) {
    return {{"time_s", o.tS},   {"omega_pu", o.omegaPu}, {"delta_deg", o.deltaRad * 180.0 / M_PI},
            {"Pe_pu", o.pePu},  {"Qe_pu", o.qePu},       {"Vt_pu", o.vtPu},
            {"Efd_pu", o.efdPu}, {"Pm_pu", o.pmPu}};
}

int simulate(const std::string& file, const std::string& outDir, bool comtrade) {
    const config::Scenario sc = config::loadScenario(file);
    auto sim = config::buildSimulation(sc);
    fs::create_directories(outDir);
    const std::string csvPath = (fs::path(outDir) / (sc.name + ".csv")).string();
    plant::TraceCsv csv(csvPath);
    const plant::RunSummary& r = sim->run([&](const plant::PlantOutputs& o) { csv.write(o); });
    csv.close();

    json summary = {{"scenario", sc.name},
                    {"file", file},
                    {"machine", sc.machineModelName()},
                    {"outcome", plant::toString(r.outcome)},
                    {"reason", r.reason},
                    {"t_stop_s", r.tStopS},
                    {"peak_abs_dw_pu", r.peakAbsDwPu},
                    {"t_peak_s", r.tPeakS},
                    {"infinite_bus_voltage_pu", sim->plant().infiniteBusVoltage()},
                    {"final", outputsJson(r.final)},
                    {"events", r.eventLog},
                    {"solver",
                     {{"steps", r.solver.steps},
                      {"rhs_evaluations", r.solver.rhsEvaluations},
                      {"jacobian_evaluations", r.solver.jacobianEvaluations},
                      {"reinitialisations", r.solver.reinits},
                      {"root_stops", r.rootStops},
                      {"limiter_mode_switches", r.modeSwitches}}},
                    {"trace_csv", csvPath}};
    formats::ComtradeFiles comtradeFiles;
    if (comtrade) {
        comtradeFiles = app::writeComtradeBeside(csvPath, sc);
        summary["comtrade_cfg"] = comtradeFiles.cfg;
        summary["comtrade_dat"] = comtradeFiles.dat;
    }
    const std::string summaryPath = (fs::path(outDir) / (sc.name + "_summary.json")).string();
    std::ofstream(summaryPath) << std::setw(2) << summary << "\n";

    std::cout << "scenario   " << sc.name << " (" << sc.machineModelName() << ")\n"
              << "outcome    " << plant::toString(r.outcome) << (r.reason.empty() ? "" : ": " + r.reason) << "\n"
              << "peak |dw|  " << r.peakAbsDwPu << " pu at t=" << r.tPeakS << " s\n"
              << "final      t=" << r.final.tS << " s, delta=" << r.final.deltaRad * 180.0 / M_PI
              << " deg, Pe=" << r.final.pePu << " pu, Vt=" << r.final.vtPu << " pu\n"
              << "trace CSV  " << csvPath << "\n";
    if (comtrade) std::cout << "COMTRADE   " << comtradeFiles.cfg << ", " << comtradeFiles.dat << "\n";
    std::cout << "summary    " << summaryPath << "\n";
    return r.outcome == plant::Outcome::Aborted ? 2 : 0;
}

int modal(const std::string& file, bool asJson) {
    const config::Scenario sc = config::loadScenario(file);
    auto p = config::buildPlant(sc);
    const plant::ModalResult m = plant::analyseModes(*p, p->initialState(), p->stateNames());
    auto topParticipants = [&](const plant::Mode& mode, std::size_t count) {
        std::vector<std::pair<double, std::string>> list;
        for (std::size_t i = 0; i < mode.participation.size(); ++i)
            list.emplace_back(mode.participation[i], m.stateNames[i]);
        std::sort(list.rbegin(), list.rend());
        list.resize(std::min(count, list.size()));
        return list;
    };
    if (asJson) {
        json modes = json::array();
        for (const auto& mode : m.modes) {
            json part = json::object();
            for (std::size_t i = 0; i < mode.participation.size(); ++i) part[m.stateNames[i]] = mode.participation[i];
            modes.push_back({{"re", mode.eigenvalue.real()},
                             {"im", mode.eigenvalue.imag()},
                             {"frequency_Hz", mode.frequencyHz},
                             {"damping_ratio", mode.dampingRatio},
                             {"participation", part}});
        }
        std::cout << std::setw(2)
                  << json{{"scenario", sc.name}, {"machine", sc.machineModelName()}, {"states", m.stateNames}, {"modes", modes}}
                  << "\n";
        return 0;
    }
    std::cout << "Modes of " << sc.name << " (" << sc.machineModelName() << ", " << m.stateNames.size()
              << " states)\n\n"
              << "      real [1/s]      imag [rad/s]   f [Hz]    zeta      dominant states (participation)\n";
    for (const auto& mode : m.modes) {
        std::cout << std::fixed << std::setprecision(4) << std::setw(14) << mode.eigenvalue.real() << "  "
                  << std::setw(14) << mode.eigenvalue.imag() << "  " << std::setw(8) << mode.frequencyHz << "  "
                  << std::setw(8) << mode.dampingRatio << "  ";
        for (const auto& [pf, name] : topParticipants(mode, 3)) std::cout << name << " (" << std::setprecision(2) << pf << ") ";
        std::cout << "\n";
    }
    return 0;
}

// `stabnet modal SCENARIO --stabilizer KIND`: the plant closed through the
// sampled stabilizer of the scenario's cosim section (config/sampled_modal.h).
// KIND may be a model directory (identifier.json, controller.json): the
// neural PSS, linearised at rest, at its own sample time.
int sampledModal(const std::string& file, const std::string& kindOrModel, bool asJson) {
    config::Scenario sc = config::loadScenario(file);
    std::string kind = kindOrModel;
    if (std::filesystem::is_directory(kindOrModel)) {
        stabilizers::StabilizerConfig ann;
        ann.kind = "ann";
        ann.annModelDir = kindOrModel;
        sc = config::withStabilizer(sc, ann, "with the neural PSS of " + kindOrModel);
        kind = "ann";
    }
    const plant::SampledModalResult r = config::analyseSampledStabilizer(sc, kind);
    const plant::SampledMode* em = plant::dominantMode(r);
    const double h = r.sampleTimeS;
    const std::string ignored = "limiters (the stabilizer's VSmin/VSmax, the plant's) are not modelled: small signal";
    auto finiteOrNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    if (asJson) {
        json modes = json::array();
        for (const auto& mode : r.modes) {
            json part = json::object();
            for (std::size_t i = 0; i < mode.participation.size(); ++i) part[r.stateNames[i]] = mode.participation[i];
            modes.push_back({{"z_re", mode.z.real()},
                             {"z_im", mode.z.imag()},
                             {"z_abs", std::abs(mode.z)},
                             {"re", finiteOrNull(mode.eigenvalue.real())},
                             {"im", mode.eigenvalue.imag()},
                             {"frequency_Hz", mode.frequencyHz},
                             {"damping_ratio", mode.dampingRatio},
                             {"deadbeat", mode.deadbeat},
                             {"electromechanical", &mode == em},
                             {"participation", part}});
        }
        std::cout << std::setw(2)
                  << json{{"scenario", sc.name},
                          {"machine", sc.machineModelName()},
                          {"stabilizer", kindOrModel},
                          {"sample_time_s", h},
                          {"computation_delay_steps", r.computationDelaySteps},
                          {"plant_states", r.plantStates},
                          {"stabilizer_states", r.controllerStates},
                          {"eigenvalue_count", r.eigenvaluesZ.size()},
                          {"nyquist_Hz", 0.5 / h},
                          {"ignored", ignored},
                          {"states", r.stateNames},
                          {"modes", modes}}
                  << "\n";
        return 0;
    }
    std::cout << "Modes of " << sc.name << " (" << sc.machineModelName() << ") closed through the sampled " << kind
              << ": h = " << h << " s, output held over each step, computation delay " << r.computationDelaySteps
              << " step(s)\n"
              << r.plantStates << " plant + " << r.controllerStates << " stabilizer + " << r.computationDelaySteps
              << " delay states = " << r.eigenvaluesZ.size() << " discrete eigenvalues z; s = ln(z)/h (unique below the "
              << "Nyquist frequency " << 0.5 / h << " Hz)\n"
              << "Ignored: " << ignored << "\n\n"
              << "     z re        z im      s real [1/s]  s imag [rad/s]  f [Hz]    zeta      dominant states (participation)\n";
    for (const auto& mode : r.modes) {
        std::vector<std::pair<double, std::string>> list;
        for (std::size_t i = 0; i < mode.participation.size(); ++i) list.emplace_back(mode.participation[i], r.stateNames[i]);
        std::sort(list.rbegin(), list.rend());
        list.resize(std::min<std::size_t>(3, list.size()));
        std::cout << std::fixed << std::setprecision(6) << std::setw(10) << mode.z.real() << "  " << std::setw(10)
                  << mode.z.imag() << "  " << std::setprecision(4) << std::setw(12) << mode.eigenvalue.real() << "  "
                  << std::setw(14) << mode.eigenvalue.imag() << "  " << std::setw(8) << mode.frequencyHz << "  "
                  << std::setw(8) << mode.dampingRatio << "  ";
        for (const auto& [pf, name] : list) std::cout << name << " (" << std::setprecision(2) << pf << ") ";
        if (&mode == em) std::cout << " <- electromechanical";
        std::cout << "\n";
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    stabnet::common::keepFreedHeapForReuse();
    CLI::App cli{"stabnet: design, train and compare power system stabilizers on a SMIB plant"};
    cli.require_subcommand(1);

    auto* sim = cli.add_subcommand("simulate", "Simulate a scenario with the plant's embedded components");
    std::string simFile, outDir = "out";
    sim->add_option("scenario", simFile, "Scenario YAML file")->required()->check(CLI::ExistingFile);
    sim->add_option("--out", outDir, "Directory for the CSV trace and the summary")->capture_default_str();
    bool comtrade = false;
    sim->add_flag("--comtrade", comtrade, "Also write the trace as COMTRADE (C37.111-2013 ASCII .cfg + .dat) beside the CSV");

    auto* mod = cli.add_subcommand("modal", "Small-signal analysis at the scenario's operating point");
    std::string modFile;
    bool asJson = false;
    mod->add_option("scenario", modFile, "Scenario YAML file")->required()->check(CLI::ExistingFile);
    mod->add_flag("--json", asJson, "Print JSON instead of a table");
    std::string modStabilizer;
    mod->add_option("--stabilizer", modStabilizer,
                    "Close the loop through this sampled stabilizer (cpss, pss1a, ieeest: the scenario's "
                    "cosim.stabilizer, at its exchange_step and computation_delay_steps; or a neural PSS's model "
                    "directory, linearised at rest, at its own sample time; the plant must have pss: none)")
        ->check(CLI::IsMember({"cpss", "pss1a", "ieeest"}) | CLI::ExistingDirectory);

    // Co-simulation over DDS.
    services::dds::ConnectionSettings dds;
    auto addDds = [&](CLI::App* c) {
        c->add_option("--domain", dds.domainId, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
        c->add_option("--partition", dds.partition, "DDS partition: runs in other partitions are invisible")
            ->capture_default_str();
        c->add_option("--qos", dds.qosFile, "QoS profiles XML (default: FASTRTPS_DEFAULT_PROFILES_FILE, else stabnet's)");
        c->add_flag("--local", dds.localOnly,
                    "This host only: shared memory and 127.0.0.1, no multicast (always on in --mode embedded)");
        c->add_option("--security", dds.securityDir,
                      "DDS Security: this service's identity directory (scripts/make-security.sh; docs/DEPLOY.md): "
                      "authenticated, access-controlled and encrypted")
            ->check(CLI::ExistingDirectory);
    };
    app::RunOptions runOptions;
    auto* run = cli.add_subcommand("run", "Run an experiment (default: the published study, scenarios/kharrazi2015.yaml), "
                                          "or one scenario in lockstep with its stabilizer (cosim section)");
    run->add_option("file", runOptions.scenarioFile, "Experiment or scenario YAML file")->check(CLI::ExistingFile);
    int jobs = 2;
    bool noFigures = false;
    run->add_option("--jobs", jobs, "Experiment: closed-loop runs at once")->check(CLI::Range(1, 64))->capture_default_str();
    run->add_flag("--no-figures", noFigures, "Experiment: no gnuplot figures");
    auto* orch = cli.add_subcommand("orchestrate", "Run an experiment: identification, training, validation, report");
    std::string experimentFile, orchOut;
    orch->add_option("experiment", experimentFile, "Experiment YAML file")->required()->check(CLI::ExistingFile);
    orch->add_option("--out", orchOut, "Run directory (default out/<experiment>)");
    orch->add_option("--jobs", jobs, "Closed-loop runs at once")->check(CLI::Range(1, 64))->capture_default_str();
    orch->add_flag("--no-figures", noFigures, "No gnuplot figures");
    std::string orchMode = "embedded";
    orch->add_option("--mode", orchMode,
                     "Validation runs: embedded (services in this process, over DDS), external (services are other "
                     "processes on the domain/partition), direct (no DDS)")
        ->check(CLI::IsMember({"embedded", "external", "direct"}))
        ->capture_default_str();
    run->add_option("--out", runOptions.outDir, "Directory for the CSV trace and the summary")->capture_default_str();
    std::string mode = "embedded";
    run->add_option("--mode", mode,
                    "embedded: plant and stabilizer services in this process over DDS; external: services are "
                    "other processes (stabnet plant / stabnet stabilizer); direct: no DDS, the reference")
        ->check(CLI::IsMember({"embedded", "external", "direct"}))
        ->capture_default_str();
    run->add_flag("--comtrade", runOptions.comtrade,
                  "Scenario: also write the trace as COMTRADE (C37.111-2013 ASCII .cfg + .dat) beside the CSV");
    run->add_option("--run-id", runOptions.runId, "Run name (default: the scenario name); over DDS the run id is this name, '@' and a tag drawn for the run");
    addDds(run);
    addDds(orch);

    auto* plantCmd = cli.add_subcommand("plant", "Serve as the plant: the lockstep time master");
    std::string serviceId;
    bool once = false;
    plantCmd->add_option("--id", serviceId, "Service id (default plant-<host>-<pid>)");
    plantCmd->add_flag("--once", once, "Exit after one run");
    addDds(plantCmd);

    auto* stabCmd = cli.add_subcommand("stabilizer", "Serve as a stabilizer");
    std::string kind = "none";
    std::string modelDir;
    stabCmd->add_option("--kind", kind, "Stabilizer kind")->check(CLI::IsMember(stabilizers::availableKinds()))->capture_default_str();
    stabCmd->add_option("--model", modelDir,
                        "Trained neural PSS directory (identifier.json, controller.json) for --kind ann; without it, the "
                        "service takes the model each run names from the model_parameters topic")
        ->check(CLI::ExistingDirectory);
    stabCmd->add_option("--id", serviceId, "Service id (default stabilizer-<kind>-<host>-<pid>)");
    stabCmd->add_flag("--once", once, "Exit after one run");
    double answerDelayMs = 0.0;
    unsigned slowEvery = 1;
    stabCmd->add_option("--answer-delay-ms", answerDelayMs,
                        "Fault injection (tests, rehearsals): answer late by this many ms, as a slow stabilizer would")
        ->check(CLI::Range(0.0, 60000.0))
        ->group("Fault injection");
    stabCmd->add_option("--slow-every", slowEvery, "Fault injection: only every N-th step is answered late")
        ->check(CLI::Range(1u, 1000000u))
        ->capture_default_str()
        ->group("Fault injection");
    addDds(stabCmd);

    auto* bench = cli.add_subcommand("bench", "Benchmarks measured on this host");
    auto* benchCosim = bench->add_subcommand("cosim", "Lockstep throughput next to a raw UDP loopback floor");
    bench->require_subcommand(1);
    std::string benchScenario = "scenarios/cosim_cpss_a.yaml";
    int roundTrips = 20000;
    benchCosim->add_option("--scenario", benchScenario, "Co-simulation scenario for the full lockstep")->capture_default_str();
    double benchTEnd = 60.0;
    benchCosim->add_option("--t-end", benchTEnd, "Simulated seconds of the full lockstep (the scenario's own end is replaced)")
        ->check(CLI::Range(1.0, 3600.0))
        ->capture_default_str();
    benchCosim->add_option("--round-trips", roundTrips, "Round trips per transport measurement")
        ->check(CLI::Range(100, 1000000))
        ->capture_default_str();
    auto* benchEcho = bench->add_subcommand("echo", "The other process of bench cosim's DDS ping-pong")->group("");
    std::string echoPartition;
    int echoRoundTrips = 20000;
    benchEcho->add_option("--partition", echoPartition)->required();
    benchEcho->add_option("--round-trips", echoRoundTrips)->check(CLI::Range(100, 1000000));
    int benchRepetitions = 3;
    benchCosim->add_option("--repetitions", benchRepetitions, "Every measurement this many times, in turn; medians are reported")
        ->check(CLI::Range(1, 20))
        ->capture_default_str();

    auto runAnnCommand = app::addAnnCommands(cli);
    auto runTuneCpss = app::addTuneCpssCommand(cli);
    auto runBound = app::addBoundCommand(cli);
    auto runFormats = app::addFormatsCommands(cli);

    CLI11_PARSE(cli, argc, argv);
    app::installSignalHandlers();
    auto defaultId = [](const std::string& prefix) {
        char host[64] = {0};
        gethostname(host, sizeof(host) - 1);
        return (prefix + "-" + host + "-" + std::to_string(getpid())).substr(0, 64);
    };
    try {
        if (const int rc = runAnnCommand(); rc >= 0) return rc;
        if (const int rc = runTuneCpss(); rc >= 0) return rc;
        if (const int rc = runBound(); rc >= 0) return rc;
        if (const int rc = runFormats(); rc >= 0) return rc;
        if (*sim) return simulate(simFile, outDir, comtrade);
        if (*mod) return modStabilizer.empty() ? modal(modFile, asJson) : sampledModal(modFile, modStabilizer, asJson);
        if (*orch) return app::orchestrateCommand(experimentFile, orchOut, jobs, !noFigures, orchMode, dds);
        if (*run && (runOptions.scenarioFile.empty() || config::isExperimentFile(runOptions.scenarioFile))) {
            const std::string file = runOptions.scenarioFile.empty() ? app::defaultExperimentFile() : runOptions.scenarioFile;
            // Not silently ignored: an experiment's traces are exported one by one.
            if (runOptions.comtrade)
                throw std::invalid_argument(file + " is an experiment: --comtrade applies to a scenario run; export an "
                                                   "experiment's traces with stabnet export-comtrade TRACE.csv --scenario FILE");
            return app::orchestrateCommand(file, run->count("--out") ? runOptions.outDir : "", jobs, !noFigures, mode, dds);
        }
        if (*run) {
            runOptions.mode = mode == "direct" ? app::RunMode::Direct
                              : mode == "external" ? app::RunMode::External : app::RunMode::Embedded;
            runOptions.dds = dds;
            runOptions.partitionGiven = run->count("--partition") > 0;
            return app::runCommand(runOptions);
        }
        if (*benchCosim) return app::benchCosim(argv[0], benchScenario, benchTEnd, roundTrips, benchRepetitions);
        if (*benchEcho) return app::benchEcho(echoPartition, echoRoundTrips);
        if (*plantCmd) return app::plantCommand(dds, serviceId.empty() ? defaultId("plant") : serviceId, once);
        if (*stabCmd) {
            return app::stabilizerCommand(dds, serviceId.empty() ? defaultId("stabilizer-" + kind) : serviceId, kind, modelDir,
                                          once, answerDelayMs, slowEvery);
        }
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
