// The lockstep co-simulation protocol without the transport: what the plant
// does at each exchange step, and how it judges the stabilizer samples it
// receives. The DDS plant service and the in-process (direct) mode both run
// this code, which is why their trajectories are identical to the last bit.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "config/scenario.h"
#include "services/protocol_time.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::services {

// One row of the co-simulation record: the plant's state at step k.
struct StepState {
    std::uint64_t step = 0;
    plant::PlantOutputs outputs;
    bool finalStep = false;
};

struct SampleCounters {
    std::uint32_t droppedOtherRun = 0;
    std::uint32_t droppedStale = 0;        // an older step
    std::uint32_t droppedFuture = 0;       // a step not yet published
    std::uint32_t droppedDuplicate = 0;    // a second answer for this step from the same stabilizer
    std::uint32_t droppedUnknownSender = 0;
    // An answer whose time_s is not its step's (protocol: t = k h, echoed
    // from the state): what a StabilizerOutput of another layout looks like
    // when its type has the same name (Fast DDS 2.9 matches topics by type
    // name alone; docs/BAD_INPUT.md).
    std::uint32_t droppedInconsistent = 0;
    std::uint32_t badValues = 0;           // NaN/Inf or |u| > output_limit: replaced by the policy
    std::uint32_t retransmittedStates = 0; // the plant published a state again: an answer was missing (not a drop)
    std::uint32_t ignoredAfterHandOver = 0; // answers of a stabilizer the plant's fallback had replaced (not a drop)
    std::uint32_t answersToResentStates = 0; // a second answer (or a late first) to a state the plant sent again (not a drop)
    std::uint32_t deadlineMisses = 0;      // steps whose answers came later than cosim.answer_deadline (not a drop)
    double slowestAnswerS = 0.0;           // the longest wait for a step's answers, from its state's first sending
    std::uint64_t total() const {
        return droppedOtherRun + droppedStale + droppedFuture + droppedDuplicate + droppedUnknownSender +
               droppedInconsistent + badValues;
    }
};

// A run's stabilizer ids: none twice (else std::invalid_argument naming the
// id and its two places).
void requireDistinctStabilizerIds(const std::vector<std::string>& ids);

// Collects the answers for one step from the stabilizers of a run.
class OutputGate {
public:
    enum class Verdict {
        Accepted, AcceptedReplaced, OtherRun, Stale, Future, Duplicate, UnknownSender, HandedOver, Inconsistent
    };
    // How far an answer's time_s may be from its state's
    // (services/protocol_time.h).
    static constexpr double kTimeToleranceS = services::kTimeToleranceS;

    OutputGate(std::string runId, std::vector<std::string> stabilizerIds, const config::CosimSettings& settings);
    // Step k, whose state carries the time stateTimeS.
    void beginStep(std::uint64_t k, double stateTimeS);
    // Views, not strings: the plant offers straight from the received sample
    // at every step, without allocating.
    Verdict offer(std::string_view runId, std::string_view stabilizerId, std::uint64_t step, double timeS,
                  double upssPu);
    bool complete() const { return answeredCount_ == ids_.size(); }
    // Sum of this step's accepted outputs (after the bad-value policy), in
    // the order of the run's stabilizer ids, whatever order they arrived in:
    // the same bits every time.
    double combined() const;
    const SampleCounters& counters() const { return counters_; }
    // The plant sent this step's state again: a second answer to it is the
    // plant's own doing, counted apart from the drops.
    void countRetransmission() {
        ++counters_.retransmittedStates;
        resentSteps_.insert(step_);
    }
    // The state of this step went out in two copies at once (a lossy
    // network): a second answer to it is an answer to a repeat, not a drop.
    void markSentInCopies() { resentSteps_.insert(step_); }
    // How long this step's answers took, from its state's first sending
    // (the plant's wall clock); later than the deadline is a miss.
    void noteAnswerTime(double seconds, double deadlineS) {
        if (seconds > deadlineS) ++counters_.deadlineMisses;
        counters_.slowestAnswerS = std::max(counters_.slowestAnswerS, seconds);
    }
    // A stabilizer found dead, replaced by the plant's fallback to the end
    // of the run: from now on substitute() answers for it at every step, and
    // its own answers (if it was not dead after all) are ignored and counted.
    // False if the id is not one of the run's.
    bool handOver(std::string_view stabilizerId);
    bool anyHandedOver() const { return handedOverCount_ > 0; }
    // This step's answer from that stabilizer is in.
    bool answered(std::string_view stabilizerId) const {
        const auto it = std::find(ids_.begin(), ids_.end(), stabilizerId);
        return it != ids_.end() && answered_[static_cast<std::size_t>(it - ids_.begin())];
    }
    // This step's answer for every handed-over stabilizer that has none.
    void substitute(double upssPu);
    const std::vector<std::string>& stabilizerIds() const { return ids_; }

private:
    std::string runId_;
    std::vector<std::string> ids_;
    config::CosimSettings settings_;
    std::uint64_t step_ = 0;
    double stepTimeS_ = 0.0;
    std::vector<bool> answered_;  // per stabilizer, this step
    std::size_t answeredCount_ = 0;
    std::vector<double> lastGood_;
    std::vector<double> applied_;  // this step's value per stabilizer (0 until it answers)
    std::unordered_set<std::uint64_t> resentSteps_;
    std::vector<bool> handedOver_;
    std::size_t handedOverCount_ = 0;
    SampleCounters counters_;
};

// The plant side of the protocol: publishes state k, takes u(k), applies
// u(k - d) over [k h, (k+1) h), advances.
class LockstepPlant {
public:
    explicit LockstepPlant(const config::Scenario& scenario);

    std::uint64_t numSteps() const { return numSteps_; }
    bool finished() const;
    StepState state() const;
    // u(k) for the current step; applies the (possibly delayed) value and advances.
    void advance(double upssK);
    const plant::RunSummary& summary() const { return sim_->summary(); }
    const config::Scenario& scenario() const { return scenario_; }
    // Ends the run early (a silent stabilizer, a stop command).
    void abort(const std::string& reason);
    const std::string& abortReason() const { return abortReason_; }

private:
    config::Scenario scenario_;
    std::unique_ptr<plant::Simulation> sim_;
    std::uint64_t k_ = 0;
    std::uint64_t numSteps_ = 0;
    std::deque<double> pending_;  // u(k-d) .. u(k-1) for the computation delay
    std::string abortReason_;
};

// The reference: the same lockstep with the stabilizer called in-process.
struct DirectRunResult {
    plant::RunSummary summary;
    SampleCounters counters;
    std::vector<std::string> stabilizerEvents;
};
DirectRunResult runDirect(const config::Scenario& scenario, const std::function<void(const StepState&)>& sink);
// The same with a stabilizer the caller owns (identification signals,
// controller training episodes).
DirectRunResult runDirect(const config::Scenario& scenario, stabilizers::Stabilizer& stabilizer,
                          const std::function<void(const StepState&)>& sink);

}  // namespace stabnet::services
