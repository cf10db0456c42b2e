#include "orchestrator/cpss_tuning.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "common/ids.h"
#include "config/sampled_modal.h"
#include "orchestrator/metrics.h"

namespace stabnet::orchestrator {

namespace fs = std::filesystem;

std::vector<CpssTrainingRun> cpssTrainingRuns(const std::vector<std::string>& files,
                                              const std::vector<config::SweepPoint>& points,
                                              const control::LeadLagPssParams& start) {
    config::StabilizerEntry e;
    e.name = "cpss";
    e.kind = "cpss";
    e.leadLag = start;
    std::vector<CpssTrainingRun> runs;
    for (const auto& point : points)
        for (const auto& f : files) {
            const std::string stem = fs::path(f).stem().string();
            const std::string name = point.set.empty() ? stem : stem + "@" + point.label;
            runs.push_back({f, point, config::composeScenario(f, point, name, &e)});
        }
    return runs;
}

CpssTransportEvaluator::CpssTransportEvaluator(Transport& transport, std::vector<CpssTrainingRun> runs, std::string runPrefix,
                                               RunRetry retry)
    : transport_(transport), runs_(std::move(runs)), prefix_(std::move(runPrefix)), retry_(std::move(retry)) {
    if (runs_.empty()) throw std::invalid_argument("CPSS tuning: no training runs");
    for (const auto& r : runs_) linearised_.push_back(config::lineariseScenarioPlant(r.scenario));
}

double CpssTransportEvaluator::minDampingRatio(const control::LeadLagPssParams& p) const {
    double zeta = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < runs_.size(); ++i) {
        config::Scenario s = runs_[i].scenario;
        s.cosim.stabilizer.leadLag = p;
        const plant::SampledModalResult m = config::analyseSampledStabilizer(s, "cpss", linearised_[i]);
        const plant::SampledMode* em = plant::dominantMode(m);
        // No oscillatory speed mode left: nothing to constrain at this point.
        if (em) zeta = std::min(zeta, em->dampingRatio);
    }
    return zeta;
}

analysis::CpssCandidate CpssTransportEvaluator::operator()(const control::LeadLagPssParams& p) {
    const int call = calls_++;
    analysis::CpssCandidate c;
    c.minDampingRatio = minDampingRatio(p);
    std::vector<double> itae(runs_.size(), 0.0);
    std::vector<std::string> failed(runs_.size());
    std::atomic<std::size_t> next{0};
    std::mutex mu;
    std::exception_ptr failure;
    auto worker = [&](int w) {
        while (true) {
            const std::size_t i = next++;
            if (i >= runs_.size()) return;
            try {
                const CpssTrainingRun& run = runs_[i];
                stabilizers::StabilizerConfig st = run.scenario.cosim.stabilizer;
                st.leadLag = p;
                const config::Scenario sc = config::withStabilizer(run.scenario, st, "as a CPSS tuning candidate");
                RunTrace tr;
                const std::string name =
                    boundedId(prefix_ + "__e" + std::to_string(call + 1) + "__" + run.scenario.name, 64);
                const RunOutcome o = runWithAttempts(
                    retry_.attempts,
                    [&](int) {
                        tr = RunTrace{};  // nothing of a start that did not count
                        return transport_.run(sc, name, [&](const services::StepState& s) {
                            tr.tS.push_back(s.outputs.tS);
                            tr.dwPu.push_back(s.outputs.dwPu);
                            tr.deltaDeg.push_back(s.outputs.deltaRad * 180.0 / M_PI);
                            tr.upssPu.push_back(s.outputs.upssPu);
                        }, w);
                    },
                    [&](const std::string& why, int nextStart) {
                        std::lock_guard<std::mutex> lock(mu);  // the workers share the progress
                        if (retry_.onRetry) retry_.onRetry(name + ": " + why, nextStart);
                    },
                    nullptr);
                if (o.outcome != "stable") {
                    failed[i] = run.scenario.name + ": " + o.outcome + (o.reason.empty() ? "" : " (" + o.reason + ")");
                    continue;
                }
                if (tr.tS.size() < 3) throw std::runtime_error("CPSS tuning run " + name + " recorded " + std::to_string(tr.tS.size()) + " states");
                itae[i] = computeMetrics(tr, metricsSettingsFor(sc, std::max(std::abs(p.vsMaxPu), std::abs(p.vsMinPu)))).itae;
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
                next = runs_.size();
            }
        }
    };
    const int workers = std::max(1, std::min(transport_.workers(), static_cast<int>(runs_.size())));
    if (workers == 1) {
        worker(0);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < workers; ++t) pool.emplace_back(worker, t);
        for (auto& t : pool) t.join();
    }
    if (failure) std::rethrow_exception(failure);
    c.cost = 0.0;
    for (std::size_t i = 0; i < runs_.size(); ++i) {
        if (!failed[i].empty()) {
            c.synchronism = false;
            c.why += (c.why.empty() ? "" : "; ") + failed[i];
        }
        c.cost += itae[i];  // in run order: the same sum whatever the workers
    }
    if (!c.synchronism) c.cost = std::numeric_limits<double>::infinity();
    return c;
}

