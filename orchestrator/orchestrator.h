// The orchestrator: runs an experiment's phases and writes its report.
//
//   1. identification: the plant excited by the identification signal (per seed);
//   2. identifier training (LM) and its validation on the first validation
//      scenario, one-step and free run;
//   3. controller training: closed-loop online episodes, per variant and seed;
//   4. closed-loop validation: every operating point x scenario x stabilizer
//      (neural ones once per seed), run concurrently on `jobs` threads.
//
// Phases 1-3 are skipped when their outputs are already in the run
// directory from a run with the same settings (a marker file records them),
// or when the experiment names a saved dataset or model.
//
// Today every phase runs in this process, without DDS: the lockstep is the
// same code the DDS services run and is bit-identical to them
// (docs/PROTOCOL.md). Distributing the phases over DDS services on other
// hosts is not written yet.
#pragma once

#include <functional>
#include <string>

#include "orchestrator/experiment.h"

namespace stabnet::orchestrator {

struct OrchestratorOptions {
    std::string runDir = "out/run";
    int jobs = 2;
    bool figures = true;  // gnuplot PNG + SVG
};

struct OrchestratorResult {
    std::string reportMarkdown, reportHtml, metricsJson;
    int runs = 0;
    std::vector<std::string> phasesSkipped;
};

// Progress: one line per event; `fraction` in [0, 1] of the current phase, or < 0.
using ProgressSink = std::function<void(const std::string& phase, const std::string& detail, double fraction)>;

OrchestratorResult orchestrate(const Experiment& experiment, const OrchestratorOptions& options, const ProgressSink& progress);

}  // namespace stabnet::orchestrator
