// A transport for the tests of runs started again: the runs in this process
// (DirectTransport), but the first `losses` starts of every run whose name
// contains `victim` ("" names every run) end `cutAfter` states in, either
// losing their stabilizer (as DdsTransport reports a service whose heartbeat
// lease ran out) or, with abort, as a run the plant aborted (its record
// stops, its result says "aborted"). Safe for several workers at once.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "orchestrator/direct_transport.h"
#include "services/service_lost.h"

namespace stabnet::orchestrator::test_support {

class LosingTransport : public DirectTransport {
public:
    LosingTransport(std::string victim, int losses, bool abort = false, int cutAfter = 300, int workers = 1)
        : DirectTransport(workers), victim_(std::move(victim)), losses_(losses), abort_(abort), cutAfter_(cutAfter) {}

    RunOutcome run(const config::Scenario& scenario, const std::string& runName, const StateSink& sink,
                   int worker = 0) override {
        if (!cutThisStart(runName)) return DirectTransport::run(scenario, runName, sink, worker);
        const std::string step = std::to_string(cutAfter_ - 1);
        struct Cut {};
        int states = 0;
        try {
            DirectTransport::run(scenario, runName, [&](const services::StepState& s) {
                sink(s);
                if (++states < cutAfter_) return;
                if (!abort_) throw services::ServiceLost("stabilizer lost-1 lost at step " + step, "lost-1");
                throw Cut{};
            }, worker);
        } catch (const Cut&) {
        }
        RunOutcome aborted;
        aborted.outcome = "aborted";
        aborted.reason = "stabilizer silent for 10 s at step " + step;
        return aborted;
    }

    // Starts so far, per run name.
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
    bool cutThisStart(const std::string& runName) {
        std::lock_guard<std::mutex> lock(mu_);
        const int start = starts_[runName]++;
        return runName.find(victim_) != std::string::npos && start < losses_;
    }

    std::string victim_;
    int losses_;
    bool abort_;
    int cutAfter_;
    mutable std::mutex mu_;
    std::map<std::string, int> starts_;
};

}  // namespace stabnet::orchestrator::test_support
