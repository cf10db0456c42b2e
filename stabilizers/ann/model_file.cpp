#include "stabilizers/ann/model_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace stabnet::stabilizers::ann {

using nlohmann::json;

namespace {

json networkJson(const DenseNetwork& net) {
    std::vector<double> w(net.weights().data(), net.weights().data() + net.weights().size());
    return {{"layers", net.layerSizes()},
            {"hidden_activation", "tanh"},
            {"output_activation", toString(net.outputActivation())},
            {"weights", w}};
}

// Reads fields with errors that name the document and the field.
class Fields {
public:
    Fields(const json& j, std::string source, std::string path) : j_(j), source_(std::move(source)), path_(std::move(path)) {
        if (!j_.is_object()) fail("must be an object");
    }
    [[noreturn]] void fail(const std::string& why, const std::string& field = "") const {
        throw ModelFileError(source_ + ": " + (field.empty() ? path_ : path_ + (path_.empty() ? "" : ".") + field) + ": " + why);
    }
    const json& at(const std::string& field) const {
        auto it = j_.find(field);
        if (it == j_.end()) fail("missing", field);
        return *it;
    }
    bool has(const std::string& field) const { return j_.contains(field); }
    double number(const std::string& field) const {
        const json& v = at(field);
        if (!v.is_number()) fail("must be a number", field);
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail("must be finite", field);
        return d;
    }
    int integer(const std::string& field, int lo, int hi) const {
        const json& v = at(field);
        if (!v.is_number_integer()) fail("must be an integer", field);
        const auto i = v.get<long long>();
        if (i < lo || i > hi) fail("must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(i), field);
        return static_cast<int>(i);
    }
    std::string string(const std::string& field) const {
        const json& v = at(field);
        if (!v.is_string()) fail("must be a string", field);
        return v.get<std::string>();
    }
    Fields object(const std::string& field) const { return Fields(at(field), source_, path_.empty() ? field : path_ + "." + field); }
    MinMax minMax(const std::string& field) const {
        const Fields f = object(field);
        MinMax m{f.number("min"), f.number("max")};
        if (!(m.max > m.min)) f.fail("min must be < max");
        return m;
    }
    const json& raw() const { return j_; }

private:
    const json& j_;
    std::string source_, path_;
};

void checkHeader(const Fields& f, const std::string& role) {
    if (f.string("format") != kModelFormat) f.fail("must be \"" + std::string(kModelFormat) + "\"", "format");
    const int version = f.integer("version", 0, 1000000);
    if (version < 1 || version > kModelVersionLatest)
        f.fail("version " + std::to_string(version) + " is not supported (this build reads versions 1 to " +
                   std::to_string(kModelVersionLatest) + ")",
               "version");
    const std::string r = f.string("role");
    if (r != role) f.fail("is \"" + r + "\", expected \"" + role + "\"", "role");
}

void readNetwork(const Fields& f, DenseNetwork& net) {
    const Fields n = f.object("network");
    const json& layers = n.at("layers");
    if (!layers.is_array()) n.fail("must be an array of layer sizes", "layers");
    std::vector<int> sizes;
    for (const auto& l : layers) {
        if (!l.is_number_integer()) n.fail("must hold integers", "layers");
        sizes.push_back(l.get<int>());
    }
    if (sizes != net.layerSizes()) {
        std::ostringstream want, got;
        for (int s : net.layerSizes()) want << s << " ";
        for (int s : sizes) got << s << " ";
        n.fail("are [ " + got.str() + "], the structure fields give [ " + want.str() + "]", "layers");
    }
    if (n.string("hidden_activation") != "tanh") n.fail("must be \"tanh\"", "hidden_activation");
    OutputActivation out;
    try {
        out = outputActivationFromString(n.string("output_activation"));
    } catch (const std::invalid_argument& e) {
        n.fail(e.what(), "output_activation");
    }
    if (out != net.outputActivation()) n.fail("must be \"" + toString(net.outputActivation()) + "\" for this role", "output_activation");
    const json& w = n.at("weights");
    if (!w.is_array()) n.fail("must be an array of numbers", "weights");
    if (static_cast<int>(w.size()) != net.numWeights())
        n.fail("has " + std::to_string(w.size()) + " values, the layers need " + std::to_string(net.numWeights()), "weights");
    Eigen::VectorXd v(net.numWeights());
    for (std::size_t i = 0; i < w.size(); ++i) {
        if (!w[i].is_number()) n.fail("value " + std::to_string(i) + " is not a number", "weights");
        v[static_cast<Eigen::Index>(i)] = w[i].get<double>();
        if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) n.fail("value " + std::to_string(i) + " is not finite", "weights");
    }
    net.setWeights(v);
}

}  // namespace

