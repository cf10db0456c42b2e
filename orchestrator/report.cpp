#include "orchestrator/report.h"

#include "orchestrator/comparison.h"
#include "orchestrator/damping.h"
#include "orchestrator/run_attempts.h"

#include "formats/csv_table.h"
#include "formats/simulator_record.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <set>
#include <tuple>

namespace stabnet::orchestrator {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The report as blocks, rendered twice (Markdown, HTML).
struct Block {
    enum class Kind { Heading, Paragraph, Table, Figure } kind;
    int level = 2;
    std::string text;                              // heading, paragraph, figure caption
    std::vector<std::vector<std::string>> rows;    // table: first row is the header
    std::string figureBase;                        // figures/<base>.png/.svg
};

std::string num(double v, int digits = 3, const char* nanText = "not settled") {
    if (!std::isfinite(v)) return nanText;
    std::ostringstream s;
    s.precision(digits);
    s << v;
    return s.str();
}

struct Stat {
    double mean = 0.0, spread = 0.0;  // spread: sample standard deviation (0 for one value)
    int n = 0, notFinite = 0;
};
Stat statOf(const std::vector<double>& v) {
    Stat s;
    std::vector<double> f;
    for (double x : v) (std::isfinite(x) ? f.push_back(x) : void(++s.notFinite));
    s.n = static_cast<int>(v.size());
    if (f.empty()) {
        s.mean = std::numeric_limits<double>::quiet_NaN();
        return s;
    }
    for (double x : f) s.mean += x;
    s.mean /= static_cast<double>(f.size());
    if (f.size() > 1) {
        for (double x : f) s.spread += (x - s.mean) * (x - s.mean);
        s.spread = std::sqrt(s.spread / static_cast<double>(f.size() - 1));
    }
    return s;
}
// nanText names what a NaN means for this metric ("not settled", "no fit").
std::string show(const Stat& s, int digits = 3, const char* nanText = "not settled") {
    if (s.n == 0) return "—";  // no stable run to measure
    if (s.notFinite == s.n) return nanText;
    std::string t = num(s.mean, digits);
    if (s.n > 1) t += " ± " + num(s.spread, 2);
    if (s.notFinite) t += " (" + std::to_string(s.notFinite) + "/" + std::to_string(s.n) + " " + nanText + ")";
    return t;
}

std::string htmlEscape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<') o += "&lt;";
        else if (c == '>') o += "&gt;";
        else if (c == '&') o += "&amp;";
        else o += c;
    }
    return o;
}

bool haveGnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

// Renders a gnuplot script (its body, without terminal/output) to PNG and SVG.
bool plot(const fs::path& figDir, const std::string& base, const std::string& body, std::string& error) {
    for (const auto& [term, ext] : {std::pair<std::string, std::string>{"pngcairo size 1000,560 font 'sans,10'", "png"},
                                    {"svg size 1000,560 dynamic font 'sans,10'", "svg"}}) {
        const fs::path script = figDir / (base + "." + ext + ".gp");
        std::ofstream(script) << "set terminal " << term << "\nset output '" << (figDir / (base + "." + ext)).string()
                              << "'\nset termoption noenhanced\nset datafile separator ','\nset grid\nset key outside right\n"
                              << body << "\n";
        const std::string cmd = "gnuplot '" + script.string() + "' > '" + (figDir / (base + ".log")).string() + "' 2>&1";
        if (std::system(cmd.c_str()) != 0) {
            error = "gnuplot failed on " + script.string();
            return false;
        }
        fs::remove(script);
    }
    fs::remove(figDir / (base + ".log"));
    return true;
}

json metricsJson(const RunMetrics& m) {
    json settle = json::array();
    for (const auto& s : m.settling)
        settle.push_back({{"after_s", s.afterS},
                          {"settling_2pct_s", std::isfinite(s.settle2S) ? json(s.settle2S) : json(nullptr)},
                          {"settling_5pct_s", std::isfinite(s.settle5S) ? json(s.settle5S) : json(nullptr)},
                          {"peak_abs_dw_pu", s.peakAbsDwPu}});
    auto orNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    return {{"settling", settle},
            {"settling_2pct_after_last_s", orNull(m.afterLast.settle2S)},
            {"settling_5pct_after_last_s", orNull(m.afterLast.settle5S)},
            {"peak_abs_dw_pu", m.peakAbsDwPu},
            {"t_peak_s", m.tPeakS},
            {"first_swing_delta_max_deg", m.firstSwingDeltaMaxDeg},
            {"overshoot_percent", m.overshootPercent},
            {"ise_pu2s", m.ise},
            {"iae_pus", m.iae},
            {"itae_pus2", m.itae},
            {"control_effort_pu2s", m.controlEffort},
            {"max_abs_upss_pu", m.maxAbsUpssPu},
            {"time_at_limit_s", m.timeAtLimitS},
            {"mode", m.modeFound ? json{{"frequency_Hz", m.modeFrequencyHz}, {"damping_ratio", m.modeDampingRatio},
                                        {"fit_relative_error", m.modeFitError}}
                                 : json(nullptr)}};
}

// Where the runs ran, from their records (RunRecord::via: "direct",
// "dds-embedded PLANT + STABILIZER", "dds-external ...").
std::string whereTheRunsRan(const std::vector<RunRecord>& runs) {
    std::map<std::string, int> count;
    for (const auto& r : runs) ++count[r.via.substr(0, r.via.find(' '))];
    auto meaning = [](const std::string& mode) -> std::string {
        if (mode == "direct") return "in this process without DDS";
        if (mode == "dds-embedded") return "over DDS, with the plant and stabilizer services in this process";
        if (mode == "dds-external") return "over DDS, on plant and stabilizer services in other processes";
        return "'" + mode + "'";
    };
    std::string s;
    for (const auto& [mode, n] : count)
        s += (s.empty() ? "" : "; ") + std::to_string(n) + " " + meaning(mode) + " (" + mode + ")";
    if (s.empty()) return "No closed-loop run is recorded.";
    // External services: how many runs each plant service ran, and the runs
    // started again after a service was lost or the run aborted (the
    // reasons' own words: orchestrator/run_attempts.h).
    std::map<std::string, int> perPlant;
    std::size_t afterLost = 0, afterAbort = 0;
    for (const auto& r : runs) {
        if (r.via.rfind("dds-external ", 0) == 0) {
            const std::string rest = r.via.substr(13);
            ++perPlant[rest.substr(0, rest.find(" + "))];
        }
        for (const auto& why : r.requeued) (isAbortedAttemptReason(why) ? afterAbort : afterLost) += 1;
    }
    std::string plants;
    for (const auto& [id, n] : perPlant) plants += (plants.empty() ? "" : ", ") + id + " " + std::to_string(n);
    std::string again;
    if (afterLost) again += std::to_string(afterLost) + " after a service was lost";
    if (afterAbort) again += (again.empty() ? "" : ", ") + std::to_string(afterAbort) + " after the run aborted";
    return "Where the closed-loop runs ran, from their records: " + s + "." +
           (perPlant.size() > 1 ? " Runs per plant service: " + plants + "." : "") +
           (again.empty() ? "" : " Runs started again: " + again + " (metrics.json, \"requeued\", gives each reason).");
}


