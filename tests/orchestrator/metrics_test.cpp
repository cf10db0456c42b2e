// Metric functions on signals with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "orchestrator/metrics.h"

using namespace stabnet::orchestrator;

namespace {
// dw = A e^{-zeta wn t} sin(wd t) after a disturbance at t0, zero before.
RunTrace dampedSine(double zeta, double fHz, double t0, double tEnd, double h = 0.01) {
    RunTrace tr;
    const double wn = 2 * M_PI * fHz / std::sqrt(1 - zeta * zeta), wd = 2 * M_PI * fHz;
    for (double t = 0.0; t <= tEnd + 1e-9; t += h) {
        const double s = t - t0;
        tr.tS.push_back(t);
        tr.dwPu.push_back(s < 0 ? 0.0 : 0.01 * std::exp(-zeta * wn * s) * std::sin(wd * s));
        tr.deltaDeg.push_back(60.0 + (s < 0 ? 0.0 : 5.0 * std::sin(wd * s)));
        tr.upssPu.push_back(0.0);
    }
    return tr;
}
}  // namespace

TEST(Metrics, MatrixPencilRecoversTheModeOfADampedSinusoidWithinOnePercent) {
    for (auto [zeta, f] : {std::pair{0.05, 1.2}, std::pair{0.15, 0.8}, std::pair{0.3, 2.0}}) {
        MetricsSettings s;
        s.disturbanceTimesS = {1.0};
        const RunMetrics m = computeMetrics(dampedSine(zeta, f, 1.0, 20.0), s);
        ASSERT_TRUE(m.modeFound);
        EXPECT_NEAR(m.modeFrequencyHz, f, 0.01 * f);
        EXPECT_NEAR(m.modeDampingRatio, zeta, 0.01 * zeta);
        EXPECT_LT(m.modeFitError, 1e-3);
    }
}

TEST(Metrics, SettlingTimeOfAKnownEnvelope) {
    // |x| = e^{-t/tau}: into 2 % of its peak (1) at tau ln 50, into 5 % at tau ln 20.
    std::vector<double> t, x;
    const double tau = 0.7;
    for (int k = 0; k <= 1000; ++k) {
        t.push_back(0.01 * k);
        x.push_back(std::exp(-t.back() / tau));
    }
    EXPECT_NEAR(settlingTime(t, x, 0, x.size(), 0.02), tau * std::log(50.0), 1e-3);
    EXPECT_NEAR(settlingTime(t, x, 0, x.size(), 0.05), tau * std::log(20.0), 1e-3);
    // A signal that never settles in the window.
    std::vector<double> s;
    for (int k = 0; k <= 1000; ++k) s.push_back(std::sin(0.1 * k));
    EXPECT_TRUE(std::isnan(settlingTime(t, s, 0, s.size(), 0.02)));
}

TEST(Metrics, IntegralsPeakOvershootAndEffortOnKnownSignals) {
    RunTrace tr;
    for (int k = 0; k <= 1000; ++k) {  // 10 s
        tr.tS.push_back(0.01 * k);
        tr.dwPu.push_back(0.002);
        tr.deltaDeg.push_back(45.0);
        tr.upssPu.push_back(k < 500 ? 0.1 : -0.05);
    }
    MetricsSettings s;
    s.disturbanceTimesS = {2.0};
    s.windowStartS = 2.0;
    s.upssLimitPu = 0.1;
    const RunMetrics m = computeMetrics(tr, s);
    EXPECT_NEAR(m.iae, 0.002 * 8.0, 1e-9);
    EXPECT_NEAR(m.ise, 0.002 * 0.002 * 8.0, 1e-12);
    EXPECT_NEAR(m.itae, 0.002 * 8.0 * 8.0 / 2.0, 2e-4);  // rectangle rule: within h
    EXPECT_NEAR(m.controlEffort, 0.01 * 5.0 + 0.0025 * 5.0, 1e-9);
    EXPECT_NEAR(m.maxAbsUpssPu, 0.1, 1e-15);
    EXPECT_NEAR(m.timeAtLimitS, 5.0, 1e-9);
    // Overshoot of a damped sine: the second (opposite) peak over the first.
    const double zeta = 0.1;
    MetricsSettings d;
    d.disturbanceTimesS = {0.0};
    const RunMetrics o = computeMetrics(dampedSine(zeta, 1.0, 0.0, 10.0, 0.001), d);
    EXPECT_NEAR(o.overshootPercent, 100.0 * std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta)), 0.5);
    EXPECT_NEAR(o.peakAbsDwPu, 0.01 * std::exp(-zeta / std::sqrt(1 - zeta * zeta) * std::atan(std::sqrt(1 - zeta * zeta) / zeta)), 1e-4);
}