json toJson(const NarxIdentifier& id, const json& training) {
    const NarxStructure& st = id.structure();
    json norm = json::object();
    for (std::size_t c = 0; c < st.channels.size(); ++c)
        norm[toString(st.channels[c]) + "_pu"] = {{"min", id.channelScales()[c].min}, {"max", id.channelScales()[c].max}};
    norm["upss_pu"] = {{"min", id.upssScale().min}, {"max", id.upssScale().max}};
    json ident = {{"model", "NARX"},
                  {"delays", st.delays},
                  {"hidden_neurons", st.hiddenNeurons},
                  {"sample_time_s", id.sampleTimeS()},
                  {"normalisation", norm},
                  {"residual_sigma_pu", id.residualSigmaPu}};
    // The study's speed-only form stays a version-1 document, byte for byte.
    if (!st.speedOnly()) {
        json channels = json::array();
        for (Channel c : st.channels) channels.push_back(toString(c));
        ident["channels"] = channels;
        ident["increments"] = st.increments;
        if (st.increments) {
            json inc = json::object();
            for (std::size_t c = 0; c < st.channels.size(); ++c) inc[toString(st.channels[c]) + "_pu"] = id.incrementScales()[c];
            ident["increment_scale"] = inc;
        }
    }
    return {{"format", kModelFormat},
            {"version", st.speedOnly() ? kModelVersion : kModelVersion2},
            {"role", "identifier"},
            {"network", networkJson(id.network())},
            {"identifier", ident},
            {"training", training}};
}

json toJson(const NeuralController& c, const json& training) {
    const bool washed = c.structure().washedSpeed(), power = c.structure().hasPowerInput();
    json j = {{"format", kModelFormat},
            {"version", power ? kModelVersionLatest : washed ? kModelVersion2 : kModelVersion},
            {"role", "controller"},
            {"network", networkJson(c.network())},
            {"controller",
             {{"model", "TDNN"},
              {"speed_delays", c.structure().speedDelays},
              {"output_delays", c.structure().outputDelays},
              {"hidden_neurons", c.structure().hiddenNeurons},
              {"sample_time_s", c.sampleTimeS()},
              {"dw_scale_pu", c.dwScalePu()},
              {"upss_min_pu", c.upssMinPu()},
              {"upss_max_pu", c.upssMaxPu()}}},
            {"training", training}};
    // A version-1 reader would ignore the washout and run another controller:
    // a washed controller is a version-2 document.
    if (washed) j["controller"]["speed_washout_s"] = c.structure().speedWashoutS;
    if (power) {
        j["controller"]["power_delays"] = c.structure().powerDelays;
        j["controller"]["power_washout_s"] = c.structure().powerWashoutS;
        j["controller"]["power_scale_pu"] = c.structure().powerScalePu;
    }
    return j;
}

