#include "config/experiment.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "common/text_file.h"
#include "config/map_reader.h"
#include "config/stabilizer_file.h"
#include "config/stabilizer_yaml.h"
#include "formats/simulator_record.h"

namespace stabnet::config {

namespace fs = std::filesystem;

namespace {

std::string resolve(const std::string& base, const std::string& p) {
    const fs::path path(p);
    return path.is_absolute() ? p : (fs::path(base).parent_path() / path).lexically_normal().string();
}

// `marks`, when given, gets where each item is in the file (for errors found later).
std::vector<std::string> fileList(MapReader& r, const std::string& key, const std::string& file,
                                  std::vector<YAML::Mark>* marks = nullptr) {
    const YAML::Node n = r.child(key);
    if (!n.IsSequence() || n.size() == 0) r.failAt(key, "must be a non-empty list of scenario files");
    std::vector<std::string> out;
    for (const auto& item : n) {
        if (!item.IsScalar()) r.fail(item.Mark(), r.field(key), "must list file names");
        const std::string p = resolve(file, item.as<std::string>());
        if (!fs::exists(p)) r.fail(item.Mark(), r.field(key), "no such file: " + p);
        out.push_back(p);
        if (marks) marks->push_back(item.Mark());
    }
    return out;
}

// The same file under two spellings (a/../b.yaml, a symbolic link) counts as the same.
bool sameFile(const std::string& a, const std::string& b) {
    std::error_code ec;
    const bool same = fs::equivalent(a, b, ec);
    return ec ? fs::path(a).lexically_normal() == fs::path(b).lexically_normal() : same;
}

// Walks a dotted path ("network.circuits.1.X") to the node it names.
YAML::Node walk(YAML::Node root, const std::string& path, const std::string& where) {
    YAML::Node n = root;
    std::stringstream ss(path);
    std::string part;
    std::vector<std::string> parts;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
        const std::string& p = parts[i];
        if (n.IsSequence()) {
            std::size_t idx = 0;
            try {
                idx = std::stoul(p);
            } catch (const std::exception&) {
                throw ScenarioError(where + ": '" + path + "': '" + p + "' must be a list index");
            }
            if (idx >= n.size()) throw ScenarioError(where + ": '" + path + "': index " + p + " is past the list's end");
            n.reset(n[idx]);
        } else if (n.IsMap() && n[p]) {
            n.reset(n[p]);
        } else {
            throw ScenarioError(where + ": '" + path + "': the scenario has no '" + p + "'");
        }
    }
    return n;
}

// A number inside a list or a free mapping (no MapReader key of its own):
// a finite number, or an error at its line naming the field.
double finiteNumberAt(const MapReader& r, const YAML::Node& n, const std::string& field, const std::string& what) {
    double v = 0.0;
    try {
        if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
        v = n.as<double>();
    } catch (const YAML::Exception&) {
        r.fail(n.Mark(), field, what + " must be numbers");
    }
    if (!std::isfinite(v)) r.fail(n.Mark(), field, what + " must be finite numbers, got " + n.as<std::string>());
    return v;
}

analysis::Bounds readBounds(MapReader& b, const std::string& key, analysis::Bounds fallback) {
    const auto n = b.optionalChild(key);
    if (!n) return fallback;
    if (!n->IsSequence() || n->size() != 2) b.failAt(key, "must be [lower, upper]");
    return {finiteNumberAt(b, (*n)[0], b.field(key), "[lower, upper]"), finiteNumberAt(b, (*n)[1], b.field(key), "[lower, upper]")};
}

// A cpss entry's tune section (the tuning phase's settings).
CpssTuning readCpssTuning(MapReader& t) {
    CpssTuning c;
    c.from = t.text("from");
    auto& s = c.settings;
    s.minDampingRatio = t.number("min_damping", s.minDampingRatio);
    const double evals = t.number("max_evaluations", s.maxEvaluations);
    if (evals != std::floor(evals)) t.failAt("max_evaluations", "must be an integer");
    s.maxEvaluations = static_cast<int>(std::clamp(evals, -1.0, 1e6));
    if (auto bn = t.optionalChild("bounds")) {
        MapReader b(*bn, t.field("bounds"), t.file());
        s.gain = readBounds(b, "K", s.gain);
        s.t1S = readBounds(b, "T1", s.t1S);
        s.t2S = readBounds(b, "T2", s.t2S);
        b.finish();
    }
    s.penaltyWeight = t.number("penalty_weight", s.penaltyWeight);
    s.initialStepLog = t.number("initial_step", s.initialStepLog);
    validateAt(t, [&] { s.validate(); });
    return c;
}

}  // namespace

