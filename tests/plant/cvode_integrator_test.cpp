// The CVODE wrapper against exact solutions: a linear oscillator against its
// matrix exponential, root stops at the known zero crossings, scheduled stops
// exactly on time; and the restart after a step of a held input: the
// Jacobian may be kept (Restart::InputStep), the trajectory must not change
// beyond the solver's tolerance, and a Discontinuity restart must never keep it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant/solver/cvode_integrator.h"

namespace stabnet::solver {
namespace {

// x1' = -x1 + x2 + u, x2' = -50 x2 + 2u: a stiff pair (eigenvalues -1 and
// -50) driven by a zero-order-hold input, with an exact solution per hold.
class HeldInputSystem : public OdeSystem {
public:
    double u = 0.0;
    std::size_t numStates() const override { return 2; }
    int rhs(double, const double* x, double* dx) override {
        dx[0] = -x[0] + x[1] + u;
        dx[1] = -50.0 * x[1] + 2.0 * u;
        return 0;
    }
    std::size_t numRoots() const override { return 0; }
    int roots(double, const double*, double*) override { return 0; }
};

// Exact state after holding u for h from x.
std::vector<double> exactHold(const std::vector<double>& x, double u, double h) {
    const double x2ss = 2.0 * u / 50.0;
    const double c2 = x[1] - x2ss;
    const double x2 = x2ss + c2 * std::exp(-50.0 * h);
    // x1' + x1 = x2(t) + u: steady part, the c2 e^{-50t} forced part, homogeneous part.
    const double x1ss = x2ss + u;
    const double a = c2 / (1.0 - 50.0);  // particular solution for c2 e^{-50 t}
    const double c1 = x[0] - x1ss - a;
    const double x1 = x1ss + a * std::exp(-50.0 * h) + c1 * std::exp(-h);
    return {x1, x2};
}

double inputAt(int k) { return std::sin(0.37 * k) + 0.3 * std::cos(1.3 * k); }

struct SteppedRun {
    double maxError = 0.0;
    long maxStepsPerHold = 0;
    CvodeIntegrator::Statistics stats;
};

SteppedRun steppedRun(CvodeIntegrator::Restart kind, int steps, double h) {
    HeldInputSystem sys;
    std::vector<double> exact = {0.2, -0.1};
    CvodeIntegrator integ(sys, 0.0, exact, Tolerances{1e-7, 1e-10});
    SteppedRun r;
    for (int k = 0; k < steps; ++k) {
        sys.u = inputAt(k);
        if (k > 0) integ.reinit(integ.time(), integ.state(), kind);
        const double tOut = (k + 1) * h;
        const long before = integ.statistics().steps;
        integ.advance(tOut, tOut);
        r.maxStepsPerHold = std::max(r.maxStepsPerHold, integ.statistics().steps - before);
        exact = exactHold(exact, sys.u, h);
        for (int i = 0; i < 2; ++i) r.maxError = std::max(r.maxError, std::abs(integ.state()[i] - exact[i]));
    }
    r.stats = integ.statistics();
    return r;
}

TEST(CvodeIntegrator, AnInputStepRestartKeepsTheJacobianAndTheTrajectoryStaysExact) {
    const int n = 500;
    const SteppedRun kept = steppedRun(CvodeIntegrator::Restart::InputStep, n, 0.01);
    const SteppedRun fresh = steppedRun(CvodeIntegrator::Restart::Discontinuity, n, 0.01);
    // Same accuracy against the exact solution, to the solver's tolerance.
    EXPECT_LT(kept.maxError, 1e-6);
    EXPECT_LT(fresh.maxError, 1e-6);
    // A Discontinuity restart computes a Jacobian every time; an input step keeps it.
    EXPECT_EQ(fresh.stats.jacobianReuses, 0);
    EXPECT_GE(fresh.stats.jacobianEvaluations, n);
    EXPECT_GT(kept.stats.jacobianReuses, n / 3);
    EXPECT_LT(kept.stats.jacobianEvaluations, fresh.stats.jacobianEvaluations / 2);
    EXPECT_LT(kept.stats.rhsEvaluations, fresh.stats.rhsEvaluations);
    // ... but not much longer than CVODE would keep one between its own
    // updates: it is kept only when younger than kJacobianMaxAgeSteps at the
    // restart, then CVODE uses it at most until the hold ends.
    EXPECT_GE(kept.stats.jacobianEvaluations * (CvodeIntegrator::kJacobianMaxAgeSteps + kept.maxStepsPerHold),
              kept.stats.steps);
    EXPECT_EQ(kept.stats.reinits, n - 1);
}

// A lightly damped oscillator, x'' + 2 zeta wn x' + wn^2 x = 0, as a first-
// order pair, with a root function on x1 (and a second one that never
// crosses): the exact solution is the matrix exponential's closed form
// (below), and its zero crossings are at known times.
class Oscillator : public OdeSystem {
public:
    static constexpr double wn = 2.0 * M_PI * 1.1, zeta = 0.05;
    std::size_t numStates() const override { return 2; }
    int rhs(double, const double* x, double* dx) override {
        dx[0] = x[1];
        dx[1] = -wn * wn * x[0] - 2.0 * zeta * wn * x[1];
        return 0;
    }
    std::size_t numRoots() const override { return 2; }
    int roots(double, const double* x, double* g) override {
        g[0] = x[0];
        g[1] = 10.0 - x[0];  // x1 never reaches 10: must never be reported
        return 0;
    }
    // exp(A t) x0 for x0 = (1, 0): x1 = e^{-s t} (cos wd t + s/wd sin wd t),
    // s = zeta wn, wd = wn sqrt(1 - zeta^2) (any textbook on second-order systems).
    static std::vector<double> exact(double t) {
        const double s = zeta * wn, wd = wn * std::sqrt(1.0 - zeta * zeta);
        const double e = std::exp(-s * t);
        return {e * (std::cos(wd * t) + s / wd * std::sin(wd * t)), -e * (wn * wn / wd) * std::sin(wd * t)};
    }
    // x1 = 0 where tan(wd t) = -wd / s: t_n = (n pi - atan(wd / s)) / wd, n = 1, 2, ...
    static double crossing(int n) {
        const double s = zeta * wn, wd = wn * std::sqrt(1.0 - zeta * zeta);
        return (n * M_PI - std::atan(wd / s)) / wd;
    }
};

TEST(CvodeIntegrator, ALinearSystemFollowsItsMatrixExponential) {
    Oscillator sys;
    CvodeIntegrator integ(sys, 0.0, {1.0, 0.0}, Tolerances{1e-9, 1e-12});
    double maxError = 0.0;
    for (int k = 1; k <= 500; ++k) {  // 5 s, past five periods
        const double t = 0.01 * k;
        while (integ.advance(t, t) == CvodeIntegrator::Stop::Root) integ.reinit(integ.time(), integ.state());
        ASSERT_DOUBLE_EQ(integ.time(), t);
        const auto x = Oscillator::exact(t);
        maxError = std::max({maxError, std::abs(integ.state()[0] - x[0]), std::abs(integ.state()[1] - x[1]) / Oscillator::wn});
    }
    // Global error of a few hundred local steps at rtol 1e-9: 1e-6 is a
    // generous bound, and far below what a wrong matrix (or a sign) gives.
    EXPECT_LT(maxError, 1e-6);
}

TEST(CvodeIntegrator, StopsOnEachRootAtItsExactTimeWithItsDirection) {
    Oscillator sys;
    CvodeIntegrator integ(sys, 0.0, {1.0, 0.0}, Tolerances{1e-9, 1e-12});
    for (int n = 1; n <= 4; ++n) {
        ASSERT_EQ(integ.advance(3.0, 3.0), CvodeIntegrator::Stop::Root) << "crossing " << n;
        EXPECT_NEAR(integ.time(), Oscillator::crossing(n), 1e-8) << "crossing " << n;
        EXPECT_NEAR(integ.state()[0], 0.0, 1e-8);
        // x1 falls through zero at odd crossings, rises at even ones; the
        // other root function never crosses.
        EXPECT_EQ(integ.rootsFound(), (std::vector<int>{n % 2 ? -1 : +1, 0})) << "crossing " << n;
        integ.reinit(integ.time(), integ.state());
    }
}

TEST(CvodeIntegrator, NeverStepsPastTheStopTime) {
    // x' = 1 up to t = 0.3, where the caller changes the system (as the plant
    // does at a scheduled event), then x' = -2: x(0.3) = 0.3 and
    // x(1) = 0.3 - 2 * 0.7 exactly. Past 0.3 the first system would be
    // evaluated with a slope of 1000, which no step across 0.3 could hide.
    struct Ramp : OdeSystem {
        double slope = 1.0, validUntil = 0.3;
        std::size_t numStates() const override { return 1; }
        int rhs(double t, const double*, double* dx) override {
            dx[0] = t <= validUntil ? slope : 1000.0;
            return 0;
        }
        std::size_t numRoots() const override { return 0; }
        int roots(double, const double*, double*) override { return 0; }
    } sys;
    CvodeIntegrator integ(sys, 0.0, {0.0}, Tolerances{1e-8, 1e-10});
    EXPECT_EQ(integ.advance(0.3, 0.3), CvodeIntegrator::Stop::ReachedTime);
    EXPECT_EQ(integ.time(), 0.3);
    EXPECT_NEAR(integ.state()[0], 0.3, 1e-9);
    sys.slope = -2.0;
    sys.validUntil = 2.0;
    integ.reinit(integ.time(), integ.state());
    integ.advance(1.0, 1.0);
    EXPECT_EQ(integ.time(), 1.0);
    EXPECT_NEAR(integ.state()[0], 0.3 - 1.4, 1e-9);
}

}  // namespace
}  // namespace stabnet::solver
