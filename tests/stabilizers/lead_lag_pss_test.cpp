#include "stabilizers/lead_lag_pss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stabilizers/stabilizer.h"

using namespace stabnet::stabilizers;

TEST(SampledCpss, RestsAtZeroSaturatesAndRejectsNonFiniteInput) {
    LeadLagPss pss(LeadLagPssParams{}, 0.01);
    EXPECT_EQ(pss.step(0.0), 0.0);
    EXPECT_THROW(pss.step(std::nan("")), std::invalid_argument);
    EXPECT_NEAR(pss.step(1.0), 0.1, 1e-12);  // a large step saturates at VSmax
}

TEST(StabilizerFactory, MakesTheKnownKindsAndNamesTheOthers) {
    EXPECT_EQ(makeStabilizer({"none", std::nullopt}, 0.01)->kind(), "none");
    EXPECT_EQ(makeStabilizer({"cpss", LeadLagPssParams{}}, 0.01)->kind(), "cpss");
    EXPECT_THROW(makeStabilizer({"cpss", std::nullopt}, 0.01), std::invalid_argument);
    try {
        makeStabilizer({"fuzzy", std::nullopt}, 0.01);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("available: none, cpss"), std::string::npos);
    }
}