stabilizers::StabilizerConfig StabilizerEntry::stabilizerConfig(const std::string& annModelDir,
                                                               const std::string& annModelId) const {
    stabilizers::StabilizerConfig c;
    c.kind = kind;
    if (kind == "cpss" || kind == "ann") c.leadLag = leadLag;
    if (control::isStandardPssKind(kind)) c.standardPss = standardPss;
    if (kind == "ann") {
        c.annModelId = annModelId;
        if (annModelId.empty()) c.annModelDir = annModelDir;
        c.assurance = assurance;
    }
    return c;
}

bool isExperimentFile(const std::string& path) {
    try {
        const YAML::Node n = YAML::LoadFile(path);
        return n.IsMap() && n["experiment"];
    } catch (const YAML::Exception&) {
        return false;
    }
}

namespace {

SweepPoint readSweepPoint(const YAML::Node& node, const std::string& field, const std::string& path) {
    MapReader p(node, field, path);
    SweepPoint op;
    op.label = p.text("label");
    if (auto set = p.optionalChild("set")) {
        const MapReader keys(*set, field + ".set", path);  // a mapping of names to values, or a clear error
        for (auto it = set->begin(); it != set->end(); ++it) {
            op.set[it->first.as<std::string>()] = finiteNumberAt(p, it->second, field + ".set", "values");
        }
    }
    p.finish();
    return op;
}

// method: horizon. Every key optional; the defaults are docs/ANN.md's.
HorizonVariant readHorizonVariant(MapReader& v) {
    namespace ann = stabilizers::ann;
    HorizonVariant h;
    h.sampleTimeS = v.number("sample_time", h.sampleTimeS);
    if (!(h.sampleTimeS > 0.0 && h.sampleTimeS <= 0.2)) v.failAt("sample_time", "must be in (0, 0.2] s");
    auto& id = h.identifier;
    id.structure.channels.clear();
    if (v.has("channels")) {
        const YAML::Node ch = v.child("channels");
        if (!ch.IsSequence() || ch.size() == 0) v.failAt("channels", "must list the identifier's channels (omega, pe, vt)");
        for (const auto& c : ch) {
            try {
                id.structure.channels.push_back(ann::channelFromString(lowerCase(c.as<std::string>())));
            } catch (const std::exception& e) {
                v.fail(c.Mark(), v.field("channels"), e.what());
            }
        }
    } else {
        id.structure.channels = {ann::Channel::Omega, ann::Channel::Pe, ann::Channel::Vt};
    }
    id.structure.increments = v.flag("increments", true);
    id.structure.delays = static_cast<int>(v.number("delays", 2));
    id.structure.hiddenNeurons = static_cast<int>(v.number("hidden", 10));
    validateAt(v, [&] { id.structure.validate(); });
    id.lm.maxEpochs = static_cast<int>(v.number("max_epochs", 200));
    id.freeRun.enabled = v.flag("free_run", true);
    id.freeRun.windowSteps = static_cast<int>(v.number("free_run_window", id.freeRun.windowSteps));
    id.freeRun.windowStride = static_cast<int>(v.number("free_run_stride", id.freeRun.windowStride));
    id.freeRun.lm.maxEpochs = static_cast<int>(v.number("free_run_epochs", id.freeRun.lm.maxEpochs));
    if (id.freeRun.windowSteps < 1 || id.freeRun.windowSteps > 1000) v.failAt("free_run_window", "must be in 1..1000 samples");
    if (id.freeRun.windowStride < 1) v.failAt("free_run_stride", "must be >= 1 sample");
    auto& hz = h.horizon;
    hz.horizon = static_cast<int>(v.number("horizon", hz.horizon));
    if (hz.horizon < 1 || hz.horizon > 1000) v.failAt("horizon", "must be in 1..1000 samples");
    hz.discount = v.number("discount", hz.discount);
    if (!(hz.discount > 0.0 && hz.discount <= 1.0)) v.failAt("discount", "must be in (0, 1]");
    hz.effortWeight = v.number("effort_weight", hz.effortWeight);
    hz.timeWeighted = v.flag("time_weighted", hz.timeWeighted);
    hz.trustRatio = v.number("trust_ratio", hz.trustRatio);
    if (!(hz.trustRatio > 0.0)) v.failAt("trust_ratio", "must be > 0");
    if (!(hz.effortWeight >= 0.0)) v.failAt("effort_weight", "must be >= 0");
    hz.lm.maxEpochs = static_cast<int>(v.number("epochs_per_round", hz.lm.maxEpochs));
    const std::string gradient = v.text("gradient", "identifier_rollout");
    if (gradient != "identifier_rollout" && gradient != "plant_trajectory")
        v.failAt("gradient", "must be identifier_rollout or plant_trajectory, got '" + gradient + "'");
    hz.gradient = gradient == "plant_trajectory" ? ann::HorizonSettings::Gradient::PlantTrajectory
                                                 : ann::HorizonSettings::Gradient::IdentifierRollout;
    hz.trajectoryDamping = v.number("trajectory_damping", hz.trajectoryDamping);
    if (!(hz.trajectoryDamping > 0.0) || !std::isfinite(hz.trajectoryDamping)) v.failAt("trajectory_damping", "must be > 0");
    const std::string backtrack = v.text("trajectory_backtrack", "halve");
    if (backtrack != "halve" && backtrack != "damp") v.failAt("trajectory_backtrack", "must be halve or damp, got '" + backtrack + "'");
    hz.backtrackByDamping = backtrack == "damp";
    // Checked as a number before the cast: a double out of int's range cast to int is undefined.
    const double window = v.number("trajectory_window", hz.trajectoryWindow);
    if (!(window >= 0.0 && window <= 100000.0) || window != std::floor(window))
        v.failAt("trajectory_window", "must be a whole number of samples in 0..100000 (0: the whole segment)");
    hz.trajectoryWindow = static_cast<int>(window);
    h.rounds = static_cast<int>(v.number("rounds", h.rounds));
    if (h.rounds < 0 || h.rounds > 100) v.failAt("rounds", "must be in 0..100");
    h.backtracks = static_cast<int>(v.number("backtracks", h.backtracks));
    if (h.backtracks < 0 || h.backtracks > 10) v.failAt("backtracks", "must be in 0..10");
    h.imitate = v.text("imitate", "");
    h.imitationRestarts = static_cast<int>(v.number("imitation_restarts", h.imitationRestarts));
    if (h.imitationRestarts < 0 || h.imitationRestarts > 20) v.failAt("imitation_restarts", "must be in 0..20");
    const std::string choice = v.text("imitation_choice", "first_passing");
    if (choice != "first_passing" && choice != "lowest_itae") v.failAt("imitation_choice", "must be first_passing or lowest_itae, got '" + choice + "'");
    h.imitationLowestItae = choice == "lowest_itae";
    h.imitationMaxUNrmse = v.number("imitation_max_u_nrmse", h.imitationMaxUNrmse);
    if (!(h.imitationMaxUNrmse > 0.0)) v.failAt("imitation_max_u_nrmse", "must be > 0 (an NRMSE of the imitation's fit)");
    h.refitIdentifier = v.flag("identifier_refit", h.refitIdentifier);
    h.identifyWithTeacher = v.flag("identify_with_teacher", h.identifyWithTeacher);
    h.imitateOnTrainingRuns = v.flag("imitate_on_training_runs", h.imitateOnTrainingRuns);
    h.imitationSwings = static_cast<int>(v.number("imitation_swings", h.imitationSwings));
    if (h.imitationSwings < 0 || h.imitationSwings > 10000) v.failAt("imitation_swings", "must be in 0..10000");
    h.minDampingRatio = v.number("min_damping", h.minDampingRatio);
    if (!(h.minDampingRatio >= -1.0 && h.minDampingRatio < 1.0)) v.failAt("min_damping", "must be in [-1, 1)");
    h.dwScalePu = v.number("dw_scale", h.dwScalePu);
    if (!(h.dwScalePu > 0.0)) v.failAt("dw_scale", "must be > 0 pu");
    h.controllerSpeedDelays = static_cast<int>(v.number("controller_speed_delays", h.controllerSpeedDelays));
    if (h.controllerSpeedDelays < 0 || h.controllerSpeedDelays > 50) v.failAt("controller_speed_delays", "must be in 0..50");
    h.controllerOutputDelays = static_cast<int>(v.number("controller_output_delays", h.controllerOutputDelays));
    if (h.controllerOutputDelays < 0 || h.controllerOutputDelays > 50) v.failAt("controller_output_delays", "must be in 0..50");
    h.speedWashoutS = v.number("speed_washout", h.speedWashoutS);
    if (!(h.speedWashoutS >= 0.0) || !std::isfinite(h.speedWashoutS)) v.failAt("speed_washout", "must be a time >= 0 s (0: none)");
    const double powerDelays = v.number("power_delays", h.powerDelays);
    if (!(powerDelays >= -1.0 && powerDelays <= 50.0) || powerDelays != std::floor(powerDelays))
        v.failAt("power_delays", "must be a whole number in 0..50 (the washed power's samples xp(k..k-q)), or -1: no power input");
    h.powerDelays = static_cast<int>(powerDelays);
    h.powerWashoutS = v.number("power_washout", h.powerWashoutS);
    if (!(h.powerWashoutS > 0.0) || !std::isfinite(h.powerWashoutS))
        v.failAt("power_washout", "must be a finite time > 0 s (the electrical power's operating value is washed out)");
    h.powerScalePu = v.number("power_scale", h.powerScalePu);
    if (!(h.powerScalePu > 0.0) || !std::isfinite(h.powerScalePu)) v.failAt("power_scale", "must be > 0 pu");
    if (h.powerDelays >= 0) {
        if (hz.gradient != ann::HorizonSettings::Gradient::PlantTrajectory)
            v.failAt("power_delays", "a power input is trained along the plant's trajectories: set gradient: plant_trajectory");
        if (h.imitationSwings > 0)
            v.failAt("power_delays", "the synthetic swings of imitation_swings have no electrical power: set imitation_swings: 0");
        if (std::find(id.structure.channels.begin(), id.structure.channels.end(), ann::Channel::Pe) == id.structure.channels.end())
            v.failAt("power_delays", "a power input needs the identifier's pe channel (channels) for its derivatives");
    }
    return h;
}

}  // namespace

