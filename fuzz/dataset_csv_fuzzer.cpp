// libFuzzer target: an identification record (CSV), as `stabnet
// train-identifier --data` reads it (stabnet's own or a grid simulator's
// export). The seed corpus is a record the program writes and a few exports
// (tests/fuzz/run_fuzzers.sh).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz/fuzz_oracle.h"
#include "stabilizers/ann/dataset_csv.h"

namespace ann = stabnet::stabilizers::ann;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    stabnet::fuzz::expectCleanRefusal<ann::DatasetError>([&] { (void)ann::parseDatasetCsv(in, stabnet::fuzz::kInputName); });
    return 0;
}
