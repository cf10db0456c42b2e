#include "plant/solver/cvode_integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>

namespace stabnet::solver {

namespace {
std::string flagName(int flag) {
    char* name = CVodeGetReturnFlagName(flag);
    std::string s = name ? name : "unknown";
    free(name);  // CVodeGetReturnFlagName allocates with malloc
    return s;
}

void check(int flag, const char* call) {
    if (flag < 0) throw SolverError(call, flag);
}

template <class T>
T* checkPtr(T* p, const char* call) {
    if (!p) throw SolverError(std::string(call) + " returned NULL", 0);
    return p;
}

int rhsTrampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* sys = static_cast<OdeSystem*>(user);
    return sys->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

int rootTrampoline(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
    auto* sys = static_cast<OdeSystem*>(user);
    return sys->roots(t, N_VGetArrayPointer(y), g);
}
}  // namespace

SolverError::SolverError(const std::string& call, int flag)
    : std::runtime_error(flag == 0 ? call : call + " failed: " + flagName(flag)), flag_(flag) {}

struct CvodeIntegrator::Impl {
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    SUNMatrix a = nullptr;
    SUNLinearSolver ls = nullptr;
    void* mem = nullptr;
    std::size_t n = 0;
    std::size_t nRoots = 0;

    ~Impl() {
        if (mem) CVodeFree(&mem);
        if (ls) SUNLinSolFree(ls);
        if (a) SUNMatDestroy(a);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

CvodeIntegrator::CvodeIntegrator(OdeSystem& system, double t0, const std::vector<double>& x0, Tolerances tol)
    : impl_(std::make_unique<Impl>()), t_(t0), x_(x0) {
    auto& m = *impl_;
    m.n = system.numStates();
    m.nRoots = system.numRoots();
    if (x0.size() != m.n) throw SolverError("CvodeIntegrator: initial state has the wrong size", 0);
    check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create");
    m.y = checkPtr(N_VNew_Serial(static_cast<sunindextype>(m.n), m.ctx), "N_VNew_Serial");
    std::copy(x0.begin(), x0.end(), N_VGetArrayPointer(m.y));
    m.mem = checkPtr(CVodeCreate(CV_BDF, m.ctx), "CVodeCreate");
    check(CVodeInit(m.mem, rhsTrampoline, t0, m.y), "CVodeInit");
    check(CVodeSetUserData(m.mem, &system), "CVodeSetUserData");
    check(CVodeSStolerances(m.mem, tol.relative, tol.absolute), "CVodeSStolerances");
    m.a = checkPtr(SUNDenseMatrix(static_cast<sunindextype>(m.n), static_cast<sunindextype>(m.n), m.ctx),
                   "SUNDenseMatrix");
    m.ls = checkPtr(SUNLinSol_Dense(m.y, m.a, m.ctx), "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(m.mem, m.ls, m.a), "CVodeSetLinearSolver");
    check(CVodeSetMaxNumSteps(m.mem, 200000), "CVodeSetMaxNumSteps");
    if (m.nRoots > 0) {
        check(CVodeRootInit(m.mem, static_cast<int>(m.nRoots), rootTrampoline), "CVodeRootInit");
        // Roots that are exactly zero where we restart (we stopped on them) are expected.
        check(CVodeSetNoInactiveRootWarn(m.mem), "CVodeSetNoInactiveRootWarn");
    }
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::reinit(double t, const std::vector<double>& x) {
    auto& m = *impl_;
    if (x.size() != m.n) throw SolverError("CvodeIntegrator::reinit: state has the wrong size", 0);
    // CVodeReInit zeroes CVODE's counters: keep what was counted so far.
    const Statistics before = statistics();
    accumulated_ = before;
    std::copy(x.begin(), x.end(), N_VGetArrayPointer(m.y));
    check(CVodeReInit(m.mem, t, m.y), "CVodeReInit");
    t_ = t;
    x_ = x;
    ++reinits_;
}

CvodeIntegrator::Stop CvodeIntegrator::advance(double tOut, double tStop) {
    auto& m = *impl_;
    check(CVodeSetStopTime(m.mem, std::max(tStop, tOut)), "CVodeSetStopTime");
    sunrealtype tReached = t_;
    const int flag = CVode(m.mem, tOut, m.y, &tReached, CV_NORMAL);
    check(flag, "CVode");
    t_ = tReached;
    const double* y = N_VGetArrayPointer(m.y);
    std::copy(y, y + m.n, x_.begin());
    return flag == CV_ROOT_RETURN ? Stop::Root : Stop::ReachedTime;
}

std::vector<int> CvodeIntegrator::rootsFound() const {
    std::vector<int> info(impl_->nRoots, 0);
    if (!info.empty()) check(CVodeGetRootInfo(impl_->mem, info.data()), "CVodeGetRootInfo");
    return info;
}

CvodeIntegrator::Statistics CvodeIntegrator::statistics() const {
    long steps = 0, rhs = 0, rhsForJacobian = 0, jac = 0, errFails = 0;
    check(CVodeGetNumSteps(impl_->mem, &steps), "CVodeGetNumSteps");
    check(CVodeGetNumRhsEvals(impl_->mem, &rhs), "CVodeGetNumRhsEvals");
    check(CVodeGetNumLinRhsEvals(impl_->mem, &rhsForJacobian), "CVodeGetNumLinRhsEvals");
    check(CVodeGetNumJacEvals(impl_->mem, &jac), "CVodeGetNumJacEvals");
    check(CVodeGetNumErrTestFails(impl_->mem, &errFails), "CVodeGetNumErrTestFails");
    Statistics s = accumulated_;
    s.steps += steps;
    s.rhsEvaluations += rhs + rhsForJacobian;
    s.jacobianEvaluations += jac;
    s.errorTestFailures += errFails;
    s.reinits = reinits_;
    return s;
}

}  // namespace stabnet::solver