using Rows = std::vector<std::vector<std::string>>;

json orNullJ(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// "0.83 (0.71-0.95)"; the seeds without a ratio and why.
std::string ratioCell(const RatioStat& s) {
    std::string t;
    if (s.values.empty()) t = "—";
    else if (s.values.size() == 1) t = num(s.mean()) + (s.seeds.size() > 1 || s.seeds.front() ? " (1 seed)" : "");
    else t = num(s.mean()) + " (" + num(s.min()) + "–" + num(s.max()) + ")";
    if (!s.undefined.empty()) {
        t += "; " + std::to_string(s.undefined.size()) + "/" + std::to_string(s.seeds.size()) + " without a ratio:";
        for (const auto& u : s.undefined) t += " " + u + ";";
        t.pop_back();
    }
    return t;
}

json ratioJson(const RatioStat& s) {
    json v = json::array();
    for (std::size_t i = 0; i < s.values.size(); ++i) v.push_back({{"seed", s.definedSeeds[i]}, {"ratio", s.values[i]}});
    return {{"mean", orNullJ(s.mean())}, {"min", orNullJ(s.min())}, {"max", orNullJ(s.max())}, {"per_seed", v},
            {"undefined", s.undefined}};
}

bool hasRunsOf(const std::vector<RunRecord>& runs, const std::string& name) {
    if (name.empty()) return false;
    for (const auto& r : runs)
        if (r.stabilizer == name) return true;
    return false;
}

// The comparison sections (ratios, held-out ITAE, synchronism and hand-overs,
// targets, closed-loop damping); returns them as metrics.json's "comparison".
json writeComparison(const config::Experiment& x, const ReportData& d,
                     const std::function<void(const std::string&, int)>& heading,
                     const std::function<void(const std::string&)>& para, const std::function<void(Rows)>& table) {
    const config::ReportSettings& rs = x.report;
    json out = {{"settings", {{"baseline", rs.baseline}, {"tuned_baseline", rs.tunedBaseline}, {"candidate", rs.candidate},
                              {"settling_ratio_max", rs.settlingRatioMax}, {"itae_ratio_max", rs.itaeRatioMax}}}};
    const bool manyPoints = x.points.size() > 1;
    heading("Comparison with the baselines", 2);
    {
        std::string s;
        for (const auto& [key, name] : {std::pair<std::string, std::string>{"baseline", rs.baseline},
                                        {"tuned_baseline", rs.tunedBaseline}, {"candidate", rs.candidate}}) {
            s += (s.empty() ? "" : "; ") + std::string("report.") + key + ": ";
            if (name.empty()) s += "not set (no column)";
            else if (!hasRunsOf(d.runs, name)) s += "'" + name + "', which has no validation runs (no column)";
            else s += name;
        }
        para("From the experiment file: " + s + ".");
    }
    // Ratios per study scenario.
    std::vector<std::string> refs;
    for (const auto& r : {rs.baseline, rs.tunedBaseline})
        if (hasRunsOf(d.runs, r) && std::find(refs.begin(), refs.end(), r) == refs.end()) refs.push_back(r);
    json ratiosJ = json::array();
    if (!refs.empty()) {
        heading("Ratios on the study's scenarios", 3);
        Rows rows = {{"stabilizer", "scenario"}};
        if (manyPoints) rows[0].insert(rows[0].begin() + 1, "operating point");
        for (const auto& ref : refs) {
            rows[0].push_back("settling 2 % / " + ref);
            rows[0].push_back("ITAE / " + ref);
        }
        std::vector<std::vector<RatioRow>> byRef;
        for (const auto& ref : refs) byRef.push_back(ratioRows(x, d.runs, ref));
        for (std::size_t i = 0; i < byRef.front().size(); ++i) {
            const RatioRow& first = byRef.front()[i];
            std::vector<std::string> row = {first.stabilizer, first.scenario};
            if (manyPoints) row.insert(row.begin() + 1, first.point);
            for (const auto& rowsOfRef : byRef) {
                const RatioRow* m = nullptr;
                for (const auto& r : rowsOfRef)
                    if (r.point == first.point && r.scenario == first.scenario && r.stabilizer == first.stabilizer) m = &r;
                row.push_back(m ? ratioCell(m->settling2) : "—");
                row.push_back(m ? ratioCell(m->itae) : "—");
                if (m)
                    ratiosJ.push_back({{"point", m->point}, {"scenario", m->scenario}, {"stabilizer", m->stabilizer},
                                       {"reference", m->reference}, {"settling_2pct", ratioJson(m->settling2)},
                                       {"itae", ratioJson(m->itae)}});
            }
            rows.push_back(row);
        }
        if (rows.size() > 1) {
            table(rows);
            para("Each neural variant's value over the reference's in the same scenario, per seed (settling into 2 % after "
                 "the last disturbance; ITAE from the first): the mean over the seeds and, in brackets, the lowest and the "
                 "highest. Below 1 is better than the reference. A seed whose run or whose reference's run is not stable, or "
                 "does not settle, has no ratio and is listed.");
        } else {
            para("No neural variant has runs on the study's scenarios: no ratios.");
        }
    }
    out["ratios"] = ratiosJ;
    // Held-out ITAE.
    json heldJ = json::array();
    const auto held = heldOutItae(x, d.runs);
    if (!held.empty()) {
        heading("Mean ITAE over the held-out cases", 3);
        Rows rows = {{"stabilizer", "held-out cases", "mean ITAE (pu s²)", "lowest–highest over seeds", "seeds without a mean"}};
        for (const auto& h : held) {
            double lo = NAN, hi = NAN;
            int defined = 0;
            std::string missing;
            json per = json::array();
            for (std::size_t i = 0; i < h.seeds.size(); ++i) {
                const double v = h.meanItae[i];
                per.push_back({{"seed", h.seeds[i]}, {"mean_itae_pus2", orNullJ(v)}, {"why", h.why[i]}});
                if (std::isfinite(v)) {
                    ++defined;
                    lo = std::isfinite(lo) ? std::min(lo, v) : v;
                    hi = std::isfinite(hi) ? std::max(hi, v) : v;
                } else {
                    missing += (missing.empty() ? "" : "; ") + (h.seeds[i] ? "seed " + std::to_string(h.seeds[i]) : std::string("run")) +
                               ": " + h.why[i];
                }
            }
            rows.push_back({h.stabilizer, std::to_string(h.cases), num(h.mean(), 3, "—"),
                            defined > 1 ? num(lo) + "–" + num(hi) : "—", missing.empty() ? "—" : missing});
            heldJ.push_back({{"stabilizer", h.stabilizer}, {"cases", h.cases}, {"mean_itae_pus2", orNullJ(h.mean())}, {"per_seed", per}});
        }
        table(rows);
        para("Per seed, the mean of the ITAE over the held-out cases (every operating point); a seed with a run that is not "
             "stable has no mean. The column is the mean over the seeds that have one.");
    }
    out["held_out_itae"] = heldJ;
    // Synchronism and hand-overs per stabilizer and scenario.
    {
        heading("Loss of synchronism and supervisor hand-overs", 3);
        std::vector<std::tuple<std::string, std::string, std::string>> cases;  // point, scenario, role
        for (const auto& r : d.runs)
            if (std::find(cases.begin(), cases.end(), std::make_tuple(r.point, r.scenario, r.role)) == cases.end())
                cases.emplace_back(r.point, r.scenario, r.role);
        Rows rows = {{"stabilizer"}};
        for (const auto& [p, s, role] : cases)
            rows[0].push_back(s + (manyPoints ? " at " + p : "") + (role == config::kRoleHeldOut ? " (held out)" : ""));
        json lj = json::array();
        for (const auto& st : x.stabilizers) {
            std::vector<std::string> row = {st.name};
            bool any = false;
            for (const auto& [p, s, role] : cases) {
                int n = 0, lost = 0, handed = 0, events = 0;
                for (const auto& r : d.runs)
                    if (r.point == p && r.scenario == s && r.stabilizer == st.name) {
                        ++n;
                        lost += r.outcome != "stable";
                        handed += !r.events.empty();
                        events += static_cast<int>(r.events.size());
                    }
                any = any || n > 0;
                row.push_back(n == 0 ? "—" : std::to_string(lost) + "/" + std::to_string(n) + " lost, " + std::to_string(handed) +
                                                  "/" + std::to_string(n) + " handed over");
                if (n) lj.push_back({{"stabilizer", st.name}, {"point", p}, {"scenario", s}, {"role", role}, {"runs", n},
                                     {"not_stable", lost}, {"runs_with_hand_over", handed}, {"hand_overs", events}});
            }
            if (any) rows.push_back(row);
        }
        table(rows);
        para("Per cell: runs that did not stay stable (pole slip or aborted) / runs, and runs in which the supervisor handed "
             "over to the fallback CPSS at least once / runs.");
        out["synchronism_and_hand_overs"] = lj;
    }
    // Targets.
    json targetsJ = json::array();
    if (!rs.candidate.empty()) {
        const auto targets = candidateTargets(x, d.runs);
        heading("Targets: " + rs.candidate, 3);
        if (targets.empty()) {
            para("report.candidate names '" + rs.candidate + "', which has no validation runs: no targets table.");
        } else {
            Rows rows = {{"target", "measured", "status"}};
            int met = 0;
            for (const auto& t : targets) {
                rows.push_back({t.what, t.measured, statusText(t.status)});
                met += t.status == Target::Status::Met;
                targetsJ.push_back({{"target", t.what}, {"measured", t.measured}, {"status", statusText(t.status)}});
            }
            table(rows);
            para(std::to_string(met) + " of " + std::to_string(targets.size()) + " targets met, from the run records above.");
        }
    }
    out["targets"] = targetsJ;
    // Closed-loop damping.
    json dampJ = json::array();
    if (!d.damping.empty()) {
        heading("Closed-loop damping of the electromechanical mode", 3);
        Rows rows = {{"operating point", "scenarios"}};
        if (manyPoints) rows[0].insert(rows[0].begin(), "sweep point");
        for (const auto& st : x.stabilizers) rows[0].push_back(st.name + ": ζ (f)");
        for (const auto& r : d.damping) {
            std::string scs;
            for (const auto& s : r.scenarios) scs += (scs.empty() ? "" : ", ") + s;
            std::vector<std::string> row = {r.operatingPoint, scs};
            if (manyPoints) row.insert(row.begin(), r.point);
            json cellsJ = json::array();
            for (const auto& st : x.stabilizers) {
                std::string cell;
                std::string sharedNote;
                bool allSameNote = true;
                int n = 0;
                for (const auto& c : r.cells) {
                    if (c.stabilizer != st.name) continue;
                    if (n == 0) sharedNote = c.note;
                    allSameNote = allSameNote && !c.available && c.note == sharedNote;
                    ++n;
                    const std::string v = c.available ? num(c.dampingRatio) + " (" + num(c.frequencyHz) + " Hz)" : c.note;
                    cell += (cell.empty() ? "" : "; ") + (c.seed ? "seed " + std::to_string(c.seed) + ": " : std::string()) + v;
                    cellsJ.push_back({{"stabilizer", c.stabilizer}, {"seed", c.seed}, {"available", c.available},
                                      {"damping_ratio", c.available ? json(c.dampingRatio) : json(nullptr)},
                                      {"frequency_Hz", c.available ? json(c.frequencyHz) : json(nullptr)}, {"note", c.note}});
                }
                if (n > 1 && allSameNote) cell = sharedNote + " (" + std::to_string(n) + " seeds)";
                row.push_back(n == 0 ? "—" : cell);
            }
            rows.push_back(row);
            dampJ.push_back({{"point", r.point}, {"operating_point", r.operatingPoint}, {"scenarios", r.scenarios}, {"cells", cellsJ}});
        }
        table(rows);
        para("The electromechanical mode (the oscillatory mode with the largest participation of the speed) of the plant "
             "closed through each stabilizer as the validation runs had it: sampled at the exchange step, output held, the "
             "computation delay as delay states (as `stabnet modal SCENARIO --stabilizer cpss`); damping ratio ζ and "
             "frequency of s = ln(z)/h, at the operating point before the first disturbance.");
    }
    out["damping"] = dampJ;
    return out;
}

// A validation.overlays record drawn on its scenario's figure and compared
// with the named stabilizer's run: the record's dw written as time_s,dw_pu
// for gnuplot (figures/overlay_N.csv), the sentence the report states, and
// metrics.json's entry. Every number comes from the two files.
struct OverlayResult {
    std::string curve;     // gnuplot plot element, empty when there is nothing to draw
    std::string sentence;
    json record;
};

OverlayResult overlay(const config::ValidationOverlay& o, std::size_t index, const std::vector<const RunRecord*>& runs,
                      const fs::path& figDir) {
    OverlayResult out;
    const formats::SpeedRecord rec = formats::readSpeedRecord(o.file);
    const fs::path csv = figDir / ("overlay_" + std::to_string(index + 1) + ".csv");
    {
        std::ofstream f(csv);
        f << "time_s,dw_pu\n" << std::setprecision(17);
        for (std::size_t k = 0; k < rec.timeS.size(); ++k) f << rec.timeS[k] << ',' << rec.dwPu[k] << '\n';
    }
    out.curve = "'" + csv.string() + "' every ::1 using 1:2 with lines lw 1.5 dt 2 title '" + o.label + "'";
    const std::string what = o.label + " (`" + o.file + "`, column '" + rec.column + "'" +
                             (rec.fromSpeed ? ", speed deviation taken as speed - 1" : "") + ", " +
                             std::to_string(rec.timeS.size()) + " rows from t = " + num(rec.timeS.front(), 6) + " s to " +
                             num(rec.timeS.back(), 6) + " s)";
    out.record = {{"scenario", o.scenario}, {"point", o.point},       {"stabilizer", o.stabilizer}, {"label", o.label},
                  {"file", o.file},         {"column", rec.column},   {"from_speed", rec.fromSpeed}, {"rows", rec.timeS.size()}};
    if (runs.empty()) {
        out.sentence = "Overlay: " + what + "; " + o.stabilizer + " has no run here, so no difference is computed.";
        out.record["rms_difference_pu"] = nullptr;
        return out;
    }
    const RunRecord& run = *runs.front();
    const formats::CsvTable trace = formats::readCsvTable(run.tracePath);
    const int cT = trace.find({"time_s"}), cW = trace.find({"dw_pu"});
    if (cT < 0 || cW < 0) throw std::runtime_error(run.tracePath + ": no time_s and dw_pu columns");
    const formats::SeriesDifference d = formats::rmsDifference(trace.columns[static_cast<std::size_t>(cT)],
                                                               trace.columns[static_cast<std::size_t>(cW)], rec.timeS, rec.dwPu);
    const std::string against = o.stabilizer + (run.seed ? " (seed " + std::to_string(run.seed) + ")" : "") + " (run " + run.name + ")";
    out.record["run"] = run.name;
    out.record["samples"] = d.samples;
    if (d.samples == 0) {
        out.sentence = "Overlay: " + what + " against " + against +
                       ": no sample of stabnet's trace lies in the record's time span, so no difference is computed.";
        out.record["rms_difference_pu"] = nullptr;
        return out;
    }
    out.sentence = "Overlay: " + what + " against " + against + ": RMS difference of the speed deviation " + num(d.rms, 4) +
                   " pu (largest " + num(d.maxAbs, 4) + " pu) over the " + std::to_string(d.samples) +
                   " samples of stabnet's trace from t = " + num(d.fromS, 6) + " s to " + num(d.toS, 6) +
                   " s, the record interpolated linearly at their times.";
    out.record["rms_difference_pu"] = d.rms;
    out.record["max_abs_difference_pu"] = d.maxAbs;
    out.record["from_s"] = d.fromS;
    out.record["to_s"] = d.toS;
    return out;
}

}  // namespace

