#include "config/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "common/text_file.h"
#include "config/dyr_import.h"
#include "config/map_reader.h"
#include "config/plant_yaml.h"
#include "config/stabilizer_yaml.h"

namespace stabnet::config {

using namespace stabnet::plant;  // the plant's parameter types, read here

namespace {

// The sample count readStabilizerConfig gives an excitation signal: the
// run's exchange steps + 1.
std::size_t runLengthSteps(const Scenario& sc) {
    return static_cast<std::size_t>(std::llround(sc.simulation.tEndS / sc.cosim.exchangeStepS)) + 1;
}

void readCosim(MapReader& r, Scenario& sc) {
    CosimSettings& c = sc.cosim;
    c.exchangeStepS = r.number("exchange_step", 0.01);
    if (!(c.exchangeStepS >= 1e-4 && c.exchangeStepS <= 0.1))
        r.failAt("exchange_step", "must lie in [1e-4, 0.1] s, got " + fmtValue(c.exchangeStepS));
    const double delay = r.number("computation_delay_steps", 0.0);
    if (delay != std::floor(delay) || delay < 0 || delay > 100)
        r.failAt("computation_delay_steps", "must be a whole number from 0 to 100, got " + fmtValue(delay));
    c.computationDelaySteps = static_cast<unsigned>(delay);
    c.outputLimitPu = r.number("output_limit", 1.0);
    if (!(c.outputLimitPu > 0.0)) r.failAt("output_limit", "must be > 0 pu, got " + fmtValue(c.outputLimitPu));
    const std::string policy = lowerCase(r.text("bad_value_policy", "hold_zero"));
    if (policy == "hold_zero") c.badValuePolicy = CosimSettings::BadValuePolicy::HoldZero;
    else if (policy == "hold_last") c.badValuePolicy = CosimSettings::BadValuePolicy::HoldLast;
    else r.failAt("bad_value_policy", "must be hold_zero or hold_last, got '" + policy + "'");
    c.stabilizerTimeoutS = r.number("timeout", 10.0);
    if (!(c.stabilizerTimeoutS > 0.0)) r.failAt("timeout", "must be > 0 s");
    // 20 ms suits one host or a LAN; across a slow link a longer wait saves
    // states sent again only because the answer was still on its way.
    c.retransmitAfterS = r.number("retransmit_after", 0.02);
    if (!(c.retransmitAfterS >= 0.001 && c.retransmitAfterS < c.stabilizerTimeoutS))
        r.failAt("retransmit_after", "must lie in [0.001 s, timeout), got " + fmtValue(c.retransmitAfterS));
    c.answerDeadlineS = r.number("answer_deadline", 0.0);
    if (!(c.answerDeadlineS >= 0.0 && c.answerDeadlineS < c.stabilizerTimeoutS))
        r.failAt("answer_deadline", "must lie in [0 s, timeout) (0: the exchange step), got " + fmtValue(c.answerDeadlineS));
    if (auto node = r.optionalChild("stabilizer")) {
        MapReader st(*node, r.field("stabilizer"), r.file());
        c.stabilizer = readStabilizerConfig(st, runLengthSteps(sc));
        st.finish();
    }
    const std::string lost = lowerCase(r.text("on_stabilizer_lost", "wait"));
    if (lost == "wait") c.onStabilizerLost = CosimSettings::LostStabilizerPolicy::Wait;
    else if (lost == "fallback") c.onStabilizerLost = CosimSettings::LostStabilizerPolicy::Fallback;
    else if (lost == "abort") c.onStabilizerLost = CosimSettings::LostStabilizerPolicy::Abort;
    else r.failAt("on_stabilizer_lost", "must be wait, fallback or abort, got '" + lost + "'");
    if (auto node = r.optionalChild("fallback_stabilizer")) {
        MapReader st(*node, r.field("fallback_stabilizer"), r.file());
        c.fallbackStabilizer = readStabilizerConfig(st, runLengthSteps(sc));
        st.finish();
        // The plant steps it in its own process: it must need nothing the
        // plant's host may lack, and it must not excite the plant.
        if (c.fallbackStabilizer->kind == "none" || c.fallbackStabilizer->excitation || c.fallbackStabilizer->onlineTraining)
            r.failAt("fallback_stabilizer", "must be a stabilizer that damps (cpss, a standard PSS, an ann with "
                                            "model_dir), not none, an excitation or online training");
        if (c.fallbackStabilizer->kind == "ann" && c.fallbackStabilizer->annModelDir.empty())
            r.failAt("fallback_stabilizer", "an ann fallback needs model_dir (the plant loads it; model_id is not read)");
    }
    if (c.onStabilizerLost == CosimSettings::LostStabilizerPolicy::Fallback && !c.fallbackStabilizer)
        r.failAt("on_stabilizer_lost", "fallback needs cosim.fallback_stabilizer (the stabilizer the plant runs in its place)");
    r.finish();
    if (!(c.exchangeStepS <= sc.simulation.tEndS)) r.failAt("exchange_step", "must not exceed simulation.t_end");
}

// cosim is optional: absent when every setting is the reader's default, so
// a scenario without it (t_end may be below the default exchange step)
// reads back as it was.
bool isDefault(const CosimSettings& c) {
    const CosimSettings d;
    return c.exchangeStepS == d.exchangeStepS && c.computationDelaySteps == d.computationDelaySteps &&
           c.outputLimitPu == d.outputLimitPu && c.badValuePolicy == d.badValuePolicy &&
           c.stabilizerTimeoutS == d.stabilizerTimeoutS && c.retransmitAfterS == d.retransmitAfterS &&
           c.answerDeadlineS == d.answerDeadlineS &&
           c.stabilizer.kind == "none" && !c.stabilizer.excitation && c.onStabilizerLost == d.onStabilizerLost &&
           !c.fallbackStabilizer;
}

// What the reader checks across a cosim.stabilizer section and the rest of
// the file, for a stabilizer set as a struct (its values were checked where
// they were read: the experiment, the orchestrator's own ids).
void checkStabilizer(const Scenario& sc) {
    const stabilizers::StabilizerConfig& c = sc.cosim.stabilizer;
    auto fail = [&](const std::string& field, const std::string& why) {
        throw ScenarioError(sc.sourceFile + ": cosim.stabilizer" + (field.empty() ? "" : "." + field) + ": " + why);
    };
    const auto kinds = stabilizers::availableKinds();
    if (std::find(kinds.begin(), kinds.end(), c.kind) == kinds.end()) fail("kind", "unknown stabilizer kind '" + c.kind + "'");
    if (c.annModelId.size() > 64) fail("model_id", "must be at most 64 characters");
    if (c.onlineTraining && (c.publishModelId.empty() || c.publishModelId.size() > 64))
        fail("training.publish_model_id", "must be 1 to 64 characters");
    if (sc.hasEmbeddedPss() && c.kind != "none")
        fail("", "the plant already has an embedded PSS (pss.model: CPSS): set it to none when an external "
                 "stabilizer drives UPSS");
}

// dyr: {file, bus, id, MVA, MBASE, kV, Ra, Xdp, use}: the machine's models
// from a PSS/E dynamic data file (config/dyr_import.h), the file's path
// relative to the scenario's folder. Sets the sections named in `use` (all
// four by default) and returns them; the scenario must not give them too.
std::set<std::string> readDyrKey(MapReader& r, Scenario& sc) {
    const std::string dyrFile = r.text("file");
    std::filesystem::path path(dyrFile);
    if (path.is_relative()) path = std::filesystem::path(sc.sourceFile).parent_path() / path;
    DyrMachineSelection which;
    const double bus = r.number("bus");
    if (bus != std::floor(bus) || bus < 1 || bus > 1e9) r.failAt("bus", "must be a positive whole number, got " + fmtValue(bus));
    which.bus = static_cast<long>(bus);
    which.id = r.text("id", "1");
    which.scenarioMva = r.number("MVA");
    if (!(which.scenarioMva > 0.0)) r.failAt("MVA", "must be > 0 MVA (the scenario's per-unit base), got " + fmtValue(which.scenarioMva));
    which.dataMva = r.number("MBASE", which.scenarioMva);
    if (!(which.dataMva > 0.0)) r.failAt("MBASE", "must be > 0 MVA (the base of the file's data), got " + fmtValue(which.dataMva));
    which.frequencyHz = sc.frequencyHz;
    which.raPu = r.number("Ra", 0.0);
    if (!(which.raPu >= 0.0)) r.failAt("Ra", "must be >= 0 pu, got " + fmtValue(which.raPu));
    which.xdpPu = r.number("Xdp", 0.0);
    std::set<std::string> use{"machine", "exciter", "governor", "pss"};
    if (auto node = r.optionalChild("use")) {
        if (!node->IsSequence() || node->size() == 0)
            r.failAt("use", "must be a list of sections (machine, exciter, governor, pss)");
        use.clear();
        for (const auto& item : *node) {
            if (!item.IsScalar()) r.fail(item.Mark(), r.field("use"), "must be a list of section names");
            const std::string key = lowerCase(item.as<std::string>());
            if (!(key == "machine" || key == "exciter" || key == "governor" || key == "pss"))
                r.fail(item.Mark(), r.field("use"), "unknown section '" + key + "' (machine, exciter, governor, pss)");
            if (!use.insert(key).second) r.fail(item.Mark(), r.field("use"), "'" + key + "' twice");
        }
    }
    const double kv = r.number("kV", 0.0);
    r.finish();
    std::string text;
    try {
        text = readTextFile(path.string());
    } catch (const FileReadError& e) {
        r.failAt("file", e.what());
    }
    applyDyrSections(importDyr(text, path.string(), which), use, which.scenarioMva, kv, sc);
    return use;
}

// The whole file from its tree; text is the caller's.
Scenario readScenario(const YAML::Node& root, const std::string& file) {
    if (!root || root.IsNull()) throw ScenarioError(file + ": the file is empty");
    Scenario sc;
    sc.sourceFile = file;
    MapReader top(root, "", file);
    sc.name = top.text("name");
    sc.description = top.text("description", "");
    sc.frequencyHz = top.number("frequency_Hz");
    if (sc.frequencyHz != 50.0 && sc.frequencyHz != 60.0) top.failAt("frequency_Hz", "must be 50 or 60");
    {
        MapReader op(top.child("operating_point"), "operating_point", file);
        sc.operatingPoint = readOperatingPoint(op);
    }
    // The machine's models from a PSS/E .dyr file (dyr.use says which of
    // them), the others from this file's sections.
    std::set<std::string> fromDyr;
    std::optional<MapReader> dyrKey;
    if (auto node = top.optionalChild("dyr")) {
        dyrKey.emplace(*node, "dyr", file);
        fromDyr = readDyrKey(*dyrKey, sc);
    }
    auto section = [&](const std::string& key) -> std::optional<MapReader> {
        if (!fromDyr.count(key)) return MapReader(top.child(key), key, file);
        if (top.has(key))
            top.failAt(key, "given here and by dyr: (dyr.use takes it from " + dyrKey->text("file") +
                                "): remove one");
        return std::nullopt;
    };
    // A rule across sections, at the section that breaks it (or at dyr:).
    auto failAtSection = [&](std::optional<MapReader>& r, const std::string& key, const std::string& why) {
        if (r) r->failAt("model", why);
        dyrKey->fail(dyrKey->mark(), "dyr", key + ": " + why);
    };
    if (auto m = section("machine")) readMachine(*m, sc);
    {
        auto e = section("exciter");
        if (e) readExciter(*e, sc);
        if (std::holds_alternative<GenclsParams>(sc.machine) && !std::holds_alternative<NoExciter>(sc.exciter))
            failAtSection(e, "exciter", "GENCLS has no field circuit, so it takes no exciter: use model: none");
    }
    if (auto g = section("governor")) readGovernor(*g, sc);
    {
        auto p = section("pss");
        if (p) readPss(*p, sc);
        if (sc.hasEmbeddedPss() && std::holds_alternative<NoExciter>(sc.exciter))
            failAtSection(p, "pss", "a PSS acts through the AVR: it needs an exciter");
    }
    {
        MapReader n(top.child("network"), "network", file);
        readNetwork(n, sc);
    }
    readEvents(top, sc);
    {
        MapReader s(top.child("simulation"), "simulation", file);
        readSimulation(s, sc);
    }
    if (auto node = top.optionalChild("cosim")) {
        MapReader c(*node, "cosim", file);
        readCosim(c, sc);
        if (sc.hasEmbeddedPss() && sc.cosim.stabilizer.kind != "none")
            c.failAt("stabilizer", "the plant already has an embedded PSS (pss.model: CPSS): set it to none "
                                   "when an external stabilizer drives UPSS");
    }
    top.finish();
    return sc;
}

}  // namespace

YAML::Node toYaml(const CosimSettings& c) {
    YAML::Node n;
    n["exchange_step"] = c.exchangeStepS;
    n["computation_delay_steps"] = c.computationDelaySteps;
    n["output_limit"] = c.outputLimitPu;
    n["bad_value_policy"] = c.badValuePolicy == CosimSettings::BadValuePolicy::HoldLast ? "hold_last" : "hold_zero";
    n["timeout"] = c.stabilizerTimeoutS;
    n["retransmit_after"] = c.retransmitAfterS;
    if (c.answerDeadlineS > 0.0) n["answer_deadline"] = c.answerDeadlineS;
    n["stabilizer"] = toYaml(c.stabilizer);
    using P = CosimSettings::LostStabilizerPolicy;
    n["on_stabilizer_lost"] = c.onStabilizerLost == P::Fallback ? "fallback" : c.onStabilizerLost == P::Abort ? "abort" : "wait";
    if (c.fallbackStabilizer) n["fallback_stabilizer"] = toYaml(*c.fallbackStabilizer);
    return n;
}

Scenario parseScenarioTree(const YAML::Node& root, const std::string& file) {
    Scenario sc = readScenario(root, file);
    sc.text = emitYaml(toYaml(sc));
    return sc;
}

Scenario parseScenario(const std::string& yamlText, const std::string& file) {
    YAML::Node root;
    try {
        root = YAML::Load(yamlText);
    } catch (const YAML::ParserException& e) {
        throw ScenarioError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                            ": YAML syntax error: " + e.msg);
    }
    Scenario sc = readScenario(root, file);
    // What travels to other services must stand alone: a scenario that
    // names a .dyr file (relative to its own folder) travels written out.
    const YAML::Node& tree = root;
    sc.text = tree.IsMap() && tree["dyr"] ? emitYaml(toYaml(sc)) : yamlText;
    return sc;
}

