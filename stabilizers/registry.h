// Makes a stabilizer of any kind this build has, from a scenario's
// cosim.stabilizer section.
#pragma once

#include <memory>

#include "stabilizers/ann/model_file.h"
#include "stabilizers/stabilizer.h"

namespace stabnet::stabilizers {

// `annModel`: a model the caller has already loaded (a stabilizer service
// started with --model); otherwise an "ann" stabilizer loads config.annModelDir.
// Throws std::invalid_argument (unknown kind, missing parameters) or
// ann::ModelFileError (a bad model).
std::unique_ptr<Stabilizer> makeStabilizer(const StabilizerConfig& config, double stepS,
                                           const ann::AnnModel* annModel = nullptr);

}  // namespace stabnet::stabilizers
