#include "orchestrator/orchestrator.h"

#include <algorithm>
#include <fstream>
#include <memory>

#include "orchestrator/dds_transport.h"
#include "orchestrator/direct_transport.h"
#include "orchestrator/damping.h"
#include "orchestrator/horizon_phase.h"
#include "orchestrator/pipeline.h"
#include "common/ids.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;

namespace {

void addOnce(std::vector<std::string>& kinds, const std::string& kind) {
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
}

// Where the phases run (OrchestratorOptions::Mode), with a service of every
// stabilizer kind they need: the identification run's, a neural one for the
// training when there are controller variants, and each compared one.
std::unique_ptr<Transport> makeTransport(const config::Experiment& x, const OrchestratorOptions& o, const ProgressSink& progress) {
    if (o.mode == OrchestratorOptions::Mode::Direct) return std::make_unique<DirectTransport>(o.jobs);
    std::vector<std::string> kinds{config::loadScenario(x.identificationScenario).cosim.stabilizer.kind};
    if (!x.variants.empty()) addOnce(kinds, "ann");  // the training episodes
    std::vector<std::string> validationKinds;
    for (const auto& st : x.stabilizers) {
        addOnce(kinds, st.kind);
        addOnce(validationKinds, st.kind);
    }
    return std::make_unique<DdsTransport>(o, kinds, validationKinds, progress);
}

}  // namespace

CpssTuningOutcome tuneCpss(const config::Experiment& x, const config::StabilizerEntry& entry, const config::CpssTuning& tuning,
                           const OrchestratorOptions& o,
                           const ProgressSink& progress,
                           const std::function<void(const analysis::CpssEvaluation&, int index)>& onEvaluation) {
    std::unique_ptr<Transport> transport;
    if (o.mode == OrchestratorOptions::Mode::Direct) transport = std::make_unique<DirectTransport>(o.jobs);
    else transport = std::make_unique<DdsTransport>(o, std::vector<std::string>{"cpss"}, std::vector<std::string>{"cpss"}, progress);
    CpssTuningOutcome out = tuneCpssOnTransport(*transport, entry, tuning, x.trainingScenarios, x.trainingPoints,
                                                boundedId(x.name + "__" + entry.name, 40), onEvaluation);
    transport->finish();
    return out;
}

OrchestratorResult orchestrate(const config::Experiment& x, const OrchestratorOptions& o, const ProgressSink& progress) {
    OrchestratorResult result;
    const fs::path dir(o.runDir);
    fs::create_directories(dir / "traces");
    std::ofstream(dir / "experiment.yaml") << x.text;
    const std::unique_ptr<Transport> transport = makeTransport(x, o, progress);
    const PipelineContext ctx{x, *transport, dir, progress, result};

    ReportData report;
    report.experiment = &x;  // the tuned entries' parameters: below, once tuned
    report.runDir = o.runDir;
    // The tuned CPSS baselines first (training data only): validation runs
    // them with the tuned parameters, and a horizon-trained controller may
    // start by imitating one.
    config::Experiment validated = x;
    for (auto& e : validated.stabilizers) {
        const auto t = x.cpssTunings.find(e.name);
        if (t == x.cpssTunings.end()) continue;
        CpssTuningPhase tuning(ctx, e, t->second);
        runOrReuse(tuning, ctx);
        e.leadLag = tuning.tuned();
    }
    for (const std::uint64_t seed : x.seeds) {
        SeedArtifacts& art = report.seeds.emplace_back();
        art.seed = seed;
        art.dir = (dir / ("seed_" + std::to_string(seed))).string();
        fs::create_directories(art.dir);
        IdentificationPhase identification(ctx, art);
        runOrReuse(identification, ctx);
        IdentifierPhase identifier(ctx, art, identification.settingsKey());
        runOrReuse(identifier, ctx);
        for (const auto& variant : x.variants) {
            if (variant.horizonMethod) {
                std::optional<control::LeadLagPssParams> teacher;
                for (const auto& e : validated.stabilizers)
                    if (e.name == variant.horizonMethod->imitate) teacher = e.leadLag;
                HorizonControllerPhase controller(ctx, art, variant, teacher);
                runOrReuse(controller, ctx);
            } else {
                ControllerPhase controller(ctx, art, variant, identifier);
                runOrReuse(controller, ctx);
            }
        }
    }
    const PipelineContext validationCtx{validated, *transport, dir, progress, result};
    ValidationPhase validation(validationCtx, report.seeds);
    runOrReuse(validation, validationCtx);
    transport->finish();  // the services it started stop here; their first error is thrown
    report.runs = std::move(validation.records());
    report.experiment = &validated;
    result.runs = static_cast<int>(report.runs.size());

    ctx.say("report", "closed-loop damping, metrics, figures, report");
    report.damping = closedLoopDamping(validated, report.seeds);
    writeReport(report, o.figures, result.metricsJson, result.reportMarkdown, result.reportHtml);
    return result;
}

}  // namespace stabnet::orchestrator
