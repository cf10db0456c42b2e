// A YAML mapping reader for stabnet's configuration files (scenarios,
// experiments): it remembers which keys were read, so finish() can report
// a misspelt key as an error instead of silently using a default, and every
// error names the file, the line and column, and the dotted field.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/param_error.h"
#include "config/scenario.h"  // ScenarioError
#include "control/blocks.h"

namespace stabnet::config {

// Reads one YAML mapping, remembers which keys were used, and reports unknown
// or missing keys and wrong types with the file, line and field path.
class MapReader {
public:
    MapReader(const YAML::Node& node, std::string path, const std::string& file)
        : node_(node), path_(std::move(path)), file_(file) {
        if (!node_.IsMap()) fail(node_.Mark(), path_, "must be a mapping of keys to values");
        // Keys are names: a list or mapping used as a key ("[a, b]: 1", "? {x: 1}")
        // is refused here, so that every later reading of a key is a plain string.
        for (auto it = node_.begin(); it != node_.end(); ++it)
            if (!it->first.IsScalar())
                fail(it->first.Mark(), path_, "a key must be a plain name, not a list or a mapping");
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
    // Every key asked about is a key this section knows: finish() suggests
    // the nearest of them for a misspelt one.
    bool has(const std::string& key) const {
        asked_.insert(key);
        return static_cast<bool>(node_[key]);
    }
    YAML::Mark mark() const { return node_.Mark(); }
    const std::string& file() const { return file_; }
    const std::string& path() const { return path_; }

    double number(const std::string& key) {
        if (!has(key)) failMissing(key);
        return toNumber(key);
    }
    double number(const std::string& key, double fallback) { return has(key) ? toNumber(key) : fallback; }
    std::optional<double> optionalNumber(const std::string& key) {
        if (!has(key)) return std::nullopt;
        return toNumber(key);
    }
    std::string text(const std::string& key) {
        if (!has(key)) failMissing(key);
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
        if (!has(key)) failMissing(key);
        used_.insert(key);
        return node_[key];
    }
    std::optional<YAML::Node> optionalChild(const std::string& key) {
        if (!has(key)) return std::nullopt;
        used_.insert(key);
        return node_[key];
    }
    void ignore(const std::string& key) {
        asked_.insert(key);
        used_.insert(key);
    }

    // A required key that is not there; when a key of the section is near
    // it, that one is probably it, misspelt ('Xdd' at line 7 for 'Xd').
    [[noreturn]] void failMissing(const std::string& key) const {
        // Only keys not read yet as themselves, the nearest of them.
        std::string suspect;
        YAML::Mark where;
        std::size_t best = std::numeric_limits<std::size_t>::max();
        for (auto it = node_.begin(); it != node_.end(); ++it) {
            const std::string present = it->first.as<std::string>();
            if (present == key || used_.count(present) || !near(present, key)) continue;
            const std::size_t dist = editDistance(present, key);
            if (dist < best) {
                best = dist;
                suspect = present;
                where = it->first.Mark();
            }
        }
        if (suspect.empty()) fail(node_.Mark(), field(key), "missing (required)");
        fail(node_.Mark(), field(key),
             "missing (required); is '" + suspect + "'" + (where.is_null() ? "" : " at line " + std::to_string(where.line + 1)) +
                 " a misspelling of it?");
    }

    // Every key must have been read: a misspelt key is an error, not a
    // default. The error names the nearest key of this section, if one is
    // near (did you mean 'KA'?).
    void finish() const {
        for (auto it = node_.begin(); it != node_.end(); ++it) {
            const std::string key = it->first.as<std::string>();
            if (used_.count(key)) continue;
            const std::string near = nearestKey(key);
            fail(it->first.Mark(), field(key), near.empty() ? "unknown key" : "unknown key (did you mean '" + near + "'?)");
        }
    }

private:
    // Edit distance (insertions, deletions, substitutions, and a swap of two
    // neighbours: "TA" for "AT"), ignoring case.
    static std::size_t editDistance(const std::string& a, const std::string& b) {
        const auto low = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
        std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
        for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
        for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
        for (std::size_t i = 1; i <= a.size(); ++i)
            for (std::size_t j = 1; j <= b.size(); ++j) {
                const std::size_t cost = low(a[i - 1]) == low(b[j - 1]) ? 0 : 1;
                d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
                if (i > 1 && j > 1 && low(a[i - 1]) == low(b[j - 2]) && low(a[i - 2]) == low(b[j - 1]))
                    d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
            }
        return d[a.size()][b.size()];
    }
    // Whether `written` looks like a misspelling of `known`: the same but for
    // case; or at most a third of the known key's letters off (at least
    // one). Between two keys of one or two letters only case or a swap
    // counts ("bt" for "TB"): one letter off would make every short key
    // near every other ("P" and "Q").
    static bool near(const std::string& written, const std::string& known) {
        const std::size_t dist = editDistance(written, known);
        if (dist == 0) return true;  // case only
        if (written.size() < 3 && known.size() < 3)
            return written.size() == 2 && known.size() == 2 && dist == 1 &&
                   std::tolower(static_cast<unsigned char>(written[0])) == std::tolower(static_cast<unsigned char>(known[1])) &&
                   std::tolower(static_cast<unsigned char>(written[1])) == std::tolower(static_cast<unsigned char>(known[0]));
        return dist <= std::max<std::size_t>(1, known.size() / 3);
    }
    // The known key nearest to a misspelt one, if one is near. Ties go to
    // the first in order.
    std::string nearestKey(const std::string& key) const {
        std::string best;
        std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
        for (const std::string& k : asked_) {
            if (k == key || !near(key, k)) continue;
            const std::size_t dist = editDistance(key, k);
            if (dist < bestDistance) {
                bestDistance = dist;
                best = k;
            }
        }
        return best;
    }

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
    mutable std::set<std::string> asked_;
};


// Model names and choices are read case-insensitively ("GENROU", "genrou").
inline std::string lowerCase(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Runs a parameter struct's validate() and turns its ParamError into a
// ScenarioError at the line of the offending key (or of the section if the
// key is absent).
template <class F>
void validateAt(const MapReader& r, F&& validate) {
    try {
        validate();
    } catch (const ParamError& e) {
        // The field may be nested ("saturation.Asat"): point at the top key.
        const std::string top = e.field().substr(0, e.field().find('.'));
        if (r.has(top)) r.failAt(top, e.field() == top ? e.why() : e.field().substr(top.size() + 1) + ": " + e.why());
        r.fail(r.mark(), r.field(e.field()), e.why());
    } catch (const control::BlockParameterError& e) {
        r.fail(r.mark(), r.path(), e.what());
    }
}

}  // namespace stabnet::config
