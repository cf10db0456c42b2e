// An experiment: the study's whole job in one YAML file (docs/EXPERIMENTS.md).
// It names scenario files for each phase, the stabilizers to compare, the
// training seeds and an optional operating-point sweep; the orchestrator
// composes one scenario per run from them.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/cpss_tuning.h"
#include "config/scenario.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/free_run_training.h"
#include "stabilizers/ann/horizon_training.h"
#include "stabilizers/ann/identifier_training.h"

namespace stabnet::config {

using IdentificationSignal = stabilizers::ann::ExcitationSignal;

// Values set in every scenario of one operating point, by dotted path
// ("operating_point.P", "exciter.KA", "network.circuits.1.X").
struct SweepPoint {
    std::string label = "nominal";
    std::map<std::string, double> set;
};

// The neural PSS trained over a horizon (method: horizon): its own sample
// time, an identifier of several channels refined in free run, a controller
// warm-started by imitating the CPSS and then trained through the frozen
// identifier, each update kept only if the plant says it is better
// (docs/ANN.md).
struct HorizonVariant {
    double sampleTimeS = 0.04;
    stabilizers::ann::PlantModelTrainingSettings identifier;
    stabilizers::ann::HorizonSettings horizon;
    int rounds = 6;             // keep-if-better rounds
    int backtracks = 2;         // halvings of a rejected update before a round gives up
    double dwScalePu = 0.01;
    // Tw of the washout on the controller's speed input (s); 0: none (dw itself).
    double speedWashoutS = 0.0;
    // The controller's inputs: speed samples x(k..k-m) and its own past
    // outputs u(k-1..k-p); 0 output delays: no feedback of its own output.
    int controllerSpeedDelays = 2, controllerOutputDelays = 2;
    // The controller's power input, the electrical power washed out
    // xp(k..k-q) (as PSS2B's second input): q = powerDelays, -1: none.
    int powerDelays = -1;
    double powerWashoutS = 2.0;  // PSS2B's Tw3 in IEEE 421.5's sample data
    double powerScalePu = 0.1;
    // A candidate whose loop, linearised at rest at a training point, has an
    // oscillatory mode damped less than this is refused like a worse one.
    double minDampingRatio = 0.05;
    // The CPSS the controller imitates first: a cpss entry of
    // validation.stabilizers (a tuned one is tuned before); empty: the
    // identification scenario's CPSS.
    std::string imitate;
    // Imitations tried from other initial weights while the loop has a mode
    // damped below minDampingRatio (or a training run is unstable).
    int imitationRestarts = 3;
    // imitation_choice: lowest_itae makes every attempt and starts from the
    // passing one whose training runs have the lowest ITAE on the plant;
    // first_passing (false) stops at the first that passes.
    bool imitationLowestItae = false;
    // An attempt whose fit of the CPSS's output on the imitation's held-out
    // block has an NRMSE above this fails like an under-damped one
    // (infinity: no bound).
    double imitationMaxUNrmse = std::numeric_limits<double>::infinity();
    // Identify again in the imitated controller's loop (a multisine added to
    // its output) and fit the identifier on both loops' records.
    bool refitIdentifier = false;
    // Identify also in the loop of the CPSS imitated (`imitate`), and imitate
    // on those records too.
    bool identifyWithTeacher = false;
    // Imitate also on the imitated CPSS's responses to the training
    // disturbances at every training point (held over Ts).
    bool imitateOnTrainingRuns = false;
    // Imitate also on this many synthetic swings (8 s each; 0: none).
    int imitationSwings = 0;
};

// A neural controller trained one way (the published 1-step, an N-step
// online; or over a horizon): a name and its settings.
struct ControllerVariant {
    std::string name;
    stabilizers::ann::ControllerTrainingSettings training;  // online methods
    std::optional<HorizonVariant> horizonMethod;            // method: horizon
};

// A cpss entry the orchestrator tunes (its tuning phase) before validation:
// K, T1, T2 from the entry named `from`, optimised on the experiment's
// training scenarios (analysis/cpss_tuning.h).
struct CpssTuning {
    std::string from;  // a cpss entry with its parameters given (inline or in a file)
    analysis::CpssTuningSettings settings;
};

// One entry of the comparison.
struct StabilizerEntry {
    std::string name;   // column in the report
    std::string kind;   // none, cpss, pss1a, pss2b, ieeest, ann
    std::optional<control::LeadLagPssParams> leadLag;  // cpss; the fallback for ann; a tuned entry: its start until tuned
    std::string variant;  // ann: which controller variant
    stabilizers::ann::AssuranceSettings assurance;
    // pss1a, pss2b, ieeest. Last and with an initialiser: entries are brace-initialised without it.
    std::optional<control::StandardPssParams> standardPss = std::nullopt;

