// The tuned CPSS baseline: analysis/cpss_tuning.h's search with each
// candidate evaluated on the plant through a Transport (so in process or
// over DDS, with the same result bit for bit) and by the closed-loop sampled
// modal analysis (config/sampled_modal.h, what `stabnet modal --stabilizer
// cpss` computes) at each training operating point.
//
// The training runs are the experiment's controller.training scenarios at
// their own operating points (where the neural controller is trained: the
// validation points stay unseen), each with its embedded PSS removed and the
// candidate CPSS as its cosim.stabilizer, as every orchestrator run.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "analysis/cpss_tuning.h"
#include "config/experiment.h"
#include "orchestrator/run_attempts.h"
#include "orchestrator/transport.h"
#include "plant/sampled_modal.h"

namespace stabnet::orchestrator {

// The training runs of a tuning: each scenario composed with `start` as its
// cosim.stabilizer (config::composeScenario), named "<stem>" (or
// "<stem>@<label>" off the nominal point).
struct CpssTrainingRun {
    std::string file;
    config::SweepPoint point;
    config::Scenario scenario;
};
std::vector<CpssTrainingRun> cpssTrainingRuns(const std::vector<std::string>& files,
                                              const std::vector<config::SweepPoint>& points,
                                              const control::LeadLagPssParams& start);

// Evaluates candidates on `transport`: every training run (spread over the
// transport's workers), the sum of their ITAE of dw (orchestrator/metrics.h,
// the validation's definition and window), and the smallest damping ratio of
// the electromechanical mode over the runs' operating points. A run that
// loses synchronism makes the candidate infeasible. A run whose service was
// lost or that aborted (the co-simulation failed, not the candidate) starts
// again, up to `retry.attempts` starts (orchestrator/run_attempts.h), so a
// lapse of the transport never decides the tuning; aborted at the last start,
// it makes the candidate infeasible. `runPrefix` makes the runs' names unique
// within the experiment.
class CpssTransportEvaluator {
public:
    CpssTransportEvaluator(Transport& transport, std::vector<CpssTrainingRun> runs, std::string runPrefix, RunRetry retry = {});
    analysis::CpssCandidate operator()(const control::LeadLagPssParams& p);
    // The damping ratio alone (no plant run): smallest over the runs' points.
    double minDampingRatio(const control::LeadLagPssParams& p) const;
    const std::vector<CpssTrainingRun>& runs() const { return runs_; }

private:
    Transport& transport_;
    std::vector<CpssTrainingRun> runs_;
    std::vector<plant::LinearPlant> linearised_;  // per run: the plant does not change with the CPSS
    std::string prefix_;
    RunRetry retry_;
    int calls_ = 0;
};

struct CpssTuningOutcome {
    analysis::CpssTuningResult result;
    std::vector<std::string> trainingRuns;  // "file (operating point)"
    double wallS = 0.0;
};

// The whole tuning of `entry` (a cpss entry: its leadLag is the start) with
// `tuning`'s settings on `files` at `points`.
CpssTuningOutcome tuneCpssOnTransport(Transport& transport, const config::StabilizerEntry& entry, const config::CpssTuning& tuning,
                                      const std::vector<std::string>& files, const std::vector<config::SweepPoint>& points,
                                      const std::string& runPrefix,
                                      const std::function<void(const analysis::CpssEvaluation&, int index)>& onEvaluation = {},
                                      const RunRetry& retry = {});

// The stabilizer file's tuning record: training runs, settings, start and
// best (cost, min damping), every evaluation. No wall time: the file is the
// same in every mode.
YAML::Node tuningRecord(const CpssTuningOutcome& o, const config::CpssTuning& tuning);

}  // namespace stabnet::orchestrator