YAML::Node toYaml(const Scenario& sc) {
    YAML::Node n;
    n["name"] = sc.name;
    n["description"] = sc.description;
    n["frequency_Hz"] = sc.frequencyHz;
    n["operating_point"] = toYaml(sc.operatingPoint);
    YAML::Node machine = toYaml(sc.machine);
    machine["MVA"] = sc.baseMva;
    machine["kV"] = sc.baseKv;
    n["machine"] = machine;
    n["exciter"] = toYaml(sc.exciter);
    n["governor"] = toYaml(sc.governor);
    n["pss"] = toYaml(sc.pss);
    n["network"] = toYaml(sc.network);
    n["events"] = toYaml(sc.events);
    n["simulation"] = toYaml(sc.simulation);
    if (!isDefault(sc.cosim)) n["cosim"] = toYaml(sc.cosim);
    return n;
}

Scenario loadScenario(const std::string& path) {
    try {
        return parseScenario(readTextFile(path), path);
    } catch (const FileReadError& e) {
        throw ScenarioError(e.what());
    }
}

Scenario withStabilizer(const Scenario& s, const stabilizers::StabilizerConfig& stabilizer, const std::string& why) {
    Scenario out = s;
    out.sourceFile = s.sourceFile + " " + why;
    setStabilizer(out, stabilizer);
    out.text = emitYaml(toYaml(out));
    return out;
}

void setStabilizer(Scenario& sc, const stabilizers::StabilizerConfig& stabilizer) {
    // As the reader would have it from the written text: the model
    // directory absolute, the excitation sized to the run.
    stabilizers::StabilizerConfig& c = sc.cosim.stabilizer;
    c = stabilizer;
    if (!c.annModelDir.empty()) c.annModelDir = std::filesystem::absolute(c.annModelDir).string();
    c.excitationSamples = c.excitation ? runLengthSteps(sc) : 0;
    checkStabilizer(sc);
}

std::string emitYaml(const YAML::Node& root) {
    YAML::Emitter out;
    out.SetDoublePrecision(17);  // every double back bit for bit
    out << root;
    return out.c_str();
}

std::unique_ptr<SmibPlant> buildPlant(const Scenario& s) {
    try {
        return plant::buildPlant(s, s.sourceFile);
    } catch (const PlantInitialisationError& e) {
        throw ScenarioError(e.what());
    }
}

std::unique_ptr<Simulation> buildSimulation(const Scenario& s) {
    return std::make_unique<Simulation>(buildPlant(s), s.events, s.simulation);
}

}  // namespace stabnet::config
