// The experiment's report: metrics.json, figures (gnuplot, PNG and SVG),
// report.md and a self-contained report.html, all in the run directory.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "config/experiment.h"
#include "orchestrator/metrics.h"
#include "services/lockstep.h"

namespace stabnet::orchestrator {

struct VariantArtifacts {
    std::string name, modelDir, trainingCsv;
    nlohmann::json training;
};

struct SeedArtifacts {
    std::uint64_t seed = 0;
    std::string dir, identificationCsv, identifierValidationCsv;
    std::vector<double> linesHz;
    nlohmann::json identifierTraining;
    std::vector<VariantArtifacts> variants;
};

struct RunRecord {
    std::string name, point, scenario, stabilizer, kind;
    std::string role = config::kRoleStudy;  // study or held_out: the experiment's validation list it came from
    std::uint64_t seed = 0;  // 0: not a trained stabilizer
    double upssLimitPu = 0.0;
    RunMetrics metrics;
    std::string outcome, reason, tracePath;
    std::vector<std::string> events;  // the stabilizer's events (supervisor hand-overs), one text each
    std::string via;                  // direct, or the DDS services that ran it
    services::SampleCounters counters;
    std::vector<std::string> requeued;  // why each earlier start of it ended (a service lost), if any
};

// The closed-loop damping of the electromechanical mode (orchestrator/damping.h computes it).
struct DampingCell {
    std::string stabilizer;
    std::uint64_t seed = 0;   // 0: not a trained stabilizer
    bool available = false;   // the stabilizer has a small-signal model and the analysis ran
    double dampingRatio = 0.0, frequencyHz = 0.0;
    std::string note;         // why not available
};

// One operating point: the validation files (and sweep point) whose plant
// before the first disturbance is the same (events and simulation settings
// do not change the linearisation).
struct DampingRow {
    std::string point;                   // the sweep point's label
    std::string operatingPoint;          // "P = 0.9 pu, Q = 0.3 pu, Et = 1 pu; circuits X 0.5, 0.93 pu"
    std::vector<std::string> scenarios;  // the files' stems sharing it
    std::vector<DampingCell> cells;      // per stabilizer (and seed), in the experiment's order
};

struct ReportData {
    const config::Experiment* experiment = nullptr;
    std::string runDir;
    std::vector<SeedArtifacts> seeds;
    std::vector<RunRecord> runs;
    std::vector<DampingRow> damping;  // empty: not computed (no table)
};

// Writes everything; returns the three paths.
void writeReport(const ReportData& data, bool figures, std::string& metricsPath, std::string& markdownPath,
                 std::string& htmlPath);

}  // namespace stabnet::orchestrator
