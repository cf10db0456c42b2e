// Min-max normalisation of one signal to [-1, 1] (the reference toolbox's
// mapminmax): xn = 2 (x - min) / (max - min) - 1. Every delayed copy of a
// signal shares its signal's mapping.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace stabnet::stabilizers::ann {

struct MinMax {
    double min = -1.0;
    double max = 1.0;

    static MinMax of(const double* x, std::size_t n, const std::string& what) {
        if (n == 0) throw std::invalid_argument(what + ": no samples to normalise");
        MinMax m{x[0], x[0]};
        for (std::size_t i = 1; i < n; ++i) {
            m.min = std::min(m.min, x[i]);
            m.max = std::max(m.max, x[i]);
        }
        if (!(m.max > m.min)) throw std::invalid_argument(what + " is constant (" + std::to_string(m.min) + "): nothing to learn from");
        return m;
    }
    void validate(const std::string& what) const {
        if (!std::isfinite(min) || !std::isfinite(max) || !(max > min))
            throw std::invalid_argument(what + ": needs finite min < max");
    }
    double halfRange() const { return 0.5 * (max - min); }
    double normalise(double x) const { return (x - min) / halfRange() - 1.0; }
    double denormalise(double xn) const { return (xn + 1.0) * halfRange() + min; }
    // Outside [min - margin*range, max + margin*range]?
    bool outside(double x, double marginFraction) const {
        const double m = marginFraction * (max - min);
        return x < min - m || x > max + m;
    }
};

}  // namespace stabnet::stabilizers::ann
