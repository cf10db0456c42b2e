// A closed-loop run that did not finish is started again.
//
// A run finishes stable or with a pole slip; both are results of the models.
// It is "aborted" when it stopped before its end: over DDS that is nearly
// always the co-simulation's own failure (a stabilizer that went silent, a
// service stopped, a record that could not be delivered), and a third-party
// plant reports such a failure with the same word. Measured: under ctest -j2
// a live plant's heartbeat lapsed for 0.9 s, its stabilizer ended the run,
// and the plant aborted it 10 s later ("stabilizer silent for 10 s at step
// 1315"); the validation took that half run as the result, and its trace
// differed from the embedded run's. An aborted run is not a measurement, so
// it is run again like one whose service was lost (ServiceLost), from the
// start, up to `attempts` starts. An abort of the plant model itself
// (integration failed) is deterministic: it aborts again, and the last
// attempt's outcome is returned as it is, with every earlier reason listed.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "orchestrator/transport.h"
#include "services/service_lost.h"

namespace stabnet::orchestrator {

// The reason recorded for a start that aborted (metrics.json "requeued"; the
// report tells these from lost services by it).
inline std::string abortedAttemptReason(const RunOutcome& r) { return "run aborted (" + r.reason + ")"; }
inline bool isAbortedAttemptReason(const std::string& why) { return why.rfind("run aborted (", 0) == 0; }

// The run inside what an attempt gives: a closed-loop run, or a training
// episode (its run and the controller it learnt).
inline const RunOutcome& runOf(const RunOutcome& r) { return r; }
inline const RunOutcome& runOf(const EpisodeOutcome& e) { return e.run; }

// attempt(n): one start of the run (n = 1, 2, ...), from a fresh trace; it
// returns a RunOutcome or an EpisodeOutcome. onRetry(why, next): before
// start `next`, why the one before did not count. Each reason is also
// appended to `requeued`. A ServiceLost at the last attempt is thrown on; an
// aborted outcome at the last attempt is returned.
// How often a run may start, and whom to tell before each new start.
struct RunRetry {
    int attempts = 1;
    std::function<void(const std::string& why, int next)> onRetry;
};

template <class Attempt>
auto runWithAttempts(int attempts, const Attempt& attempt,
                     const std::function<void(const std::string& why, int next)>& onRetry,
                     std::vector<std::string>* requeued) -> decltype(attempt(1)) {
    for (int n = 1;; ++n) {
        std::string why;
        try {
            auto r = attempt(n);
            if (runOf(r).outcome != "aborted" || n >= attempts) return r;
            why = abortedAttemptReason(runOf(r));
        } catch (const services::ServiceLost& e) {
            if (n >= attempts) throw;
            why = e.what();
        }
        if (requeued) requeued->push_back(why);
        if (onRetry) onRetry(why, n + 1);
    }
}

}  // namespace stabnet::orchestrator
