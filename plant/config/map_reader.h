// A YAML mapping reader for stabnet's configuration files (scenarios,
// experiments): it remembers which keys were read, so finish() can report
// a misspelt key as an error instead of silently using a default, and every
// error names the file, the line and column, and the dotted field.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "plant/config/scenario.h"  // ScenarioError

namespace stabnet::plant {

// Reads one YAML mapping, remembers which keys were used, and reports unknown
// or missing keys and wrong types with the file, line and field path.
class MapReader {
public:
    MapReader(const YAML::Node& node, std::string path, const std::string& file)
        : node_(node), path_(std::move(path)), file_(file) {
        if (!node_.IsMap()) fail(node_.Mark(), path_, "must be a mapping of keys to values");
    }

    [[noreturn]] void fail(const YAML::Mark& m, const std::string& field, const std::string& why) const {
        std::ostringstream s;
        s << file_;
        if (!m.is_null()) s << ":" << m.line + 1 << ":" << m.column + 1;
        s << ": " << field << ": " << why;
        throw ScenarioError(s.str());
    }
    [[noreturn]] void failAt(const std::string& key, const std::string& why) const {
        const YAML::Node n = node_[key];
        fail(n ? n.Mark() : node_.Mark(), field(key), why);
    }
    std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
    YAML::Mark mark() const { return node_.Mark(); }
    const std::string& file() const { return file_; }
    const std::string& path() const { return path_; }

    double number(const std::string& key) {
        if (!has(key)) fail(node_.Mark(), field(key), "missing (required)");
        return toNumber(key);
    }
    double number(const std::string& key, double fallback) { return has(key) ? toNumber(key) : fallback; }
    std::optional<double> optionalNumber(const std::string& key) {
        if (!has(key)) return std::nullopt;
        return toNumber(key);
    }
    std::string text(const std::string& key) {
        if (!has(key)) fail(node_.Mark(), field(key), "missing (required)");
        return toText(key);
    }
    std::string text(const std::string& key, const std::string& fallback) { return has(key) ? toText(key) : fallback; }
    bool flag(const std::string& key, bool fallback) {
        if (!has(key)) return fallback;
        used_.insert(key);
        try {
            return node_[key].as<bool>();
        } catch (const YAML::Exception&) {
            failAt(key, "must be true or false");
        }
    }
    YAML::Node child(const std::string& key) {
        if (!has(key)) fail(node_.Mark(), field(key), "missing (required)");
        used_.insert(key);
        return node_[key];
    }
    std::optional<YAML::Node> optionalChild(const std::string& key) {
        if (!has(key)) return std::nullopt;
        used_.insert(key);
        return node_[key];
    }
    void ignore(const std::string& key) { used_.insert(key); }

    // Every key must have been read: a misspelt key is an error, not a default.
    void finish() const {
        for (auto it = node_.begin(); it != node_.end(); ++it) {
            const std::string key = it->first.as<std::string>();
            if (!used_.count(key)) fail(it->first.Mark(), field(key), "unknown key");
        }
    }

private:
    double toNumber(const std::string& key) {
        used_.insert(key);
        const YAML::Node n = node_[key];
        double v = 0.0;
        try {
            if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
            v = n.as<double>();
        } catch (const YAML::Exception&) {
            failAt(key, "must be a number");
        }
        if (!std::isfinite(v)) failAt(key, "must be a finite number");
        return v;
    }
    std::string toText(const std::string& key) {
        used_.insert(key);
        const YAML::Node n = node_[key];
        if (!n.IsScalar()) failAt(key, "must be a string");
        return n.as<std::string>();
    }

    YAML::Node node_;
    std::string path_;
    std::string file_;
    std::set<std::string> used_;
};


// The lead-lag PSS keys (K, Tw, T1..T4, VSmax, VSmin) of a CPSS section.
inline stabilizers::LeadLagPssParams readLeadLagPss(MapReader& r) {
    stabilizers::LeadLagPssParams p;
    p.gain = r.number("K");
    p.tWashoutS = r.number("Tw");
    p.t1S = r.number("T1");
    p.t2S = r.number("T2");
    p.t3S = r.number("T3", 0.0);
    p.t4S = r.number("T4", 0.0);
    p.vsMaxPu = r.number("VSmax");
    p.vsMinPu = r.number("VSmin");
    return p;
}

// An identification signal: an experiment's identification.signal or a
// scenario's cosim.stabilizer.excitation (same keys; `seed` only in the
// scenario, where the experiment's seeds have put it).
inline stabilizers::ann::ExcitationSignal readExcitationSignal(MapReader& s, bool seedAllowed) {
    stabilizers::ann::ExcitationSignal x;
    const std::string kind = s.text("kind", "multisine");
    if (kind == "prbs") x.kind = stabilizers::ann::ExcitationSignal::Kind::Prbs;
    else if (kind != "multisine") s.failAt("kind", "must be multisine or prbs");
    x.bandLowHz = s.number("band_low_Hz", x.bandLowHz);
    x.bandHighHz = s.number("band_high_Hz", x.bandHighHz);
    x.multisine.levelMinPu = x.prbs.levelMinPu = s.number("min", -0.05);
    x.multisine.levelMaxPu = x.prbs.levelMaxPu = s.number("max", 0.05);
    x.multisine.sinusoids = static_cast<int>(s.number("sinusoids", 30));
    x.multisine.trials = static_cast<int>(s.number("trials", 10));
    if (seedAllowed) {
        const double seed = s.number("seed", 1.0);
        if (!(seed >= 0.0) || seed != std::floor(seed)) s.failAt("seed", "must be a whole number >= 0");
        x.multisine.seed = static_cast<std::uint64_t>(seed);
    } else if (s.has("seed")) {
        s.failAt("seed", "is set per run from the experiment's seeds");
    }
    return x;
}

// The same, as YAML, for a scenario's text.
inline YAML::Node excitationYaml(const stabilizers::ann::ExcitationSignal& x) {
    YAML::Node n;
    n["kind"] = x.kind == stabilizers::ann::ExcitationSignal::Kind::Prbs ? "prbs" : "multisine";
    n["band_low_Hz"] = x.bandLowHz;
    n["band_high_Hz"] = x.bandHighHz;
    n["min"] = x.multisine.levelMinPu;
    n["max"] = x.multisine.levelMaxPu;
    n["sinusoids"] = x.multisine.sinusoids;
    n["trials"] = x.multisine.trials;
    n["seed"] = x.multisine.seed;
    return n;
}

}  // namespace stabnet::plant
