#include "orchestrator/damping.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

#include "plant/sampled_modal.h"
#include "stabilizers/registry.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;

namespace {

// What the linearisation depends on: the scenario as written, without its
// name, description, events and simulation settings.
std::string linearisationKey(const config::Scenario& sc) {
    YAML::Node n = config::toYaml(sc);
    for (const char* k : {"name", "description", "events", "simulation"}) n.remove(k);
    n.remove("cosim");
    n.remove("pss");
    return config::emitYaml(n) + "\nh=" + std::to_string(sc.cosim.exchangeStepS) + " d=" +
           std::to_string(sc.cosim.computationDelaySteps);
}

DampingCell dampingCellOf(const config::Scenario& sc, const config::StabilizerEntry& st, std::uint64_t seed,
                    const StabilizerFactory& factory) {
    DampingCell c;
    c.stabilizer = st.name;
    c.seed = seed;
    try {
        const double h = sc.cosim.exchangeStepS;
        stabilizers::StabilizerConfig cfg = sc.cosim.stabilizer;
        cfg.excitation.reset();  // an identification signal is an exogenous input
        const std::unique_ptr<stabilizers::Stabilizer> s = factory ? factory(cfg, h) : stabilizers::makeStabilizer(cfg, h);
        const auto model = s->smallSignalModel();
        if (!model) {
            c.note = "not available: kind " + st.kind + " has no small-signal model";
            return c;
        }
        auto plant = config::buildPlant(sc);
        const plant::SampledModalResult r =
            plant::analyseSampledModes(plant::linearisePlant(*plant), *model, h, sc.cosim.computationDelaySteps);
        const plant::SampledMode* em = plant::dominantMode(r);
        if (!em) {
            c.note = "no oscillatory mode";
            return c;
        }
        c.available = true;
        c.dampingRatio = em->dampingRatio;
        c.frequencyHz = em->frequencyHz;
    } catch (const std::exception& e) {
        c.note = std::string("analysis failed: ") + e.what();
    }
    return c;
}

}  // namespace

std::string describeOperatingPoint(const config::Scenario& sc) {
    std::ostringstream s;
    s.precision(4);
    const auto& op = sc.operatingPoint;
    s << "P = " << op.pPu << " pu";
    if (op.qPu) s << ", Q = " << *op.qPu << " pu";
    if (op.vInfPu) s << ", Vinf = " << *op.vInfPu << " pu";
    s << ", Et = " << op.etPu << " pu; circuits X";
    bool first = true;
    for (const auto& c : sc.network.circuits) {
        s << (first ? " " : ", ") << c.x << (c.inService ? "" : " (out)");
        first = false;
    }
    s << " pu";
    return s.str();
}

std::vector<DampingRow> closedLoopDamping(const config::Experiment& x, const std::vector<SeedArtifacts>& seeds,
                                          const StabilizerFactory& factory) {
    std::vector<DampingRow> rows;
    std::vector<std::string> keys;
    std::vector<std::string> files = x.validationScenarios;
    files.insert(files.end(), x.heldOutScenarios.begin(), x.heldOutScenarios.end());
    for (const auto& point : x.points)
        for (const auto& file : files) {
            const std::string stem = fs::path(file).stem().string();
            const config::Scenario plain = config::composeScenario(file, point, "modal_" + stem);
            const std::string key = point.label + "\n" + linearisationKey(plain);
            bool seen = false;
            for (std::size_t i = 0; i < keys.size(); ++i)
                if (keys[i] == key) {
                    rows[i].scenarios.push_back(stem);
                    seen = true;
                }
            if (seen) continue;
            keys.push_back(key);
            DampingRow row;
            row.point = point.label;
            row.operatingPoint = describeOperatingPoint(plain);
            row.scenarios = {stem};
            for (const auto& st : x.stabilizers) {
                if (st.kind != "ann") {
                    row.cells.push_back(dampingCellOf(config::composeScenario(file, point, "modal_" + stem, &st), st, 0, factory));
                    continue;
                }
                for (const auto& art : seeds)
                    for (const auto& va : art.variants)
                        if (va.name == st.variant)
                            row.cells.push_back(
                                dampingCellOf(config::composeScenario(file, point, "modal_" + stem, &st, va.modelDir), st, art.seed, factory));
            }
            rows.push_back(std::move(row));
        }
    return rows;
}

}  // namespace stabnet::orchestrator
