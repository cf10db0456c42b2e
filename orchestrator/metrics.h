// Performance metrics of one run, computed from its trace: how fast and how
// well a stabilizer damps the electromechanical swing after a disturbance.
//
// Definitions (dw = rotor speed deviation, pu; t in s):
// - settling time into b % (2 and 5): after a disturbance at t0, the time
//   from t0 after which |dw| stays within b % of its peak |dw| since t0,
//   measured up to the next disturbance (or the end); NaN if it never does;
// - peak |dw| and its time; first-swing maximum rotor angle: the first local
//   maximum of delta after the first disturbance;
// - overshoot: the extremum of the swing of opposite sign that follows the
//   first peak of dw, as a percentage of that peak;
// - ISE, IAE, ITAE of dw over the window [window start, end] (ITAE with t
//   counted from the window start), pu^2 s, pu s, pu s^2;
// - control effort: integral of u^2 dt, max |u|, time with |u| at a limit;
// - dominant mode: a matrix-pencil fit of dw after the last disturbance
//   (settle 0.5 s first): frequency, damping ratio and the fit's relative
//   error, so a poor fit is visible.
#pragma once

#include <string>
#include <vector>

#include "config/scenario.h"

namespace stabnet::orchestrator {

struct RunTrace {
    std::vector<double> tS, dwPu, deltaDeg, upssPu;
};

struct SettlingTimes {
    double afterS = 0.0;  // the disturbance time
    double settle2S = 0.0, settle5S = 0.0;  // NaN: not settled
    double peakAbsDwPu = 0.0;
};

struct MetricsSettings {
    std::vector<double> disturbanceTimesS;  // sorted
    double windowStartS = 0.0;
    double upssLimitPu = 0.0;  // |u| at or above this counts as at the limit (0: none)
};

struct RunMetrics {
    std::vector<SettlingTimes> settling;  // one per disturbance
    SettlingTimes afterLast;
    double peakAbsDwPu = 0.0, tPeakS = 0.0;
    double firstSwingDeltaMaxDeg = 0.0;
    double overshootPercent = 0.0;
    double ise = 0.0, iae = 0.0, itae = 0.0;
    double controlEffort = 0.0, maxAbsUpssPu = 0.0, timeAtLimitS = 0.0;
    double modeFrequencyHz = 0.0, modeDampingRatio = 0.0, modeFitError = 0.0;
    bool modeFound = false;
};

RunMetrics computeMetrics(const RunTrace& trace, const MetricsSettings& settings);

// The settings for a run of `scenario`: its disturbances (every event but a
// fault's clearing, simultaneous ones once), the window from the first.
MetricsSettings metricsSettingsFor(const config::Scenario& scenario, double upssLimitPu);

// Settling of |x| into `fraction` of its peak since index `from`, up to index `to`
// (exclusive); NaN if not settled. Exposed for the tests.
double settlingTime(const std::vector<double>& tS, const std::vector<double>& x, std::size_t from, std::size_t to,
                    double fraction);

}  // namespace stabnet::orchestrator
