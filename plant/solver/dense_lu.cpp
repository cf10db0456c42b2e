// Compiled with -ffp-contract=off (plant/CMakeLists.txt): a fused
// multiply-add would round differently from SUNDIALS's library build.
// The inner loops are marked `ivdep` (they read one column, or the factors,
// and write another, or b, which never overlap) so that they vectorise;
// vectorising changes no element's arithmetic, only how many at a time.
#include "plant/solver/dense_lu.h"

#include <cmath>
#include <utility>

namespace stabnet::solver {

void formNewtonMatrix(double gamma, const double* jacobian, double* m, std::size_t n) {
    // SUNMatScaleAddI(-gamma, A) on a copy of J: every element scaled, then
    // one added on the diagonal.
    const double c = -gamma;
    for (std::size_t k = 0; k < n * n; ++k) m[k] = c * jacobian[k];
    for (std::size_t i = 0; i < n; ++i) m[i * n + i] += 1.0;
}

std::size_t luFactor(double* a, std::size_t n, std::size_t* pivots) {
    for (std::size_t k = 0; k < n; ++k) {
        double* colK = a + k * n;
        std::size_t pivot = k;
        for (std::size_t i = k + 1; i < n; ++i)
            if (std::abs(colK[i]) > std::abs(colK[pivot])) pivot = i;
        pivots[k] = pivot;
        if (colK[pivot] == 0.0) return k + 1;
        if (pivot != k)
            for (std::size_t j = 0; j < n; ++j) std::swap(a[j * n + pivot], a[j * n + k]);
        // Multipliers a(i,k) / a(k,k) below the diagonal, as SUNDIALS: times
        // the reciprocal, not a division per element.
        const double reciprocal = 1.0 / colK[k];
        for (std::size_t i = k + 1; i < n; ++i) colK[i] *= reciprocal;
        for (std::size_t j = k + 1; j < n; ++j) {
            double* colJ = a + j * n;
            const double akj = colJ[k];
            if (akj == 0.0) continue;
#pragma GCC ivdep
            for (std::size_t i = k + 1; i < n; ++i) colJ[i] -= akj * colK[i];
        }
    }
    return 0;
}

void luSolve(const double* lu, std::size_t n, const std::size_t* pivots, double* b) {
    if (n == 0) return;
    // All the row interchanges first: they were applied to whole rows,
    // the multipliers included.
    for (std::size_t k = 0; k < n; ++k)
        if (pivots[k] != k) std::swap(b[k], b[pivots[k]]);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double* colK = lu + k * n;
        const double bk = b[k];
#pragma GCC ivdep
        for (std::size_t i = k + 1; i < n; ++i) b[i] -= colK[i] * bk;
    }
    for (std::size_t k = n - 1; k > 0; --k) {
        const double* colK = lu + k * n;
        b[k] /= colK[k];
        const double bk = b[k];
#pragma GCC ivdep
        for (std::size_t i = 0; i < k; ++i) b[i] -= colK[i] * bk;
    }
    b[0] /= lu[0];
}

}  // namespace stabnet::solver
