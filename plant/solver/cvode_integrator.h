// The single owner of SUNDIALS in stabnet: CVODE (BDF, Newton iteration,
// dense direct linear solver) integrating an OdeSystem with root finding.
// The Newton matrix I - gamma J is formed and LU-factored by our own small
// dense code (plant/solver/dense_lu.h), bit-identical to SUNDIALS's.
//
// Every SUNDIALS call is checked; a failure throws SolverError naming the
// call and CVODE's own return-flag name.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant/solver/ode_system.h"

namespace stabnet::solver {

class SolverError : public std::runtime_error {
public:
    SolverError(const std::string& call, int flag);
    int flag() const { return flag_; }

private:
    int flag_;
};

struct Tolerances {
    double relative = 1e-6;
    double absolute = 1e-8;
};

class CvodeIntegrator {
public:
    enum class Stop { ReachedTime, Root };

    CvodeIntegrator(OdeSystem& system, double t0, const std::vector<double>& x0, Tolerances tol);
    ~CvodeIntegrator();
    CvodeIntegrator(const CvodeIntegrator&) = delete;
    CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

    // What a restart may keep. CVODE rebuilds its Jacobian at the first step
    // after every CVodeReInit. After a step of a held input (the co-simulation's
    // UPSS, every exchange step) df/dx is the same as just before, so the
    // Jacobian last computed may be kept, as CVODE itself keeps one between
    // steps (it updates it every 51 steps or when Newton fails): kept when it
    // was computed fewer than kJacobianMaxAgeSteps solver steps before the
    // restart, and only for the first request after it (if Newton then fails
    // to converge, CVODE asks again and gets a fresh one). After an event or
    // a mode switch (Restart::Discontinuity) it is always rebuilt.
    enum class Restart { Discontinuity, InputStep };
    static constexpr long kJacobianMaxAgeSteps = 50;  // CVODE's own default (msbj 51)

    // Restart from (t, x) after a discontinuity: the BDF history is discarded.
    void reinit(double t, const std::vector<double>& x, Restart kind = Restart::Discontinuity);

    // Integrate towards tOut without ever stepping past tStop (tStop >= tOut).
    // On return time() and state() hold where it stopped: tOut, or a root.
    Stop advance(double tOut, double tStop);

    double time() const { return t_; }
    const std::vector<double>& state() const { return x_; }
    // After Stop::Root: for each root function, +1/-1 if it crossed
    // (direction of g), 0 otherwise.
    std::vector<int> rootsFound() const;

    struct Statistics {
        long steps = 0;
        long rhsEvaluations = 0;
        long jacobianEvaluations = 0;  // difference-quotient Jacobians computed
        long jacobianReuses = 0;       // restarts that kept the last one (Restart::InputStep)
        long errorTestFailures = 0;
        long reinits = 0;
    };
    Statistics statistics() const;

    // Defined in the .cpp (SUNDIALS stays out of this header); named here so
    // that the SUNDIALS callbacks there can reach it.
    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
    double t_;
    std::vector<double> x_;
    long reinits_ = 0;
    Statistics accumulated_;
};

}  // namespace stabnet::solver
