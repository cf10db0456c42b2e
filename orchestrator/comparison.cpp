#include "orchestrator/comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace stabnet::orchestrator {

namespace {

const double kNoFigure = std::numeric_limits<double>::quiet_NaN();

std::string figureText(double v, int digits = 3) {
    std::ostringstream s;
    s.precision(digits);
    s << v;
    return s.str();
}

std::string seedLabel(std::uint64_t s) { return s ? "seed " + std::to_string(s) : "the run"; }

bool isStable(const RunRecord& r) { return r.outcome == "stable"; }

std::vector<const RunRecord*> runsOf(const std::vector<RunRecord>& runs, const std::string& point, const std::string& scenario,
                                     const std::string& stabilizer) {
    std::vector<const RunRecord*> out;
    for (const auto& r : runs)
        if (r.point == point && r.scenario == scenario && r.stabilizer == stabilizer) out.push_back(&r);
    return out;
}

// The reference's run for a seed: the same seed if it was trained, else its one untrained run.
const RunRecord* referenceFor(const std::vector<const RunRecord*>& ref, std::uint64_t seed) {
    for (auto* r : ref)
        if (r->seed == seed) return r;
    for (auto* r : ref)
        if (r->seed == 0) return r;
    return nullptr;
}

// The (point, scenario) pairs of one role, in run order.
std::vector<std::pair<std::string, std::string>> casesOfRole(const std::vector<RunRecord>& runs, const std::string& role) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& r : runs)
        if (r.role == role && std::find(out.begin(), out.end(), std::make_pair(r.point, r.scenario)) == out.end())
            out.emplace_back(r.point, r.scenario);
    return out;
}

bool hasRunsNamed(const std::vector<RunRecord>& runs, const std::string& stabilizer) {
    if (stabilizer.empty()) return false;
    for (const auto& r : runs)
        if (r.stabilizer == stabilizer) return true;
    return false;
}

std::string caseName(const std::string& point, const std::string& scenario, bool manyPoints) {
    return manyPoints ? scenario + " at " + point : scenario;
}

template <typename Metric>
void addRatio(RatioStat& st, const RunRecord& r, const RunRecord* ref, const std::string& refName, Metric metric) {
    st.seeds.push_back(r.seed);
    const std::string who = seedLabel(r.seed);
    if (!ref) return st.undefined.push_back(who + ": no " + refName + " run");
    if (!isStable(*ref)) return st.undefined.push_back(who + ": " + refName + " " + ref->outcome);
    if (!isStable(r)) return st.undefined.push_back(who + ": " + r.outcome);
    const double a = metric(r.metrics), b = metric(ref->metrics);
    if (!std::isfinite(b)) return st.undefined.push_back(who + ": " + refName + " not settled");
    if (!std::isfinite(a)) return st.undefined.push_back(who + ": not settled");
    if (!(b > 0.0)) return st.undefined.push_back(who + ": " + refName + "'s value is 0");
    st.values.push_back(a / b);
    st.definedSeeds.push_back(r.seed);
}

}  // namespace

double RatioStat::mean() const {
    if (values.empty()) return kNoFigure;
    double s = 0.0;
    for (double v : values) s += v;
    return s / static_cast<double>(values.size());
}
double RatioStat::min() const { return values.empty() ? kNoFigure : *std::min_element(values.begin(), values.end()); }
double RatioStat::max() const { return values.empty() ? kNoFigure : *std::max_element(values.begin(), values.end()); }

std::vector<RatioRow> ratioRows(const config::Experiment& x, const std::vector<RunRecord>& runs, const std::string& reference) {
    std::vector<RatioRow> rows;
    if (!hasRunsNamed(runs, reference)) return rows;
    for (const auto& [point, scenario] : casesOfRole(runs, config::kRoleStudy)) {
        const auto ref = runsOf(runs, point, scenario, reference);
        for (const auto& st : x.stabilizers) {
            if (st.kind != "ann" || st.name == reference) continue;
            const auto mine = runsOf(runs, point, scenario, st.name);
            if (mine.empty()) continue;
            RatioRow row{point, scenario, st.name, reference, {}, {}};
            for (auto* r : mine) {
                const RunRecord* b = referenceFor(ref, r->seed);
                addRatio(row.settling2, *r, b, reference, [](const RunMetrics& m) { return m.afterLast.settle2S; });
                addRatio(row.itae, *r, b, reference, [](const RunMetrics& m) { return m.itae; });
            }
            rows.push_back(std::move(row));
        }
    }
    return rows;
}

