#include "orchestrator/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis/ringdown.h"

namespace stabnet::orchestrator {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t indexAt(const std::vector<double>& t, double time) {
    return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), time - 1e-9) - t.begin());
}
}  // namespace

double settlingTime(const std::vector<double>& t, const std::vector<double>& x, std::size_t from, std::size_t to,
                    double fraction) {
    to = std::min(to, x.size());
    if (from >= to) return kNaN;
    double peak = 0.0;
    for (std::size_t k = from; k < to; ++k) peak = std::max(peak, std::abs(x[k]));
    if (peak == 0.0) return 0.0;
    const double band = fraction * peak;
    std::size_t last = from;  // last sample outside the band
    bool outside = false;
    for (std::size_t k = from; k < to; ++k)
        if (std::abs(x[k]) > band) {
            last = k;
            outside = true;
        }
    if (!outside) return 0.0;
    if (last + 1 >= to) return kNaN;  // still outside at the end of the window
    // Interpolate the band crossing between the last outside sample and the next.
    const double a = std::abs(x[last]), b = std::abs(x[last + 1]);
    const double frac = a > b ? (a - band) / (a - b) : 0.0;
    return t[last] + frac * (t[last + 1] - t[last]) - t[from];
}

RunMetrics computeMetrics(const RunTrace& tr, const MetricsSettings& s) {
    const std::size_t n = tr.tS.size();
    if (n < 3 || tr.dwPu.size() != n || tr.deltaDeg.size() != n || tr.upssPu.size() != n)
        throw std::invalid_argument("metrics: a trace needs at least 3 samples and equal-length signals");
    RunMetrics m;
    std::vector<double> times = s.disturbanceTimesS;
    if (times.empty()) times.push_back(tr.tS.front());
    for (std::size_t i = 0; i < times.size(); ++i) {
        const std::size_t from = indexAt(tr.tS, times[i]);
        const std::size_t to = i + 1 < times.size() ? indexAt(tr.tS, times[i + 1]) : n;
        SettlingTimes st;
        st.afterS = times[i];
        for (std::size_t k = from; k < to; ++k) st.peakAbsDwPu = std::max(st.peakAbsDwPu, std::abs(tr.dwPu[k]));
        st.settle2S = settlingTime(tr.tS, tr.dwPu, from, to, 0.02);
        st.settle5S = settlingTime(tr.tS, tr.dwPu, from, to, 0.05);
        m.settling.push_back(st);
    }
    m.afterLast = m.settling.back();

    std::size_t kPeak = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (std::abs(tr.dwPu[k]) > m.peakAbsDwPu) {
            m.peakAbsDwPu = std::abs(tr.dwPu[k]);
            kPeak = k;
        }
    m.tPeakS = tr.tS[kPeak];

    // First swing: the first local maximum of delta after the first disturbance.
    const std::size_t k0 = indexAt(tr.tS, times.front());
    m.firstSwingDeltaMaxDeg = tr.deltaDeg[std::min(k0, n - 1)];
    for (std::size_t k = std::max<std::size_t>(k0, 1); k + 1 < n; ++k) {
        m.firstSwingDeltaMaxDeg = std::max(m.firstSwingDeltaMaxDeg, tr.deltaDeg[k]);
        if (tr.deltaDeg[k] >= tr.deltaDeg[k - 1] && tr.deltaDeg[k] > tr.deltaDeg[k + 1] && k > k0) break;
    }

    // Overshoot: after the first peak of dw since the first disturbance.
    std::size_t kFirst = k0;
    for (std::size_t k = std::max<std::size_t>(k0, 1); k + 1 < n; ++k)
        if (std::abs(tr.dwPu[k]) >= std::abs(tr.dwPu[k - 1]) && std::abs(tr.dwPu[k]) > std::abs(tr.dwPu[k + 1])) {
            kFirst = k;
            break;
        }
    // The next swing of the opposite sign: its extremum until dw crosses back.
    const double p1 = tr.dwPu[std::min(kFirst, n - 1)];
    const double sign = p1 < 0.0 ? -1.0 : 1.0;
    double opposite = 0.0;
    bool crossed = false;
    for (std::size_t k = kFirst; k < n; ++k) {
        const double v = -sign * tr.dwPu[k];
        if (v > 0.0) crossed = true;
        else if (crossed) break;  // back to the first peak's sign: the opposite swing is over
        opposite = std::max(opposite, v);
    }
    m.overshootPercent = p1 != 0.0 ? 100.0 * opposite / std::abs(p1) : 0.0;

    // Integrals (rectangle rule on the sample grid: the exchange step is uniform).
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double dt = tr.tS[k + 1] - tr.tS[k];
        const double u = tr.upssPu[k];
        m.controlEffort += u * u * dt;
        m.maxAbsUpssPu = std::max(m.maxAbsUpssPu, std::abs(u));
        if (s.upssLimitPu > 0.0 && std::abs(u) >= s.upssLimitPu * (1.0 - 1e-9)) m.timeAtLimitS += dt;
        if (tr.tS[k] < s.windowStartS) continue;
        const double e = tr.dwPu[k];
        m.ise += e * e * dt;
        m.iae += std::abs(e) * dt;
        m.itae += (tr.tS[k] - s.windowStartS) * std::abs(e) * dt;
    }
    m.maxAbsUpssPu = std::max(m.maxAbsUpssPu, std::abs(tr.upssPu.back()));

    // Dominant mode after the last disturbance, sampled at >= 20 ms.
    const double tFit = times.back() + 0.5;
    const std::size_t kFit = indexAt(tr.tS, tFit);
    if (kFit + 50 < n) {
        const double h = tr.tS[1] - tr.tS[0];
        const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(0.02 / h)));
        std::vector<double> y;
        for (std::size_t k = kFit; k < n; k += stride) y.push_back(tr.dwPu[k]);
        if (y.size() > 30) {
            const auto fit = analysis::matrixPencil(y, h * static_cast<double>(stride), 8);
            if (const auto* mode = analysis::dominantOscillatoryMode(fit)) {
                m.modeFound = true;
                m.modeFrequencyHz = mode->frequencyHz;
                m.modeDampingRatio = mode->dampingRatio;
                m.modeFitError = fit.relativeError;
            }
        }
    }
    return m;
}

MetricsSettings metricsSettingsFor(const config::Scenario& sc, double upssLimitPu) {
    MetricsSettings ms;
    for (const auto& e : sc.events)
        if (e.type != plant::Event::Type::ClearFault &&
            (ms.disturbanceTimesS.empty() || e.tS > ms.disturbanceTimesS.back() + 1e-9))
            ms.disturbanceTimesS.push_back(e.tS);
    ms.windowStartS = ms.disturbanceTimesS.empty() ? 0.0 : ms.disturbanceTimesS.front();
    ms.upssLimitPu = upssLimitPu;
    return ms;
}

}  // namespace stabnet::orchestrator
