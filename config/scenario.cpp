#include "config/scenario.h"

#include <yaml-cpp/yaml.h>

#include "config/map_reader.h"
#include "config/stabilizer_yaml.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace stabnet::config {

using namespace stabnet::plant;  // the plant's parameter types, read here

namespace {

// Closes a model section: no unknown keys, the parameters' own rules, then store.
template <class Params, class Slot>
void acceptSection(const MapReader& r, const Params& p, Slot& slot) {
    r.finish();
    validateAt(r, [&] { p.validate(); });
    slot = p;
}

MechanicalParams readMechanical(MapReader& r, double fHz) {
    MechanicalParams m;
    m.hS = r.number("H");
    m.kdPu = r.number("KD", 0.0);
    m.omega0 = 2.0 * M_PI * fHz;
    return m;
}

SaturationParams readSaturation(MapReader& parent, bool* frozen) {
    SaturationParams s;
    auto node = parent.optionalChild("saturation");
    if (!node) return s;
    MapReader r(*node, parent.field("saturation"), parent.file());
    s.enabled = true;
    s.aSat = r.number("Asat");
    s.bSat = r.number("Bsat");
    s.psiT1 = r.number("psiT1");
    if (frozen) {
        const std::string mode = lowerCase(r.text("mode", "frozen"));
        if (mode != "frozen" && mode != "dynamic") r.failAt("mode", "must be 'frozen' or 'dynamic', got '" + mode + "'");
        *frozen = mode == "frozen";
    }
    r.finish();
    validateAt(r, [&] { s.validate(); });
    return s;
}

void readMachine(MapReader& r, Scenario& sc) {
    const std::string model = lowerCase(r.text("model"));
    sc.baseMva = r.number("MVA", 0.0);
    sc.baseKv = r.number("kV", 0.0);
    const MechanicalParams mech = readMechanical(r, sc.frequencyHz);
    if (model == "gencls") {
        GenclsParams p;
        p.mech = mech;
        p.ra = r.number("Ra", 0.0);
        p.xdp = r.number("Xdp");
        acceptSection(r, p, sc.machine);
    } else if (model == "field_circuit") {
        FieldCircuitParams p;
        p.mech = mech;
        p.ra = r.number("Ra");
        p.ladu = r.number("Ladu");
        p.laqu = r.number("Laqu");
        p.ll = r.number("Ll");
        p.lfd = r.number("Lfd");
        p.rfd = r.number("Rfd");
        p.saturation = readSaturation(r, &p.saturationFrozen);
        acceptSection(r, p, sc.machine);
    } else if (model == "two_axis") {
        TwoAxisParams p;
        p.mech = mech;
        p.ra = r.number("Ra");
        p.xd = r.number("Xd");
        p.xq = r.number("Xq");
        p.xdp = r.number("Xdp");
        p.xqp = r.number("Xqp");
        p.tdop = r.number("Tdop");
        p.tqop = r.number("Tqop");
        acceptSection(r, p, sc.machine);
    } else if (model == "genrou") {
        GenrouParams p;
        p.mech = mech;
        p.ra = r.number("Ra");
        p.xd = r.number("Xd");
        p.xq = r.number("Xq");
        p.xdp = r.number("Xdp");
        p.xqp = r.number("Xqp");
        p.xdpp = r.number("Xdpp");
        p.xqpp = r.number("Xqpp");
        p.xl = r.number("Xl");
        p.tdop = r.number("Tdop");
        p.tqop = r.number("Tqop");
        p.tdopp = r.number("Tdopp");
        p.tqopp = r.number("Tqopp");
        p.saturation = readSaturation(r, nullptr);
        acceptSection(r, p, sc.machine);
    } else {
        r.failAt("model", "unknown machine model '" + model + "' (GENCLS, FIELD_CIRCUIT, TWO_AXIS, GENROU)");
    }
}

void readExciter(MapReader& r, Scenario& sc) {
    const std::string model = lowerCase(r.text("model"));
    if (model == "none") {
        r.finish();
        sc.exciter = NoExciter{};
    } else if (model == "static") {
        StaticExciterParams p;
        p.ka = r.number("KA");
        p.trS = r.number("TR");
        p.taS = r.number("TA", 0.0);
        p.tbS = r.number("TB", 0.0);
        p.efdMaxPu = r.number("Efd_max");
        p.efdMinPu = r.number("Efd_min");
        acceptSection(r, p, sc.exciter);
    } else if (model == "sexs") {
        SexsParams p;
        p.taOverTb = r.number("TA_TB");
        p.tbS = r.number("TB");
        p.k = r.number("K");
        p.teS = r.number("TE");
        p.eMinPu = r.number("EMIN");
        p.eMaxPu = r.number("EMAX");
        acceptSection(r, p, sc.exciter);
    } else {
        r.failAt("model", "unknown exciter model '" + model + "' (none, STATIC, SEXS)");
    }
}

void readGovernor(MapReader& r, Scenario& sc) {
    const std::string model = lowerCase(r.text("model"));
    if (model == "constant") {
        r.finish();
        sc.governor = ConstantGovernor{};
    } else if (model == "tgov1") {
        Tgov1Params p;
        p.r = r.number("R");
        p.t1S = r.number("T1");
        p.vMaxPu = r.number("VMAX");
        p.vMinPu = r.number("VMIN");
        p.t2S = r.number("T2");
        p.t3S = r.number("T3");
        p.dt = r.number("Dt", 0.0);
        acceptSection(r, p, sc.governor);
    } else {
        r.failAt("model", "unknown governor model '" + model + "' (constant, TGOV1)");
    }
}


void readPss(MapReader& r, Scenario& sc) {
    const std::string model = lowerCase(r.text("model"));
    if (model == "none") {
        r.finish();
        sc.pss = NoPss{};
    } else if (model == "cpss") {
        acceptSection(r, readLeadLagPss(r), sc.pss);
    } else {
        r.failAt("model", "unknown PSS model '" + model + "' (none, CPSS)");
    }
}

void readCosim(MapReader& r, Scenario& sc) {
    CosimSettings& c = sc.cosim;
    c.exchangeStepS = r.number("exchange_step", 0.01);
    if (!(c.exchangeStepS >= 1e-4 && c.exchangeStepS <= 0.1))
        r.failAt("exchange_step", "must lie in [1e-4, 0.1] s, got " + fmtValue(c.exchangeStepS));
    const double delay = r.number("computation_delay_steps", 0.0);
    if (delay != std::floor(delay) || delay < 0 || delay > 100)
        r.failAt("computation_delay_steps", "must be a whole number from 0 to 100, got " + fmtValue(delay));
    c.computationDelaySteps = static_cast<unsigned>(delay);
    c.outputLimitPu = r.number("output_limit", 1.0);
    if (!(c.outputLimitPu > 0.0)) r.failAt("output_limit", "must be > 0 pu, got " + fmtValue(c.outputLimitPu));
    const std::string policy = lowerCase(r.text("bad_value_policy", "hold_zero"));
    if (policy == "hold_zero") c.badValuePolicy = CosimSettings::BadValuePolicy::HoldZero;
    else if (policy == "hold_last") c.badValuePolicy = CosimSettings::BadValuePolicy::HoldLast;
    else r.failAt("bad_value_policy", "must be hold_zero or hold_last, got '" + policy + "'");
    c.stabilizerTimeoutS = r.number("timeout", 10.0);
    if (!(c.stabilizerTimeoutS > 0.0)) r.failAt("timeout", "must be > 0 s");
    // 20 ms suits one host or a LAN; across a slow link a longer wait saves
    // states sent again only because the answer was still on its way.
    c.retransmitAfterS = r.number("retransmit_after", 0.02);
    if (!(c.retransmitAfterS >= 0.001 && c.retransmitAfterS < c.stabilizerTimeoutS))
        r.failAt("retransmit_after", "must lie in [0.001 s, timeout), got " + fmtValue(c.retransmitAfterS));
    if (auto node = r.optionalChild("stabilizer")) {
        MapReader st(*node, r.field("stabilizer"), r.file());
        c.stabilizer = readStabilizerConfig(st, static_cast<std::size_t>(std::llround(sc.simulation.tEndS / c.exchangeStepS)) + 1);
        st.finish();
    }
    r.finish();
    if (!(c.exchangeStepS <= sc.simulation.tEndS)) r.failAt("exchange_step", "must not exceed simulation.t_end");
}

void readNetwork(MapReader& r, Scenario& sc) {
    NetworkParams& n = sc.network;
    {
        MapReader t(r.child("transformer"), r.field("transformer"), r.file());
        n.rTransformer = t.number("R", 0.0);
        n.xTransformer = t.number("X");
        t.finish();
    }
    const YAML::Node circuits = r.child("circuits");
    if (!circuits.IsSequence() || circuits.size() == 0)
        r.failAt("circuits", "must be a list of one or more circuits");
    for (std::size_t i = 0; i < circuits.size(); ++i) {
        MapReader c(circuits[i], r.field("circuits[" + std::to_string(i + 1) + "]"), r.file());
        CircuitParams p;
        p.r = c.number("R", 0.0);
        p.x = c.number("X");
        p.b = c.number("B", 0.0);
        p.inService = c.flag("in_service", true);
        c.finish();
        if (!(p.r >= 0.0)) c.failAt("R", "must be >= 0, got " + fmtValue(p.r));
        if (!(p.x > 0.0)) c.failAt("X", "must be > 0, got " + fmtValue(p.x));
        if (!(p.b >= 0.0)) c.failAt("B", "must be >= 0, got " + fmtValue(p.b));
        n.circuits.push_back(p);
    }
    if (auto load = r.optionalChild("load")) {
        MapReader l(*load, r.field("load"), r.file());
        n.loadP = l.number("P");
        n.loadQ = l.number("Q");
        l.finish();
        if (!(n.loadP >= 0.0)) l.failAt("P", "must be >= 0, got " + fmtValue(n.loadP));
    }
    r.finish();
    validateAt(r, [&] { n.validate(); });
}

int readCircuitIndex(MapReader& e, const Scenario& sc) {
    const double c = e.number("circuit");
    if (c != std::floor(c) || c < 1 || c > static_cast<double>(sc.network.circuits.size()))
        e.failAt("circuit", "must name a circuit from 1 to " + std::to_string(sc.network.circuits.size()) + ", got " +
                                fmtValue(c));
    return static_cast<int>(c) - 1;
}

Event readEvent(MapReader& e, const Scenario& sc) {
    Event ev;
    ev.tS = e.number("t");
    if (!(ev.tS >= 0.0)) e.failAt("t", "must be >= 0 s, got " + fmtValue(ev.tS));
    const std::string type = lowerCase(e.text("type"));
    if (type == "fault") {
        ev.type = Event::Type::Fault;
        const std::string where = lowerCase(e.text("location"));
        if (where == "terminal_bus") {
            ev.fault.location.kind = FaultLocation::Kind::TerminalBus;
        } else if (where == "hv_bus") {
            ev.fault.location.kind = FaultLocation::Kind::HighVoltageBus;
        } else if (where == "circuit") {
            ev.fault.location.kind = FaultLocation::Kind::Circuit;
            ev.fault.location.circuit = readCircuitIndex(e, sc);
            ev.fault.location.position = e.number("position");
            if (!(ev.fault.location.position > 0.0 && ev.fault.location.position < 1.0))
                e.failAt("position", "must lie strictly between 0 (HV bus) and 1 (infinite bus), got " +
                                         fmtValue(ev.fault.location.position) +
                                         "; a fault at the HV bus is location: hv_bus");
        } else {
            e.failAt("location", "must be terminal_bus, hv_bus or circuit, got '" + where + "'");
        }
        const double rf = e.number("R", 0.0), xf = e.number("X", 0.0);
        if (!(rf >= 0.0)) e.failAt("R", "fault resistance must be >= 0, got " + fmtValue(rf));
        if (!(xf >= 0.0)) e.failAt("X", "fault reactance must be >= 0, got " + fmtValue(xf));
        ev.fault.impedance = Complex(rf, xf);
    } else if (type == "clear_fault") {
        ev.type = Event::Type::ClearFault;
        ev.tripFaultedCircuit = e.flag("trip", false);
    } else if (type == "trip" || type == "reclose") {
        ev.type = type == "trip" ? Event::Type::TripCircuit : Event::Type::RecloseCircuit;
        ev.circuit = readCircuitIndex(e, sc);
    } else if (type == "load_step") {
        ev.type = Event::Type::LoadStep;
        ev.dpPercent = e.number("dP_percent");
        ev.dqPercent = e.number("dQ_percent");
        if (sc.network.loadP == 0.0 && sc.network.loadQ == 0.0)
            e.failAt("type", "a load step needs a local load: network.load is zero or absent");
    } else if (type == "pm_step") {
        ev.type = Event::Type::MechanicalPowerStep;
        ev.deltaPu = e.number("dP");
    } else if (type == "vref_step") {
        ev.type = Event::Type::VoltageReferenceStep;
        ev.deltaPu = e.number("dV");
        if (std::holds_alternative<NoExciter>(sc.exciter))
            e.failAt("type", "a voltage reference step needs an exciter (exciter.model is none)");
    } else {
        e.failAt("type", "unknown event type '" + type +
                             "' (fault, clear_fault, trip, reclose, load_step, pm_step, vref_step)");
    }
    e.finish();
    return ev;
}

void readEvents(MapReader& top, Scenario& sc) {
    auto node = top.optionalChild("events");
    if (!node) return;
    if (!node->IsSequence()) top.failAt("events", "must be a list");
    // Check the sequence of faults and clearings as it will happen.
    bool faulted = false;
    double tPrevious = 0.0;
    for (std::size_t i = 0; i < node->size(); ++i) {
        MapReader e((*node)[i], "events[" + std::to_string(i + 1) + "]", top.file());
        Event ev = readEvent(e, sc);
        if (ev.tS < tPrevious) e.failAt("t", "events must be listed in time order");
        tPrevious = ev.tS;
        if (ev.type == Event::Type::Fault && faulted) e.failAt("type", "a fault is already applied: clear it first");
        if (ev.type == Event::Type::ClearFault && !faulted) e.failAt("type", "no fault to clear");
        if (ev.type == Event::Type::Fault) faulted = true;
        if (ev.type == Event::Type::ClearFault) faulted = false;
        sc.events.push_back(ev);
    }
}

void readSimulation(MapReader& r, Scenario& sc) {
    SimulationSettings& s = sc.simulation;
    s.tEndS = r.number("t_end");
    s.outputStepS = r.number("output_step", 0.01);
    s.tolerances.relative = r.number("rtol", 1e-6);
    s.tolerances.absolute = r.number("atol", 1e-8);
    s.poleSlipAngleDeg = r.number("pole_slip_angle_deg", 180.0);
    r.finish();
    if (!(s.tEndS > 0.0)) r.failAt("t_end", "must be > 0 s, got " + fmtValue(s.tEndS));
    if (!(s.outputStepS > 0.0 && s.outputStepS <= s.tEndS))
        r.failAt("output_step", "must be > 0 s and <= t_end, got " + fmtValue(s.outputStepS));
    if (!(s.tolerances.relative > 0.0 && s.tolerances.relative < 1e-2))
        r.failAt("rtol", "must lie in (0, 1e-2), got " + fmtValue(s.tolerances.relative));
    if (!(s.tolerances.absolute > 0.0 && s.tolerances.absolute < 1e-2))
        r.failAt("atol", "must lie in (0, 1e-2), got " + fmtValue(s.tolerances.absolute));
    if (!(s.poleSlipAngleDeg > 90.0 && s.poleSlipAngleDeg <= 360.0))
        r.failAt("pole_slip_angle_deg", "must lie in (90, 360], got " + fmtValue(s.poleSlipAngleDeg));
}

}  // namespace