double HeldOutItae::mean() const {
    double s = 0.0;
    int n = 0;
    for (double v : meanItae)
        if (std::isfinite(v)) s += v, ++n;
    return n ? s / n : kNoFigure;
}

std::vector<HeldOutItae> heldOutItae(const config::Experiment& x, const std::vector<RunRecord>& runs) {
    std::vector<HeldOutItae> out;
    const auto held = casesOfRole(runs, config::kRoleHeldOut);
    if (held.empty()) return out;
    std::map<std::string, bool> points;
    for (const auto& r : runs) points[r.point] = true;
    const bool manyPoints = points.size() > 1;
    for (const auto& st : x.stabilizers) {
        std::map<std::uint64_t, std::vector<const RunRecord*>> bySeed;
        for (const auto& r : runs)
            if (r.role == config::kRoleHeldOut && r.stabilizer == st.name) bySeed[r.seed].push_back(&r);
        if (bySeed.empty()) continue;
        HeldOutItae h;
        h.stabilizer = st.name;
        h.cases = static_cast<int>(held.size());
        for (const auto& [seed, rs] : bySeed) {
            double sum = 0.0;
            std::string why;
            for (auto* r : rs) {
                if (!isStable(*r)) why += (why.empty() ? "" : ", ") + caseName(r->point, r->scenario, manyPoints) + ": " + r->outcome;
                else sum += r->metrics.itae;
            }
            if (rs.size() < held.size()) why += (why.empty() ? "" : ", ") + std::to_string(held.size() - rs.size()) + " case(s) not run";
            h.seeds.push_back(seed);
            h.meanItae.push_back(why.empty() ? sum / static_cast<double>(rs.size()) : kNoFigure);
            h.why.push_back(why);
        }
        out.push_back(std::move(h));
    }
    return out;
}

const char* statusText(Target::Status s) {
    switch (s) {
        case Target::Status::Met: return "met";
        case Target::Status::Missed: return "missed";
        case Target::Status::NotEvaluated: return "not evaluated";
    }
    return "";
}