NarxIdentifier identifierFromJson(const json& j, const std::string& source) {
    const Fields f(j, source, "");
    checkHeader(f, "identifier");
    const Fields s = f.object("identifier");
    NarxStructure st;
    st.delays = s.integer("delays", 0, 50);
    st.hiddenNeurons = s.integer("hidden_neurons", 1, 1000);
    if (s.has("channels")) {
        const json& ch = s.at("channels");
        if (!ch.is_array() || ch.empty()) s.fail("must be a non-empty array of channel names (omega, pe, vt)", "channels");
        st.channels.clear();
        for (const auto& c : ch) {
            if (!c.is_string()) s.fail("must be channel names (omega, pe, vt)", "channels");
            try {
                st.channels.push_back(channelFromString(c.get<std::string>()));
            } catch (const std::invalid_argument& e) {
                s.fail(e.what(), "channels");
            }
        }
    }
    if (s.has("increments")) {
        if (!s.at("increments").is_boolean()) s.fail("must be true or false", "increments");
        st.increments = s.at("increments").get<bool>();
    }
    try {
        st.validate();
    } catch (const std::invalid_argument& e) {
        s.fail(e.what(), "channels");
    }
    const double h = s.number("sample_time_s");
    if (!(h > 0.0)) s.fail("must be > 0", "sample_time_s");
    const Fields norm = s.object("normalisation");
    std::vector<MinMax> scales;
    std::vector<double> increments;
    for (Channel c : st.channels) scales.push_back(norm.minMax(toString(c) + "_pu"));
    if (st.increments) {
        const Fields inc = s.object("increment_scale");
        for (Channel c : st.channels) {
            const double v = inc.number(toString(c) + "_pu");
            if (!(v > 0.0)) inc.fail("must be > 0", toString(c) + "_pu");
            increments.push_back(v);
        }
    }
    NarxIdentifier id(st, h, scales, norm.minMax("upss_pu"), increments);
    id.residualSigmaPu = s.number("residual_sigma_pu");
    if (id.residualSigmaPu < 0.0) s.fail("must be >= 0", "residual_sigma_pu");
    readNetwork(f, id.network());
    return id;
}

NeuralController controllerFromJson(const json& j, const std::string& source) {
    const Fields f(j, source, "");
    checkHeader(f, "controller");
    const Fields s = f.object("controller");
    ControllerStructure st;
    st.speedDelays = s.integer("speed_delays", 0, 50);
    st.outputDelays = s.integer("output_delays", 0, 50);
    st.hiddenNeurons = s.integer("hidden_neurons", 1, 1000);
    if (s.has("speed_washout_s")) {
        st.speedWashoutS = s.number("speed_washout_s");
        if (!(st.speedWashoutS > 0.0) || !std::isfinite(st.speedWashoutS)) s.fail("must be a finite time > 0 s", "speed_washout_s");
    }
    if (s.has("power_delays")) {
        // A version-2 reader would run the controller without its power:
        // the writer puts the power in version 3 only, and so must a file.
        if (f.integer("version", 0, 1000000) < kModelVersionLatest)
            s.fail("is a version-3 field (the controller's power input): the document says version " +
                       std::to_string(f.integer("version", 0, 1000000)),
                   "power_delays");
        st.powerDelays = s.integer("power_delays", 0, 50);
        st.powerWashoutS = s.number("power_washout_s");
        if (!(st.powerWashoutS > 0.0) || !std::isfinite(st.powerWashoutS)) s.fail("must be a finite time > 0 s", "power_washout_s");
        st.powerScalePu = s.number("power_scale_pu");
        if (!(st.powerScalePu > 0.0) || !std::isfinite(st.powerScalePu)) s.fail("must be > 0 pu", "power_scale_pu");
    }
    const double h = s.number("sample_time_s");
    if (!(h > 0.0)) s.fail("must be > 0", "sample_time_s");
    const double scale = s.number("dw_scale_pu");
    if (!(scale > 0.0)) s.fail("must be > 0", "dw_scale_pu");
    const double lo = s.number("upss_min_pu"), hi = s.number("upss_max_pu");
    if (!(hi > lo)) s.fail("must be > upss_min_pu", "upss_max_pu");
    NeuralController c(st, h, scale, lo, hi);
    readNetwork(f, c.network());
    return c;
}

void saveModel(const std::string& path, const json& model) {
    const std::filesystem::path p(path);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) throw ModelFileError(path + ": cannot write");
        out << std::setw(1) << model << "\n";
        if (!out) throw ModelFileError(path + ": write failed");
    }
    std::filesystem::rename(tmp, path);  // a reader never sees half a model
}

json readModel(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ModelFileError(path + ": cannot open");
    try {
        return json::parse(in);
    } catch (const json::parse_error& e) {
        throw ModelFileError(path + ": not valid JSON (" + std::string(e.what()) + ")");
    }
}

NarxIdentifier loadIdentifier(const std::string& path) {
    try {
        return identifierFromJson(readModel(path), path);
    } catch (const std::invalid_argument& e) {
        throw ModelFileError(path + ": " + e.what());
    }
}

NeuralController loadController(const std::string& path) {
    try {
        return controllerFromJson(readModel(path), path);
    } catch (const std::invalid_argument& e) {
        throw ModelFileError(path + ": " + e.what());
    }
}

