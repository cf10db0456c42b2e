// The comparison the report draws from the validation runs' records
// (docs/EXPERIMENTS.md, "The report"): each neural variant over a reference
// CPSS (ratios of settling time and ITAE per study scenario, over seeds),
// the mean ITAE over the held-out cases per stabilizer, and the targets the
// candidate is checked against. Every figure and every status here is
// computed from RunRecords; nothing is a fixed sentence.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "orchestrator/report.h"

namespace stabnet::orchestrator {

// A ratio over the seeds: mean and range of the seeds where it is defined.
struct RatioStat {
    std::vector<std::uint64_t> seeds;  // every seed of the stabilizer's runs
    std::vector<double> values;        // the defined ratios, in the order of definedSeeds
    std::vector<std::uint64_t> definedSeeds;
    std::vector<std::string> undefined;  // "seed 2: pole_slip", "baseline not settled", one per seed without a ratio
    double mean() const;
    double min() const;
    double max() const;
};

struct RatioRow {
    std::string point, scenario, stabilizer, reference;
    RatioStat settling2, itae;  // stabilizer / reference, settling into 2 % after the last disturbance, ITAE
};

// Every ann stabilizer over `reference` on each study scenario and point;
// empty when the reference has no runs (not in the experiment).
std::vector<RatioRow> ratioRows(const config::Experiment& x, const std::vector<RunRecord>& runs, const std::string& reference);

// The mean ITAE over the held-out cases (every point), per seed.
struct HeldOutItae {
    std::string stabilizer;
    std::vector<std::uint64_t> seeds;      // 0 for an untrained stabilizer
    std::vector<double> meanItae;          // per seed; NaN when a run was not stable
    std::vector<std::string> why;          // per seed: "" or what made it undefined
    int cases = 0;                         // held-out runs per seed
    double mean() const;                   // over the seeds where it is defined; NaN if none
};
std::vector<HeldOutItae> heldOutItae(const config::Experiment& x, const std::vector<RunRecord>& runs);

struct Target {
    enum class Status { Met, Missed, NotEvaluated } status = Status::NotEvaluated;
    std::string what;      // the target, with the names and thresholds it was given
    std::string measured;  // the figures it was decided on
};
const char* statusText(Target::Status s);

// The targets for x.report.candidate; empty when the candidate has no runs.
std::vector<Target> candidateTargets(const config::Experiment& x, const std::vector<RunRecord>& runs);

}  // namespace stabnet::orchestrator
