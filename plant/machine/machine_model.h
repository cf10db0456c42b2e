// Interface of every synchronous machine model.
//
// Conventions (all models): per unit on machine base, stator transients
// neglected, speed taken as 1 pu in the stator voltage equations. State 0 is
// the rotor angle delta (rad, angle of the q axis ahead of the infinite-bus
// voltage), state 1 the speed deviation dw (pu). Network phasors rotate into
// the machine's dq frame by (vd + j vq) = V * exp(-j(delta - pi/2)).
// Mechanical torque equals mechanical power in pu (Kundur ch. 12).
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "common/param_error.h"

namespace stabnet::plant {

using Complex = std::complex<double>;

// The rest of the network as seen from the machine terminals, Vt = Vth + Zth*It
// (It leaving the machine), expressed in the machine's dq frame.
struct TheveninDq {
    double vd = 0.0, vq = 0.0;  // Vth components, pu
    double r = 0.0, x = 0.0;    // Zth, pu
};

struct StatorSolution {
    double id = 0.0, iq = 0.0;  // stator current, pu (leaving the machine)
    double vd = 0.0, vq = 0.0;  // terminal voltage, pu
};

// Rotor-speed and inertia data common to every model.
struct MechanicalParams {
    double hS = 3.5;        // H, inertia constant, s (MW s / MVA)
    double kdPu = 0.0;      // KD, damping torque, pu torque / pu speed
    double omega0 = 376.99111843077515;  // rated angular frequency, rad/s

    void validate() const {
        requirePositive("H", hS);
        requireNonNegative("KD", kdPu);
        requirePositive("f", omega0);
    }
};

struct MachineEquilibrium {
    std::vector<double> states;
    double efdPu = 0.0;  // field voltage that holds the point (Xad-ifd base)
    double tmPu = 0.0;   // mechanical torque (= power) that holds the point
};

class MachineModel {
public:
    static constexpr int kDelta = 0;
    static constexpr int kSpeed = 1;

    explicit MachineModel(MechanicalParams mech) : mech_(mech) { mech_.validate(); }
    virtual ~MachineModel() = default;

    virtual std::string modelName() const = 0;          // GENCLS, GENROU, ...
    virtual std::vector<std::string> stateNames() const = 0;
    std::size_t numStates() const { return stateNames().size(); }
    virtual double armatureResistance() const = 0;

    // Stator algebraic equations together with the network's Thevenin equivalent.
    virtual StatorSolution solveStator(const double* x, const TheveninDq& th) const;
    // Derivatives of all states (the swing equation included).
    virtual void derivatives(const double* x, const StatorSolution& s, double efdPu, double tmPu,
                             double* dxdt) const = 0;
    // Field current in Xad-ifd units (1 pu gives 1 pu open-circuit voltage on the air-gap line).
    virtual double fieldCurrent(const double* x, const StatorSolution& s) const = 0;

    // Roots the integrator must stop on (for example a saturation breakpoint).
    virtual std::size_t numRoots() const { return 0; }
    virtual void roots(const double* /*x*/, const StatorSolution& /*s*/, double* /*g*/) const {}

    // Electrical (air-gap) torque from a stator solution.
    double airGapTorque(const StatorSolution& s) const {
        return s.vd * s.id + s.vq * s.iq + armatureResistance() * (s.id * s.id + s.iq * s.iq);
    }

    // Equilibrium that delivers current it at terminal voltage vt (network
    // phasors, infinite bus on the real axis). A model-specific guess is
    // polished by Newton's method on the model's own equations; throws
    // std::runtime_error if it does not converge. Non-const because a model
    // may fix internal constants here (the classical model's EMF).
    virtual MachineEquilibrium initialise(Complex vt, Complex it);

    const MechanicalParams& mechanical() const { return mech_; }

protected:
    // Voltage behind reactances, vd = ed - Ra id + xq iq, vq = eq - Ra iq - xd id.
    struct BehindReactance {
        double ed, eq, xd, xq;
    };
    // Models whose stator is a constant-reactance voltage source implement
    // this and inherit solveStator(); others override solveStator().
    virtual BehindReactance behindReactance(const double* x) const;
    static StatorSolution solveBehindReactance(const BehindReactance& e, double ra, const TheveninDq& th);

    // Model-specific first guess for the equilibrium (delta from the q-axis EMF).
    virtual MachineEquilibrium initialGuess(Complex vt, Complex it) const = 0;
    // The Newton polish behind initialise().
    MachineEquilibrium polishEquilibrium(MachineEquilibrium guess, Complex vt, Complex it) const;

    void swing(const StatorSolution& s, const double* x, double tmPu, double* dxdt) const {
        const double te = airGapTorque(s);
        dxdt[kDelta] = mech_.omega0 * x[kSpeed];
        dxdt[kSpeed] = (tmPu - te - mech_.kdPu * x[kSpeed]) / (2.0 * mech_.hS);
    }

    // Angle of E = vt + (Ra + j xq) it, the q axis at steady state.
    static double qAxisAngle(Complex vt, Complex it, double ra, double xq) {
        return std::arg(vt + Complex(ra, xq) * it);
    }

    MechanicalParams mech_;
};

// Network phasor -> machine dq frame and back.
inline Complex toDq(Complex network, double delta) {
    return network * std::polar(1.0, -(delta - 1.5707963267948966));
}
inline Complex fromDq(Complex dq, double delta) { return dq * std::polar(1.0, delta - 1.5707963267948966); }

TheveninDq theveninInDq(Complex vth, Complex zth, double delta);

}  // namespace stabnet::plant
