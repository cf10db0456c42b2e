// The exciters on their own (plant/exciter/), with the machine's signals
// held by the test: steady state at initialisation, step responses against
// the analytic first-order and lead-lag answers, and the limits.
#include <gtest/gtest.h>

#include <cmath>

#include "plant/exciter/sexs.h"
#include "plant/exciter/static_exciter.h"
#include "tests/plant/component_harness.h"

using namespace stabnet;
using namespace stabnet::plant;
using stabnet::testing::ComponentHarness;

namespace {

PlantSignals at(double vt, double upss = 0.0) {
    PlantSignals s;
    s.vt = vt;
    s.upssExternal = upss;
    return s;
}

std::vector<double> derivativesOf(const ControlComponent& c, const std::vector<double>& x, const PlantSignals& s) {
    std::vector<double> dx(x.size(), 99.0);
    c.derivatives(x.data(), s, dx.data());
    return dx;
}

// Bisection for the time where a monotonic f crosses zero on [a, b].
template <class F>
double crossing(F f, double a, double b) {
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b);
        (f(a) < 0) == (f(m) < 0) ? a = m : b = m;
    }
    return 0.5 * (a + b);
}

}  // namespace

// ------------------------------------------------------------------ static

TEST(StaticExciter, InitialisesOnItsOperatingPointWithZeroDerivatives) {
    StaticExciterParams p;  // KA 200, TR 0.02 s
    p.taS = 1.0;
    p.tbS = 10.0;
    StaticExciter e(p);
    const auto x = e.initialise(2.0, 1.02);
    // Hand computation: Efd0 = KA verr0, so Vref = Vt0 + Efd0 / KA.
    EXPECT_NEAR(e.voltageReference(), 1.02 + 2.0 / 200.0, 1e-15);
    for (double d : derivativesOf(e, x, at(1.02))) EXPECT_NEAR(d, 0.0, 1e-12);  // rounding of Vref only
    EXPECT_NEAR(e.fieldVoltage(x.data(), at(1.02)), 2.0, 1e-12);
    // Outside the ceiling the operating point cannot be held.
    EXPECT_THROW(e.initialise(7.5, 1.0), std::invalid_argument);
}

TEST(StaticExciter, TransducerLagGivesTheFirstOrderStepResponse) {
    StaticExciter e(StaticExciterParams{});  // KA 200, TR 0.02 s, no TGR
    const auto x0 = e.initialise(2.0, 1.0);
    ComponentHarness h(e, x0, at(1.001));  // Vt steps up by 1 mV at t = 0
    for (double t : {0.005, 0.02, 0.05, 0.1}) {
        h.to(t);
        // Vm = 1 + 0.001 (1 - e^{-t/TR}); Efd = KA (Vref - Vm) = 2 - 0.2 (1 - e^{-t/TR}).
        const double expected = 2.0 - 0.2 * (1.0 - std::exp(-t / 0.02));
        // KA = 200 magnifies the integrator's error on Vm (rtol 1e-10): 1e-6
        // on Efd is 5e-9 on Vm, and 5e-6 of the 0.2 pu change.
        EXPECT_NEAR(e.fieldVoltage(h.state().data(), h.signals()), expected, 1e-6) << "t " << t;
    }
}

TEST(StaticExciter, TransientGainReductionGivesTheLeadLagStepResponse) {
    StaticExciterParams p;
    p.trS = 0.0;  // no transducer: only the (1+sTA)/(1+sTB) state
    p.taS = 1.0;
    p.tbS = 10.0;
    StaticExciter e(p);
    ASSERT_EQ(e.numStates(), 1u);
    ComponentHarness h(e, e.initialise(2.0, 1.0), at(1.0, 0.001));  // UPSS step of 1 mV
    // A step a through (1+sTA)/(1+sTB): a (1 - (1 - TA/TB) e^{-t/TB}); times KA.
    EXPECT_NEAR(e.fieldVoltage(h.state().data(), h.signals()), 2.0 + 0.2 * 0.1, 1e-12);  // the lead passes TA/TB at once
    for (double t : {0.5, 5.0, 20.0}) {
        h.to(t);
        EXPECT_NEAR(e.fieldVoltage(h.state().data(), h.signals()), 2.0 + 0.2 * (1.0 - 0.9 * std::exp(-t / 10.0)), 1e-8)
            << "t " << t;
    }
}