AnnModel loadModelDirectory(const std::string& dir) {
    const std::filesystem::path d(dir);
    if (!std::filesystem::is_directory(d)) throw ModelFileError(dir + ": not a directory (expected identifier.json and controller.json in it)");
    AnnModel m{loadIdentifier((d / "identifier.json").string()), loadController((d / "controller.json").string())};
    if (std::abs(m.identifier.sampleTimeS() - m.controller.sampleTimeS()) > 1e-12)
        throw ModelFileError(dir + ": the identifier's sample time differs from the controller's");
    return m;
}

nlohmann::json toJson(const IdentifierTrainingSettings& s) {
    return {{"delays", s.structure.delays},
            {"hidden", s.structure.hiddenNeurons},
            {"train_fraction", s.trainFraction},
            {"validation_fraction", s.validationFraction},
            {"seed", s.seed},
            {"restarts", s.restarts},
            {"lm",
             {{"mu", s.lm.mu},
              {"mu_decrease", s.lm.muDecrease},
              {"mu_increase", s.lm.muIncrease},
              {"mu_max", s.lm.muMax},
              {"max_epochs", s.lm.maxEpochs},
              {"min_gradient", s.lm.minGradient},
              {"max_validation_failures", s.lm.maxValidationFailures},
              {"goal_mse", s.lm.goalMse}}}};
}

IdentifierTrainingSettings identifierSettingsFromJson(const nlohmann::json& j, const std::string& source) {
    IdentifierTrainingSettings s;
    std::string field;
    auto num = [&](const nlohmann::json& o, const char* key, const std::string& path) -> const nlohmann::json& {
        field = path + key;
        if (!o.is_object() || !o.contains(key) || !o.at(key).is_number())
            throw ModelFileError(source + ": " + field + ": missing or not a number");
        return o.at(key);
    };
    s.structure.delays = num(j, "delays", "").get<int>();
    s.structure.hiddenNeurons = num(j, "hidden", "").get<int>();
    s.trainFraction = num(j, "train_fraction", "").get<double>();
    s.validationFraction = num(j, "validation_fraction", "").get<double>();
    s.seed = num(j, "seed", "").get<std::uint64_t>();
    s.restarts = num(j, "restarts", "").get<int>();
    if (!j.contains("lm")) throw ModelFileError(source + ": lm: missing");
    const auto& lm = j.at("lm");
    s.lm.mu = num(lm, "mu", "lm.").get<double>();
    s.lm.muDecrease = num(lm, "mu_decrease", "lm.").get<double>();
    s.lm.muIncrease = num(lm, "mu_increase", "lm.").get<double>();
    s.lm.muMax = num(lm, "mu_max", "lm.").get<double>();
    s.lm.maxEpochs = num(lm, "max_epochs", "lm.").get<int>();
    s.lm.minGradient = num(lm, "min_gradient", "lm.").get<double>();
    s.lm.maxValidationFailures = num(lm, "max_validation_failures", "lm.").get<int>();
    s.lm.goalMse = num(lm, "goal_mse", "lm.").get<double>();
    if (s.structure.delays < 1 || s.structure.hiddenNeurons < 1 || s.restarts < 1 || s.lm.maxEpochs < 1)
        throw ModelFileError(source + ": delays, hidden, restarts and lm.max_epochs must be >= 1");
    return s;
}

nlohmann::json toJson(const PredictionError& e) {
    return {{"nrmse", e.nrmse}, {"rmse_pu", e.rmsePu}, {"max_abs_pu", e.maxAbsPu},
            {"persistence_nrmse", e.persistenceNrmse}, {"diverged", e.diverged}};
}

nlohmann::json trainingRecord(const IdentifierTrainingReport& rep, std::uint64_t seed) {
    return {{"algorithm", "levenberg-marquardt"}, {"seed", seed},
            {"epochs", rep.lm.epochs},          {"best_epoch", rep.lm.bestEpoch},
            {"stop_reason", rep.lm.stopReason}, {"wall_s", rep.wallS},
            {"one_step_test", toJson(rep.oneStepTest)}, {"free_run_test", toJson(rep.freeRunTest)}};
}

}  // namespace stabnet::stabilizers::ann
