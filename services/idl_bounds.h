// The bounds of idl/stabnet.idl's sequences, checked on what a service
// receives. Fast DDS 2.9's generated code does not check a received sequence
// against its bound: a RunControl whose scenario_yaml held 262,495 bytes
// (the bound is 262,144) was read, and a plant and a stabilizer prepared
// for it (measured 2026-12-17; so was one of 300,000 bytes: the readers'
// payloads grow, PREALLOCATED_WITH_REALLOC). A sender of another version or
// a faulty one must
// get a refusal that names the field, not silent acceptance. Header only:
// the C API uses it too.
#pragma once

#include <cstddef>
#include <string>

#include "idl/stabnet.h"

namespace stabnet::services {

constexpr std::size_t kScenarioYamlBound = 262144;    // RunControl.scenario_yaml
constexpr std::size_t kStabilizerIdsBound = 8;        // RunControl.stabilizer_ids
constexpr std::size_t kSettingsJsonBound = 262144;    // TrainingJob.settings_json
constexpr std::size_t kTrainingDataBound = 3000000;   // TrainingJob.data

namespace detail {
inline std::string beyond(const char* field, std::size_t size, std::size_t bound, const char* unit) {
    return std::string(field) + ": " + std::to_string(size) + " " + unit + ", more than the protocol's bound of " +
           std::to_string(bound) + " (idl/stabnet.idl): refused (a sender of another stabnet version?)";
}
}  // namespace detail

// Empty when every sequence is within its bound, else why not.
inline std::string beyondBounds(const cosim::RunControl& c) {
    if (c.scenario_yaml().size() > kScenarioYamlBound)
        return detail::beyond("run_control.scenario_yaml", c.scenario_yaml().size(), kScenarioYamlBound, "bytes");
    if (c.stabilizer_ids().size() > kStabilizerIdsBound)
        return detail::beyond("run_control.stabilizer_ids", c.stabilizer_ids().size(), kStabilizerIdsBound, "ids");
    return {};
}

inline std::string beyondBounds(const cosim::TrainingJob& j) {
    if (j.settings_json().size() > kSettingsJsonBound)
        return detail::beyond("training_job.settings_json", j.settings_json().size(), kSettingsJsonBound, "bytes");
    if (j.data().size() > kTrainingDataBound)
        return detail::beyond("training_job.data", j.data().size(), kTrainingDataBound, "numbers");
    return {};
}

}  // namespace stabnet::services
