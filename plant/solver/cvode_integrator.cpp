#include "plant/solver/cvode_integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "plant/solver/dense_lu.h"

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

// CVODE's own counters since the last CVodeReInit.
CvodeIntegrator::Statistics cvodeCounters(void* mem) {
    CvodeIntegrator::Statistics c;
    check(CVodeGetNumSteps(mem, &c.steps), "CVodeGetNumSteps");
    check(CVodeGetNumRhsEvals(mem, &c.rhsEvaluations), "CVodeGetNumRhsEvals");
    check(CVodeGetNumErrTestFails(mem, &c.errorTestFailures), "CVodeGetNumErrTestFails");
    return c;
}

}  // namespace

SolverError::SolverError(const std::string& call, int flag)
    : std::runtime_error(flag == 0 ? call : call + " failed: " + flagName(flag)), flag_(flag) {}

struct CvodeIntegrator::Impl {
    OdeSystem* system = nullptr;
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    SUNMatrix a = nullptr;
    SUNLinearSolver ls = nullptr;
    void* mem = nullptr;
    N_Vector errorWeights = nullptr;
    std::size_t n = 0;
    std::size_t nRoots = 0;

    // The last difference-quotient Jacobian (column-major, as SUNDenseMatrix)
    // and the solver step (counted across restarts) at which it was computed.
    // CVODE keeps none of its own: we form its Newton matrix from this one.
    std::vector<double> jacobian;
    long jacobianAtStep = 0;
    bool reuseJacobianOnce = false;  // set by reinit(.., Restart::InputStep)
    long stepsBeforeRestarts = 0;    // CVODE's step counter restarts at 0
    long jacobians = 0, jacobianReuses = 0, rhsForJacobians = 0;
    std::vector<std::size_t> pivots;  // of the LU factors held in `a`