Scenario parseScenario(const std::string& yamlText, const std::string& file) {
    YAML::Node root;
    try {
        root = YAML::Load(yamlText);
    } catch (const YAML::ParserException& e) {
        throw ScenarioError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                            ": YAML syntax error: " + e.msg);
    }
    if (!root || root.IsNull()) throw ScenarioError(file + ": the file is empty");
    Scenario sc;
    sc.sourceFile = file;
    MapReader top(root, "", file);
    sc.name = top.text("name");
    sc.description = top.text("description", "");
    sc.frequencyHz = top.number("frequency_Hz");
    if (sc.frequencyHz != 50.0 && sc.frequencyHz != 60.0) top.failAt("frequency_Hz", "must be 50 or 60");
    {
        MapReader op(top.child("operating_point"), "operating_point", file);
        sc.operatingPoint.pPu = op.number("P");
        sc.operatingPoint.etPu = op.number("Et");
        sc.operatingPoint.qPu = op.optionalNumber("Q");
        sc.operatingPoint.vInfPu = op.optionalNumber("Vinf");
        op.finish();
        try {
            sc.operatingPoint.validate();
        } catch (const ParamError& e) {
            const std::string key = e.field().substr(e.field().find('.') + 1);
            if (op.has(key)) op.failAt(key, e.why());
            op.fail(op.mark(), e.field(), e.why());
        }
    }
    {
        MapReader m(top.child("machine"), "machine", file);
        readMachine(m, sc);
    }
    {
        MapReader e(top.child("exciter"), "exciter", file);
        readExciter(e, sc);
        if (std::holds_alternative<GenclsParams>(sc.machine) && !std::holds_alternative<NoExciter>(sc.exciter))
            e.failAt("model", "GENCLS has no field circuit, so it takes no exciter: use model: none");
    }
    {
        MapReader g(top.child("governor"), "governor", file);
        readGovernor(g, sc);
    }
    {
        MapReader p(top.child("pss"), "pss", file);
        readPss(p, sc);
        if (sc.hasEmbeddedPss() && std::holds_alternative<NoExciter>(sc.exciter))
            p.failAt("model", "a PSS acts through the AVR: it needs an exciter");
    }
    {
        MapReader n(top.child("network"), "network", file);
        readNetwork(n, sc);
    }
    readEvents(top, sc);
    {
        MapReader s(top.child("simulation"), "simulation", file);
        readSimulation(s, sc);
    }
    if (auto node = top.optionalChild("cosim")) {
        MapReader c(*node, "cosim", file);
        readCosim(c, sc);
        if (sc.hasEmbeddedPss() && sc.cosim.stabilizer.kind != "none")
            c.failAt("stabilizer", "the plant already has an embedded PSS (pss.model: CPSS): set it to none "
                                   "when an external stabilizer drives UPSS");
    }
    sc.text = yamlText;
    top.finish();
    return sc;
}

