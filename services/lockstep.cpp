#include "services/lockstep.h"

#include "stabilizers/registry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stabnet::services {

void requireDistinctStabilizerIds(const std::vector<std::string>& ids) {
    for (std::size_t i = 0; i < ids.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (ids[i] == ids[j])
                throw std::invalid_argument("stabilizer id '" + ids[i] + "' is listed twice (entries " + std::to_string(j + 1) +
                                            " and " + std::to_string(i + 1) +
                                            "): the plant waits for one answer per id, so the run could never step");
}

OutputGate::OutputGate(std::string runId, std::vector<std::string> stabilizerIds, const config::CosimSettings& settings)
    : runId_(std::move(runId)),
      ids_(std::move(stabilizerIds)),
      settings_(settings),
      answered_(ids_.size(), false),
      lastGood_(ids_.size(), 0.0),
      applied_(ids_.size(), 0.0),
      handedOver_(ids_.size(), false) {
    requireDistinctStabilizerIds(ids_);
}

bool OutputGate::handOver(std::string_view stabilizerId) {
    const auto it = std::find(ids_.begin(), ids_.end(), stabilizerId);
    if (it == ids_.end()) return false;
    const auto index = static_cast<std::size_t>(it - ids_.begin());
    if (!handedOver_[index]) {
        handedOver_[index] = true;
        ++handedOverCount_;
    }
    return true;
}

void OutputGate::substitute(double upssPu) {
    for (std::size_t i = 0; i < ids_.size(); ++i)
        if (handedOver_[i] && !answered_[i]) {
            answered_[i] = true;
            ++answeredCount_;
            applied_[i] = upssPu;
        }
}

void OutputGate::beginStep(std::uint64_t k, double stateTimeS) {
    step_ = k;
    stepTimeS_ = stateTimeS;
    std::fill(answered_.begin(), answered_.end(), false);
    answeredCount_ = 0;
    std::fill(applied_.begin(), applied_.end(), 0.0);
}

double OutputGate::combined() const {
    double sum = 0.0;
    for (double u : applied_) sum += u;
    return sum;
}

OutputGate::Verdict OutputGate::offer(std::string_view runId, std::string_view stabilizerId, std::uint64_t step,
                                      double timeS, double upssPu) {
    if (runId != runId_) {
        ++counters_.droppedOtherRun;
        return Verdict::OtherRun;
    }
    const auto it = std::find(ids_.begin(), ids_.end(), stabilizerId);
    if (it == ids_.end()) {
        ++counters_.droppedUnknownSender;
        return Verdict::UnknownSender;
    }
    if (step < step_) {
        ++(resentSteps_.count(step) ? counters_.answersToResentStates : counters_.droppedStale);
        return Verdict::Stale;
    }
    if (step > step_) {
        ++counters_.droppedFuture;
        return Verdict::Future;
    }
    // Before the duplicate check: an inconsistent sample is not an answer,
    // so it neither takes the place of the real one nor is taken for it.
    if (!sameProtocolTime(timeS, stepTimeS_)) {
        ++counters_.droppedInconsistent;
        return Verdict::Inconsistent;
    }
    const auto index = static_cast<std::size_t>(it - ids_.begin());
    if (handedOver_[index]) {
        ++counters_.ignoredAfterHandOver;
        return Verdict::HandedOver;
    }
    if (answered_[index]) {
        ++(resentSteps_.count(step) ? counters_.answersToResentStates : counters_.droppedDuplicate);
        return Verdict::Duplicate;
    }
    answered_[index] = true;
    ++answeredCount_;
    if (!std::isfinite(upssPu) || std::abs(upssPu) > settings_.outputLimitPu) {
        // Never integrated: the run's policy decides what the plant holds instead.
        ++counters_.badValues;
        applied_[index] = settings_.badValuePolicy == config::CosimSettings::BadValuePolicy::HoldLast ? lastGood_[index] : 0.0;
        return Verdict::AcceptedReplaced;
    }
    lastGood_[index] = upssPu;
    applied_[index] = upssPu;
    return Verdict::Accepted;
}

LockstepPlant::LockstepPlant(const config::Scenario& scenario) : scenario_(scenario) {
    if (scenario_.hasEmbeddedPss() && scenario_.cosim.stabilizer.kind != "none")
        throw config::ScenarioError(scenario_.sourceFile + ": pss: an embedded PSS and an external stabilizer together");
    sim_ = config::buildSimulation(scenario_);
    numSteps_ = static_cast<std::uint64_t>(std::llround(scenario_.simulation.tEndS / scenario_.cosim.exchangeStepS));
    pending_.assign(scenario_.cosim.computationDelaySteps, 0.0);
}

bool LockstepPlant::finished() const {
    return k_ >= numSteps_ || sim_->outcome() != plant::Outcome::Running || !abortReason_.empty();
}

StepState LockstepPlant::state() const {
    StepState s;
    s.step = k_;
    s.outputs = sim_->outputs();
    s.finalStep = finished();
    return s;
}

void LockstepPlant::advance(double upssK) {
    double applied = upssK;
    if (!pending_.empty()) {
        pending_.push_back(upssK);
        applied = pending_.front();
        pending_.pop_front();
    }
    const double h = scenario_.cosim.exchangeStepS;
    // Step to (k+1) h, computed from k rather than accumulated, so that every
    // mode lands on the same times.
    sim_->advanceTo(static_cast<double>(k_ + 1) * h, applied);
    ++k_;
}

void LockstepPlant::abort(const std::string& reason) { abortReason_ = reason; }

DirectRunResult runDirect(const config::Scenario& scenario, const std::function<void(const StepState&)>& sink) {
    auto stabilizer = stabilizers::makeStabilizer(scenario.cosim.stabilizer, scenario.cosim.exchangeStepS);
    return runDirect(scenario, *stabilizer, sink);
}

DirectRunResult runDirect(const config::Scenario& scenario, stabilizers::Stabilizer& stabilizerRef,
                          const std::function<void(const StepState&)>& sink) {
    stabilizers::Stabilizer* stabilizer = &stabilizerRef;
    LockstepPlant plant(scenario);
    OutputGate gate("direct", {"direct"}, scenario.cosim);
    while (true) {
        const StepState s = plant.state();
        if (sink) sink(s);
        if (s.finalStep) break;
        gate.beginStep(s.step, s.outputs.tS);
        const stabilizers::StabilizerInput in{s.step, s.outputs.tS, s.outputs.dwPu, s.outputs.pePu, s.outputs.vtPu};
        gate.offer("direct", "direct", s.step, s.outputs.tS, stabilizer->step(in));
        plant.advance(gate.combined());
    }
    return {plant.summary(), gate.counters(), stabilizer->eventLog()};
}

}  // namespace stabnet::services
