// libFuzzer target: a neural PSS model file (JSON) read as an identifier and
// as a controller, as `stabnet stabilizer --kind ann --model DIR` reads them.
// The seed corpus is a trained identifier and controller
// (tests/fuzz/run_fuzzers.sh trains them with the program first).
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_oracle.h"
#include "stabilizers/ann/model_file.h"

namespace ann = stabnet::stabilizers::ann;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Not JSON at all is readModel's to refuse (it names the file); the
    // loaders below get whatever parses.
    const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
    if (j.is_discarded()) return 0;
    stabnet::fuzz::expectCleanRefusal<ann::ModelFileError>([&] { (void)ann::identifierFromJson(j, stabnet::fuzz::kInputName); });
    stabnet::fuzz::expectCleanRefusal<ann::ModelFileError>([&] { (void)ann::controllerFromJson(j, stabnet::fuzz::kInputName); });
    return 0;
}
