#include "orchestrator/orchestrator.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>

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
    for (const auto& st : x.stabilizers) addOnce(kinds, st.kind);
    return std::make_unique<DdsTransport>(o, kinds, progress);
}

// Identification, identifier and controllers of every seed. The work comes
// in units that share nothing: per seed, the identification with its
// identifier and the controllers trained through it, and each horizon
// variant (which records its own identification at its sample time). The
// units go to the transport's workers, one thread each, longest first; a
// unit's results do not depend on which worker ran it or when.
void trainSeeds(const PipelineContext& ctx, const config::Experiment& validated, Transport& transport,
                std::vector<SeedArtifacts>& seeds) {
    const config::Experiment& x = ctx.experiment;
    struct Unit {
        std::size_t seed = 0;
        const config::ControllerVariant* horizon = nullptr;  // null: the seed's identification, identifier and other variants
        SeedArtifacts horizonArtifacts;            // a horizon unit's own (merged below, in the variants' order)
        OrchestratorResult result;                 // its phasesSkipped (merged below, in the units' order)
    };
    std::vector<Unit> units;
    for (const std::uint64_t seed : x.seeds) {
        SeedArtifacts& art = seeds.emplace_back();
        art.seed = seed;
        art.dir = (ctx.runDir / ("seed_" + std::to_string(seed))).string();
        fs::create_directories(art.dir);
    }
    for (std::size_t i = 0; i < seeds.size(); ++i)
        for (const auto& variant : x.variants) {
            if (!variant.horizonMethod) continue;
            Unit& unit = units.emplace_back();
            unit.seed = i;
            unit.horizon = &variant;
            unit.horizonArtifacts.seed = seeds[i].seed;
            unit.horizonArtifacts.dir = seeds[i].dir;
        }
    for (std::size_t i = 0; i < seeds.size(); ++i) units.emplace_back().seed = i;

    std::mutex mu;  // the progress sink and the first failure
    const ProgressSink progress = [&](const std::string& phase, const std::string& detail, double fraction) {
        std::lock_guard<std::mutex> lock(mu);
        ctx.say(phase, detail, fraction);
    };
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    auto worker = [&](int w) {
        WorkerTransport mine(transport, w);
        while (true) {
            const std::size_t u = next++;
            if (u >= units.size()) return;
            Unit& unit = units[u];
            const PipelineContext uctx{x, mine, ctx.runDir, progress, unit.result};
            try {
                if (unit.horizon) {
                    std::optional<control::LeadLagPssParams> teacher;
                    for (const auto& e : validated.stabilizers)
                        if (e.name == unit.horizon->horizonMethod->imitate) teacher = e.leadLag;
                    HorizonControllerPhase controller(uctx, unit.horizonArtifacts, *unit.horizon, teacher);
                    runOrReuse(controller, uctx);
                    continue;
                }
                SeedArtifacts& art = seeds[unit.seed];
                IdentificationPhase identification(uctx, art);
                runOrReuse(identification, uctx);
                IdentifierPhase identifier(uctx, art, identification.settingsKey());
                runOrReuse(identifier, uctx);
                for (const auto& variant : x.variants) {
                    if (variant.horizonMethod) continue;
                    ControllerPhase controller(uctx, art, variant, identifier);
                    runOrReuse(controller, uctx);
                }
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
                next = units.size();  // the first failure ends the training
            }
        }
    };
    const int threads = std::max(1, std::min(transport.workers(), static_cast<int>(units.size())));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);

    // The variants of each seed in the experiment's order, as a sequential
    // run would have them.
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        std::vector<VariantArtifacts> ordered;
        for (const auto& variant : x.variants) {
            const std::vector<VariantArtifacts>* from = &seeds[i].variants;
            for (const auto& unit : units)
                if (unit.seed == i && unit.horizon == &variant) from = &unit.horizonArtifacts.variants;
            for (const auto& va : *from)
                if (va.name == variant.name) ordered.push_back(va);
        }
        seeds[i].variants = std::move(ordered);
    }
    for (const auto& unit : units)
        ctx.result.phasesSkipped.insert(ctx.result.phasesSkipped.end(), unit.result.phasesSkipped.begin(),
                                        unit.result.phasesSkipped.end());
}

}  // namespace

CpssTuningOutcome tuneCpss(const config::Experiment& x, const config::StabilizerEntry& entry, const config::CpssTuning& tuning,
                           const OrchestratorOptions& o,
                           const ProgressSink& progress,
                           const std::function<void(const analysis::CpssEvaluation&, int index)>& onEvaluation) {
    std::unique_ptr<Transport> transport;
    if (o.mode == OrchestratorOptions::Mode::Direct) transport = std::make_unique<DirectTransport>(o.jobs);
    else transport = std::make_unique<DdsTransport>(o, std::vector<std::string>{"cpss"}, progress);
    const int attempts = x.runAttempts;
    const RunRetry retry{attempts, [&progress, attempts](const std::string& why, int next) {
                             if (progress)
                                 progress("cpss tuning", why + "; run again (attempt " + std::to_string(next) + " of " +
                                                             std::to_string(attempts) + ")", -1.0);
                         }};
    CpssTuningOutcome out = tuneCpssOnTransport(*transport, entry, tuning, x.trainingScenarios, x.trainingPoints,
                                                boundedId(x.name + "__" + entry.name, 40), onEvaluation, retry);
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
    trainSeeds(ctx, validated, *transport, report.seeds);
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
