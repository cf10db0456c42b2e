// The network on its own (plant/network/): its Thevenin equivalent seen
// from the terminal bus against hand reductions of series and parallel
// impedances, for each topology and fault, and the power it carries against
// P = E V sin(delta) / X.
#include <gtest/gtest.h>

#include <cmath>

#include "plant/network/network.h"

using namespace stabnet;
using namespace stabnet::plant;

namespace {

const Complex j(0.0, 1.0);

NetworkParams twoCircuits() {
    NetworkParams p;
    p.xTransformer = 0.15;
    p.circuits = {CircuitParams{0.0, 0.5, 0.0, true}, CircuitParams{0.0, 0.93, 0.0, true}};
    return p;
}

Complex parallel(Complex a, Complex b) { return a * b / (a + b); }

void expectNear(Complex got, Complex want, const char* what) {
    EXPECT_NEAR(got.real(), want.real(), 1e-12) << what;
    EXPECT_NEAR(got.imag(), want.imag(), 1e-12) << what;
}

}  // namespace

TEST(Network, SeriesAndParallelReactancesReduceAsByHand) {
    Network n(twoCircuits());
    n.setLoadFromOperatingPoint(1.0);  // no load given: zero admittance
    Thevenin th = n.thevenin();
    expectNear(th.k, 1.0, "k, both circuits");
    expectNear(th.zth, j * (0.15 + 0.5 * 0.93 / 1.43), "Zth, both circuits");
    n.setCircuitInService(1, false);
    th = n.thevenin();
    expectNear(th.k, 1.0, "k, circuit 2 out");
    expectNear(th.zth, j * 0.65, "Zth, circuit 2 out");  // Kundur Ex. 12.3/12.4: XE = 0.65
    n.setCircuitInService(0, false);
    EXPECT_THROW(n.thevenin(), std::runtime_error);  // islanded
}

TEST(Network, ALocalLoadDividesTheSourceVoltage) {
    NetworkParams p = twoCircuits();
    p.loadP = 0.2;
    p.loadQ = 0.05;
    Network n(p);
    n.setLoadFromOperatingPoint(1.05);
    // By hand: yL = (P - jQ) / V^2; from H, the lines in parallel (zl) and
    // the load in shunt: ZH = 1 / (yL + 1/zl), k = (1/zl) ZH, Zth = zT + ZH.
    const Complex yL = Complex(0.2, -0.05) / (1.05 * 1.05);
    expectNear(n.loadAdmittance(), yL, "load admittance");
    const Complex zl = parallel(j * 0.5, j * 0.93);
    const Complex zh = 1.0 / (yL + 1.0 / zl);
    const Thevenin th = n.thevenin();
    expectNear(th.k, zh / zl, "k");
    expectNear(th.zth, j * 0.15 + zh, "Zth");
    // A load step scales the admittance.
    n.scaleLoad(1.1, 1.2);
    expectNear(n.loadAdmittance(), Complex(yL.real() * 1.1, yL.imag() * 1.2), "scaled load");
}

TEST(Network, FaultsChangeTheEquivalentAsByHand) {
    Network n(twoCircuits());
    n.setLoadFromOperatingPoint(1.0);
    const Complex zl = parallel(j * 0.5, j * 0.93);
    {  // bolted at the HV bus: the source is cut off, only the transformer is left
        n.applyFault({FaultLocation{FaultLocation::Kind::HighVoltageBus}, 0.0});
        const Thevenin th = n.thevenin();
        expectNear(th.k, 0.0, "k, bolted HV");
        expectNear(th.zth, j * 0.15, "Zth, bolted HV");
    }
    {  // through Zf = j0.5 at the HV bus: Zf in parallel with the lines
        const Complex zf = j * 0.5;
        n.applyFault({FaultLocation{FaultLocation::Kind::HighVoltageBus}, zf});
        const Thevenin th = n.thevenin();
        const Complex zh = parallel(zl, zf);
        expectNear(th.k, zh / zl, "k, HV through Zf");
        expectNear(th.zth, j * 0.15 + zh, "Zth, HV through Zf");
    }
    {  // bolted at the terminals: Vt = 0 whatever the current
        n.applyFault({FaultLocation{FaultLocation::Kind::TerminalBus}, 0.0});
        const Thevenin th = n.thevenin();
        expectNear(th.k, 0.0, "k, bolted T");
        expectNear(th.zth, 0.0, "Zth, bolted T");
    }
    {  // bolted at 30 % along circuit 1: from H, a*z1 to ground in parallel
       // with circuit 2 to the source (the far part of circuit 1 hangs
       // between ground and the source and does not matter)
        n.applyFault({FaultLocation{FaultLocation::Kind::Circuit, 0, 0.3}, 0.0});
        const Thevenin th = n.thevenin();
        const Complex zh = parallel(0.3 * j * 0.5, j * 0.93);
        expectNear(th.k, zh / (j * 0.93), "k, bolted on circuit 1");
        expectNear(th.zth, j * 0.15 + zh, "Zth, bolted on circuit 1");
    }
    {  // tripping the faulted circuit isolates the fault
        n.setCircuitInService(0, false);
        EXPECT_FALSE(n.faulted());
        expectNear(n.thevenin().zth, j * (0.15 + 0.93), "Zth, faulted circuit tripped");
    }
    n.setCircuitInService(0, true);
    n.clearFault();
    expectNear(n.thevenin().zth, j * 0.15 + zl, "Zth, cleared");
}

TEST(Network, ALosslessLineCarriesEVSinDeltaOverX) {
    NetworkParams p = twoCircuits();
    p.circuits[1].inService = false;
    Network n(p);
    n.setLoadFromOperatingPoint(1.0);
    const Thevenin th = n.thevenin();
    const double vinf = 0.995, vt = 1.02;
    for (double deltaDeg : {5.0, 30.0, 60.0}) {
        const double d = deltaDeg * M_PI / 180.0;
        // The current leaving the machine for terminal voltage Vt at angle
        // delta ahead of the infinite bus: Vt = k Vinf + Zth It.
        const Complex vtPhasor = std::polar(vt, d);
        const Complex it = (vtPhasor - th.k * vinf) / th.zth;
        const double pe = (vtPhasor * std::conj(it)).real();
        EXPECT_NEAR(pe, vt * vinf * std::sin(d) / 0.65, 1e-12) << deltaDeg;
        // The HV bus lies on the straight line between them, at 0.5 / 0.65 of the drop.
        const Complex vh = n.hvVoltage(vtPhasor, it);
        const Complex expected = vinf + (vtPhasor - vinf) * (0.5 / 0.65);
        expectNear(vh, expected, "HV bus voltage");
    }
}

TEST(Network, ResistanceAndChargingEnterTheEquivalent) {
    NetworkParams p;
    p.rTransformer = 0.01;
    p.xTransformer = 0.15;
    p.circuits = {CircuitParams{0.02, 0.5, 0.1, true}};
    Network n(p);
    n.setLoadFromOperatingPoint(1.0);
    // pi section: B/2 at H (the half at the infinite bus is shorted by the source).
    const Complex z(0.02, 0.5), yc = j * 0.05;
    const Complex zh = 1.0 / (yc + 1.0 / z);
    const Thevenin th = n.thevenin();
    expectNear(th.k, zh / z, "k");
    expectNear(th.zth, Complex(0.01, 0.15) + zh, "Zth");
}
