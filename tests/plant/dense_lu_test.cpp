// Our Newton-matrix LU (plant/solver/dense_lu.h) against SUNDIALS's own
// dense routines, which CVODE used before: the same factors, pivots and
// solutions to the last bit, so that swapping it in changed no trajectory.
#include <gtest/gtest.h>

#include <sundials/sundials_context.hpp>
#include <sundials/sundials_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "plant/solver/dense_lu.h"

namespace stabnet::solver {
namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A random Jacobian-like matrix: entries spanning several decades, as a
// machine's (fast stator and damper time constants next to slow mechanics).
std::vector<double> randomMatrix(std::mt19937& rng, std::size_t n) {
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> decades(-3.0, 3.0);
    std::vector<double> a(n * n);
    for (auto& v : a) v = normal(rng) * std::pow(10.0, decades(rng));
    return a;
}

struct SundialsLu {
    std::vector<double> lu;
    std::vector<sunindextype> pivots;
    sunindextype flag = 0;
};

SundialsLu sundialsFactor(const std::vector<double>& a, std::size_t n) {
    SundialsLu r{a, std::vector<sunindextype>(n), 0};
    std::vector<double*> columns(n);
    for (std::size_t j = 0; j < n; ++j) columns[j] = r.lu.data() + j * n;
    r.flag = SUNDlsMat_denseGETRF(columns.data(), static_cast<sunindextype>(n), static_cast<sunindextype>(n),
                                  r.pivots.data());
    return r;
}

TEST(DenseLu, FactorsAndSolvesBitForBitAsSundials) {
    std::mt19937 rng(20261215);
    std::normal_distribution<double> normal;
    int compared = 0;
    for (std::size_t n : {1u, 2u, 3u, 7u, 11u, 16u, 23u}) {
        for (int trial = 0; trial < 20; ++trial) {
            const std::vector<double> a = randomMatrix(rng, n);
            const SundialsLu ref = sundialsFactor(a, n);
            ASSERT_EQ(ref.flag, 0);  // random matrices are not singular

            std::vector<double> lu = a;
            std::vector<std::size_t> pivots(n);
            ASSERT_EQ(luFactor(lu.data(), n, pivots.data()), 0u);
            EXPECT_TRUE(sameBits(lu, ref.lu)) << "n = " << n << ", trial " << trial;
            for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(pivots[k], static_cast<std::size_t>(ref.pivots[k]));

            std::vector<double> b(n);
            for (auto& v : b) v = normal(rng);
            std::vector<double> x = b, xRef = b;
            std::vector<double*> columns(n);
            std::vector<double> refLu = ref.lu;
            for (std::size_t j = 0; j < n; ++j) columns[j] = refLu.data() + j * n;
            std::vector<sunindextype> refPivots = ref.pivots;
            SUNDlsMat_denseGETRS(columns.data(), static_cast<sunindextype>(n), refPivots.data(), xRef.data());
            luSolve(lu.data(), n, pivots.data(), x.data());
            EXPECT_TRUE(sameBits(x, xRef)) << "n = " << n << ", trial " << trial;

            // And it is a solution: |A x - b| small against |A| |x|.
            for (std::size_t i = 0; i < n; ++i) {
                double ax = 0.0, scale = 0.0;
                for (std::size_t j = 0; j < n; ++j) {
                    ax += a[j * n + i] * x[j];
                    scale += std::abs(a[j * n + i] * x[j]);
                }
                EXPECT_LE(std::abs(ax - b[i]), 1e-9 * (scale + std::abs(b[i])));
            }
            ++compared;
        }
    }
    EXPECT_EQ(compared, 140);
}

TEST(DenseLu, ReportsTheFirstColumnWithoutAPivotAsSundials) {
    // Column 2 (0-based) is zero, and stays zero through the elimination.
    const std::size_t n = 4;
    const std::vector<double> a = {1, 2, 0, 1, /**/ 0, 1, 3, 1, /**/ 0, 0, 0, 0, /**/ 4, 0, 1, 2};
    const SundialsLu ref = sundialsFactor(a, n);
    std::vector<std::size_t> pivots(n);
    std::vector<double> lu = a;
    EXPECT_EQ(luFactor(lu.data(), n, pivots.data()), 3u);
    EXPECT_EQ(ref.flag, 3);
}

TEST(DenseLu, NewtonMatrixIsSundialsScaleAddIOfTheJacobian) {
    sundials::Context ctx;
    std::mt19937 rng(7);
    const std::size_t n = 11;
    const std::vector<double> jacobian = randomMatrix(rng, n);
    const double gamma = 0.0123456789;
    SUNMatrix ref = SUNDenseMatrix(static_cast<sunindextype>(n), static_cast<sunindextype>(n), ctx);
    ASSERT_NE(ref, nullptr);
    std::copy(jacobian.begin(), jacobian.end(), SUNDenseMatrix_Data(ref));
    ASSERT_EQ(SUNMatScaleAddI(-gamma, ref), 0);
    std::vector<double> m(n * n);
    formNewtonMatrix(gamma, jacobian.data(), m.data(), n);
    const std::vector<double> refData(SUNDenseMatrix_Data(ref), SUNDenseMatrix_Data(ref) + n * n);
    EXPECT_TRUE(sameBits(m, refData));
    SUNMatDestroy(ref);
}

}  // namespace
}  // namespace stabnet::solver
