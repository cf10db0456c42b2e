#include "control/blocks.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace stabnet::control;

TEST(LeadLag, SteadyStateIsInputAndOutputMatchesTransferFunctionAtHighFrequency) {
    LeadLag ll(0.154, 0.033);
    const double x = ll.initialState(0.7);
    EXPECT_DOUBLE_EQ(ll.derivative(x, 0.7), 0.0);
    EXPECT_DOUBLE_EQ(ll.output(x, 0.7), 0.7);
    // A step from 0: the instantaneous output is T1/T2 times the step.
    EXPECT_NEAR(ll.output(0.0, 1.0), 0.154 / 0.033, 1e-12);
}

TEST(LeadLag, ImproperAndNegativeParametersAreRejected) {
    EXPECT_THROW(LeadLag(0.1, 0.0), BlockParameterError);
    EXPECT_THROW(LeadLag(-0.1, 0.2), BlockParameterError);
    EXPECT_NO_THROW(LeadLag(0.0, 0.0));
    EXPECT_FALSE(LeadLag(0.0, 0.0).hasState());
}

TEST(Washout, BlocksDcAndRejectsZeroTimeConstant) {
    Washout w(1.4);
    const double x = w.initialState(0.3);
    EXPECT_DOUBLE_EQ(w.output(x, 0.3), 0.0);
    EXPECT_THROW(Washout(0.0), BlockParameterError);
}

TEST(Lag, ZeroTimeConstantIsAlgebraic) {
    Lag lag(2.0, 0.0);
    EXPECT_FALSE(lag.hasState());
    EXPECT_DOUBLE_EQ(lag.output(123.0, 0.5), 1.0);
}

TEST(NonWindupLag, EntersAndLeavesTheLimitOnlyWhenTheDriveSaysSo) {
    NonWindupLag b(1.0, 0.5, 0.0, 1.0);
    auto mode = NonWindupLag::Mode::Free;
    double x = 1.0;
    EXPECT_TRUE(b.updateMode(x, 1.5, mode));  // at the limit and driven beyond it
    EXPECT_EQ(mode, NonWindupLag::Mode::AtMax);
    EXPECT_DOUBLE_EQ(b.derivative(x, 1.5, mode), 0.0);
    EXPECT_FALSE(b.updateMode(x, 1.2, mode));  // still driven upwards: stays
    EXPECT_TRUE(b.updateMode(x, 0.8, mode));   // drive reverses: released at once
    EXPECT_EQ(mode, NonWindupLag::Mode::Free);
    EXPECT_LT(b.derivative(x, 0.8, mode), 0.0);
    EXPECT_THROW(b.initialState(1.1), BlockParameterError);
}

TEST(DiscreteLeadLag, TracksTheContinuousStepResponseAtSmallSampleTime) {
    // Step response of (1+sT1)/(1+sT2): y(t) = 1 + (T1/T2 - 1) exp(-t/T2).
    const double t1 = 0.154, t2 = 0.033, h = 1e-4;
    DiscreteLeadLag d(LeadLag(t1, t2), h);
    d.reset(0.0);
    double y = 0.0;
    for (int k = 0; k < 500; ++k) y = d.step(1.0);
    const double t = 500 * h;
    // Tustin treats the step as a ramp over the first sample: allow O(h) error.
    EXPECT_NEAR(y, 1.0 + (t1 / t2 - 1.0) * std::exp(-t / t2), 2e-2);
    for (int k = 0; k < 20000; ++k) y = d.step(1.0);
    EXPECT_NEAR(y, 1.0, 1e-9);
}
