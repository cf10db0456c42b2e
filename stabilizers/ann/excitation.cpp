#include "stabilizers/ann/excitation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stabilizers/ann/dense_network.h"  // SeededUniform

namespace stabnet::stabilizers::ann {

namespace {
void checkLevels(double lo, double hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
        throw std::invalid_argument("excitation levels: need finite min < max, got [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "]");
}
}  // namespace

Excitation multisine(std::size_t n, double h, const MultisineSpec& s) {
    if (n < 4) throw std::invalid_argument("multisine: at least 4 samples");
    if (!(h > 0.0)) throw std::invalid_argument("multisine: sample time must be > 0");
    if (!(s.bandLow >= 0.0 && s.bandHigh > s.bandLow && s.bandHigh <= 1.0))
        throw std::invalid_argument("multisine band: need 0 <= low < high <= 1 (fractions of the Nyquist frequency)");
    if (s.sinusoids < 1) throw std::invalid_argument("multisine sinusoids: must be >= 1");
    if (s.trials < 1) throw std::invalid_argument("multisine trials: must be >= 1");
    if (s.gridSkip < 1) throw std::invalid_argument("multisine grid_skip: must be >= 1");
    checkLevels(s.levelMinPu, s.levelMaxPu);

    // Grid lines j with normalised angular frequency 2 pi j / n inside the band (band * pi).
    std::vector<double> grid;
    for (std::size_t j = 1; j <= n / 2; j += static_cast<std::size_t>(s.gridSkip)) {
        const double fraction = 2.0 * static_cast<double>(j) / static_cast<double>(n);  // of Nyquist
        if (fraction >= s.bandLow && fraction <= s.bandHigh) grid.push_back(static_cast<double>(j));
    }
    if (grid.empty())
        throw std::invalid_argument("multisine band: no frequency of the " + std::to_string(n) +
                                    "-sample grid lies in it (record too short for this band)");
    const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(s.sinusoids), grid.size());
    std::vector<double> lines(count);
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t idx = count == 1 ? 0
                                           : static_cast<std::size_t>(std::llround(static_cast<double>(i) *
                                                                                  static_cast<double>(grid.size() - 1) /
                                                                                  static_cast<double>(count - 1)));
        lines[i] = grid[idx];
    }

    SeededUniform rng(s.seed);
    std::vector<double> best, u(n);
    double bestPeak = std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < s.trials; ++trial) {
        std::vector<double> phase(count);
        for (double& p : phase) p = 2.0 * M_PI * rng.next();
        double peak = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            double v = 0.0;
            for (std::size_t i = 0; i < count; ++i)
                v += std::cos(2.0 * M_PI * lines[i] * static_cast<double>(k) / static_cast<double>(n) + phase[i]);
            u[k] = v;
            peak = std::max(peak, std::abs(v));
        }
        if (peak < bestPeak) {
            bestPeak = peak;
            best = u;
        }
    }
    const auto [lo, hi] = std::minmax_element(best.begin(), best.end());
    const double a = *lo, b = *hi;
    Excitation e;
    e.values.resize(n);
    for (std::size_t k = 0; k < n; ++k)
        e.values[k] = s.levelMinPu + (best[k] - a) / (b - a) * (s.levelMaxPu - s.levelMinPu);
    for (double j : lines) e.frequenciesHz.push_back(j / (static_cast<double>(n) * h));
    return e;
}

Excitation prbs(std::size_t n, const PrbsSpec& s) {
    if (n < 2) throw std::invalid_argument("prbs: at least 2 samples");
    if (!(s.bandHigh > 0.0 && s.bandHigh <= 1.0)) throw std::invalid_argument("prbs band: high must be in (0, 1]");
    checkLevels(s.levelMinPu, s.levelMaxPu);
    const std::size_t clock = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(1.0 / s.bandHigh)));
    // Taps (1-based) of maximum-length LFSRs, Xilinx XAPP052, orders 2..20.
    static const std::vector<std::vector<int>> taps = {
        {}, {}, {2, 1}, {3, 2}, {4, 3}, {5, 3}, {6, 5}, {7, 6}, {8, 6, 5, 4}, {9, 5}, {10, 7}, {11, 9},
        {12, 6, 4, 1}, {13, 4, 3, 1}, {14, 5, 3, 1}, {15, 14}, {16, 15, 13, 4}, {17, 14}, {18, 11},
        {19, 6, 2, 1}, {20, 17}};
    int order = s.registerLength;
    if (order == 0) {
        order = 2;
        while (order < 20 && ((std::size_t{1} << order) - 1) * clock < n) ++order;
    }
    if (order < 2 || order > 20) throw std::invalid_argument("prbs register_length: must be 0 (automatic) or 2..20");
    std::uint32_t reg = 1;
    Excitation e;
    e.values.resize(n);
    int bit = 0;
    for (std::size_t k = 0; k < n; ++k) {
        if (k % clock == 0) {
            std::uint32_t fb = 0;
            for (int t : taps[static_cast<std::size_t>(order)]) fb ^= (reg >> (t - 1)) & 1u;
            bit = static_cast<int>((reg >> (order - 1)) & 1u);
            reg = ((reg << 1) | fb) & ((1u << order) - 1u);
        }
        e.values[k] = bit ? s.levelMaxPu : s.levelMinPu;
    }
    return e;
}

Excitation makeExcitation(const ExcitationSignal& signal, std::size_t samples, double h) {
    const double nyquistHz = 0.5 / h;
    if (signal.kind == ExcitationSignal::Kind::Multisine) {
        MultisineSpec spec = signal.multisine;
        spec.bandLow = signal.bandLowHz / nyquistHz;
        spec.bandHigh = signal.bandHighHz / nyquistHz;
        return multisine(samples, h, spec);
    }
    PrbsSpec spec = signal.prbs;
    spec.bandHigh = std::min(1.0, signal.bandHighHz / nyquistHz);
    return prbs(samples, spec);
}

}  // namespace stabnet::stabilizers::ann