    ~Impl() {
        if (errorWeights) N_VDestroy(errorWeights);
        if (mem) CVodeFree(&mem);
        if (ls) SUNLinSolFree(ls);
        if (a) SUNMatDestroy(a);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

namespace {
int rhsTrampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* m = static_cast<CvodeIntegrator::Impl*>(user);
    return m->system->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

int rootTrampoline(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
    auto* m = static_cast<CvodeIntegrator::Impl*>(user);
    return m->system->roots(t, N_VGetArrayPointer(y), g);
}

// The dense Jacobian CVODE would compute itself (cvLsDenseDQJac: forward
// differences, increment max(sqrt(eps)|y_j|, min_inc / w_j)), into m.jacobian.
int computeJacobian(CvodeIntegrator::Impl& m, sunrealtype t, N_Vector y, N_Vector fy, N_Vector tmp1, long stepsNow) {
    const auto n = m.n;
    if (CVodeGetErrWeights(m.mem, m.errorWeights) < 0) return -1;
    sunrealtype h = 0;
    if (CVodeGetCurrentStep(m.mem, &h) < 0) return -1;
    const double* w = N_VGetArrayPointer(m.errorWeights);
    double* yData = N_VGetArrayPointer(y);
    const double* f0 = N_VGetArrayPointer(fy);
    const double* f1 = N_VGetArrayPointer(tmp1);
    const double srur = std::sqrt(DBL_EPSILON);
    const double fnorm = N_VWrmsNorm(fy, m.errorWeights);
    const double minInc = fnorm != 0.0 ? 1000.0 * std::abs(h) * DBL_EPSILON * static_cast<double>(n) * fnorm : 1.0;
    m.jacobian.resize(n * n);
    for (std::size_t j = 0; j < n; ++j) {
        const double saved = yData[j];
        const double inc = std::max(srur * std::abs(saved), minInc / w[j]);
        yData[j] = saved + inc;
        const int flag = m.system->rhs(t, yData, N_VGetArrayPointer(tmp1));
        ++m.rhsForJacobians;
        yData[j] = saved;
        if (flag != 0) {
            m.jacobian.clear();
            return flag;
        }
        double* column = m.jacobian.data() + j * n;
        const double invInc = 1.0 / inc;
        for (std::size_t i = 0; i < n; ++i) column[i] = invInc * f1[i] - invInc * f0[i];
    }
    m.jacobianAtStep = stepsNow;
    ++m.jacobians;
    return 0;
}

// CVODE's linear system A = I - gamma J (CVodeSetLinSysFn), in place of its
// internal one, which would keep a second copy of J and form A with
// SUNDIALS's per-element matrix operations. jok: CVODE would reuse its saved
// J (it decides when, as always). !jok: a new J, except for the first
// request after an input-step restart, which gets the last one back if it
// is young enough (CvodeIntegrator::Restart). Reported current (jcur) as a
// J just computed, so that CVODE's handling of a Newton failure is the
// same: it asks again, and the second request computes afresh.
int linearSystemTrampoline(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix a, sunbooleantype jok,
                           sunbooleantype* jcur, sunrealtype gamma, void* user, N_Vector tmp1, N_Vector, N_Vector) {
    auto& m = *static_cast<CvodeIntegrator::Impl*>(user);
    if (jok && !m.jacobian.empty()) {
        *jcur = SUNFALSE;
    } else {
        long stepsNow = 0;
        if (CVodeGetNumSteps(m.mem, &stepsNow) < 0) return -1;
        stepsNow += m.stepsBeforeRestarts;
        const bool reuse = m.reuseJacobianOnce && !m.jacobian.empty() &&
                           stepsNow - m.jacobianAtStep < CvodeIntegrator::kJacobianMaxAgeSteps;
        m.reuseJacobianOnce = false;  // a second request (Newton failed with it) computes afresh
        if (reuse) {
            ++m.jacobianReuses;
        } else {
            const int flag = computeJacobian(m, t, y, fy, tmp1, stepsNow);
            if (flag != 0) return flag;
        }
        *jcur = SUNTRUE;
    }
    formNewtonMatrix(gamma, m.jacobian.data(), SUNDenseMatrix_Data(a), m.n);
    return 0;
}

// A direct SUNLinearSolver on CVODE's dense matrix, with our LU
// (plant/solver/dense_lu.h): the same factors, bit for bit, as SUNDIALS's
// dense solver, at a fraction of the cost for this size. Its content is the
// integrator's Impl (pivots), which outlives it.
SUNLinearSolver_Type denseLuType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID denseLuId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int denseLuInitialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int denseLuSetup(SUNLinearSolver ls, SUNMatrix a) {
    auto& m = *static_cast<CvodeIntegrator::Impl*>(ls->content);
    if (SUNDenseMatrix_Rows(a) != static_cast<sunindextype>(m.n)) return SUNLS_ILL_INPUT;
    // A zero pivot is recoverable for CVODE (it retries with a smaller step).
    return luFactor(SUNDenseMatrix_Data(a), m.n, m.pivots.data()) == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

int denseLuSolve(SUNLinearSolver ls, SUNMatrix a, N_Vector x, N_Vector b, sunrealtype) {
    auto& m = *static_cast<CvodeIntegrator::Impl*>(ls->content);
    const double* bData = N_VGetArrayPointer(b);
    double* xData = N_VGetArrayPointer(x);
    std::copy(bData, bData + m.n, xData);
    luSolve(SUNDenseMatrix_Data(a), m.n, m.pivots.data(), xData);
    return SUNLS_SUCCESS;
}

int denseLuFree(SUNLinearSolver ls) {
    ls->content = nullptr;  // the Impl is not ours to free
    SUNLinSolFreeEmpty(ls);
    return SUNLS_SUCCESS;
}

SUNLinearSolver makeDenseLuSolver(CvodeIntegrator::Impl& m) {
    SUNLinearSolver ls = checkPtr(SUNLinSolNewEmpty(m.ctx), "SUNLinSolNewEmpty");
    ls->ops->gettype = denseLuType;
    ls->ops->getid = denseLuId;
    ls->ops->initialize = denseLuInitialize;
    ls->ops->setup = denseLuSetup;
    ls->ops->solve = denseLuSolve;
    ls->ops->free = denseLuFree;
    ls->content = &m;
    m.pivots.assign(m.n, 0);
    return ls;
}
}  // namespace

CvodeIntegrator::CvodeIntegrator(OdeSystem& system, double t0, const std::vector<double>& x0, Tolerances tol)
    : impl_(std::make_unique<Impl>()), t_(t0), x_(x0) {
    auto& m = *impl_;
    m.system = &system;
    m.n = system.numStates();
    m.nRoots = system.numRoots();
    if (x0.size() != m.n) throw SolverError("CvodeIntegrator: initial state has the wrong size", 0);
    check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create");
    m.y = checkPtr(N_VNew_Serial(static_cast<sunindextype>(m.n), m.ctx), "N_VNew_Serial");
    std::copy(x0.begin(), x0.end(), N_VGetArrayPointer(m.y));
    m.mem = checkPtr(CVodeCreate(CV_BDF, m.ctx), "CVodeCreate");
    check(CVodeInit(m.mem, rhsTrampoline, t0, m.y), "CVodeInit");
    check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
    check(CVodeSStolerances(m.mem, tol.relative, tol.absolute), "CVodeSStolerances");
    m.a = checkPtr(SUNDenseMatrix(static_cast<sunindextype>(m.n), static_cast<sunindextype>(m.n), m.ctx),
                   "SUNDenseMatrix");
    m.ls = makeDenseLuSolver(m);
    check(CVodeSetLinearSolver(m.mem, m.ls, m.a), "CVodeSetLinearSolver");
    m.errorWeights = checkPtr(N_VClone(m.y), "N_VClone");
    check(CVodeSetLinSysFn(m.mem, linearSystemTrampoline), "CVodeSetLinSysFn");
    check(CVodeSetMaxNumSteps(m.mem, 200000), "CVodeSetMaxNumSteps");
    if (m.nRoots > 0) {
        check(CVodeRootInit(m.mem, static_cast<int>(m.nRoots), rootTrampoline), "CVodeRootInit");
        // Roots that are exactly zero where we restart (we stopped on them) are expected.
        check(CVodeSetNoInactiveRootWarn(m.mem), "CVodeSetNoInactiveRootWarn");
    }
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::reinit(double t, const std::vector<double>& x, Restart kind) {
    auto& m = *impl_;
    if (x.size() != m.n) throw SolverError("CvodeIntegrator::reinit: state has the wrong size", 0);
    // CVodeReInit zeroes CVODE's counters: keep what was counted so far.
    const Statistics sinceRestart = cvodeCounters(m.mem);
    accumulated_.steps += sinceRestart.steps;
    accumulated_.rhsEvaluations += sinceRestart.rhsEvaluations;
    accumulated_.errorTestFailures += sinceRestart.errorTestFailures;
    m.stepsBeforeRestarts = accumulated_.steps;
    m.reuseJacobianOnce = kind == Restart::InputStep;
    if (kind == Restart::Discontinuity) m.jacobian.clear();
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
    // CVODE's counters restart at 0 with CVodeReInit (what they had counted
    // is in accumulated_); ours, for the Jacobians, never do.
    const Statistics sinceRestart = cvodeCounters(impl_->mem);
    Statistics s = accumulated_;
    s.steps += sinceRestart.steps;
    s.rhsEvaluations += sinceRestart.rhsEvaluations + impl_->rhsForJacobians;
    s.errorTestFailures += sinceRestart.errorTestFailures;
    s.jacobianEvaluations = impl_->jacobians;
    s.jacobianReuses = impl_->jacobianReuses;
    s.reinits = reinits_;
    return s;
}

}  // namespace stabnet::solver