// Which operating points the training runs (controller.training at
// controller.training_points) and the validation runs (every validation and
// held-out file at every sweep point) are at, and which are in both: from
// the scenarios as composed for those runs.
std::string trainingAndValidationPoints(const config::Experiment& x) {
    std::vector<std::string> training, online, validation;
    auto add = [](std::vector<std::string>& v, const std::string& s) {
        if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
    };
    auto at = [](const std::string& f, const config::SweepPoint& p) {
        return describeOperatingPoint(config::composeScenario(f, p, "point", nullptr));
    };
    bool anyOnline = false;
    for (const auto& v : x.variants) anyOnline = anyOnline || !v.horizonMethod;
    for (const auto& f : x.trainingScenarios) {
        for (const auto& p : x.trainingPoints) add(training, at(f, p));
        if (anyOnline) add(online, at(f, config::SweepPoint{}));
    }
    if (anyOnline) add(online, at(x.identificationScenario, config::SweepPoint{}));
    for (const auto* list : {&x.validationScenarios, &x.heldOutScenarios})
        for (const auto& f : *list)
            for (const auto& p : x.points) add(validation, at(f, p));
    auto shared = [&](const std::vector<std::string>& v) {
        std::vector<std::string> out;
        for (const auto& t : v)
            if (std::find(validation.begin(), validation.end(), t) != validation.end()) out.push_back(t);
        return out;
    };
    auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& e : v) s += (s.empty() ? "" : "; ") + e;
        return s.empty() ? std::string("none") : s;
    };
    std::string text = "Operating points of the identification and training of the controllers trained over a horizon and of "
                       "the CPSS tuning (controller.training_points): " + join(training) + "; of these, also validated at: " +
                       join(shared(training)) + ".";
    if (anyOnline)
        text += " The online (published) variants identify and train at their files' own points: " + join(online) +
                "; of these, also validated at: " + join(shared(online)) + ".";
    return text + " Validation and held-out runs: " + join(validation) + ".";
}