    // This entry as a scenario's cosim.stabilizer: an ann's model from a
    // directory, or (over DDS) a model published under annModelId.
    stabilizers::StabilizerConfig stabilizerConfig(const std::string& annModelDir = "",
                                                   const std::string& annModelId = "") const;
};

// What the report compares (the `report` section; every entry optional: an
// empty name, or a name that is not among the validation stabilizers, gives
// no column). The thresholds are the targets the candidate is checked
// against (docs/EXPERIMENTS.md).
struct ReportSettings {
    std::string baseline;        // the reference CPSS (Kundur's settings)
    std::string tunedBaseline;   // the CPSS tuned on the training data
    std::string candidate;       // the stabilizer the targets table is about
    double settlingRatioMax = 0.6;  // candidate / baseline, settling into 2 %, each study scenario, every seed
    double itaeRatioMax = 0.5;      // candidate / baseline, ITAE, each study scenario, every seed
};

// A commercial simulator's response (a PowerFactory result export, say) for
// one validation scenario, drawn on the report's figure of that scenario
// beside stabnet's runs and compared with one of them
// (validation.overlays, docs/EXPERIMENTS.md; the file's columns:
// formats/simulator_record.h).
struct ValidationOverlay {
    std::string scenario;    // a validation or held-out file's stem, as the report's section names it
    std::string stabilizer;  // the validation entry whose run it is compared with (its first seed's)
    std::string point;       // the operating point's label (default: the first point's)
    std::string file;        // the record, resolved against the experiment file's folder
    std::string label;       // legend and report text
};

struct Experiment {
    std::string sourceFile;
    std::string name, description;
    std::string identificationScenario;  // resolved paths
    IdentificationSignal signal;
    stabilizers::ann::IdentifierTrainingSettings identifier;
    std::vector<std::string> trainingScenarios;
    // The operating points every training runs at (controller.training_points;
    // default: the files' own): the horizon-trained controller and the tuned CPSS.
    std::vector<SweepPoint> trainingPoints = {SweepPoint{}};
    int episodes = 3;
    double upssLimitPu = 0.1;
    std::vector<ControllerVariant> variants;
    std::vector<std::string> validationScenarios;  // the study's disturbances (validation.scenarios)
    std::vector<std::string> heldOutScenarios;     // held-out cases (validation.held_out), none used in training
    // Starts of a validation run whose plant or stabilizer process is lost
    // mid-run (validation.run_attempts; 1: such a run fails the experiment).
    int runAttempts = 3;
    std::vector<StabilizerEntry> stabilizers;
    std::vector<ValidationOverlay> overlays;       // validation.overlays
    std::map<std::string, CpssTuning> cpssTunings;  // by entry name: the cpss entries with a tune section
    ReportSettings report;
    std::vector<std::uint64_t> seeds = {1, 2, 3};
    std::vector<SweepPoint> points = {SweepPoint{}};
    std::string text;  // the file as read
};

// A validation file's role, as the report and metrics.json name it.
inline constexpr const char* kRoleStudy = "study";
inline constexpr const char* kRoleHeldOut = "held_out";

// Throws ScenarioError naming file, line and field; also when a validation
// or held-out file is a training or identification file, or is listed both
// as a study scenario and as a held-out case.
Experiment loadExperiment(const std::string& path);
// Whether a YAML file is an experiment (has a top-level `experiment` key).
bool isExperimentFile(const std::string& path);

// The scenario of one run: `file` with the operating point's values set and,
// when `stabilizer` is given, its cosim.stabilizer replaced (ann models at
// annModelDir). `runName` becomes the scenario's name.
// For DDS runs an ann stabilizer gets annModelId (a model published on the
// model_parameters topic) instead of a directory.
Scenario composeScenario(const std::string& file, const SweepPoint& point, const std::string& runName,
                                const StabilizerEntry* stabilizer = nullptr, const std::string& annModelDir = "",
                                const std::string& annModelId = "");

}  // namespace stabnet::config
