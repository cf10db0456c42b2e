#include "plant/sampled_modal.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "plant/machine/machine_model.h"

namespace stabnet::plant {

LinearPlant linearisePlant(SmibPlant& plant) {
    LinearPlant lp;
    lp.stateNames = plant.stateNames();
    const std::vector<double>& x0 = plant.initialState();
    const double upssBefore = plant.externalUpss();
    plant.setExternalUpss(0.0);
    lp.a = stateJacobian(plant, x0, lp.stateNames);

    const auto n = static_cast<Eigen::Index>(x0.size());
    std::vector<double> x = x0, fp(x0.size()), fm(x0.size());
    const double du = 1e-6;  // UPSS is a small signal around 0 pu
    plant.setExternalUpss(du);
    plant.rhs(0.0, x.data(), fp.data());
    plant.setExternalUpss(-du);
    plant.rhs(0.0, x.data(), fm.data());
    plant.setExternalUpss(upssBefore);
    lp.b.resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
        lp.b(i) = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2.0 * du);
    if (!lp.b.allFinite()) throw std::runtime_error("input vector: a derivative with respect to UPSS is not finite");

    // The stabilizer's input: the speed deviation, a state of every machine model.
    lp.speedState = MachineModel::kSpeed;
    lp.c = Eigen::RowVectorXd::Zero(n);
    lp.c(lp.speedState) = 1.0;

    // The electrical power's row, by central differences of the plant's
    // outputs at x0 (a relative step, as stateJacobian's).
    lp.cPower.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double h = 1e-7 * std::max(1.0, std::abs(x0[k]));
        x = x0;
        x[k] = x0[k] + h;
        const double up = plant.outputs(0.0, x.data()).pePu;
        x[k] = x0[k] - h;
        const double down = plant.outputs(0.0, x.data()).pePu;
        lp.cPower(i) = (up - down) / (2.0 * h);
    }
    x = x0;
    if (!lp.cPower.allFinite()) throw std::runtime_error("output row: a derivative of the electrical power is not finite");
    // Pe must not depend on UPSS at a fixed state (the loop's D would be
    // algebraic): checked, not assumed.
    plant.setExternalUpss(du);
    const double peUp = plant.outputs(0.0, x.data()).pePu;
    plant.setExternalUpss(-du);
    const double peDown = plant.outputs(0.0, x.data()).pePu;
    plant.setExternalUpss(upssBefore);
    if (std::abs(peUp - peDown) / (2.0 * du) > 1e-6)
        throw std::runtime_error("output row: the electrical power depends on UPSS directly (dPe/dUPSS = " +
                                 std::to_string((peUp - peDown) / (2.0 * du)) + " at a fixed state); a power-input loop is not modelled so");
    return lp;
}

ZohPlant discretiseZoh(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double hS) {
    if (!(hS > 0.0) || !std::isfinite(hS))
        throw std::invalid_argument("sample time must be finite and > 0 s, got " + std::to_string(hS));
    const Eigen::Index n = a.rows();
    if (a.cols() != n || b.size() != n) throw std::invalid_argument("discretiseZoh: A must be square and B match it");
    if (!a.allFinite() || !b.allFinite()) throw std::invalid_argument("discretiseZoh: A or B has an entry that is not finite");
    // exp([[A, B], [0, 0]] h) = [[exp(A h), int_0^h exp(A s) ds B], [0, 1]]:
    // no inverse of A (which may be singular), one scaling-and-squaring Pade.
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
    m.topLeftCorner(n, n) = a * hS;
    m.topRightCorner(n, 1) = b * hS;
    const Eigen::MatrixXd e = m.exp();
    ZohPlant z;
    z.ad = e.topLeftCorner(n, n);
    z.bd = e.topRightCorner(n, 1);
    if (!z.ad.allFinite() || !z.bd.allFinite()) throw std::runtime_error("discretiseZoh: the matrix exponential is not finite");
    return z;
}

