// stabnet: design, train and compare power system stabilizers.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "app/trace_csv.h"
#include "plant/config/scenario.h"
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

int simulate(const std::string& file, const std::string& outDir) {
    const plant::Scenario sc = plant::loadScenario(file);
    auto sim = plant::buildSimulation(sc);
    fs::create_directories(outDir);
    const std::string csvPath = (fs::path(outDir) / (sc.name + ".csv")).string();
    app::TraceCsv csv(csvPath);
    const plant::RunSummary& r = sim->run([&](const plant::PlantOutputs& o) { csv.write(o); });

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
    const std::string summaryPath = (fs::path(outDir) / (sc.name + "_summary.json")).string();
    std::ofstream(summaryPath) << std::setw(2) << summary << "\n";

    std::cout << "scenario   " << sc.name << " (" << sc.machineModelName() << ")\n"
              << "outcome    " << plant::toString(r.outcome) << (r.reason.empty() ? "" : ": " + r.reason) << "\n"
              << "peak |dw|  " << r.peakAbsDwPu << " pu at t=" << r.tPeakS << " s\n"
              << "final      t=" << r.final.tS << " s, delta=" << r.final.deltaRad * 180.0 / M_PI
              << " deg, Pe=" << r.final.pePu << " pu, Vt=" << r.final.vtPu << " pu\n"
              << "trace CSV  " << csvPath << "\n"
              << "summary    " << summaryPath << "\n";
    return r.outcome == plant::Outcome::Aborted ? 2 : 0;
}

int modal(const std::string& file, bool asJson) {
    const plant::Scenario sc = plant::loadScenario(file);
    auto p = plant::buildPlant(sc);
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

}  // namespace

int main(int argc, char** argv) {
    CLI::App cli{"stabnet: design, train and compare power system stabilizers on a SMIB plant"};
    cli.require_subcommand(1);

    auto* sim = cli.add_subcommand("simulate", "Simulate a scenario with the plant's embedded components");
    std::string simFile, outDir = "out";
    sim->add_option("scenario", simFile, "Scenario YAML file")->required()->check(CLI::ExistingFile);
    sim->add_option("--out", outDir, "Directory for the CSV trace and the summary")->capture_default_str();

    auto* mod = cli.add_subcommand("modal", "Small-signal analysis at the scenario's operating point");
    std::string modFile;
    bool asJson = false;
    mod->add_option("scenario", modFile, "Scenario YAML file")->required()->check(CLI::ExistingFile);
    mod->add_flag("--json", asJson, "Print JSON instead of a table");

    CLI11_PARSE(cli, argc, argv);
    try {
        if (*sim) return simulate(simFile, outDir);
        if (*mod) return modal(modFile, asJson);
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
