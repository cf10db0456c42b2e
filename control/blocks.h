// Small linear control blocks shared by the plant (exciters, governors, the
// embedded CPSS) and the stabilizers.
//
// Each block is a value type holding only its parameters. State values live
// elsewhere (in the integrator's vector for continuous-time use, in the
// stabilizer for discrete-time use), so the same block describes both. Every
// block documents:
//   - its transfer function and state equation,
//   - its steady-state initial state for a constant input,
//   - what happens when a time constant is zero (the block becomes algebraic
//     and has no state, so it adds no spurious zero eigenvalue).
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

namespace stabnet::control {

// Thrown when a block is built with parameters that make it improper or
// unstable. The message names the parameter and the rule.
class BlockParameterError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

// First-order lag  y = K / (1 + sT) u.
//   dx/dt = (K u - x) / T,  y = x.          Steady state: x = K u.
//   T = 0: y = K u, no state.
struct Lag {
    double gain = 1.0;
    double tS = 0.0;

    Lag() = default;
    Lag(double k, double t, const std::string& name = "lag") : gain(k), tS(t) {
        if (t < 0.0) throw BlockParameterError(name + ": time constant must be >= 0, got " + std::to_string(t));
    }
    bool hasState() const { return tS > 0.0; }
    double derivative(double x, double u) const { return hasState() ? (gain * u - x) / tS : 0.0; }
    double output(double x, double u) const { return hasState() ? x : gain * u; }
    double initialState(double u) const { return gain * u; }
};

// Lead-lag  y = (1 + sT1) / (1 + sT2) u.
//   dx/dt = (u - x) / T2,  y = (T1/T2) u + (1 - T1/T2) x.   Steady state: x = u.
//   T2 = 0 requires T1 = 0 (improper otherwise): y = u, no state.
//   T1 = T2 > 0 is kept as a state (exact pole-zero cancellation) so that the
//   state layout does not depend on the numbers.
struct LeadLag {
    double t1S = 0.0;
    double t2S = 0.0;

    LeadLag() = default;
    LeadLag(double t1, double t2, const std::string& name = "lead-lag") : t1S(t1), t2S(t2) {
        if (t1 < 0.0) throw BlockParameterError(name + ": T1 must be >= 0, got " + std::to_string(t1));
        if (t2 < 0.0) throw BlockParameterError(name + ": T2 must be >= 0, got " + std::to_string(t2));
        if (t2 == 0.0 && t1 != 0.0)
            throw BlockParameterError(name + ": T2 = 0 with T1 = " + std::to_string(t1) +
                                      " is an improper (pure derivative) block; give T2 > 0");
    }
    bool hasState() const { return t2S > 0.0; }
    double derivative(double x, double u) const { return hasState() ? (u - x) / t2S : 0.0; }
    double output(double x, double u) const {
        if (!hasState()) return u;
        const double r = t1S / t2S;
        return r * u + (1.0 - r) * x;
    }
    double initialState(double u) const { return u; }
};

// Washout (high-pass)  y = sT / (1 + sT) u.
//   dx/dt = (u - x) / T,  y = u - x.   Steady state: x = u, y = 0.
//   T must be > 0: a washout with T = 0 would block everything.
struct Washout {
    double tS = 1.0;

    Washout() = default;
    Washout(double t, const std::string& name = "washout") : tS(t) {
        if (!(t > 0.0)) throw BlockParameterError(name + ": time constant must be > 0, got " + std::to_string(t));
    }
    bool hasState() const { return true; }
    double derivative(double x, double u) const { return (u - x) / tS; }
    double output(double x, double u) const { return u - x; }
    double initialState(double u) const { return u; }
};

// Static output limiter  y = clamp(u, min, max).
// Used on algebraic outputs; the caller registers roots at u = min and u = max
// so the integrator stops on each kink instead of stepping across it.
struct Limiter {
    double minValue = -1e300;
    double maxValue = 1e300;

