#include <gtest/gtest.h>

#include <string>

#include "common/ids.h"

namespace {

TEST(BoundedId, AnIdThatFitsIsKeptAsItIs) {
    EXPECT_EQ(stabnet::boundedId("kharrazi2015_a__cpss", 64), "kharrazi2015_a__cpss");
    const std::string exactly64(64, 'x');
    EXPECT_EQ(stabnet::boundedId(exactly64, 64), exactly64);
}

TEST(BoundedId, ALongerIdIsCutToTheLimitAndIdsDifferingOnlyAtTheEndStayApart) {
    const std::string stem(80, 'a');
    const std::string a = stabnet::boundedId(stem + "_seed1", 64);
    const std::string b = stabnet::boundedId(stem + "_seed2", 64);
    EXPECT_LE(a.size(), 64u);
    EXPECT_LE(b.size(), 64u);
    EXPECT_NE(a, b);
    EXPECT_EQ(a.substr(0, 52), stem.substr(0, 52));  // the readable start is kept
    EXPECT_EQ(a[52], '~');
    EXPECT_EQ(a.find('#'), std::string::npos);  // usable in a file name the report links to
}

}  // namespace
