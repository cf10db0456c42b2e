// Co-simulation subcommands: stabnet run, stabnet plant, stabnet stabilizer.
#pragma once

#include <string>

#include "services/dds/participant.h"

namespace stabnet::app {

enum class RunMode { Embedded, Direct, External };

struct RunOptions {
    std::string scenarioFile;
    std::string outDir = "out";
    RunMode mode = RunMode::Embedded;
    std::string runId;  // empty: derived from the scenario name
    services::dds::ConnectionSettings dds;
    bool partitionGiven = false;
    bool comtrade = false;  // also the trace as COMTRADE beside the CSV (app/formats_commands.h)
};

int runCommand(const RunOptions& options);
int plantCommand(const services::dds::ConnectionSettings& dds, const std::string& id, bool once);
// modelDir: the trained neural PSS (kind ann), empty otherwise.
// answerDelayMs > 0: fault injection, every slowEvery-th step answered that late.
int stabilizerCommand(const services::dds::ConnectionSettings& dds, const std::string& id, const std::string& kind,
                      const std::string& modelDir, bool once, double answerDelayMs = 0.0, unsigned slowEvery = 1);
// SIGINT and SIGTERM end services cleanly.
void installSignalHandlers();

}  // namespace stabnet::app
