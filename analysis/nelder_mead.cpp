#include "analysis/nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace stabnet::analysis {

NelderMeadResult minimiseNelderMead(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                                    const Eigen::VectorXd& step, const Eigen::VectorXd& lower,
                                    const Eigen::VectorXd& upper, const NelderMeadSettings& s) {
    const Eigen::Index n = x0.size();
    if (n < 1 || step.size() != n || lower.size() != n || upper.size() != n)
        throw std::invalid_argument("Nelder-Mead: x0, step, lower and upper must have the same size >= 1");
    if (s.maxEvaluations < 1) throw std::invalid_argument("Nelder-Mead: maxEvaluations must be >= 1");
    for (Eigen::Index i = 0; i < n; ++i) {
        if (!(lower[i] < upper[i])) throw std::invalid_argument("Nelder-Mead: lower must be < upper in coordinate " + std::to_string(i));
        if (!(x0[i] >= lower[i] && x0[i] <= upper[i]))
            throw std::invalid_argument("Nelder-Mead: x0 is outside the box in coordinate " + std::to_string(i));
        if (!(step[i] > 0.0)) throw std::invalid_argument("Nelder-Mead: step must be > 0 in coordinate " + std::to_string(i));
    }
    NelderMeadResult best;
    best.f = std::numeric_limits<double>::infinity();
    best.x = x0;
    auto clamp = [&](Eigen::VectorXd x) {
        for (Eigen::Index i = 0; i < n; ++i) x[i] = std::clamp(x[i], lower[i], upper[i]);
        return x;
    };
    // Evaluates unless the budget is spent (then +inf: never accepted).
    auto eval = [&](const Eigen::VectorXd& x) {
        if (best.evaluations >= s.maxEvaluations) return std::numeric_limits<double>::infinity();
        ++best.evaluations;
        double v = f(x);
        if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
        if (v < best.f) {
            best.f = v;
            best.x = x;
        }
        return v;
    };
    std::vector<Eigen::VectorXd> p(static_cast<std::size_t>(n + 1));
    std::vector<double> fv(p.size());
    p[0] = x0;
    fv[0] = eval(p[0]);
    for (Eigen::Index i = 0; i < n; ++i) {
        Eigen::VectorXd x = x0;
        x[i] = x0[i] + step[i] <= upper[i] ? x0[i] + step[i] : x0[i] - step[i];
        p[static_cast<std::size_t>(i + 1)] = clamp(x);
        fv[static_cast<std::size_t>(i + 1)] = eval(p[static_cast<std::size_t>(i + 1)]);
    }
    std::vector<std::size_t> order(p.size());
    while (best.evaluations < s.maxEvaluations) {
        std::iota(order.begin(), order.end(), std::size_t{0});
        // Stable: ties keep the earlier vertex first, so the run is deterministic.
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fv[a] < fv[b]; });
        const std::size_t lo = order.front(), hi = order.back(), second = order[order.size() - 2];
        double spread = 0.0;
        for (const auto& q : p) spread = std::max(spread, (q - p[lo]).cwiseAbs().maxCoeff());
        if (std::isfinite(fv[hi]) && fv[hi] - fv[lo] <= s.fTolerance && spread <= s.xTolerance) {
            best.converged = true;
            break;
        }
        Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
        for (std::size_t i = 0; i < p.size(); ++i)
            if (i != hi) centroid += p[i];
        centroid /= static_cast<double>(n);
        const Eigen::VectorXd xr = clamp(centroid + (centroid - p[hi]));
        const double fr = eval(xr);
        if (fr < fv[lo]) {
            const Eigen::VectorXd xe = clamp(centroid + 2.0 * (centroid - p[hi]));
            const double fe = eval(xe);
            if (fe < fr) p[hi] = xe, fv[hi] = fe;
            else p[hi] = xr, fv[hi] = fr;
            continue;
        }
        if (fr < fv[second]) {
            p[hi] = xr, fv[hi] = fr;
            continue;
        }
        // Contraction: outside when the reflection beat the worst, else inside.
        const bool outside = fr < fv[hi];
        const Eigen::VectorXd xc = clamp(outside ? centroid + 0.5 * (xr - centroid) : centroid + 0.5 * (p[hi] - centroid));
        const double fc = eval(xc);
        if (fc < (outside ? fr : fv[hi])) {
            p[hi] = xc, fv[hi] = fc;
            continue;
        }
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (i == lo) continue;
            p[i] = clamp(p[lo] + 0.5 * (p[i] - p[lo]));
            fv[i] = eval(p[i]);
        }
    }
    return best;
}

}  // namespace stabnet::analysis
