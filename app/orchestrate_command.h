// stabnet orchestrate <experiment.yaml>, and stabnet run on an experiment.
#pragma once

#include <string>

#include "services/dds/participant.h"

namespace stabnet::app {

// The shipped experiment (`stabnet run` with no argument): scenarios/kharrazi2015.yaml
// in the working directory, else in the source tree this binary was built from.
std::string defaultExperimentFile();
// mode: embedded, external or direct (orchestrator::OrchestratorOptions::Mode).
int orchestrateCommand(const std::string& experimentFile, const std::string& outDir, int jobs, bool figures,
                       const std::string& mode, const services::dds::ConnectionSettings& dds);

}  // namespace stabnet::app
