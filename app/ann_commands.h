// The neural PSS's commands: stabnet identify, train-identifier, train-controller.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace stabnet::app {

// Registers the subcommands; the returned function runs the one chosen (or
// returns -1 when none of them was).
std::function<int()> addAnnCommands(CLI::App& cli);

}  // namespace stabnet::app
