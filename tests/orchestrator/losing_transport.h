// A transport for the tests of runs started again: the runs in this process
// (DirectTransport), but the first `losses` starts of every run whose name
// contains `victim` ("" names every run) end `cutAfter` states in, either
// losing their stabilizer (as DdsTransport reports a service whose heartbeat
// lease ran out) or, with abort, as a run the plant aborted (its record
// stops, its result says "aborted"); training episodes the same. Safe for
// several workers at once.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "orchestrator/direct_transport.h"
#include "services/service_lost.h"

namespace stabnet::orchestrator::test_support {

class LosingTransport : public DirectTransport {
public:
    // acrossNames: the first `losses` starts of all runs named with victim
    // together (a training episode's attempts have names of their own), not
    // of each run.
    LosingTransport(std::string victim, int losses, bool abort = false, int cutAfter = 300, int workers = 1,
                    bool acrossNames = false)
        : DirectTransport(workers),
          victim_(std::move(victim)),
          losses_(losses),
          abort_(abort),
          cutAfter_(cutAfter),
          acrossNames_(acrossNames) {}

    RunOutcome run(const config::Scenario& scenario, const std::string& runName, const StateSink& sink,
                   int worker = 0) override {
        if (!cutThisStart(runName)) return DirectTransport::run(scenario, runName, sink, worker);
        startCut(sink, [&](const StateSink& cutting) { DirectTransport::run(scenario, runName, cutting, worker); });
        RunOutcome aborted;
        aborted.outcome = "aborted";
        aborted.reason = abortReason();
        return aborted;
    }

    // A training episode (named by episodeName) is cut the same way; its
    // aborted outcome carries weights unlike the start's (as half an episode
    // would have learnt), so a caller that kept them would be seen to.
    EpisodeOutcome trainingEpisode(const stabilizers::ann::AnnModel& start, const config::Scenario& scenario,
                                   const stabilizers::ann::ControllerTrainingSettings& training, const std::string& episodeName,
                                   const StateSink& sink, int worker = 0) override {
        if (!cutThisStart(episodeName)) return DirectTransport::trainingEpisode(start, scenario, training, episodeName, sink, worker);
        startCut(sink, [&](const StateSink& cutting) {
            DirectTransport::trainingEpisode(start, scenario, training, episodeName, cutting, worker);
        });
        EpisodeOutcome aborted;
        aborted.run.outcome = "aborted";
        aborted.run.reason = abortReason();
        aborted.controller = start.controller;
        aborted.controller.network().setWeights(1.5 * start.controller.network().weights());
        return aborted;
    }

    // Starts so far, per run (or episode) name.
    std::map<std::string, int> starts() const {
        std::lock_guard<std::mutex> lock(mu_);
        return starts_;
    }
    int starts(const std::string& runName) const {
        const auto s = starts();
        const auto it = s.find(runName);
        return it == s.end() ? 0 : it->second;
    }

private:
    // Runs `begin(sink that cuts)`: the states pass on to `sink` until the
    // cut, where the stabilizer is lost (ServiceLost, thrown on) or, with
    // abort, the run stops (the caller reports it aborted).
    template <class Begin>
    void startCut(const StateSink& sink, const Begin& begin) const {
        struct Cut {};
        int states = 0;
        try {
            begin([&](const services::StepState& s) {
                sink(s);
                if (++states < cutAfter_) return;
                if (!abort_) throw services::ServiceLost("stabilizer lost-1 lost at step " + std::to_string(cutAfter_ - 1), "lost-1");
                throw Cut{};
            });
        } catch (const Cut&) {
        }
    }
    std::string abortReason() const { return "stabilizer silent for 10 s at step " + std::to_string(cutAfter_ - 1); }

    bool cutThisStart(const std::string& runName) {
        std::lock_guard<std::mutex> lock(mu_);
        const int start = starts_[runName]++;
        if (runName.find(victim_) == std::string::npos) return false;
        return (acrossNames_ ? victimStarts_++ : start) < losses_;
    }

    std::string victim_;
    int losses_;
    bool abort_;
    int cutAfter_;
    bool acrossNames_;
    int victimStarts_ = 0;
    mutable std::mutex mu_;
    std::map<std::string, int> starts_;
};

}  // namespace stabnet::orchestrator::test_support
