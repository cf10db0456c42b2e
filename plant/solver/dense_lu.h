// The Newton matrix of a BDF step and its LU factorisation, for the small
// dense systems of one machine (11 states for GENROU + exciter + governor +
// PSS): M = I - gamma J, factored with partial pivoting and solved.
//
// Why our own: CVODE re-forms and re-factors M at every restart, and the
// co-simulation restarts it at every exchange step (the held UPSS changes),
// about twice per 10 ms step. SUNDIALS's generic dense routines reach each
// element through an array of column pointers with 64-bit indices, and its
// matrix operations (copy, I - gamma J) through a macro per element; for an
// 11x11 matrix that was a fifth of a co-simulation step (docs/PERFORMANCE.md).
//
// The arithmetic is SUNDIALS's own, operation for operation, in the same
// order (row interchanges on whole rows, multipliers stored below the
// diagonal, b permuted first, then L y = b, then U x = y), and this file is
// compiled without floating-point contraction, so results are bit-identical
// to SUNDlsMat_denseGETRF / SUNDlsMat_denseGETRS and SUNMatScaleAddI
// (tests/plant/dense_lu_test.cpp checks that). Storage is column-major,
// a(i, j) = a[j * n + i], as a SUNDIALS dense matrix.
#pragma once

#include <cstddef>

namespace stabnet::solver {

// m = I - gamma * jacobian (n x n, column-major; m and jacobian distinct).
void formNewtonMatrix(double gamma, const double* jacobian, double* m, std::size_t n);

// In-place LU with partial pivoting (the first largest |a(i,k)| is the
// pivot). Returns 0, or k + 1 if column k has no non-zero pivot (a is then
// left part-factored), as SUNDIALS does.
std::size_t luFactor(double* a, std::size_t n, std::size_t* pivots);

// Solves (LU) x = b in place, b becoming x, with the factors and pivots
// from luFactor.
void luSolve(const double* lu, std::size_t n, const std::size_t* pivots, double* b);

}  // namespace stabnet::solver