Experiment loadExperiment(const std::string& path) {
    Experiment x;
    x.sourceFile = path;
    std::vector<std::pair<std::size_t, YAML::Mark>> overlayPointMarks;  // overlays with a point:, checked after the sweep
    try {
        x.text = readTextFile(path);
    } catch (const FileReadError& e) {
        throw ScenarioError(e.what());
    }
    YAML::Node root;
    try {
        root = YAML::Load(x.text);
    } catch (const YAML::ParserException& e) {
        throw ScenarioError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    MapReader top(root, "", path);
    x.name = top.text("experiment");
    x.description = top.text("description", "");
    {
        MapReader id(top.child("identification"), "identification", path);
        x.identificationScenario = resolve(path, id.text("scenario"));
        if (!fs::exists(x.identificationScenario)) id.failAt("scenario", "no such file: " + x.identificationScenario);
        if (auto sig = id.optionalChild("signal")) {
            MapReader s(*sig, id.field("signal"), path);
            x.signal = readExcitationSignal(s, false);
            s.finish();
        }
        id.finish();
    }
    if (auto node = top.optionalChild("identifier")) {
        MapReader r(*node, "identifier", path);
        x.identifier.structure.delays = static_cast<int>(r.number("delays", 2));
        x.identifier.structure.hiddenNeurons = static_cast<int>(r.number("hidden", 10));
        x.identifier.restarts = static_cast<int>(r.number("restarts", 1));
        x.identifier.lm.maxEpochs = static_cast<int>(r.number("max_epochs", 1000));
        if (x.identifier.restarts < 1) r.failAt("restarts", "must be >= 1");
        r.finish();
    }
    {
        MapReader c(top.child("controller"), "controller", path);
        x.trainingScenarios = fileList(c, "training", path);
        if (auto pts = c.optionalChild("training_points")) {
            if (!pts->IsSequence() || pts->size() == 0) c.failAt("training_points", "must list operating points ({label, set})");
            x.trainingPoints.clear();
            for (std::size_t i = 0; i < pts->size(); ++i)
                x.trainingPoints.push_back(
                    readSweepPoint((*pts)[i], c.field("training_points") + "[" + std::to_string(i + 1) + "]", path));
        }
        x.episodes = static_cast<int>(c.number("episodes", 3));
        if (x.episodes < 1 || x.episodes > 1000) c.failAt("episodes", "must be in 1..1000");
        x.upssLimitPu = c.number("umax", 0.1);
        if (!(x.upssLimitPu > 0.0)) c.failAt("umax", "must be > 0 pu");
        const YAML::Node vs = c.child("variants");
        if (!vs.IsSequence() || vs.size() == 0) c.failAt("variants", "must list at least one controller variant");
        for (std::size_t i = 0; i < vs.size(); ++i) {
            // A variant is a name and a cosim.stabilizer.training section's keys.
            MapReader v(vs[i], c.field("variants") + "[" + std::to_string(i + 1) + "]", path);
            ControllerVariant cv;
            cv.name = v.text("name");
            const std::string method = lowerCase(v.text("method", "online"));
            if (method == "horizon") {
                cv.horizonMethod = readHorizonVariant(v);
            } else if (method == "online") {
                cv.training = readControllerTraining(v);
                if (cv.training.horizon > 1000) v.failAt("horizon", "must be in 1..1000");
            } else {
                v.failAt("method", "must be online (the study's, trained in closed loop at every step) or horizon, got '" +
                                       method + "'");
            }
            for (const auto& other : x.variants)
                if (other.name == cv.name) v.failAt("name", "'" + cv.name + "' is listed twice");
            v.finish();
            x.variants.push_back(cv);
        }
        c.finish();
    }
    {
        MapReader v(top.child("validation"), "validation", path);
        std::vector<YAML::Mark> studyMarks, heldOutMarks;
        x.validationScenarios = fileList(v, "scenarios", path, &studyMarks);
        if (v.has("held_out")) x.heldOutScenarios = fileList(v, "held_out", path, &heldOutMarks);
        x.runAttempts = static_cast<int>(v.number("run_attempts", x.runAttempts));
        if (x.runAttempts < 1 || x.runAttempts > 10) v.failAt("run_attempts", "must be in 1..10 (1: a run whose service is lost fails)");
        // Training set and test set are disjoint: no file validates what it trained.
        auto checkDisjoint = [&](const std::vector<std::string>& files, const std::vector<YAML::Mark>& marks,
                                 const std::string& field) {
            for (std::size_t i = 0; i < files.size(); ++i) {
                auto clash = [&](const std::string& other, const std::string& otherField, const std::string& use) {
                    if (sameFile(files[i], other))
                        v.fail(marks[i], v.field(field),
                               fs::path(files[i]).filename().string() + " (" + files[i] + ") is also " + use + " (" +
                                   otherField + "): a validation case must not be one the networks were " +
                                   "trained or identified on");
                };
                clash(x.identificationScenario, "identification.scenario", "the identification scenario");
                for (const auto& t : x.trainingScenarios) clash(t, "controller.training", "a training scenario");
            }
        };
        checkDisjoint(x.validationScenarios, studyMarks, "scenarios");
        checkDisjoint(x.heldOutScenarios, heldOutMarks, "held_out");
        for (std::size_t i = 0; i < x.heldOutScenarios.size(); ++i)
            for (const auto& s : x.validationScenarios)
                if (sameFile(x.heldOutScenarios[i], s))
                    v.fail(heldOutMarks[i], v.field("held_out"),
                           fs::path(s).filename().string() + " (" + s + ") is also listed in validation.scenarios: a case " +
                               "is either one of the study's or held out, not both");
        const YAML::Node ss = v.child("stabilizers");
        if (!ss.IsSequence() || ss.size() == 0) v.failAt("stabilizers", "must list the stabilizers to compare");
        for (std::size_t i = 0; i < ss.size(); ++i) {
            MapReader s(ss[i], v.field("stabilizers") + "[" + std::to_string(i + 1) + "]", path);
            StabilizerEntry e;
            std::optional<CpssTuning> tune;
            e.kind = s.text("kind");
            e.name = s.text("name", e.kind);
            if (e.kind == "cpss" && s.has("tune")) {
                // Its parameters come from tune.from (resolved below), then the tuning phase.
                for (const char* k : {"file", "K", "Tw", "T1", "T2", "T3", "T4", "VSmax", "VSmin"})
                    if (s.has(k)) s.failAt(k, "a tuned entry takes its parameters from the entry named by tune.from");
                MapReader t(s.child("tune"), s.field("tune"), path);
                tune = readCpssTuning(t);
                t.finish();
            } else if (e.kind == "cpss" && s.has("file")) {
                for (const char* k : {"K", "Tw", "T1", "T2", "T3", "T4", "VSmax", "VSmin"})
                    if (s.has(k)) s.failAt(k, "the parameters are in the stabilizer file (file:), not beside it");
                const std::string file = resolve(path, s.text("file"));
                if (!fs::exists(file)) s.failAt("file", "no such file: " + file);
                e.leadLag = loadCpssStabilizerFile(file).leadLag;
            } else if (e.kind == "cpss") {
                e.leadLag = readLeadLagPss(s);
            } else if (control::isStandardPssKind(e.kind)) {
                e.standardPss = readStandardPss(s, e.kind);
            } else if (e.kind == "ann") {
                e.variant = s.text("variant");
                bool known = false;
                for (const auto& cv : x.variants) known = known || cv.name == e.variant;
                if (!known) s.failAt("variant", "no controller variant named '" + e.variant + "' in controller.variants");
                if (auto fb = s.optionalChild("fallback")) {
                    MapReader f(*fb, s.field("fallback"), path);
                    e.leadLag = readLeadLagPss(f);
                    f.finish();
                }
                if (auto as = s.optionalChild("assurance")) {
                    MapReader a(*as, s.field("assurance"), path);
                    e.assurance = readAssurance(a);
                    a.finish();
                }
                if (s.has("supervisor")) e.assurance.supervisorEnabled = s.flag("supervisor", true);
            } else if (e.kind != "none") {
                std::string kinds;
                for (const auto& k : stabilizers::availableKinds()) kinds += (kinds.empty() ? "" : ", ") + k;
                s.failAt("kind", "no stabilizer kind '" + e.kind + "' is available (available: " + kinds + ")");
            }
            for (const auto& other : x.stabilizers)
                if (other.name == e.name) s.failAt("name", "'" + e.name + "' is listed twice");
            s.finish();
            if (tune) x.cpssTunings[e.name] = *tune;
            x.stabilizers.push_back(e);
        }
        // A tuned entry starts from the cpss entry it names.
        for (std::size_t i = 0; i < x.stabilizers.size(); ++i) {
            StabilizerEntry& e = x.stabilizers[i];
            const auto tune = x.cpssTunings.find(e.name);
            if (tune == x.cpssTunings.end()) continue;
            const std::string& wanted = tune->second.from;
            const StabilizerEntry* from = nullptr;
            for (const auto& o : x.stabilizers)
                if (o.name == wanted && o.kind == "cpss" && !x.cpssTunings.count(o.name)) from = &o;
            if (!from) {
                std::string names;
                for (const auto& o : x.stabilizers)
                    if (o.kind == "cpss" && !x.cpssTunings.count(o.name)) names += (names.empty() ? "" : ", ") + o.name;
                MapReader s(ss[i], v.field("stabilizers") + "[" + std::to_string(i + 1) + "]", path);
                MapReader t(s.child("tune"), s.field("tune"), path);
                t.failAt("from", "no cpss entry with its parameters named '" + wanted + "' (cpss entries: " +
                                     (names.empty() ? "none" : names) + ")");
            }
            e.leadLag = from->leadLag;
        }
        if (auto ov = v.optionalChild("overlays")) {
            if (!ov->IsSequence() || ov->size() == 0) v.failAt("overlays", "must be a non-empty list of records to overlay");
            for (std::size_t i = 0; i < ov->size(); ++i) {
                MapReader o((*ov)[i], v.field("overlays") + "[" + std::to_string(i + 1) + "]", path);
                ValidationOverlay e;
                e.scenario = o.text("scenario");
                bool known = false;
                std::string stems;
                for (const auto* list : {&x.validationScenarios, &x.heldOutScenarios})
                    for (const auto& f : *list) {
                        known = known || fs::path(f).stem().string() == e.scenario;
                        stems += (stems.empty() ? "" : ", ") + fs::path(f).stem().string();
                    }
                if (!known) o.failAt("scenario", "'" + e.scenario + "' is not a validation scenario (" + stems + ")");
                e.stabilizer = o.text("stabilizer");
                bool entry = false;
                for (const auto& st : x.stabilizers) entry = entry || st.name == e.stabilizer;
                if (!entry) o.failAt("stabilizer", "no entry named '" + e.stabilizer + "' in validation.stabilizers");
                e.point = o.text("point", "");
                if (!e.point.empty()) overlayPointMarks.emplace_back(x.overlays.size(), o.child("point").Mark());
                e.file = resolve(path, o.text("file"));
                if (!fs::exists(e.file)) o.failAt("file", "no such file: " + e.file);
                // Read now: a bad row fails before the hour-long run, not in the report.
                try {
                    formats::readSpeedRecord(e.file);
                } catch (const formats::CsvTableError& err) {
                    o.failAt("file", err.what());
                }
                e.label = o.text("label", "external record");
                o.finish();
                x.overlays.push_back(e);
            }
        }
        v.finish();
    }
    if (auto rep = top.optionalChild("report")) {
        MapReader r(*rep, "report", path);
        x.report.baseline = r.text("baseline", "");
        x.report.tunedBaseline = r.text("tuned_baseline", "");
        x.report.candidate = r.text("candidate", "");
        x.report.settlingRatioMax = r.number("settling_ratio_max", x.report.settlingRatioMax);
        x.report.itaeRatioMax = r.number("itae_ratio_max", x.report.itaeRatioMax);
        if (!(x.report.settlingRatioMax > 0.0)) r.failAt("settling_ratio_max", "must be > 0");
        if (!(x.report.itaeRatioMax > 0.0)) r.failAt("itae_ratio_max", "must be > 0");
        r.finish();
    }
    if (top.has("seeds")) {
        const YAML::Node s = top.child("seeds");
        if (!s.IsSequence() || s.size() == 0) top.failAt("seeds", "must be a non-empty list of integers");
        x.seeds.clear();
        for (const auto& v : s) {
            try {
                x.seeds.push_back(v.as<std::uint64_t>());
            } catch (const YAML::Exception&) {
                top.fail(v.Mark(), "seeds", "must hold non-negative integers");
            }
        }
    }
    if (auto sw = top.optionalChild("sweep")) {
        MapReader s(*sw, "sweep", path);
        x.points.clear();
        if (auto pts = s.optionalChild("points")) {
            if (!pts->IsSequence()) s.failAt("points", "must be a list of operating points (label, set)");
            for (std::size_t i = 0; i < pts->size(); ++i)
                x.points.push_back(readSweepPoint((*pts)[i], "sweep.points[" + std::to_string(i + 1) + "]", path));
        }
        if (auto grid = s.optionalChild("grid")) {
            const MapReader keys(*grid, "sweep.grid", path);  // a mapping of names to value lists, or a clear error
            // Cartesian product of the listed values.
            std::vector<SweepPoint> pts = {SweepPoint{"", {}}};
            for (auto it = grid->begin(); it != grid->end(); ++it) {
                const std::string key = it->first.as<std::string>();
                // A named copy: `for (v : it->second)` would bind the range to
                // a member of the temporary proxy that yaml-cpp's operator->
                // returns, which dies before the loop runs (GCC 12 warns when
                // it can see through the inlining, as in a unity build).
                const YAML::Node values = it->second;
                if (!values.IsSequence() || values.size() == 0)
                    s.fail(values.Mark(), "sweep.grid." + key, "must be a non-empty list of values");
                std::vector<SweepPoint> next;
                for (const auto& p : pts)
                    for (const auto& v : values) {
                        SweepPoint q = p;
                        const double value = finiteNumberAt(s, v, "sweep.grid." + key, "values");
                        q.set[key] = value;
                        std::ostringstream l;
                        l << (q.label.empty() ? "" : q.label + ",") << key << "=" << value;
                        q.label = l.str();
                        next.push_back(q);
                    }
                pts = next;
            }
            x.points.insert(x.points.end(), pts.begin(), pts.end());
        }
        s.finish();
        if (x.points.empty()) s.fail(s.mark(), "sweep", "needs points or a grid");
    }
    for (const auto& cv : x.variants)
        if (cv.horizonMethod && !cv.horizonMethod->imitate.empty()) {
            bool found = false;
            for (const auto& e : x.stabilizers) found = found || (e.name == cv.horizonMethod->imitate && e.kind == "cpss");
            if (!found)
                top.failAt("controller", "variant " + cv.name + ": imitate: no cpss entry named '" + cv.horizonMethod->imitate +
                                             "' in validation.stabilizers");
        }
    // An overlay's operating point must be one of the experiment's (its
    // default, the first, is set here: the sweep is read after validation).
    for (const auto& [i, mark] : overlayPointMarks) {
        bool found = false;
        std::string labels;
        for (const auto& p : x.points) {
            found = found || p.label == x.overlays[i].point;
            labels += (labels.empty() ? "" : ", ") + p.label;
        }
        if (!found)
            top.fail(mark, "validation.overlays[" + std::to_string(i + 1) + "].point",
                     "no operating point labelled '" + x.overlays[i].point + "' (" + labels + ")");
    }
    for (auto& o : x.overlays)
        if (o.point.empty()) o.point = x.points.front().label;
    top.finish();
    // Every operating point must apply to the files (a misspelt path fails now, not mid-run).
    for (const auto& p : x.points) {
        for (const auto& f : x.validationScenarios) composeScenario(f, p, "check");
        for (const auto& f : x.heldOutScenarios) composeScenario(f, p, "check");
    }
    return x;
}

Scenario composeScenario(const std::string& file, const SweepPoint& point, const std::string& runName,
                                const StabilizerEntry* st, const std::string& annModelDir, const std::string& annModelId) {
    // The sweep's paths name the file's own keys: set them in its tree and
    // read that once; the rest are edits of the struct read.
    YAML::Node root;
    try {
        root = YAML::Load(readTextFile(file));
    } catch (const FileReadError& e) {
        throw ScenarioError(e.what());
    } catch (const YAML::ParserException& e) {
        throw ScenarioError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                            ": YAML syntax error: " + e.msg);
    }
    const std::string where = file + " (operating point " + point.label + ")";
    for (const auto& [path, value] : point.set) {
        YAML::Node parent = walk(root, path, where);
        const std::string leaf = path.substr(path.rfind('.') + 1);
        if (parent.IsSequence()) parent[std::stoul(leaf)] = value;
        else if (parent.IsMap() && parent[leaf]) parent[leaf] = value;
        else throw ScenarioError(where + ": '" + path + "': the scenario has no '" + leaf + "' to set");
    }
    Scenario sc = parseScenarioTree(root, file + " as run " + runName);
    sc.name = runName;
    if (st) {
        // The stabilizer replaces the embedded PSS.
        sc.pss = plant::NoPss{};
        setStabilizer(sc, st->stabilizerConfig(annModelDir, annModelId));
    }
    sc.text = emitYaml(toYaml(sc));
    return sc;
}

}  // namespace stabnet::config
