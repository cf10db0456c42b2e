// The SMIB network: generator terminal bus T, step-up transformer to the HV
// bus H, a local constant-impedance load at H, parallel transmission circuits
// (pi sections) from H to the infinite bus B, and an optional three-phase
// fault at T, at H, or at a point F along one circuit.
//
// The network is linear, so it is reduced once per topology to a Thevenin
// equivalent seen from T:  Vt = k * Vinf + Zth * It  (It leaving the machine).
// The plant re-reduces only when an event changes the topology; a right-hand
// side evaluation then costs one complex multiply and a rotation.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "common/param_error.h"

namespace stabnet::plant {

using Complex = std::complex<double>;

struct CircuitParams {
    double r = 0.0;  // series resistance, pu
    double x = 0.5;  // series reactance, pu
    double b = 0.0;  // total shunt susceptance (B/2 at each end), pu
    bool inService = true;
};

struct NetworkParams {
    double rTransformer = 0.0;   // pu
    double xTransformer = 0.15;  // pu
    std::vector<CircuitParams> circuits;
    double loadP = 0.0;  // local load at the HV bus at the operating point, pu
    double loadQ = 0.0;  // pu (positive = inductive)

    void validate() const;
};

struct FaultLocation {
    enum class Kind { TerminalBus, HighVoltageBus, Circuit };
    Kind kind = Kind::HighVoltageBus;
    int circuit = 0;        // 0-based index, Kind::Circuit only
    double position = 0.5;  // fraction of the circuit's length from H, in (0, 1)

    std::string describe() const;
};

struct Fault {
    FaultLocation location;
    Complex impedance{0.0, 0.0};  // pu; zero for a bolted fault
};

struct Thevenin {
    Complex k;    // Vth = k * Vinf
    Complex zth;  // pu
};

class Network {
public:
    explicit Network(NetworkParams p);

    // Constant-impedance load sized so that it draws (P, Q) at the bus voltage
    // magnitude vHv; scaled later by load steps.
    void setLoadFromOperatingPoint(double vHv);
    void scaleLoad(double factorP, double factorQ);
    void applyFault(const Fault& f);
    void clearFault();
    void setCircuitInService(int circuit, bool inService);

    bool faulted() const { return fault_.has_value(); }
    const std::optional<Fault>& fault() const { return fault_; }
    bool circuitInService(int circuit) const { return params_.circuits.at(static_cast<std::size_t>(circuit)).inService; }
    std::size_t numCircuits() const { return params_.circuits.size(); }
    Complex loadAdmittance() const { return yLoad_; }

    // Thevenin equivalent of the present topology. Throws std::runtime_error
    // when the terminal bus has no path to the infinite bus.
    Thevenin thevenin() const;
    // HV bus voltage from terminal conditions (no fault on the transformer).
    Complex hvVoltage(Complex vt, Complex it) const;

private:
    NetworkParams params_;
    std::optional<Fault> fault_;
    Complex yLoadBase_{0.0, 0.0};
    Complex yLoad_{0.0, 0.0};
};

}  // namespace stabnet::plant