    Limiter() = default;
    Limiter(double lo, double hi, const std::string& name = "limiter") : minValue(lo), maxValue(hi) {
        if (!(lo <= hi))
            throw BlockParameterError(name + ": minimum " + std::to_string(lo) + " exceeds maximum " + std::to_string(hi));
    }
    double apply(double u) const { return std::clamp(u, minValue, maxValue); }
    double rootAtMax(double u) const { return u - maxValue; }
    double rootAtMin(double u) const { return u - minValue; }
    bool within(double u) const { return u >= minValue && u <= maxValue; }
};

// The discrete part of a non-windup (anti-windup) limit on a state x, as in
// IEEE 421.5: `drive` is the sign of what dx/dt would be without the limit.
// The mode only changes where the integrator stopped on a root, so the
// right-hand side is smooth between stops and cannot chatter.
//   Free:     roots at x = max and x = min.
//   At max:   dx/dt = 0, x = max, root at drive = 0 (release when it turns negative).
//   At min:   dx/dt = 0, x = min, root at drive = 0 (release when it turns positive).
struct NonWindupLimit {
    enum class Mode { Free, AtMax, AtMin };

    Limiter limit;

    NonWindupLimit() = default;
    NonWindupLimit(double lo, double hi, const std::string& name) : limit(lo, hi, name) {}

    void roots(double x, double drive, Mode mode, double* g) const {
        if (mode == Mode::Free) {
            g[0] = x - limit.maxValue;
            g[1] = x - limit.minValue;
        } else {
            g[0] = drive;
            g[1] = drive;
        }
    }
    // Decide the mode from the values at a stop. Returns true if the mode
    // changed; x may be snapped onto the limit it entered.
    bool updateMode(double& x, double drive, Mode& mode) const {
        const Mode before = mode;
        if (mode == Mode::Free) {
            if (x >= limit.maxValue && drive >= 0.0) { mode = Mode::AtMax; x = limit.maxValue; }
            else if (x <= limit.minValue && drive <= 0.0) { mode = Mode::AtMin; x = limit.minValue; }
        } else if (mode == Mode::AtMax && drive < 0.0) {
            mode = Mode::Free;
        } else if (mode == Mode::AtMin && drive > 0.0) {
            mode = Mode::Free;
        }
        return mode != before;
    }
    // Throws if a steady-state value lies outside the limits.
    double checkedInitial(double x) const {
        if (!limit.within(x))
            throw BlockParameterError("initial output " + std::to_string(x) + " lies outside the limits [" +
                                      std::to_string(limit.minValue) + ", " + std::to_string(limit.maxValue) + "]");
        return x;
    }
};

// First-order lag with a non-windup limit on its state, as in IEEE 421.5 and
// the TGOV1 valve (a hybrid block, see NonWindupLimit).
//   Free:     dx/dt = (K u - x) / T, roots at x = max and x = min.
//   Limited:  dx/dt = 0, root at the drive K u - x = 0.
//   T = 0: y = clamp(K u), no state.
struct NonWindupLag {
    using Mode = NonWindupLimit::Mode;

    Lag lag;
    NonWindupLimit nonWindup;

    NonWindupLag() = default;
    NonWindupLag(double k, double t, double lo, double hi, const std::string& name = "non-windup lag")
        : lag(k, t, name), nonWindup(lo, hi, name) {}

    bool hasState() const { return lag.hasState(); }
    double derivative(double x, double u, Mode mode) const {
        if (!hasState() || mode != Mode::Free) return 0.0;
        return lag.derivative(x, u);
    }
    double output(double x, double u) const { return hasState() ? x : nonWindup.limit.apply(lag.gain * u); }
    // Two roots: in Free mode x-max and x-min; when limited, the drive K u - x.
    void roots(double x, double u, Mode mode, double* g) const { nonWindup.roots(x, lag.gain * u - x, mode, g); }
    bool updateMode(double& x, double u, Mode& mode) const {
        if (!hasState()) return false;
        return nonWindup.updateMode(x, lag.gain * u - x, mode);
    }
    // Steady-state initial state; throws if the output would sit outside the limits.
    double initialState(double u) const { return nonWindup.checkedInitial(lag.initialState(u)); }
};

// Integrator with a non-windup limit on its state (the IEEEG1 gate
// position): dx/dt = u while free, 0 while held at a limit with u pushing
// into it (see NonWindupLimit). Steady state needs u = 0; any x within the
// limits is one.
struct NonWindupIntegrator {
    using Mode = NonWindupLimit::Mode;

