// The IDL's bounds, checked on received samples (services/idl_bounds.h).
#include <gtest/gtest.h>

#include <string>

#include "services/idl_bounds.h"

using namespace stabnet;
using namespace stabnet::services;

// Fast DDS 2.9 does not check a received sequence against its IDL bound
// (tests/services/oversized_test.sh sends such samples over DDS).
TEST(IdlBounds, ASequenceBeyondItsBoundIsNamedWithBothSizesAndOneAtTheBoundPasses) {
    cosim::RunControl c;
    c.scenario_yaml().assign(kScenarioYamlBound, 'x');
    for (std::size_t i = 0; i < kStabilizerIdsBound; ++i) c.stabilizer_ids().push_back("s" + std::to_string(i));
    EXPECT_EQ(beyondBounds(c), "");
    c.scenario_yaml().push_back('x');
    EXPECT_EQ(beyondBounds(c).rfind("run_control.scenario_yaml: 262145 bytes, more than the protocol's bound of 262144", 0), 0u)
        << beyondBounds(c);
    c.scenario_yaml().pop_back();
    c.stabilizer_ids().push_back("one-too-many");
    EXPECT_EQ(beyondBounds(c).rfind("run_control.stabilizer_ids: 9 ids, more than the protocol's bound of 8", 0), 0u);

    cosim::TrainingJob j;
    j.data().assign(kTrainingDataBound, 0.0);
    EXPECT_EQ(beyondBounds(j), "");
    j.data().push_back(0.0);
    EXPECT_EQ(beyondBounds(j).rfind("training_job.data: 3000001 numbers", 0), 0u);
    j.data().clear();
    j.settings_json().assign(kSettingsJsonBound + 1, '{');
    EXPECT_EQ(beyondBounds(j).rfind("training_job.settings_json: 262145 bytes", 0), 0u);
}
