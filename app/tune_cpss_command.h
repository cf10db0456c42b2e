// stabnet tune-cpss EXPERIMENT.yaml [--out FILE.yaml] [--mode direct|embedded]:
// the tuned CPSS baseline (orchestrator/cpss_tuning.h) written as a
// stabilizer file (config/stabilizer_file.h) that an experiment's stabilizer
// entry can name.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace stabnet::app {

// Registers the subcommand; the returned function runs it (or returns -1
// when it was not chosen).
std::function<int()> addTuneCpssCommand(CLI::App& cli);

}  // namespace stabnet::app
