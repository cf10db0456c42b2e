#include "config/stabilizer_file.h"

#include "common/text_file.h"
#include "config/map_reader.h"
#include "config/stabilizer_yaml.h"

namespace stabnet::config {

CpssStabilizerFile loadCpssStabilizerFile(const std::string& path) {
    std::string text;
    try {
        text = readTextFile(path);
    } catch (const FileReadError& e) {
        throw ScenarioError(e.what());
    }
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        throw ScenarioError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    MapReader r(root, "", path);
    const std::string kind = lowerCase(r.text("kind"));
    if (kind != "cpss") r.failAt("kind", "a stabilizer file holds kind cpss, not '" + kind + "'");
    CpssStabilizerFile f;
    f.leadLag = readLeadLagPss(r);
    if (auto t = r.optionalChild("tuning")) {
        if (!t->IsMap()) r.failAt("tuning", "must be a mapping (the record of how the settings were found)");
        f.tuning = *t;
    }
    r.finish();
    return f;
}

std::string cpssStabilizerFileText(const control::LeadLagPssParams& p, const YAML::Node& tuning) {
    YAML::Node n;
    n["kind"] = "cpss";
    writeLeadLagPss(n, p);
    if (tuning && !tuning.IsNull()) n["tuning"] = tuning;
    return emitYaml(n);
}

}  // namespace stabnet::config
