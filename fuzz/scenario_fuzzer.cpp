// libFuzzer target: a scenario file (YAML) as `stabnet simulate` reads it,
// then the plant built from it (operating point initialised) when it loads.
// The seed corpus is scenarios/*.yaml (tests/fuzz/run_fuzzers.sh).
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/scenario.h"
#include "fuzz/fuzz_oracle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    stabnet::fuzz::expectCleanRefusal<stabnet::config::ScenarioError>([&] {
        const stabnet::config::Scenario s = stabnet::config::parseScenario(text, stabnet::fuzz::kInputName);
        (void)stabnet::config::buildPlant(s);
    });
    return 0;
}
