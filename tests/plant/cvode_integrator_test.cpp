// The CVODE wrapper's restart after a step of a held input: the Jacobian may
// be kept (Restart::InputStep), the trajectory must not change beyond the
// solver's tolerance, and a Discontinuity restart must never keep it.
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

TEST(CvodeIntegrator, ARestartIsDeterministic) {
    const SteppedRun a = steppedRun(CvodeIntegrator::Restart::InputStep, 200, 0.01);
    const SteppedRun b = steppedRun(CvodeIntegrator::Restart::InputStep, 200, 0.01);
    EXPECT_EQ(a.maxError, b.maxError);
    EXPECT_EQ(a.stats.steps, b.stats.steps);
    EXPECT_EQ(a.stats.jacobianEvaluations, b.stats.jacobianEvaluations);
}

}  // namespace
}  // namespace stabnet::solver