std::vector<Target> candidateTargets(const config::Experiment& x, const std::vector<RunRecord>& runs) {
    std::vector<Target> out;
    const config::ReportSettings& rs = x.report;
    const std::string& c = rs.candidate;
    if (!hasRunsNamed(runs, c)) return out;
    const bool haveBase = hasRunsNamed(runs, rs.baseline), haveTuned = hasRunsNamed(runs, rs.tunedBaseline);
    std::map<std::string, bool> points;
    for (const auto& r : runs) points[r.point] = true;
    const bool manyPoints = points.size() > 1;
    const std::string base = rs.baseline.empty() ? "the baseline (report.baseline not set)" : rs.baseline;
    const std::string tuned = rs.tunedBaseline.empty() ? "the tuned baseline (report.tuned_baseline not set)" : rs.tunedBaseline;

    // 1. Synchronism wherever the baseline keeps it.
    {
        Target t;
        t.what = "no loss of synchronism wherever " + base + " keeps it (every scenario, every seed)";
        if (!haveBase) {
            t.measured = "no runs of " + base + " in this experiment";
        } else {
            int considered = 0;
            std::string lost;
            int nLost = 0;
            for (const auto& role : {config::kRoleStudy, config::kRoleHeldOut})
                for (const auto& [point, scenario] : casesOfRole(runs, role)) {
                    const auto ref = runsOf(runs, point, scenario, rs.baseline);
                    const bool kept = !ref.empty() && std::all_of(ref.begin(), ref.end(), [](auto* r) { return isStable(*r); });
                    if (!kept) continue;
                    for (auto* r : runsOf(runs, point, scenario, c)) {
                        ++considered;
                        if (isStable(*r)) continue;
                        ++nLost;
                        lost += (lost.empty() ? "" : "; ") + caseName(point, scenario, manyPoints) + " " + seedLabel(r->seed) + " (" + r->outcome + ")";
                    }
                }
            t.status = considered == 0 ? Target::Status::NotEvaluated : nLost == 0 ? Target::Status::Met : Target::Status::Missed;
            t.measured = std::to_string(nLost) + " of " + std::to_string(considered) + " runs where " + rs.baseline +
                         " stays in synchronism lose it" + (lost.empty() ? "" : ": " + lost);
        }
        out.push_back(t);
    }
    // 2. No hand-over on the study's scenarios.
    {
        Target t;
        t.what = "no supervisor hand-over on the study's scenarios";
        int n = 0, with = 0;
        std::string list;
        for (const auto& r : runs)
            if (r.role == config::kRoleStudy && r.stabilizer == c) {
                ++n;
                if (r.events.empty()) continue;
                ++with;
                list += (list.empty() ? "" : "; ") + caseName(r.point, r.scenario, manyPoints) + " " + seedLabel(r.seed) + " (" +
                        std::to_string(r.events.size()) + ")";
            }
        t.status = n == 0 ? Target::Status::NotEvaluated : with == 0 ? Target::Status::Met : Target::Status::Missed;
        t.measured = std::to_string(with) + " of " + std::to_string(n) + " study runs with a hand-over" + (list.empty() ? "" : ": " + list);
        out.push_back(t);
    }
    // 3, 4. Ratios on each study scenario, every seed.
    const std::vector<RatioRow> ratios = haveBase ? ratioRows(x, runs, rs.baseline) : std::vector<RatioRow>{};
    auto ratioTarget = [&](const std::string& metric, double limit, const RatioStat& s, const std::string& at) {
        Target t;
        t.what = metric + " <= " + figureText(limit) + " x " + base + "'s on " + at + ", every seed";
        std::string vals;
        for (std::size_t i = 0; i < s.values.size(); ++i)
            vals += (vals.empty() ? "" : ", ") + seedLabel(s.definedSeeds[i]) + " " + figureText(s.values[i]);
        std::string undef;
        for (const auto& u : s.undefined) undef += (undef.empty() ? "" : "; ") + u;
        bool refProblem = false;
        for (const auto& u : s.undefined) refProblem = refProblem || u.find(": " + rs.baseline) != std::string::npos;
        if (s.seeds.empty()) t.status = Target::Status::NotEvaluated;
        else if (refProblem) t.status = Target::Status::NotEvaluated;
        else if (!s.undefined.empty()) t.status = Target::Status::Missed;
        else t.status = s.max() <= limit ? Target::Status::Met : Target::Status::Missed;
        t.measured = (vals.empty() ? std::string("no ratio") : "ratio " + vals + " (max " + figureText(s.max()) + ")") +
                     (undef.empty() ? "" : "; undefined: " + undef);
        return t;
    };
    for (const auto& [point, scenario] : casesOfRole(runs, config::kRoleStudy)) {
        const RatioRow* row = nullptr;
        for (const auto& r : ratios)
            if (r.point == point && r.scenario == scenario && r.stabilizer == c) row = &r;
        const std::string at = caseName(point, scenario, manyPoints);
        if (!row) {
            for (const char* m : {"settling into 2 %", "ITAE"}) {
                Target t;
                t.what = std::string(m) + " <= " + figureText(std::string(m) == "ITAE" ? rs.itaeRatioMax : rs.settlingRatioMax) + " x " +
                         base + "'s on " + at + ", every seed";
                t.measured = haveBase ? c + " has no runs here" : "no runs of " + base + " in this experiment";
                out.push_back(t);
            }
            continue;
        }
        out.push_back(ratioTarget("settling into 2 %", rs.settlingRatioMax, row->settling2, at));
        out.push_back(ratioTarget("ITAE", rs.itaeRatioMax, row->itae, at));
    }
    // 5. Held-out ITAE against the tuned CPSS.
    {
        Target t;
        t.what = "mean ITAE over the held-out cases <= " + tuned + "'s, every seed";
        const auto held = heldOutItae(x, runs);
        const HeldOutItae *mine = nullptr, *ref = nullptr;
        for (const auto& h : held) {
            if (h.stabilizer == c) mine = &h;
            if (h.stabilizer == rs.tunedBaseline) ref = &h;
        }
        if (held.empty()) t.measured = "the experiment has no held-out cases (validation.held_out)";
        else if (!haveTuned) t.measured = "no runs of " + tuned + " in this experiment";
        else if (!ref || !std::isfinite(ref->mean())) t.measured = rs.tunedBaseline + " has no defined mean held-out ITAE" +
                                                                   (ref && !ref->why.empty() ? " (" + ref->why.front() + ")" : "");
        else if (!mine) t.measured = c + " has no held-out runs";
        else {
            const double limit = ref->mean();
            bool all = true;
            std::string vals;
            for (std::size_t i = 0; i < mine->seeds.size(); ++i) {
                const double v = mine->meanItae[i];
                vals += (vals.empty() ? "" : ", ") + seedLabel(mine->seeds[i]) + " " + (std::isfinite(v) ? figureText(v) : mine->why[i]);
                all = all && std::isfinite(v) && v <= limit;
            }
            t.status = all ? Target::Status::Met : Target::Status::Missed;
            t.measured = c + ": " + vals + " pu s² against " + rs.tunedBaseline + "'s " + figureText(limit) + " pu s²";
        }
        out.push_back(t);
    }
    return out;
}

}  // namespace stabnet::orchestrator