    NonWindupLimit nonWindup;

    NonWindupIntegrator() = default;
    NonWindupIntegrator(double lo, double hi, const std::string& name = "non-windup integrator")
        : nonWindup(lo, hi, name) {}

    double derivative(double u, Mode mode) const { return mode == Mode::Free ? u : 0.0; }
    void roots(double x, double u, Mode mode, double* g) const { nonWindup.roots(x, u, mode, g); }
    bool updateMode(double& x, double u, Mode& mode) const { return nonWindup.updateMode(x, u, mode); }
    double initialState(double x0) const { return nonWindup.checkedInitial(x0); }
};

// Rate (derivative) feedback  y = sK / (1 + sT) u, the stabilizing feedback
// of IEEE 421.5 exciters (KF, TF).
//   dx/dt = (u - x) / T,  y = (K/T) (u - x).   Steady state: x = u, y = 0.
//   K = 0: y = 0, no state. K > 0 needs T > 0 (a pure derivative otherwise).
struct RateFeedback {
    double gain = 0.0;
    double tS = 1.0;

    RateFeedback() = default;
    RateFeedback(double k, double t, const std::string& name = "rate feedback") : gain(k), tS(t) {
        if (k < 0.0) throw BlockParameterError(name + ": gain must be >= 0, got " + std::to_string(k));
        if (k > 0.0 && !(t > 0.0))
            throw BlockParameterError(name + ": time constant must be > 0 when the gain is, got " + std::to_string(t));
    }
    bool hasState() const { return gain > 0.0; }
    double derivative(double x, double u) const { return hasState() ? (u - x) / tS : 0.0; }
    double output(double x, double u) const { return hasState() ? gain / tS * (u - x) : 0.0; }
    double initialState(double u) const { return u; }
};

// Second-order lead-lag  y = (1 + sN1 + s^2 N2) / (1 + sD1 + s^2 D2) u, the
// signal-conditioning filter of PSS1A and IEEEST (IEEE 421.5 A1..A6).
//   D2 > 0, two states z1 = w, z2 = dw/dt of  D2 w'' + D1 w' + w = u:
//     dz1/dt = z2,  dz2/dt = (u - z1 - D1 z2) / D2,
//     y = N2 dz2/dt + N1 z2 + z1.                   Steady state: z1 = u, z2 = 0.
//   D2 = 0, D1 > 0: the first-order LeadLag(N1, D1), one state (needs N2 = 0).
//   D2 = D1 = 0: y = u, no state (needs N1 = N2 = 0).
// A numerator of higher order than the denominator is improper and refused.
struct SecondOrderLeadLag {
    double n1S = 0.0, n2S2 = 0.0;  // numerator: s and s^2 coefficients
    double d1S = 0.0, d2S2 = 0.0;  // denominator: s and s^2 coefficients

