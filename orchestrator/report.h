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
    std::uint64_t seed = 0;  // 0: not a trained stabilizer
    double upssLimitPu = 0.0;
    RunMetrics metrics;
    std::string outcome, reason, tracePath;
    std::vector<std::string> events;  // the stabilizer's events (supervisor hand-overs), one text each
    std::string via;                  // direct, or the DDS services that ran it
    services::SampleCounters counters;
};

struct ReportData {
    const config::Experiment* experiment = nullptr;
    std::string runDir;
    std::vector<SeedArtifacts> seeds;
    std::vector<RunRecord> runs;
};

// Writes everything; returns the three paths.
void writeReport(const ReportData& data, bool figures, std::string& metricsPath, std::string& markdownPath,
                 std::string& htmlPath);

}  // namespace stabnet::orchestrator
