// A run that aborted or lost a service is started again
// (orchestrator/run_attempts.h).
#include "orchestrator/run_attempts.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace stabnet::orchestrator {
namespace {

RunOutcome outcome(const std::string& o, const std::string& reason = "") {
    RunOutcome r;
    r.outcome = o;
    r.reason = reason;
    return r;
}

// Plays `script` one entry per start: "lost" throws ServiceLost, anything
// else is the outcome returned. Counts the starts and the retry notices.
struct Script {
    explicit Script(std::vector<std::string> s) : script(std::move(s)) {}
    std::vector<std::string> script;
    int starts = 0;
    std::vector<std::pair<std::string, int>> retries;
    RunOutcome run(int attempts, std::vector<std::string>* requeued) {
        return runWithAttempts(
            attempts,
            [this](int n) {
                EXPECT_EQ(n, starts + 1);
                const std::string what = script.at(static_cast<std::size_t>(starts++));
                if (what == "lost") throw services::ServiceLost("plant p1 lost", "p1");
                return outcome(what, what == "aborted" ? "stabilizer silent for 10 s at step 1315" : "");
            },
            [this](const std::string& why, int next) { retries.emplace_back(why, next); }, requeued);
    }
};

TEST(RunAttempts, AFinishedRunIsTakenAtOnce) {
    for (const char* o : {"stable", "pole_slip"}) {
        Script s({o});
        std::vector<std::string> requeued;
        EXPECT_EQ(s.run(3, &requeued).outcome, o);
        EXPECT_EQ(s.starts, 1);
        EXPECT_TRUE(requeued.empty());
    }
}

TEST(RunAttempts, AnAbortedRunIsStartedAgainAndItsReasonKept) {
    Script s({"aborted", "stable"});
    std::vector<std::string> requeued;
    EXPECT_EQ(s.run(3, &requeued).outcome, "stable");
    EXPECT_EQ(s.starts, 2);
    ASSERT_EQ(requeued.size(), 1u);
    EXPECT_EQ(requeued[0], "run aborted (stabilizer silent for 10 s at step 1315)");
    ASSERT_EQ(s.retries.size(), 1u);
    EXPECT_EQ(s.retries[0].second, 2);
}

TEST(RunAttempts, ALostServiceAndAnAbortBothCountAsAttempts) {
    Script s({"lost", "aborted", "stable"});
    std::vector<std::string> requeued;
    EXPECT_EQ(s.run(3, &requeued).outcome, "stable");
    ASSERT_EQ(requeued.size(), 2u);
    EXPECT_EQ(requeued[0], "plant p1 lost");
}

TEST(RunAttempts, AnAbortAtTheLastAttemptIsReturnedAsItIs) {
    // An abort of the model itself repeats: after the last start it is the result.
    Script s({"aborted", "aborted", "aborted", "stable"});
    std::vector<std::string> requeued;
    const RunOutcome r = s.run(3, &requeued);
    EXPECT_EQ(r.outcome, "aborted");
    EXPECT_EQ(r.reason, "stabilizer silent for 10 s at step 1315");
    EXPECT_EQ(s.starts, 3);
    EXPECT_EQ(requeued.size(), 2u);
}

TEST(RunAttempts, ALostServiceAtTheLastAttemptIsThrownOn) {
    Script s({"aborted", "lost"});
    EXPECT_THROW(s.run(2, nullptr), services::ServiceLost);
    EXPECT_EQ(s.starts, 2);
    Script once({"aborted"});
    EXPECT_EQ(once.run(1, nullptr).outcome, "aborted");  // run_attempts: 1, no second start
    EXPECT_TRUE(once.retries.empty());
}

}  // namespace
}  // namespace stabnet::orchestrator