CpssTuningOutcome tuneCpssOnTransport(Transport& transport, const config::StabilizerEntry& entry, const config::CpssTuning& tuning,
                                      const std::vector<std::string>& files, const std::vector<config::SweepPoint>& points,
                                      const std::string& runPrefix,
                                      const std::function<void(const analysis::CpssEvaluation&, int)>& onEvaluation,
                                      const RunRetry& retry) {
    if (entry.kind != "cpss" || !entry.leadLag) throw std::invalid_argument("CPSS tuning: entry '" + entry.name + "' is not a cpss entry with parameters");
    const auto t0 = std::chrono::steady_clock::now();
    CpssTuningOutcome o;
    CpssTransportEvaluator evaluator(transport, cpssTrainingRuns(files, points, *entry.leadLag), runPrefix, retry);
    for (const auto& r : evaluator.runs()) o.trainingRuns.push_back(r.file + " (" + r.point.label + ")");
    o.result = analysis::tuneCpss(*entry.leadLag, tuning.settings, std::ref(evaluator), onEvaluation);
    o.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return o;
}

namespace {

YAML::Node evaluationYaml(const analysis::CpssEvaluation& e) {
    YAML::Node n;
    n["K"] = e.params.gain;
    n["T1"] = e.params.t1S;
    n["T2"] = e.params.t2S;
    // .inf would not read back as a number in every YAML reader: null for a lost run.
    if (std::isfinite(e.candidate.cost)) n["cost"] = e.candidate.cost;
    else n["cost"] = YAML::Node(YAML::NodeType::Null);
    n["min_damping"] = e.candidate.minDampingRatio;
    n["feasible"] = e.feasible;
    if (!e.candidate.why.empty()) n["why"] = e.candidate.why;
    return n;
}

}  // namespace

YAML::Node tuningRecord(const CpssTuningOutcome& o, const config::CpssTuning& tuning) {
    const analysis::CpssTuningSettings& s = tuning.settings;
    YAML::Node n;
    n["from"] = tuning.from;
    n["cost"] = "sum of ITAE of dw over the training runs, pu s^2";
    for (const auto& r : o.trainingRuns) n["training"].push_back(r);
    n["min_damping_required"] = s.minDampingRatio;
    n["max_evaluations"] = s.maxEvaluations;
    for (const auto& [key, b] : {std::pair<const char*, analysis::Bounds>{"K", s.gain}, {"T1", s.t1S}, {"T2", s.t2S}}) {
        YAML::Node pair;
        pair.SetStyle(YAML::EmitterStyle::Flow);
        pair.push_back(b.lower);
        pair.push_back(b.upper);
        n["bounds"][key] = pair;
    }
    n["before"] = evaluationYaml(o.result.start);
    n["after"] = evaluationYaml(o.result.best);
    n["feasible"] = o.result.best.feasible;
    n["converged"] = o.result.converged;
    n["evaluation_count"] = static_cast<int>(o.result.evaluations.size());
    for (const auto& e : o.result.evaluations) {
        YAML::Node row = evaluationYaml(e);
        row.SetStyle(YAML::EmitterStyle::Flow);
        n["evaluations"].push_back(row);
    }
    return n;
}

}  // namespace stabnet::orchestrator
