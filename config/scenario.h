// A scenario: one SMIB plant, its operating point, the disturbances, the
// simulation settings and the co-simulation settings (the external
// stabilizer), as read from a YAML file (docs/SCENARIOS.md). This layer sits
// above plant/ and stabilizers/: it knows both, they know nothing of it.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "plant/plant_config.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::config {

// Bad scenario input. what() reads "FILE:LINE:COLUMN: FIELD: why".
class ScenarioError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// How the plant exchanges with external (sampled) stabilizers.
struct CosimSettings {
    double exchangeStepS = 0.01;        // h, s
    unsigned computationDelaySteps = 0;  // u(k - d) is applied over step k (a digital PSS's latency)
    double outputLimitPu = 1.0;          // |u| above this is out of range
    enum class BadValuePolicy { HoldZero, HoldLast } badValuePolicy = BadValuePolicy::HoldZero;
    double stabilizerTimeoutS = 10.0;    // no answer for this long aborts the run
    double retransmitAfterS = 0.02;      // an answer missing this long: the plant sends its state again
    // An answer later than this after its state was first sent is counted
    // as a deadline miss (the lockstep still waits for it, up to `timeout`,
    // so the trajectory does not change). 0: the exchange step, the time a
    // real-time plant would give it.
    double answerDeadlineS = 0.0;
    double effectiveAnswerDeadlineS() const { return answerDeadlineS > 0.0 ? answerDeadlineS : exchangeStepS; }
    stabilizers::StabilizerConfig stabilizer;
    // A stabilizer's process found dead (its DDS liveliness lease ran out):
    //   wait      go on sending the state until it (or a restarted service
    //             with its id) answers, up to `timeout`; then abort
    //   fallback  from that step on, the plant's own `fallback_stabilizer`
    //             (stepped on every state from step 0, so it takes over warm)
    //             answers in its place, to the end of the run
    //   abort     end the run at once
    enum class LostStabilizerPolicy { Wait, Fallback, Abort } onStabilizerLost = LostStabilizerPolicy::Wait;
    std::optional<stabilizers::StabilizerConfig> fallbackStabilizer;  // required by fallback
};

// A scenario file: the plant (plant::PlantConfig), how it exchanges with
// an external stabilizer (cosim), and where it came from.
struct Scenario : plant::PlantConfig {
    std::string sourceFile;
    std::string name;
    std::string description;
    double baseMva = 0.0;  // informational
    double baseKv = 0.0;   // informational
    CosimSettings cosim;
    std::string text;  // the file as read, so it can travel to other services
};

// YAML text of a configuration tree, doubles with 17 significant digits.
std::string emitYaml(const YAML::Node& root);

// Reads and validates a scenario. Throws ScenarioError naming file, line and field.
// text is the file's text as read.
Scenario loadScenario(const std::string& path);
Scenario parseScenario(const std::string& yamlText, const std::string& nameForErrors);
// A scenario's tree already loaded (and edited: composeScenario's sweep
// values); text is written from the struct read.
Scenario parseScenarioTree(const YAML::Node& root, const std::string& nameForErrors);

// The whole scenario file: every key the reader reads (config/plant_yaml.h
// for the plant's sections, config/stabilizer_yaml.h for cosim.stabilizer),
// so parseScenario(emitYaml(toYaml(s))) gives s back, double for double.
// cosim is left out when all its settings are the defaults.
YAML::Node toYaml(const Scenario& s);
YAML::Node toYaml(const CosimSettings& c);

// Sets cosim.stabilizer as the reader would have read it from the written
// section: the ann model directory made absolute, an excitation signal
// sized to the run (exchange steps + 1). Does not touch text. Checks what
// the reader checks across sections (a known kind, the ids' lengths, no
// embedded PSS beside it): a ScenarioError naming s.sourceFile and the field.
void setStabilizer(Scenario& s, const stabilizers::StabilizerConfig& stabilizer);

// The scenario with its cosim.stabilizer replaced by `stabilizer` (as
// setStabilizer) and its text written again from the struct, which is what
// travels to the services; `why` goes into its source name for errors
// ("with its identification signal").
Scenario withStabilizer(const Scenario& s, const stabilizers::StabilizerConfig& stabilizer, const std::string& why);

// Builds the plant for a scenario and initialises it at its operating point;
// an operating point the plant cannot reach is a ScenarioError naming the file.
std::unique_ptr<plant::SmibPlant> buildPlant(const Scenario& s);
std::unique_ptr<plant::Simulation> buildSimulation(const Scenario& s);

}  // namespace stabnet::config