TEST(StaticExciter, ClampsAtTheCeilingFromTheAnalyticCrossingOnAndStopsThere) {
    StaticExciter e(StaticExciterParams{});  // Efd_max 7
    ComponentHarness h(e, e.initialise(2.0, 1.0), at(0.96));  // a 40 mV dip
    // Unlimited: 2 + 200 * 0.04 (1 - e^{-t/TR}) reaches 7 at t = TR ln(8/3).
    const double tHit = 0.02 * std::log(8.0 / 3.0);
    h.to(0.2);
    ASSERT_EQ(h.rootStops.size(), 1u);
    EXPECT_NEAR(h.rootStops[0], tHit, 1e-8);
    EXPECT_EQ(e.fieldVoltage(h.state().data(), h.signals()), 7.0);
    // Held while the error lasts; below the ceiling again as soon as it reverses.
    h.to(1.0);
    EXPECT_EQ(e.fieldVoltage(h.state().data(), h.signals()), 7.0);
    h.setSignals(at(1.04));
    h.to(1.1);
    EXPECT_LT(e.fieldVoltage(h.state().data(), h.signals()), 2.0);
}

// -------------------------------------------------------------------- SEXS

TEST(Sexs, InitialisesOnItsOperatingPointWithZeroDerivatives) {
    Sexs e(SexsParams{});  // TA/TB 0.1, TB 10, K 100, TE 0.05, [-5, 5]
    const auto x = e.initialise(2.0, 1.0);
    ASSERT_EQ(x.size(), 2u);
    EXPECT_NEAR(e.voltageReference(), 1.0 + 2.0 / 100.0, 1e-15);  // Vref = Vt0 + Efd0 / K
    for (double d : derivativesOf(e, x, at(1.0))) EXPECT_NEAR(d, 0.0, 1e-12);  // rounding of Vref only
    EXPECT_NEAR(e.fieldVoltage(x.data(), at(1.0)), 2.0, 1e-12);
    EXPECT_THROW(e.initialise(5.5, 1.0), std::invalid_argument);
}

namespace {
// The SEXS's step response, by hand: verr steps by a; the lead-lag gives
// w(t) = a - b e^{-t/TB}, b = a (1 - TA/TB); the lag K/(1+sTE) of that, from
// rest, is K a - K b e^{-t/TB} / (1 - TE/TB) + C e^{-t/TE} with C making it 0 at t = 0.
double sexsStep(double a, double t) {
    const double tb = 10.0, te = 0.05, k = 100.0, b = a * 0.9, r = te / tb;
    const double c = -k * a + k * b / (1.0 - r);
    return k * a - k * b * std::exp(-t / tb) / (1.0 - r) + c * std::exp(-t / te);
}
}  // namespace

TEST(Sexs, StepResponseIsTheLeadLagThroughTheFieldLag) {
    Sexs e(SexsParams{});
    ComponentHarness h(e, e.initialise(2.0, 1.0), at(0.999));  // verr +1 mV
    for (double t : {0.01, 0.05, 0.2, 1.0, 10.0}) {
        h.to(t);
        EXPECT_NEAR(e.fieldVoltage(h.state().data(), h.signals()), 2.0 + sexsStep(0.001, t), 1e-8) << "t " << t;
    }
}

TEST(Sexs, NonWindupLimitIsReachedOnTimeHeldAndLeftAtOnce) {
    Sexs e(SexsParams{});
    ComponentHarness h(e, e.initialise(2.0, 1.0), at(0.8));  // verr +0.2: 2 + K w would reach 22
    const double tHit = crossing([](double t) { return 2.0 + sexsStep(0.2, t) - 5.0; }, 0.0, 2.0);
    ASSERT_GT(tHit, 0.1);
    h.to(tHit - 0.002);
    EXPECT_NEAR(e.fieldVoltage(h.state().data(), h.signals()), 2.0 + sexsStep(0.2, tHit - 0.002), 1e-7);
    h.to(2.0);
    ASSERT_EQ(h.modeChanges.size(), 1u);
    EXPECT_NEAR(h.modeChanges[0], tHit, 1e-7);
    EXPECT_EQ(e.fieldVoltage(h.state().data(), h.signals()), 5.0);  // held exactly at EMAX
    EXPECT_EQ(derivativesOf(e, h.state(), h.signals())[1], 0.0);
    // The error reverses: the lead-lag output falls to K w = 3.46 < EMAX, so
    // a non-windup lag leaves the limit at once (a wound-up state would first
    // have to come down from above EMAX).
    h.setSignals(at(1.2));
    ASSERT_EQ(h.modeChanges.size(), 2u);
    EXPECT_EQ(h.modeChanges[1], 2.0);
    h.to(2.01);
    EXPECT_LT(e.fieldVoltage(h.state().data(), h.signals()), 5.0 - 0.1);
}