// The variants trained over a horizon: the identifier's acceptance checks
// and the controller's training, per seed, from the training records the
// phase saved (controller.json "training").
template <class Heading, class Para, class Table>
void horizonTrainingSection(const ReportData& d, Heading heading, Para para, Table table) {
    auto number = [](const json& j, const char* key, int digits = 3) {
        return j.contains(key) && j[key].is_number() ? num(j[key].get<double>(), digits) : std::string("—");
    };
    std::vector<std::vector<std::string>> ident = {{"variant", "seed", "fitted on", "records", "dw/du sign as the plant's",
                                                    "dw/du size / plant's", "closed-loop free-run NRMSE, test (worst point)",
                                                    "closed-loop free-run NRMSE, validation"}};
    std::set<std::string> fitBounds;  // imitation_max_u_nrmse of the variants that set one
    std::vector<std::vector<std::string>> ctrl = {{"variant", "seed", "inputs", "update from", "imitation records", "imitation attempts", "imitation held-out u NRMSE",
                                                   "training-set ITAE, start", "training-set ITAE, final", "updates kept / refused",
                                                   "least damping deployed (required)", "untrusted starts before / after refit"}};
    std::string validationName;
    for (const auto& s : d.seeds)
        for (const auto& v : s.variants) {
            const json& t = v.training;
            if (t.value("method", std::string()) != "horizon") continue;
            const std::string seed = std::to_string(s.seed);
            if (t.contains("identifier")) {
                const json& i = t["identifier"];
                const json sens = i.value("sensitivity", json::object());
                const json check = i.value("validation_check", json::object());
                if (check.contains("scenario")) validationName = check["scenario"].get<std::string>();
                ident.push_back({v.name, seed, i.value("fitted_on", std::string("—")), i.value("records", json(0)).dump(),
                                 sens.contains("sign_agrees") ? (sens["sign_agrees"].get<bool>() ? "yes" : "no") : "—",
                                 number(sens, "size_ratio"), number(i, "closed_loop_free_run_test_worst_nrmse"),
                                 check.contains("closed_loop_free_run") ? number(check["closed_loop_free_run"], "nrmse") : "—"});
            }
            const json im = t.value("imitation", json::object());
            if (im.contains("max_u_nrmse") && im["max_u_nrmse"].is_number()) fitBounds.insert(number(im, "max_u_nrmse"));
            std::string attempts = "—";
            if (im.contains("attempts") && im["attempts"].is_array() && !im["attempts"].empty()) {
                int passed = 0;
                for (const auto& a : im["attempts"]) passed += a.value("passes", false) ? 1 : 0;
                attempts = std::to_string(im["attempts"].size()) + " (" + std::to_string(passed) + " passed)";
            }
            std::string refit = "not refitted";
            if (t.contains("identifier_refit") && t["identifier_refit"].contains("starts_before")) {
                auto count = [](const json& j) {
                    return j.contains("untrusted") ? j["untrusted"].dump() + " of " +
                                                         std::to_string(j["trusted"].get<std::size_t>() + j["untrusted"].get<std::size_t>())
                                                   : std::string("all");
                };
                refit = count(t["identifier_refit"]["starts_before"]) + " / " + count(t["identifier_refit"]["starts_after"]);
            }
            std::string speedInput = "—";
            if (t.contains("controller_speed_washout_s") && t["controller_speed_washout_s"].is_number()) {
                const double tw = t["controller_speed_washout_s"].get<double>();
                speedInput = tw > 0.0 ? "dw through a washout, Tw " + num(tw, 3) + " s" : "dw";
            }
            if (t.contains("controller_power_input") && t["controller_power_input"].is_object()) {
                const json& pw = t["controller_power_input"];
                speedInput += "; and Pe through a washout, Tw " + number(pw, "washout_s") + " s, " +
                              std::to_string(pw.value("delays", 0) + 1) + " samples";
            }
            std::string imitationRecords = "—";
            if (im.contains("records") && im["records"].is_object()) {
                const json& r = im["records"];
                imitationRecords = r.value("identification", json(0)).dump() + " identification, " +
                                   r.value("teacher_training_runs", json(0)).dump() + " teacher training runs";
                if (r.value("synthetic_swings", 0) > 0)
                    imitationRecords += ", " + r["synthetic_swings"].dump() + " synthetic swings up to " +
                                        number(r, "synthetic_swing_peak_pu") + " pu";
            }
            // Records written before the key existed trained through the identifier's free runs.
            std::string gradient = t.value("gradient", std::string("identifier_rollout")) == "plant_trajectory"
                                       ? "the plant's recorded trajectories, the identifier's derivatives"
                                       : "the identifier's free runs";
            if (t.value("trajectory_window_samples", 0) > 0)
                gradient += ", sensitivities restarted every " + t["trajectory_window_samples"].dump() + " samples";
            ctrl.push_back({v.name, seed, speedInput, gradient, imitationRecords, attempts, number(im, "held_out_u_nrmse"), number(t, "training_set_itae_start", 4),
                            number(t, "training_set_itae_final", 4),
                            t.value("updates_kept", json(0)).dump() + " / " + t.value("updates_rejected", json(0)).dump(),
                            number(t, "deployed_min_damping") + " (" + number(t, "min_damping_required") + ")", refit});
        }
    if (ctrl.size() == 1) return;
    heading("Neural PSS trained over a horizon");
    para("Identifier: sensitivity dw/du of the model against the plant's after a 0.001 pu Vref step at rest (it enters the "
         "AVR where UPSS does); closed-loop free run: the model and the identification CPSS in a loop from the recorded "
         "state, on each training point's test block and on " + (validationName.empty() ? std::string("the first validation scenario") : validationName) +
         " (never trained on).");
    table(ident);
    std::string fitBound;
    for (const auto& b : fitBounds) fitBound += (fitBound.empty() ? "" : ", ") + b;
    para("Controller: imitation of a CPSS, tried again from other initial weights while the loop linearised at rest has a mode "
         "damped below the required ratio or a training run is unstable" +
         (fitBound.empty() ? std::string() : " or the fit's held-out u NRMSE is above " + fitBound) +
         "; then rounds of training, each update (from the "
         "identifier run free with the controller, or from the plant's own closed-loop records with the identifier's "
         "derivatives: column 'update from') kept only if the training-set ITAE measured on the plant falls (pu s², the sum over the training "
         "disturbances and operating points). Least damping: of every oscillatory mode of the deployed controller's loop "
         "linearised at rest at the training points. Inputs: what the network takes (the speed, and the electrical power when it has a power input); imitation records: what the "
         "imitation was fitted on (identification records, and the imitated CPSS's own responses to the training "
         "disturbances at the training points).");
    table(ctrl);
}

