// A stabilizer file: one stabilizer's settings on their own, as
// `stabnet tune-cpss` writes them and an experiment's stabilizer entry names
// them ({name: cpss_tuned, kind: cpss, file: cpss_tuned.yaml}):
//
//   kind: cpss
//   K: 31.2
//   Tw: 1.4
//   T1: 0.2
//   T2: 0.05
//   T3: 0
//   T4: 0
//   VSmax: 0.1
//   VSmin: -0.1
//   tuning: {...}      # optional: how the settings were found (not read back)
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "control/lead_lag_pss_params.h"

namespace stabnet::config {

struct CpssStabilizerFile {
    control::LeadLagPssParams leadLag;
    YAML::Node tuning;  // null when absent
};

// Throws ScenarioError naming the file, line and field (an unknown key, a kind
// other than cpss, a parameter out of range).
CpssStabilizerFile loadCpssStabilizerFile(const std::string& path);
// The file's text (doubles with 17 significant digits: it loads back exactly).
std::string cpssStabilizerFileText(const control::LeadLagPssParams& p, const YAML::Node& tuning = YAML::Node());

}  // namespace stabnet::config