    SecondOrderLeadLag() = default;
    SecondOrderLeadLag(double n1, double n2, double d1, double d2, const std::string& name = "2nd-order lead-lag")
        : n1S(n1), n2S2(n2), d1S(d1), d2S2(d2) {
        for (double v : {n1, n2, d1, d2})
            if (!(v >= 0.0)) throw BlockParameterError(name + ": coefficients must be >= 0, got " + std::to_string(v));
        if ((d2 == 0.0 && n2 != 0.0) || (d2 == 0.0 && d1 == 0.0 && n1 != 0.0))
            throw BlockParameterError(name + ": the numerator's order exceeds the denominator's (an improper, "
                                             "differentiating block); give the denominator its s^2 / s term");
    }
    int numStates() const { return d2S2 > 0.0 ? 2 : (d1S > 0.0 ? 1 : 0); }
    void derivatives(const double* z, double u, double* dz) const {
        if (numStates() == 2) {
            dz[0] = z[1];
            dz[1] = (u - z[0] - d1S * z[1]) / d2S2;
        } else if (numStates() == 1) {
            dz[0] = firstOrder().derivative(z[0], u);
        }
    }
    double output(const double* z, double u) const {
        if (numStates() == 2) return n2S2 * (u - z[0] - d1S * z[1]) / d2S2 + n1S * z[1] + z[0];
        if (numStates() == 1) return firstOrder().output(z[0], u);
        return u;
    }
    void initialState(double* z, double u) const {
        if (numStates() >= 1) z[0] = u;
        if (numStates() == 2) z[1] = 0.0;
    }

private:
    LeadLag firstOrder() const { return LeadLag(n1S, d1S); }
};

// Ramp-tracking filter  y = [ (1 + sT8) / (1 + sT9)^M ]^N u  (PSS2B), built of
// the first-order blocks: N times a LeadLag(T8, T9) followed by M - 1 Lag(1, T9).
// Unity steady-state gain; with T8 = M T9 its output follows a ramp with zero
// steady-state error (the first moment of the error cancels).
//   T9 = 0 needs T8 = 0 (improper otherwise): y = u, no state.
// `apply` runs the chain through a pass (control/block_passes.h), so the
// same blocks serve the continuous and the sampled forms.
struct RampTrackingFilter {
    LeadLag lead;
    Lag lag;
    int m = 5, n = 1;

