#include "plant/network/network.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace stabnet::plant {

void NetworkParams::validate() const {
    requireNonNegative("transformer.R", rTransformer);
    requirePositive("transformer.X", xTransformer);
    if (circuits.empty()) throw ParamError("circuits", "at least one circuit is needed");
    bool any = false;
    for (std::size_t i = 0; i < circuits.size(); ++i) {
        const auto& c = circuits[i];
        const std::string f = "circuits[" + std::to_string(i) + "]";
        if (!(c.r >= 0.0)) throw ParamError(f + ".R", "must be >= 0, got " + fmtValue(c.r));
        if (!(c.x > 0.0)) throw ParamError(f + ".X", "must be > 0, got " + fmtValue(c.x));
        if (!(c.b >= 0.0)) throw ParamError(f + ".B", "must be >= 0, got " + fmtValue(c.b));
        any = any || c.inService;
    }
    if (!any) throw ParamError("circuits", "no circuit is in service: the machine has no path to the infinite bus");
    if (!(loadP >= 0.0)) throw ParamError("load.P", "must be >= 0, got " + fmtValue(loadP));
    if (!std::isfinite(loadQ)) throw ParamError("load.Q", "must be finite");
}

std::string FaultLocation::describe() const {
    switch (kind) {
        case Kind::TerminalBus: return "terminal bus";
        case Kind::HighVoltageBus: return "HV bus";
        case Kind::Circuit:
            return "circuit " + std::to_string(circuit + 1) + " at " + fmtValue(position * 100.0) + " % from the HV bus";
    }
    return "?";
}

Network::Network(NetworkParams p) : params_(std::move(p)) { params_.validate(); }

void Network::setLoadFromOperatingPoint(double vHv) {
    yLoadBase_ = Complex(params_.loadP, -params_.loadQ) / (vHv * vHv);
    yLoad_ = yLoadBase_;
}

void Network::scaleLoad(double factorP, double factorQ) {
    yLoad_ = Complex(yLoadBase_.real() * factorP, yLoadBase_.imag() * factorQ);
}

void Network::applyFault(const Fault& f) {
    if (f.location.kind == FaultLocation::Kind::Circuit) {
        if (f.location.circuit < 0 || f.location.circuit >= static_cast<int>(params_.circuits.size()))
            throw std::invalid_argument("fault on circuit " + std::to_string(f.location.circuit + 1) +
                                        ", which does not exist");
        if (!(f.location.position > 0.0 && f.location.position < 1.0))
            throw std::invalid_argument("fault position along a circuit must lie strictly between 0 and 1");
    }
    fault_ = f;
}

void Network::clearFault() { fault_.reset(); }

void Network::setCircuitInService(int circuit, bool inService) {
    auto& c = params_.circuits.at(static_cast<std::size_t>(circuit));
    c.inService = inService;
    // A fault on a tripped circuit is isolated with it.
    if (!inService && fault_ && fault_->location.kind == FaultLocation::Kind::Circuit && fault_->location.circuit == circuit)
        fault_.reset();
}

Thevenin Network::thevenin() const {
    bool connected = false;
    for (const auto& c : params_.circuits) connected = connected || c.inService;
    if (!connected) throw std::runtime_error("the network is islanded: no circuit connects the machine to the infinite bus");
    // Nodes: 0 = T, 1 = H, 2 = F (only with a fault along a circuit); source B.
    const bool alongCircuit = fault_ && fault_->location.kind == FaultLocation::Kind::Circuit;
    const int n = alongCircuit ? 3 : 2;
    Eigen::MatrixXcd y = Eigen::MatrixXcd::Zero(n, n);
    Eigen::VectorXcd yToSource = Eigen::VectorXcd::Zero(n);  // admittance from each node to B
    auto branch = [&](int a, int b, Complex z) {              // b = -1 means the source
        const Complex yb = 1.0 / z;
        y(a, a) += yb;
        if (b >= 0) {
            y(b, b) += yb;
            y(a, b) -= yb;
            y(b, a) -= yb;
        } else {
            yToSource(a) += yb;
        }
    };
    branch(0, 1, Complex(params_.rTransformer, params_.xTransformer));
    y(1, 1) += yLoad_;
    for (std::size_t i = 0; i < params_.circuits.size(); ++i) {
        const auto& c = params_.circuits[i];
        if (!c.inService) continue;
        const Complex z(c.r, c.x);
        const Complex halfB(0.0, c.b / 2.0);
        if (alongCircuit && fault_->location.circuit == static_cast<int>(i)) {
            const double a = fault_->location.position;
            branch(1, 2, a * z);
            branch(2, -1, (1.0 - a) * z);
            y(1, 1) += a * halfB;
            y(2, 2) += a * halfB + (1.0 - a) * halfB;  // the far-end half at B does not matter
        } else {
            branch(1, -1, z);
            y(1, 1) += halfB;
        }
    }
    int faultNode = -1;
    if (fault_) {
        faultNode = fault_->location.kind == FaultLocation::Kind::TerminalBus ? 0
                    : fault_->location.kind == FaultLocation::Kind::HighVoltageBus ? 1 : 2;
    }
    const bool bolted = fault_ && std::abs(fault_->impedance) == 0.0;
    if (fault_ && !bolted) y(faultNode, faultNode) += 1.0 / fault_->impedance;

    if (bolted && faultNode == 0) return {Complex(0.0, 0.0), Complex(0.0, 0.0)};

    // A bolted fault grounds its node: drop it from the system (its voltage is zero).
    std::vector<int> keep;
    for (int i = 0; i < n; ++i)
        if (!(bolted && i == faultNode)) keep.push_back(i);
    const int m = static_cast<int>(keep.size());
    Eigen::MatrixXcd yr(m, m);
    Eigen::VectorXcd sr(m);
    for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) yr(a, b) = y(keep[a], keep[b]);
        sr(a) = yToSource(keep[a]);
    }
    // Y V = I_inj + yToSource * Vinf  =>  V_T = Zth It + k Vinf
    Eigen::FullPivLU<Eigen::MatrixXcd> lu(yr);
    if (!lu.isInvertible()) throw std::runtime_error("the network equations are singular");
    Eigen::VectorXcd e0 = Eigen::VectorXcd::Zero(m);
    e0(0) = 1.0;  // node T is always kept (keep[0] == 0)
    const Eigen::VectorXcd zCol = lu.solve(e0);
    const Eigen::VectorXcd kCol = lu.solve(sr);
    return {kCol(0), zCol(0)};
}

Complex Network::hvVoltage(Complex vt, Complex it) const {
    return vt - Complex(params_.rTransformer, params_.xTransformer) * it;
}

}  // namespace stabnet::plant
