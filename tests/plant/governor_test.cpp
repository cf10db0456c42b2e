// TGOV1 on its own (plant/governor/tgov1.h), with the speed held by the
// test: steady state at initialisation, the step response against the
// analytic answer of 1/(1+sT1) (1+sT2)/(1+sT3), and the non-windup valve limit.
#include <gtest/gtest.h>

#include <cmath>

#include "plant/governor/tgov1.h"
#include "tests/plant/component_harness.h"

using namespace stabnet;
using namespace stabnet::plant;
using stabnet::testing::ComponentHarness;

namespace {

PlantSignals speed(double dw) {
    PlantSignals s;
    s.dw = dw;
    return s;
}

Tgov1Params params() {
    Tgov1Params p;  // R 0.05, T1 0.5, T2 3, T3 10
    p.vMaxPu = 1.0;
    p.vMinPu = 0.0;
    return p;
}

// Step response of (1+sT2) / ((1+sT1)(1+sT3)) by partial fractions:
// 1 - (T1-T2)/(T1-T3) e^{-t/T1} - (T3-T2)/(T3-T1) e^{-t/T3}.
double stepResponse(double t) {
    const double t1 = 0.5, t2 = 3.0, t3 = 10.0;
    return 1.0 - (t1 - t2) / (t1 - t3) * std::exp(-t / t1) - (t3 - t2) / (t3 - t1) * std::exp(-t / t3);
}

}  // namespace

TEST(Tgov1, InitialisesOnItsOperatingPointWithZeroDerivatives) {
    Tgov1 g(params());
    const auto x = g.initialise(0.9);
    ASSERT_EQ(x.size(), 2u);
    EXPECT_EQ(g.reference(), 0.9);  // at rated speed Pref = Pm0
    std::vector<double> dx(2, 99.0);
    g.derivatives(x.data(), speed(0.0), dx.data());
    EXPECT_EQ(dx, (std::vector<double>{0.0, 0.0}));
    EXPECT_NEAR(g.mechanicalPower(x.data(), speed(0.0)), 0.9, 1e-15);
    EXPECT_THROW(g.initialise(1.1), std::invalid_argument);  // beyond VMAX
}

TEST(Tgov1, SpeedStepGivesTheDroopTimesTheValveAndReheatResponse) {
    Tgov1 g(params());
    ComponentHarness h(g, g.initialise(0.6), speed(-0.001));  // 1 mpu under speed
    // Valve input steps by -dw / R = +0.02 pu.
    for (double t : {0.1, 0.5, 2.0, 10.0, 40.0}) {
        h.to(t);
        EXPECT_NEAR(h.state()[0], 0.6 + 0.02 * (1.0 - std::exp(-t / 0.5)), 1e-8) << "valve, t " << t;
        EXPECT_NEAR(g.mechanicalPower(h.state().data(), h.signals()), 0.6 + 0.02 * stepResponse(t), 1e-8) << "Pm, t " << t;
    }
    EXPECT_TRUE(h.modeChanges.empty());
}

TEST(Tgov1, TurbineDampingActsAtOnce) {
    Tgov1Params p = params();
    p.dt = 2.0;
    Tgov1 g(p);
    const auto x = g.initialise(0.6);
    // Pm = turbine - Dt dw, before any state has moved.
    EXPECT_NEAR(g.mechanicalPower(x.data(), speed(0.001)), 0.6 - 0.002, 1e-15);
}

TEST(Tgov1, ValveLimitIsReachedOnTimeHeldAndLeftAtOnce) {
    Tgov1 g(params());
    ComponentHarness h(g, g.initialise(0.9), speed(-0.01));  // valve input 1.1 > VMAX 1.0
    // 0.9 + 0.2 (1 - e^{-t/T1}) reaches 1.0 at t = T1 ln 2.
    h.to(3.0);
    ASSERT_EQ(h.modeChanges.size(), 1u);
    EXPECT_NEAR(h.modeChanges[0], 0.5 * std::log(2.0), 1e-8);
    EXPECT_EQ(h.state()[0], 1.0);
    // Speed back above rated: the input falls to 0.7 and the valve leaves
    // the limit at once, then follows 0.7 + 0.3 e^{-(t-3)/T1}.
    h.setSignals(speed(0.01));
    ASSERT_EQ(h.modeChanges.size(), 2u);
    for (double t : {3.1, 3.5, 5.0}) {
        h.to(t);
        EXPECT_NEAR(h.state()[0], 0.7 + 0.3 * std::exp(-(t - 3.0) / 0.5), 1e-8) << "t " << t;
    }
}