    RampTrackingFilter() = default;
    RampTrackingFilter(double t8, double t9, int mOrder, int nOrder, const std::string& name = "ramp-tracking filter")
        : lead(t8, t9, name + " T8/T9"), lag(1.0, t9, name + " T9"), m(mOrder), n(nOrder) {
        if (m < 1 || n < 1 || m * n > 8)
            throw BlockParameterError(name + ": M and N must be >= 1 with M N <= 8, got M = " + std::to_string(m) +
                                      ", N = " + std::to_string(n));
    }
    template <class Pass>
    double apply(Pass& pass, double u) const {
        double y = u;
        for (int i = 0; i < n; ++i) {
            y = pass(lead, y, "rtf_lead");
            for (int j = 1; j < m; ++j) y = pass(lag, y, "rtf_lag");
        }
        return y;
    }
};

// Discrete-time forms for sampled stabilizers: bilinear (Tustin) discretisation
// at sample time h, which preserves stability and the steady-state gain.
// Each holds its own previous input and state.
class DiscreteLeadLag {
public:
    DiscreteLeadLag(const LeadLag& block, double hS) : block_(block), h_(hS) {}
    void reset(double u0) { uPrev_ = u0; yPrev_ = u0; }
    double step(double u) {
        if (!block_.hasState()) return u;
        // (1 + sT1)/(1 + sT2) with s = 2/h (z-1)/(z+1)
        const double a = 2.0 * block_.t1S / h_, b = 2.0 * block_.t2S / h_;
        const double y = ((1.0 + a) * u + (1.0 - a) * uPrev_ - (1.0 - b) * yPrev_) / (1.0 + b);
        uPrev_ = u;
        yPrev_ = y;
        return y;
    }

private:
    LeadLag block_;
    double h_;
    double uPrev_ = 0.0, yPrev_ = 0.0;
};

class DiscreteWashout {
public:
    DiscreteWashout(const Washout& block, double hS) : block_(block), h_(hS) {}
    void reset(double u0) { uPrev_ = u0; yPrev_ = 0.0; }
    double step(double u) {
        const double y = next(block_, h_, u, uPrev_, yPrev_);
        uPrev_ = u;
        yPrev_ = y;
        return y;
    }
    // The recursion without a state of its own (for callers that carry the
    // state themselves, e.g. through an unrolled loop):
    //   sT/(1 + sT) with s = 2/h (z-1)/(z+1):  y = gain (u - uPrev) + pole yPrev.
    static double next(const Washout& block, double hS, double u, double uPrev, double yPrev) {
        const double a = 2.0 * block.tS / hS;
        return (a * (u - uPrev) - (1.0 - a) * yPrev) / (1.0 + a);
    }
    static double gain(const Washout& block, double hS) {
        const double a = 2.0 * block.tS / hS;
        return a / (1.0 + a);
    }
    static double pole(const Washout& block, double hS) {
        const double a = 2.0 * block.tS / hS;
        return -(1.0 - a) / (1.0 + a);
    }

private:
    Washout block_;
    double h_;
    double uPrev_ = 0.0, yPrev_ = 0.0;
};

// A block's transfer function (b0 + b1 s + b2 s^2) / (a0 + a1 s + a2 s^2):
// the common description the sampled forms are made from.
struct Rational2 {
    double b[3];
    double a[3];
};
inline Rational2 rational(const Lag& l) { return {{l.gain, 0.0, 0.0}, {1.0, l.tS, 0.0}}; }
inline Rational2 rational(const LeadLag& l) { return {{1.0, l.t1S, 0.0}, {1.0, l.t2S, 0.0}}; }
inline Rational2 rational(const Washout& w) { return {{0.0, w.tS, 0.0}, {1.0, w.tS, 0.0}}; }
inline Rational2 rational(const SecondOrderLeadLag& f) { return {{1.0, f.n1S, f.n2S2}, {1.0, f.d1S, f.d2S2}}; }

// A block discretised by the bilinear (Tustin) transform at sample time h,
// of the block's own order (0, 1 or 2: a first-order block written as a
// second-order one would gain a cancelled pole at z = -1), in transposed
// direct form II:
//   y = B0 u + s1,   s1 <- B1 u - A1 y + s2,   s2 <- B2 u - A2 y.
// s1, s2 are a minimal state, so probing step() gives the section's exact
// state-space model. rest(u) puts it at the steady state for a constant u.
class DiscreteSection {
public:
    DiscreteSection(const Rational2& g, double hS) {
        if (!(hS > 0.0)) throw BlockParameterError("sample time must be > 0, got " + std::to_string(hS));
        order_ = g.a[2] > 0.0 ? 2 : (g.a[1] > 0.0 ? 1 : 0);
        dcGain_ = g.b[0] / g.a[0];
        const double c = 2.0 / hS, c2 = c * c;
        double bz[3] = {g.b[0], 0.0, 0.0}, az[3] = {g.a[0], 0.0, 0.0};
        if (order_ == 1) {
            bz[0] = g.b[0] + g.b[1] * c;
            bz[1] = g.b[0] - g.b[1] * c;
            az[0] = g.a[0] + g.a[1] * c;
            az[1] = g.a[0] - g.a[1] * c;
        } else if (order_ == 2) {
            bz[0] = g.b[0] + g.b[1] * c + g.b[2] * c2;
            bz[1] = 2.0 * (g.b[0] - g.b[2] * c2);
            bz[2] = g.b[0] - g.b[1] * c + g.b[2] * c2;
            az[0] = g.a[0] + g.a[1] * c + g.a[2] * c2;
            az[1] = 2.0 * (g.a[0] - g.a[2] * c2);
            az[2] = g.a[0] - g.a[1] * c + g.a[2] * c2;
        }
        for (int i = 0; i < 3; ++i) {
            b_[i] = bz[i] / az[0];
            a_[i] = az[i] / az[0];
        }
    }
    int order() const { return order_; }
    double step(double u) {
        const double y = b_[0] * u + s_[0];
        if (order_ >= 1) s_[0] = b_[1] * u - a_[1] * y + s_[1];
        if (order_ == 2) s_[1] = b_[2] * u - a_[2] * y;
        return y;
    }
    void rest(double u) {
        const double y = dcGain_ * u;
        s_[1] = order_ == 2 ? b_[2] * u - a_[2] * y : 0.0;
        s_[0] = order_ >= 1 ? y - b_[0] * u : 0.0;
    }
    double* state() { return s_; }

private:
    int order_ = 0;
    double dcGain_ = 1.0;
    double b_[3] = {1.0, 0.0, 0.0}, a_[3] = {1.0, 0.0, 0.0};
    double s_[2] = {0.0, 0.0};
};

}  // namespace stabnet::control
