#include "analysis/ringdown.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace stabnet::analysis;

TEST(MatrixPencil, RecoversFrequencyAndDampingOfADampedSinusoid) {
    const double f = 1.15, zeta = 0.07, dt = 0.01;
    const double wn = 2.0 * M_PI * f / std::sqrt(1.0 - zeta * zeta);
    std::vector<double> y;
    for (int k = 0; k < 800; ++k) {
        const double t = k * dt;
        y.push_back(0.02 * std::exp(-zeta * wn * t) * std::cos(2.0 * M_PI * f * t + 0.3) + 0.005 * std::exp(-0.8 * t));
    }
    const RingdownFit fit = matrixPencil(y, dt, 6);
    const FittedMode* m = dominantOscillatoryMode(fit);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(m->frequencyHz / f, 1.0, 0.01);
    EXPECT_NEAR(m->dampingRatio / zeta, 1.0, 0.01);
    EXPECT_NEAR(m->amplitude, 0.02, 1e-4);
    EXPECT_LT(fit.relativeError, 1e-6);
}

TEST(MatrixPencil, RejectsTooShortOrZeroSignals) {
    EXPECT_THROW(matrixPencil(std::vector<double>(5, 1.0), 0.01), std::invalid_argument);
    EXPECT_THROW(matrixPencil(std::vector<double>(100, 0.0), 0.01), std::invalid_argument);
}
