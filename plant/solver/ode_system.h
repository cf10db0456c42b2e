// The one interface the integrator sees: a hybrid ODE system.
//
// Continuous states evolve by rhs(); discrete modes (limiters, network
// topology) change only where the integrator has stopped, either on a root of
// roots() or at a scheduled time. The integrator knows nothing about power
// systems; the plant knows nothing about SUNDIALS.
#pragma once

#include <cstddef>

namespace stabnet::solver {

class OdeSystem {
public:
    virtual ~OdeSystem() = default;

    virtual std::size_t numStates() const = 0;
    // dx/dt = f(t, x). Returns 0 on success, > 0 for a recoverable failure
    // (the integrator retries with a smaller step), < 0 for a fatal one
    // (for example a non-finite state).
    virtual int rhs(double t, const double* x, double* dxdt) = 0;

    virtual std::size_t numRoots() const = 0;
    // Functions whose zero crossings the integrator must locate and stop on.
    virtual int roots(double t, const double* x, double* g) = 0;
};

}  // namespace stabnet::solver