void writeReport(const ReportData& d, bool figures, std::string& metricsPath, std::string& markdownPath,
                 std::string& htmlPath) {
    const config::Experiment& x = *d.experiment;
    const fs::path dir(d.runDir);
    const fs::path figDir = dir / "figures";
    fs::create_directories(figDir);
    std::vector<Block> blocks;
    auto heading = [&](const std::string& t, int level = 2) { blocks.push_back({Block::Kind::Heading, level, t, {}, ""}); };
    auto para = [&](const std::string& t) { blocks.push_back({Block::Kind::Paragraph, 0, t, {}, ""}); };
    auto table = [&](std::vector<std::vector<std::string>> rows) { blocks.push_back({Block::Kind::Table, 0, "", rows, ""}); };
    std::string figureError;
    const bool canPlot = figures && haveGnuplot();
    if (figures && !canPlot) figureError = "gnuplot not found: figures not rendered";
    auto figure = [&](const std::string& base, const std::string& caption, const std::string& body) {
        if (!canPlot || !figureError.empty()) return;
        if (plot(figDir, base, body, figureError)) blocks.push_back({Block::Kind::Figure, 0, caption, {}, base});
    };

    heading("stabnet report: " + x.name, 1);
    para(x.description);
    para("Experiment file `" + x.sourceFile + "`; seeds " + [&] {
        std::string s;
        for (auto v : x.seeds) s += (s.empty() ? "" : ", ") + std::to_string(v);
        return s;
    }() + "; " + std::to_string(x.points.size()) + " operating point(s); " + std::to_string(d.runs.size()) +
         " closed-loop runs. Software: " STABNET_VERSION_INFO ".");
    para(whereTheRunsRan(d.runs) + " Values for trained stabilizers are mean ± standard deviation over the seeds.");

    // Identifier.
    heading("Neural identifier");
    {
        std::vector<std::vector<std::string>> rows = {{"seed", "epochs", "stop", "one-step NRMSE (test)", "persistence NRMSE",
                                                       "free-run NRMSE (test)", "one-step NRMSE (validation)",
                                                       "free-run NRMSE (validation)"}};
        for (const auto& s : d.seeds) {
            const json& t = s.identifierTraining;
            auto g = [&](const char* a, const char* b) {
                return t.contains(a) && t[a].contains(b) && t[a][b].is_number() ? num(t[a][b].get<double>(), 3) : "—";
            };
            rows.push_back({std::to_string(s.seed), t.value("epochs", json(0)).dump(), t.value("stop_reason", std::string("—")),
                            g("one_step_test", "nrmse"), g("one_step_test", "persistence_nrmse"), g("free_run_test", "nrmse"),
                            g("validation_one_step", "nrmse"), g("validation_free_run", "nrmse")});
        }
        table(rows);
        para("NRMSE = ||w - w^|| / ||w - mean(w)||. Persistence is w^(k+1) = w(k), the bar a one-step predictor must clear. "
             "The validation run is the first validation scenario with UPSS from the CPSS.");
    }
    if (!d.seeds.empty()) {
        const auto& s = d.seeds.front();
        figure("identification_signal", "Identification record, seed " + std::to_string(s.seed) + " (first 30 s): UPSS and speed (study Fig. 10)",
               "set multiplot layout 2,1\nset xlabel 'time (s)'\nset ylabel 'UPSS (pu)'\nplot [0:30] '" + s.identificationCsv +
                   "' every ::1 using 1:2 with lines lw 1 title 'UPSS'\nset ylabel 'speed (pu)'\nplot [0:30] '" +
                   s.identificationCsv + "' every ::1 using 1:3 with lines lw 1 title 'omega'\nunset multiplot");
        figure("identifier_validation", "Neural identifier against the plant on the validation disturbance, seed " +
                                            std::to_string(s.seed) + " (study Fig. 11)",
               "set xlabel 'time (s)'\nset ylabel 'speed (pu)'\nplot '" + s.identifierValidationCsv +
                   "' every ::1 using 1:2 with lines lw 2 title 'plant', '' every ::1 using 1:3 with lines lw 1 dt 2 title "
                   "'NI one step ahead', '' every ::1 using 1:($4 > 0.9 && $4 < 1.1 ? $4 : 1/0) with lines lw 1 title 'NI free run'");
        for (const auto& v : s.variants)
            if (v.training.contains("episodes"))  // online training: its per-step error and dJ/du
            figure("controller_training_" + v.name, "Controller training, " + v.name + ", seed " + std::to_string(s.seed) +
                                                        ": error wd - w^(k+1) and back-propagated error dJ/du (study Fig. 13)",
                   "set multiplot layout 2,1\nset xlabel 'training step'\nset ylabel 'error (pu)'\nplot '" + v.trainingCsv +
                       "' every ::1 using 0:5 with lines title 'wd - w^(k+1)'\nset ylabel 'dJ/du'\nplot '" + v.trainingCsv +
                       "' every ::1 using 0:6 with lines title 'back-propagated error'\nunset multiplot");
    }

    // Controller training.
    heading("Neural controller training");
    {
        std::vector<std::vector<std::string>> rows = {{"variant", "seed", "episode", "scenario", "mean J", "ITAE", "outcome"}};
        for (const auto& s : d.seeds)
            for (const auto& v : s.variants)
                if (v.training.contains("episodes"))
                    for (const auto& e : v.training["episodes"])
                        rows.push_back({v.name, std::to_string(s.seed), e["episode"].dump(), e["scenario"].get<std::string>(),
                                        num(e["mean_cost"].get<double>()), num(e["itae"].get<double>()),
                                        e["outcome"].get<std::string>()});
        table(rows);
    }
    horizonTrainingSection(d, heading, para, table);

    // Validation, per point and scenario.
    json runsJ = json::array();
    for (const auto& r : d.runs) {
        json c = {{"dropped_other_run", r.counters.droppedOtherRun}, {"dropped_stale", r.counters.droppedStale},
                  {"dropped_future", r.counters.droppedFuture},      {"dropped_duplicate", r.counters.droppedDuplicate},
                  {"dropped_unknown_sender", r.counters.droppedUnknownSender},
                  {"dropped_inconsistent", r.counters.droppedInconsistent}, {"bad_values", r.counters.badValues},
                  {"retransmitted_states", r.counters.retransmittedStates},
                  {"deadline_misses", r.counters.deadlineMisses}, {"slowest_answer_s", r.counters.slowestAnswerS}};
        runsJ.push_back({{"run", r.name}, {"point", r.point}, {"scenario", r.scenario}, {"role", r.role}, {"stabilizer", r.stabilizer},
                         {"kind", r.kind}, {"seed", r.seed}, {"outcome", r.outcome}, {"reason", r.reason},
                         {"trace_csv", r.tracePath}, {"metrics", metricsJson(r.metrics)}, {"counters", c},
                         {"supervisor_hand_overs", r.events.size()}, {"stabilizer_events", r.events}, {"via", r.via},
                         {"requeued", r.requeued}});
    }
    json verdicts = json::array();
    json overlaysJ = json::array();
    for (const auto& point : x.points)
      for (const std::string role : {config::kRoleStudy, config::kRoleHeldOut}) {
        std::vector<std::string> scenarios;
        for (const auto& r : d.runs)
            if (r.point == point.label && r.role == role && std::find(scenarios.begin(), scenarios.end(), r.scenario) == scenarios.end())
                scenarios.push_back(r.scenario);
        if (scenarios.empty()) continue;
        const std::string where = x.points.size() > 1 ? ": operating point " + point.label : std::string();
        if (role == config::kRoleStudy) heading("Closed-loop validation" + where);
        else {
            heading("Held-out cases" + where);
            para("Validation cases listed under validation.held_out in the experiment file: the loader checked that none of "
                 "them is an identification or training file.");
            para(trainingAndValidationPoints(x));
        }
        for (const auto& sc : scenarios) {
            heading(sc, 3);
            std::vector<std::vector<std::string>> rows = {
                {"stabilizer", "outcome", "settling 2 % (s)", "settling 5 % (s)", "peak |dw| (pu)", "first swing delta (deg)",
                 "overshoot (%)", "ITAE (pu s²)", "∫u² dt", "max |u| (pu)", "at limit (s)", "mode f (Hz)", "mode ζ",
                 "hand-overs"}};
            std::map<std::string, Stat> settle2;
            std::map<std::string, int> handOvers;
            std::map<std::string, std::pair<int, int>> slips;  // not stable / runs
            std::string plotBody = "set xlabel 'time (s)'\nset ylabel 'speed deviation (pu)'\nplot ";
            bool firstCurve = true;
            for (const auto& st : x.stabilizers) {
                std::vector<const RunRecord*> rs;
                for (const auto& r : d.runs)
                    if (r.point == point.label && r.scenario == sc && r.stabilizer == st.name) rs.push_back(&r);
                if (rs.empty()) continue;
                // A pole slip ends a run early: its integrals and settling times would
                // flatter it, so the columns are over the stable runs only.
                auto col = [&](auto f) {
                    std::vector<double> v;
                    for (auto* r : rs)
                        if (r->outcome == "stable") v.push_back(f(r->metrics));
                    return statOf(v);
                };
                int slipped = 0;
                for (auto* r : rs) slipped += r->outcome != "stable";
                slips[st.name] = {slipped, static_cast<int>(rs.size())};
                std::map<std::string, int> outcomes;
                int ho = 0;
                for (auto* r : rs) {
                    ++outcomes[r->outcome];
                    ho += static_cast<int>(r->events.size());
                }
                std::string out;
                for (const auto& [k, n] : outcomes) out += (out.empty() ? "" : ", ") + k + (rs.size() > 1 ? " " + std::to_string(n) : "");
                settle2[st.name] = col([](const RunMetrics& m) { return m.afterLast.settle2S; });
                handOvers[st.name] = ho;
                rows.push_back({st.name, out, show(settle2[st.name]), show(col([](const RunMetrics& m) { return m.afterLast.settle5S; })),
                                show(col([](const RunMetrics& m) { return m.peakAbsDwPu; })),
                                show(col([](const RunMetrics& m) { return m.firstSwingDeltaMaxDeg; }), 4),
                                show(col([](const RunMetrics& m) { return m.overshootPercent; })),
                                show(col([](const RunMetrics& m) { return m.itae; })),
                                show(col([](const RunMetrics& m) { return m.controlEffort; })),
                                show(col([](const RunMetrics& m) { return m.maxAbsUpssPu; })),
                                show(col([](const RunMetrics& m) { return m.timeAtLimitS; })),
                                show(col([](const RunMetrics& m) { return m.modeFound ? m.modeFrequencyHz : NAN; }), 3, "no fit"),
                                show(col([](const RunMetrics& m) { return m.modeFound ? m.modeDampingRatio : NAN; }), 3, "no fit"),
                                std::to_string(ho) + "/" + std::to_string(rs.size())});
                plotBody += std::string(firstCurve ? "" : ", ") + "'" + rs.front()->tracePath +
                            "' every ::1 using 1:3 with lines lw 1.5 title '" + st.name +
                            (rs.front()->seed ? " (seed " + std::to_string(rs.front()->seed) + ")" : "") + "'";
                firstCurve = false;
            }
            // validation.overlays for this scenario at this point.
            std::vector<std::string> overlaySentences;
            for (std::size_t oi = 0; oi < x.overlays.size(); ++oi) {
                const config::ValidationOverlay& o = x.overlays[oi];
                if (o.scenario != sc || o.point != point.label) continue;
                std::vector<const RunRecord*> rs;
                for (const auto& r : d.runs)
                    if (r.point == point.label && r.scenario == sc && r.stabilizer == o.stabilizer) rs.push_back(&r);
                OverlayResult ov = overlay(o, oi, rs, figDir);
                plotBody += std::string(firstCurve ? "" : ", ") + ov.curve;
                firstCurve = false;
                overlaySentences.push_back(ov.sentence);
                overlaysJ.push_back(ov.record);
            }
            table(rows);
            para("Columns after the outcome are over the stable runs only (a pole slip ends a run early and would flatter "
                 "its integrals); — means no stable run. Settling: after the last disturbance, into 2 % / 5 % of the peak |dw| since it. ITAE and ISE/IAE (metrics.json) "
                 "over the run from the first disturbance. Mode: matrix-pencil fit of dw from 0.5 s after the last disturbance "
                 "(fit errors in metrics.json). Hand-overs: supervisor hand-overs to the fallback CPSS / runs.");
            figure("speed_" + sc + (x.points.size() > 1 ? "_p" + std::to_string(&point - x.points.data() + 1) : ""),
                   "Speed deviation, " + sc + ", all stabilizers (study Fig. 14-16)", plotBody);
            for (const auto& t : overlaySentences) para(t);
            // The study's claim: does the neural PSS settle faster than the CPSS?
            const config::StabilizerEntry* cpss = nullptr;
            for (const auto& st : x.stabilizers)
                if (st.kind == "cpss") cpss = &st;
            for (const auto& st : x.stabilizers) {
                if (st.kind != "ann" || !cpss || !settle2.count(st.name) || !settle2.count(cpss->name)) continue;
                const Stat& n = settle2[st.name];
                const Stat& c = settle2[cpss->name];
                std::string v;
                bool faster = false;
                if (slips[st.name].first > 0)
                    v = "no: " + std::to_string(slips[st.name].first) + " of " + std::to_string(slips[st.name].second) +
                        " runs of the neural PSS lose synchronism";
                else if (c.n == 0) v = "the CPSS loses synchronism here; the neural PSS does not";
                else if (c.notFinite == c.n && n.notFinite == n.n) v = "neither settles into 2 % within the run";
                else if (n.notFinite > 0) v = "no: the neural PSS does not settle in " + std::to_string(n.notFinite) + " of " + std::to_string(n.n) + " seeds";
                else if (c.notFinite == c.n) { v = "yes: the CPSS does not settle, the neural PSS does"; faster = true; }
                else {
                    faster = n.mean < c.mean;
                    v = std::string(faster ? "yes" : "no") + ": " + num(n.mean) + " s against " + num(c.mean) + " s";
                }
                if (handOvers[st.name] > 0)
                    v += "; but the supervisor handed over to the CPSS in " + std::to_string(handOvers[st.name]) +
                         " run(s), so those results are partly the CPSS's";
                para("**Verdict, " + st.name + " vs " + cpss->name + "**: does the neural PSS settle faster? " + v + ".");
                verdicts.push_back({{"point", point.label}, {"scenario", sc}, {"role", role}, {"neural", st.name}, {"cpss", cpss->name},
                                    {"settles_faster", faster}, {"hand_overs", handOvers[st.name]}, {"text", v}});
            }
        }
      }
    const json comparison = writeComparison(x, d, heading, para, table);
    // Across operating points: a summary table and a heat-map of the mean ITAE.
    if (x.points.size() > 1) {
        heading("Summary across operating points");
        std::vector<std::vector<std::string>> rows = {{"operating point"}};
        for (const auto& st : x.stabilizers) rows[0].push_back(st.name + ": mean ITAE (stable runs)");
        const fs::path dat = figDir / "sweep_itae.dat";
        std::ofstream m(dat);
        for (const auto& point : x.points) {
            std::vector<std::string> row = {point.label};
            for (const auto& st : x.stabilizers) {
                std::vector<double> v;
                int runs = 0;
                for (const auto& r : d.runs)
                    if (r.point == point.label && r.stabilizer == st.name) {
                        ++runs;
                        if (r.outcome == "stable") v.push_back(r.metrics.itae);
                    }
                const Stat s = statOf(v);
                row.push_back(v.empty() ? "— (0/" + std::to_string(runs) + " stable)"
                                        : num(s.mean) + " (" + std::to_string(v.size()) + "/" + std::to_string(runs) + " stable)");
                m << (v.empty() ? std::string("NaN") : num(std::log10(std::max(s.mean, 1e-12)), 6)) << " ";
            }
            m << "\n";
            rows.push_back(row);
        }
        m.close();
        table(rows);
        std::string xt, yt;
        for (std::size_t i = 0; i < x.stabilizers.size(); ++i)
            xt += (i ? ", " : "") + std::string("'") + x.stabilizers[i].name + "' " + std::to_string(i);
        for (std::size_t i = 0; i < x.points.size(); ++i) yt += (i ? ", " : "") + std::string("'") + x.points[i].label + "' " + std::to_string(i);
        figure("sweep_itae", "log10 of the mean ITAE over the validation scenarios, per operating point and stabilizer (blank: no stable run)",
               "set datafile separator whitespace\nunset grid\nset xtics (" + xt + ") rotate by -30\nset ytics (" + yt +
                   ")\nset cblabel 'log10 ITAE (pu s^2)'\nplot '" + dat.string() + "' matrix with image notitle");
    }
    if (!figureError.empty()) para("Figures: " + figureError + ".");

    // metrics.json
    metricsPath = (dir / "metrics.json").string();
    json metrics = {{"experiment", x.name}, {"file", x.sourceFile}, {"runs", runsJ}, {"verdicts", verdicts},
                    {"comparison", comparison}, {"software", STABNET_VERSION_INFO}};
    if (!x.overlays.empty()) metrics["overlays"] = overlaysJ;  // absent without overlays: earlier files unchanged
    std::ofstream(metricsPath) << std::setw(1) << metrics << "\n";

    // Markdown.
    markdownPath = (dir / "report.md").string();
    {
        std::ofstream md(markdownPath);
        for (const auto& b : blocks) {
            if (b.kind == Block::Kind::Heading) md << std::string(static_cast<std::size_t>(b.level), '#') << " " << b.text << "\n\n";
            if (b.kind == Block::Kind::Paragraph) md << b.text << "\n\n";
            if (b.kind == Block::Kind::Figure) md << "![" << b.text << "](figures/" << b.figureBase << ".png)\n\n*" << b.text << "*\n\n";
            if (b.kind == Block::Kind::Table) {
                for (std::size_t r = 0; r < b.rows.size(); ++r) {
                    md << "|";
                    for (const auto& c : b.rows[r]) {
                        std::string cell = c;
                        for (std::size_t q = 0; (q = cell.find('|', q)) != std::string::npos; q += 2) cell.replace(q, 1, "\\|");
                        md << " " << cell << " |";
                    }
                    md << "\n";
                    if (r == 0) {
                        md << "|";
                        for (std::size_t i = 0; i < b.rows[0].size(); ++i) md << "---|";
                        md << "\n";
                    }
                }
                md << "\n";
            }
        }
    }
    // HTML, self-contained: the SVG figures inline.
    htmlPath = (dir / "report.html").string();
    {
        std::ofstream h(htmlPath);
        h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>stabnet report: " << htmlEscape(x.name)
          << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
             "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}"
             "td:first-child,th:first-child{text-align:left}th{background:#eee}figure{margin:1em 0}figcaption{font-style:italic}"
             "svg{max-width:100%;height:auto}</style></head><body>\n";
        for (const auto& b : blocks) {
            if (b.kind == Block::Kind::Heading) h << "<h" << b.level << ">" << htmlEscape(b.text) << "</h" << b.level << ">\n";
            if (b.kind == Block::Kind::Paragraph) {
                std::string t = htmlEscape(b.text);
                for (std::size_t p; (p = t.find("**")) != std::string::npos;) {
                    t.replace(p, 2, "<b>");
                    const std::size_t q = t.find("**", p);
                    if (q == std::string::npos) break;
                    t.replace(q, 2, "</b>");
                }
                h << "<p>" << t << "</p>\n";
            }
            if (b.kind == Block::Kind::Table) {
                h << "<table>\n";
                for (std::size_t r = 0; r < b.rows.size(); ++r) {
                    h << "<tr>";
                    for (const auto& c : b.rows[r]) h << (r == 0 ? "<th>" : "<td>") << htmlEscape(c) << (r == 0 ? "</th>" : "</td>");
                    h << "</tr>\n";
                }
                h << "</table>\n";
            }
            if (b.kind == Block::Kind::Figure) {
                std::ifstream svg(figDir / (b.figureBase + ".svg"));
                std::stringstream s;
                s << svg.rdbuf();
                std::string content = s.str();
                const auto start = content.find("<svg");
                h << "<figure>" << (start == std::string::npos ? "" : content.substr(start)) << "<figcaption>" << htmlEscape(b.text)
                  << "</figcaption></figure>\n";
            }
        }
        h << "</body></html>\n";
    }
}

}  // namespace stabnet::orchestrator