Scenario loadScenario(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ScenarioError(path + ": cannot open the file");
    std::stringstream buf;
    buf << in.rdbuf();
    return parseScenario(buf.str(), path);
}

Scenario withStabilizer(const Scenario& s, const stabilizers::StabilizerConfig& stabilizer, const std::string& why) {
    // Through the text, which is what travels to the services; parsed again
    // so that what travels is what was checked.
    YAML::Node root = YAML::Load(s.text);
    if (!root["cosim"]) root["cosim"] = YAML::Node(YAML::NodeType::Map);
    root["cosim"]["stabilizer"] = toYaml(stabilizer);
    return parseScenario(emitYaml(root), s.sourceFile + " " + why);
}

std::string emitYaml(const YAML::Node& root) {
    YAML::Emitter out;
    out.SetDoublePrecision(17);  // every double back bit for bit
    out << root;
    return out.c_str();
}

std::unique_ptr<SmibPlant> buildPlant(const Scenario& s) {
    try {
        return plant::buildPlant(s, s.sourceFile);
    } catch (const PlantInitialisationError& e) {
        throw ScenarioError(e.what());
    }
}

std::unique_ptr<Simulation> buildSimulation(const Scenario& s) {
    return std::make_unique<Simulation>(buildPlant(s), s.events, s.simulation);
}

}  // namespace stabnet::config
