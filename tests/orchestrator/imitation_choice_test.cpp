// The rule that picks the imitation attempt the horizon training starts from
// (orchestrator/imitation_choice.h).
#include "orchestrator/imitation_choice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace stabnet::orchestrator {
namespace {

// Runs the attempts in order as HorizonControllerPhase does: returns the
// index chosen and how many attempts were made.
std::pair<int, int> choose(const std::vector<ImitationAttempt>& attempts, const ImitationRule& rule) {
    int chosen = -1, made = 0;
    for (int i = 0; i < static_cast<int>(attempts.size()); ++i) {
        ++made;
        if (betterStart(attempts[i], chosen >= 0 ? &attempts[chosen] : nullptr, rule)) chosen = i;
        if (stopAfter(attempts[i], rule)) break;
    }
    return {chosen, made};
}

const ImitationAttempt kPoorFit{true, 0.3, 0.0060, 0.31};  // damped, stable, its fit failed
const ImitationAttempt kGoodFit{true, 0.2, 0.0055, 0.02};
const ImitationAttempt kUnderDamped{true, 0.01, 0.0050, 0.01};
const ImitationAttempt kUnstable{false, 0.4, std::numeric_limits<double>::infinity(), 0.01};

TEST(ImitationChoice, WithoutAFitBoundAPoorFitThatIsDampedIsTheStart) {
    const ImitationRule rule{0.1, std::numeric_limits<double>::infinity(), false};
    EXPECT_EQ(choose({kPoorFit, kGoodFit}, rule), std::make_pair(0, 1));
}

TEST(ImitationChoice, AFitAboveTheBoundFailsAndTheNextAttemptIsMade) {
    const ImitationRule rule{0.1, 0.1, false};
    EXPECT_FALSE(passes(kPoorFit, rule));
    EXPECT_TRUE(passes(kGoodFit, rule));
    EXPECT_EQ(choose({kPoorFit, kUnderDamped, kGoodFit, kGoodFit}, rule), std::make_pair(2, 3));
}

TEST(ImitationChoice, AFitExactlyAtTheBoundPassesAndANaNFitFails) {
    ImitationAttempt atBound = kGoodFit;
    atBound.heldOutUNrmse = 0.1;
    EXPECT_TRUE(passes(atBound, {0.1, 0.1, false}));
    ImitationAttempt nan = kGoodFit;
    nan.heldOutUNrmse = std::nan("");
    EXPECT_FALSE(passes(nan, {0.1, 0.1, false}));
}

TEST(ImitationChoice, WhenNonePassesOneThatFailedOnlyTheFitBeatsUnderDampedAndUnstableOnes) {
    const ImitationRule rule{0.1, 0.1, false};
    ImitationAttempt worseFit = kPoorFit;
    worseFit.heldOutUNrmse = 0.5;
    // All four attempts are made; the damped and stable one of the best fit is the start.
    EXPECT_EQ(choose({kUnderDamped, worseFit, kUnstable, kPoorFit}, rule), std::make_pair(3, 4));
    // Among under-damped ones only, the best damped.
    ImitationAttempt lessDamped = kUnderDamped;
    lessDamped.minDamping = -0.02;
    EXPECT_EQ(choose({lessDamped, kUnderDamped}, rule).first, 1);
}

TEST(ImitationChoice, LowestItaeMakesEveryAttemptAndTakesThePassingOneOfLowestItae) {
    const ImitationRule rule{0.1, 0.1, true};
    ImitationAttempt lower = kGoodFit;
    lower.plantItae = 0.0051;
    // kUnderDamped has the lowest ITAE of all but fails; kPoorFit fails the bound.
    EXPECT_EQ(choose({kGoodFit, kUnderDamped, kPoorFit, lower}, rule), std::make_pair(3, 4));
}

}  // namespace
}  // namespace stabnet::orchestrator