SampledModalResult analyseSampledModes(const LinearPlant& plant, const control::DiscreteStateSpace& controller,
                                       double hS, unsigned computationDelaySteps) {
    const Eigen::Index n = plant.a.rows();
    if (plant.c.size() != n || static_cast<Eigen::Index>(plant.stateNames.size()) != n)
        throw std::invalid_argument("analyseSampledModes: the plant's output row or state names do not match A");
    if (!plant.c.allFinite()) throw std::invalid_argument("analyseSampledModes: the plant's output row is not finite");
    controller.validate("analyseSampledModes: the stabilizer");
    if (controller.hasPowerInput() && plant.cPower.size() != n)
        throw std::invalid_argument("analyseSampledModes: the stabilizer takes the electrical power and the plant has no power "
                                    "output row");
    if (computationDelaySteps > 1000)
        throw std::invalid_argument("analyseSampledModes: computation delay of " + std::to_string(computationDelaySteps) +
                                    " steps is beyond 1000");

    // A stabilizer with a sample time of its own holds its output over it:
    // the loop is then sampled at that time (the plant's ZOH over it).
    if (controller.sampleTimeS > 0.0 && std::abs(controller.sampleTimeS - hS) > 1e-9 * hS) {
        if (computationDelaySteps > 0)
            throw std::invalid_argument("analyseSampledModes: a computation delay with a stabilizer sample time (" +
                                        std::to_string(controller.sampleTimeS) + " s) other than the exchange step (" +
                                        std::to_string(hS) + " s) is not modelled");
        hS = controller.sampleTimeS;
    }
    SampledModalResult r;
    r.sampleTimeS = hS;
    r.computationDelaySteps = computationDelaySteps;
    r.plant = discretiseZoh(plant.a, plant.b, hS);
    const Eigen::Index m = controller.numStates(), d = computationDelaySteps, N = n + m + d;
    r.plantStates = static_cast<std::size_t>(n);
    r.controllerStates = static_cast<std::size_t>(m);
    r.speedState = plant.speedState;

    // u(k) = Cc xc(k) + Dc c x(k);  xc(k+1) = Ac xc(k) + Bc c x(k);
    // d = 0: x(k+1) = Ad x(k) + Bd u(k);
    // d > 0: x(k+1) = Ad x(k) + Bd q_d(k), q_1(k+1) = u(k), q_i(k+1) = q_{i-1}(k).
    Eigen::MatrixXd& f = r.closedLoop;
    f = Eigen::MatrixXd::Zero(N, N);
    // The controller's inputs from the plant's state: dw = c x and, with a
    // power input, dPe = cPower x.
    Eigen::RowVectorXd uFromX = controller.d * plant.c;  // u's row over x
    Eigen::MatrixXd xcFromX = controller.b * plant.c;
    if (controller.hasPowerInput()) {
        uFromX += controller.dPower * plant.cPower;
        xcFromX += controller.bPower * plant.cPower;
    }
    f.topLeftCorner(n, n) = r.plant.ad;
    f.block(n, 0, m, n) = xcFromX;
    f.block(n, n, m, m) = controller.a;
    if (d == 0) {
        f.topLeftCorner(n, n) += r.plant.bd * uFromX;
        f.block(0, n, n, m) = r.plant.bd * controller.c;
    } else {
        const Eigen::Index q1 = n + m;
        f.block(0, q1 + d - 1, n, 1) = r.plant.bd;
        f.block(q1, 0, 1, n) = uFromX;
        f.block(q1, n, 1, m) = controller.c;
        for (Eigen::Index i = 1; i < d; ++i) f(q1 + i, q1 + i - 1) = 1.0;
    }
    r.stateNames = plant.stateNames;
    r.stateNames.insert(r.stateNames.end(), controller.stateNames.begin(), controller.stateNames.end());
    for (Eigen::Index i = 1; i <= d; ++i) r.stateNames.push_back("u(k-" + std::to_string(i) + ")");

    Eigen::EigenSolver<Eigen::MatrixXd> es(f);
    if (es.info() != Eigen::Success) throw std::runtime_error("analyseSampledModes: the eigensolver did not converge");
    r.eigenvaluesZ = es.eigenvalues();
    const Eigen::MatrixXcd v = es.eigenvectors();
    const Eigen::MatrixXcd w = v.inverse();
    for (Eigen::Index k = 0; k < N; ++k) {
        const std::complex<double> z = r.eigenvaluesZ(k);
        if (z.imag() < 0.0) continue;  // each conjugate pair once
        SampledMode mode;
        mode.z = z;
        if (std::abs(z) == 0.0) {
            mode.deadbeat = true;
            mode.eigenvalue = {-std::numeric_limits<double>::infinity(), 0.0};
            mode.frequencyHz = 0.0;
            mode.dampingRatio = 1.0;
        } else {
            setEigenvalue(mode, std::log(z) / hS);
        }
        mode.participation = participationFactors(w, v, k);
        r.modes.push_back(std::move(mode));
    }
    std::sort(r.modes.begin(), r.modes.end(), [](const SampledMode& a, const SampledMode& b) { return listedBefore(a, b); });
    return r;
}

const SampledMode* dominantMode(const SampledModalResult& r) {
    const SampledMode* best = nullptr;
    const auto speed = static_cast<std::size_t>(r.speedState);
    for (const auto& m : r.modes) {
        if (!(m.z.imag() > 0.0)) continue;
        if (!best || m.participation[speed] > best->participation[speed]) best = &m;
    }
    return best;
}

}  // namespace stabnet::plant
