#include "app/orchestrate_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "orchestrator/orchestrator.h"

namespace stabnet::app {

std::string defaultExperimentFile() {
    const std::string local = "scenarios/kharrazi2015.yaml";
    if (std::filesystem::exists(local)) return local;
    return STABNET_SOURCE_DIR "/scenarios/kharrazi2015.yaml";
}

int orchestrateCommand(const std::string& file, const std::string& outDir, int jobs, bool figures, const std::string& mode,
                       const services::dds::ConnectionSettings& dds) {
    const auto t0 = std::chrono::steady_clock::now();
    const config::Experiment x = config::loadExperiment(file);
    orchestrator::OrchestratorOptions o;
    o.runDir = outDir.empty() ? "out/" + x.name : outDir;
    o.jobs = jobs;
    o.figures = figures;
    o.dds = dds;
    o.mode = mode == "direct"     ? orchestrator::OrchestratorOptions::Mode::Direct
             : mode == "external" ? orchestrator::OrchestratorOptions::Mode::External
                                  : orchestrator::OrchestratorOptions::Mode::Embedded;
    const bool terminal = ::isatty(STDOUT_FILENO);
    std::string lastPhase;
    auto progress = [&](const std::string& phase, const std::string& detail, double fraction) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!terminal) {
            // Plain log lines; the epoch ticks of LM only on a terminal.
            if (phase == "identifier" && detail.find(" epoch ") != std::string::npos) return;
            std::printf("[%6.1f s] %-14s %s\n", s, phase.c_str(), detail.c_str());
            std::fflush(stdout);
            return;
        }
        if (phase != lastPhase && !lastPhase.empty()) std::printf("\n");
        lastPhase = phase;
        char bar[31] = {0};
        const int filled = fraction < 0 ? 0 : static_cast<int>(30 * std::min(1.0, fraction) + 0.5);
        for (int i = 0; i < 30; ++i) bar[i] = i < filled ? '#' : '.';
        std::printf("\r\033[K[%6.1f s] %-14s %s %s", s, phase.c_str(), fraction < 0 ? "" : ("[" + std::string(bar) + "]").c_str(),
                    detail.substr(0, 90).c_str());
        std::fflush(stdout);
    };
    std::cout << "experiment " << x.name << " (" << file << "): " << x.seeds.size() << " seeds, " << x.validationScenarios.size()
              << " validation scenarios, " << x.stabilizers.size() << " stabilizers, " << x.points.size()
              << " operating point(s)\nrun dir    " << o.runDir << "\nvalidation " << mode
              << (mode == "direct" ? " (in-process lockstep, no DDS)" : " (over DDS)") << std::endl;
    const auto r = orchestrator::orchestrate(x, o, progress);
    if (terminal) std::printf("\n");
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "done       " << r.runs << " closed-loop runs in " << wall << " s";
    if (!r.phasesSkipped.empty()) std::cout << " (" << r.phasesSkipped.size() << " phases reused from an earlier run)";
    std::cout << "\nmetrics    " << r.metricsJson << "\nreport     " << r.reportMarkdown << "\nreport     " << r.reportHtml << "\n";
    return 0;
}

}  // namespace stabnet::app
