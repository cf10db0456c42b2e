// A scenario: one SMIB plant, its operating point, the disturbances and the
// simulation settings, as read from a YAML file (docs/SCENARIOS.md).
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "plant/events.h"
#include "plant/exciter/sexs.h"
#include "plant/exciter/static_exciter.h"
#include "plant/governor/tgov1.h"
#include "plant/machine/field_circuit.h"
#include "plant/machine/gencls.h"
#include "plant/machine/genrou.h"
#include "plant/machine/two_axis.h"
#include "plant/network/network.h"
#include "plant/simulation.h"
#include "plant/smib.h"
#include "stabilizers/lead_lag_pss_params.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::plant {

// Bad scenario input. what() reads "FILE:LINE:COLUMN: FIELD: why".
class ScenarioError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct NoExciter {};
struct ConstantGovernor {};
struct NoPss {};

// How the plant exchanges with external (sampled) stabilizers.
struct CosimSettings {
    double exchangeStepS = 0.01;        // h, s
    unsigned computationDelaySteps = 0;  // u(k - d) is applied over step k (a digital PSS's latency)
    double outputLimitPu = 1.0;          // |u| above this is out of range
    enum class BadValuePolicy { HoldZero, HoldLast } badValuePolicy = BadValuePolicy::HoldZero;
    double stabilizerTimeoutS = 10.0;    // no answer for this long aborts the run
    double retransmitAfterS = 0.02;      // an answer missing this long: the plant sends its state again
    stabilizers::StabilizerConfig stabilizer;
};

struct Scenario {
    std::string sourceFile;
    std::string name;
    std::string description;
    double frequencyHz = 60.0;
    double baseMva = 0.0;  // informational
    double baseKv = 0.0;   // informational
    OperatingPoint operatingPoint;
    std::variant<GenclsParams, FieldCircuitParams, TwoAxisParams, GenrouParams> machine;
    std::variant<NoExciter, StaticExciterParams, SexsParams> exciter;
    std::variant<ConstantGovernor, Tgov1Params> governor;
    std::variant<NoPss, stabilizers::LeadLagPssParams> pss;
    NetworkParams network;
    std::vector<Event> events;
    SimulationSettings simulation;
    CosimSettings cosim;
    std::string text;  // the file as read, so it can travel to other services

    std::string machineModelName() const;
    bool hasEmbeddedPss() const { return std::holds_alternative<stabilizers::LeadLagPssParams>(pss); }
};

// Reads and validates a scenario. Throws ScenarioError naming file, line and field.
Scenario loadScenario(const std::string& path);
Scenario parseScenario(const std::string& yamlText, const std::string& nameForErrors);

// Builds the plant for a scenario and initialises it at its operating point.
std::unique_ptr<SmibPlant> buildPlant(const Scenario& s);
std::unique_ptr<Simulation> buildSimulation(const Scenario& s);

}  // namespace stabnet::plant
