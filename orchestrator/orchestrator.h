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
// Each phase is written once (orchestrator/pipeline.h) against a Transport
// (orchestrator/transport.h). By default it is DDS (see
// OrchestratorOptions::Mode): the identification and training episodes on a
// plant service, the identifier training as a job for a neural stabilizer
// service, which also learns the controllers online and publishes them. The
// direct mode runs the same phases in this process without DDS; the results
// are the same bit for bit. docs/ARCHITECTURE.md.
#pragma once

#include <functional>
#include <string>

#include "config/experiment.h"
#include "orchestrator/cpss_tuning.h"
#include "services/dds/participant.h"

namespace stabnet::orchestrator {

struct OrchestratorOptions {
    std::string runDir = "out/run";
    int jobs = 2;
    bool figures = true;  // gnuplot PNG + SVG
    // Where the phases run:
    //   Embedded: plant and stabilizer services started in this process, one
    //     set per job, each set in its own DDS partition; runs over DDS;
    //   External: the services are other processes (stabnet plant, stabnet
    //     stabilizer --kind ...) on `dds`'s domain and partition; one job;
    //   Direct: in-process lockstep without DDS (the reference).
    // Trained models go to the stabilizers over the model_parameters topic.
    enum class Mode { Embedded, External, Direct } mode = Mode::Embedded;
    services::dds::ConnectionSettings dds;
};

struct OrchestratorResult {
    std::string reportMarkdown, reportHtml, metricsJson;
    int runs = 0;
    std::vector<std::string> phasesSkipped;
};

// Progress: one line per event; `fraction` in [0, 1] of the current phase, or < 0.
using ProgressSink = std::function<void(const std::string& phase, const std::string& detail, double fraction)>;

OrchestratorResult orchestrate(const config::Experiment& experiment, const OrchestratorOptions& options, const ProgressSink& progress);

// The tuning phase's work alone (`stabnet tune-cpss`): `entry` (a cpss entry,
// its parameters the start) tuned with `tuning`'s settings on the experiment's training scenarios at their
// own operating points, on a transport of options.mode (direct, or embedded
// / external services of kind cpss).
CpssTuningOutcome tuneCpss(const config::Experiment& experiment, const config::StabilizerEntry& entry,
                           const config::CpssTuning& tuning, const OrchestratorOptions& options, const ProgressSink& progress,
                           const std::function<void(const analysis::CpssEvaluation&, int index)>& onEvaluation = {});

}  // namespace stabnet::orchestrator
