#include "app/tune_cpss_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "common/param_error.h"
#include "config/experiment.h"
#include "config/stabilizer_file.h"
#include "orchestrator/orchestrator.h"

namespace stabnet::app {

namespace fs = std::filesystem;

namespace {

struct TuneCpssOptions {
    std::string experimentFile, outFile, mode = "embedded", from, entry;
    int jobs = 2;
    double minDamping = -1.0;  // < 0: the experiment's (or the default)
    int maxEvaluations = 0;    // 0: the experiment's (or the default)
};

// The entry to tune and its settings: --entry, else the experiment's first
// tuned cpss entry, else one made here that starts from --from (default
// "cpss") with the default settings.
std::pair<config::StabilizerEntry, config::CpssTuning> entryToTune(const config::Experiment& x, const TuneCpssOptions& o) {
    const config::StabilizerEntry* chosen = nullptr;
    for (const auto& e : x.stabilizers)
        if (x.cpssTunings.count(e.name) && (o.entry.empty() ? !chosen : e.name == o.entry)) chosen = &e;
    if (!o.entry.empty() && !chosen)
        throw std::invalid_argument(x.sourceFile + ": --entry: no stabilizer entry '" + o.entry + "' with a tune section");
    config::StabilizerEntry e;
    config::CpssTuning t;
    e.name = chosen ? chosen->name : "cpss_tuned";
    e.kind = "cpss";
    if (chosen) t = x.cpssTunings.at(chosen->name);
    else t.from = "cpss";
    if (!o.from.empty()) t.from = o.from;
    std::string names;
    for (const auto& s : x.stabilizers) {
        if (s.kind != "cpss" || x.cpssTunings.count(s.name)) continue;
        names += (names.empty() ? "" : ", ") + s.name;
        if (s.name == t.from) e.leadLag = s.leadLag;
    }
    if (!e.leadLag)
        throw std::invalid_argument(x.sourceFile + ": validation.stabilizers: no cpss entry named '" + t.from +
                                    "' to start from (cpss entries: " + (names.empty() ? "none" : names) + ")");
    if (o.minDamping >= 0.0) t.settings.minDampingRatio = o.minDamping;
    if (o.maxEvaluations > 0) t.settings.maxEvaluations = o.maxEvaluations;
    try {
        t.settings.validate();
    } catch (const ParamError& err) {
        throw std::invalid_argument("tune-cpss: " + err.field() + ": " + err.why());
    }
    return {e, t};
}

int tuneCpssCommand(const TuneCpssOptions& o) {
    const config::Experiment x = config::loadExperiment(o.experimentFile);
    const auto [entry, tuning] = entryToTune(x, o);
    orchestrator::OrchestratorOptions oo;
    oo.jobs = o.jobs;
    oo.mode = o.mode == "direct" ? orchestrator::OrchestratorOptions::Mode::Direct : orchestrator::OrchestratorOptions::Mode::Embedded;
    const std::string out = o.outFile.empty() ? "out/" + x.name + "/" + entry.name + ".yaml" : o.outFile;
    std::cout << "tune-cpss  " << entry.name << " from " << tuning.from << " on " << x.trainingScenarios.size()
              << " training scenario(s), min damping " << tuning.settings.minDampingRatio << ", at most "
              << tuning.settings.maxEvaluations << " evaluations, " << o.mode << std::endl;
    const orchestrator::CpssTuningOutcome r = orchestrator::tuneCpss(
        x, entry, tuning, oo, {}, [](const analysis::CpssEvaluation& e, int i) {
            std::printf("  %3d  K %9.5g  T1 %8.5g  T2 %8.5g  ITAE %10.5g  min damping %8.5f%s\n", i + 1, e.params.gain,
                        e.params.t1S, e.params.t2S, e.candidate.cost, e.candidate.minDampingRatio,
                        e.feasible ? "" : (e.candidate.synchronism ? "  (damping below the minimum)" : "  (lost synchronism)"));
            std::fflush(stdout);
        });
    if (!fs::path(out).parent_path().empty()) fs::create_directories(fs::path(out).parent_path());
    std::ofstream(out) << config::cpssStabilizerFileText(r.result.best.params, orchestrator::tuningRecord(r, tuning));
    const auto& a = r.result.start;
    const auto& b = r.result.best;
    std::printf("before     K %.6g  T1 %.6g  T2 %.6g  ITAE %.6g  min damping %.5f\n", a.params.gain, a.params.t1S, a.params.t2S,
                a.candidate.cost, a.candidate.minDampingRatio);
    std::printf("after      K %.6g  T1 %.6g  T2 %.6g  ITAE %.6g  min damping %.5f%s\n", b.params.gain, b.params.t1S, b.params.t2S,
                b.candidate.cost, b.candidate.minDampingRatio, b.feasible ? "" : "  NO FEASIBLE POINT FOUND");
    std::printf("done       %zu evaluations in %.2f s%s\nwritten    %s\n", r.result.evaluations.size(), r.wallS,
                r.result.converged ? " (converged)" : "", out.c_str());
    return b.feasible ? 0 : 2;
}

}  // namespace

std::function<int()> addTuneCpssCommand(CLI::App& cli) {
    auto o = std::make_shared<TuneCpssOptions>();
    auto* c = cli.add_subcommand("tune-cpss",
                                 "Tune the lead-lag CPSS's K, T1, T2 on an experiment's training scenarios (sum of ITAE of "
                                 "dw, subject to a minimum damping of the electromechanical mode); writes a stabilizer file");
    c->add_option("experiment", o->experimentFile, "Experiment YAML file")->required()->check(CLI::ExistingFile);
    c->add_option("--out", o->outFile, "Stabilizer file to write (default out/<experiment>/<entry>.yaml)");
    c->add_option("--mode", o->mode, "embedded: plant and stabilizer services in this process over DDS; direct: no DDS")
        ->check(CLI::IsMember({"embedded", "direct"}))
        ->capture_default_str();
    c->add_option("--jobs", o->jobs, "Training runs at once")->check(CLI::Range(1, 64))->capture_default_str();
    c->add_option("--entry", o->entry, "The experiment's tuned stabilizer entry whose tune settings to use (default: the first)");
    c->add_option("--from", o->from, "The cpss entry to start from (default: the tune entry's from, else cpss)");
    c->add_option("--min-damping", o->minDamping, "Minimum damping ratio of the electromechanical mode (default: the entry's, else 0.1)");
    c->add_option("--max-evaluations", o->maxEvaluations, "Evaluation budget (default: the entry's, else 60)");
    return [o, c]() -> int { return *c ? tuneCpssCommand(*o) : -1; };
}

}  // namespace stabnet::app
