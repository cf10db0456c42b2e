// The scenario writer (config::toYaml) against the reader: every shipped
// scenario and every test text written out and read back gives the same
// struct, every field, every double bit for bit; the edits withStabilizer
// and composeScenario make are what their text says; the experiment's
// controller variants read the scenario's training keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/text_file.h"
#include "config/experiment.h"
#include "config/map_reader.h"
#include "config/scenario.h"
#include "tests/config/scenario_text.h"

using namespace stabnet::plant;
using namespace stabnet::config;
using stabnet::testing::ScenarioText;
namespace fs = std::filesystem;
namespace ann = stabnet::stabilizers::ann;

namespace {

const std::string kScenarios = STABNET_SOURCE_DIR "/scenarios/";

// Every field of a Scenario as "path = value" lines, doubles in hexadecimal
// (exact), written apart from the YAML writer so that a key the writer drops
// shows here as a changed value. sourceFile and text are not compared (the
// name and the text a scenario was read from).
class Fields {
public:
    void add(const std::string& k, double v) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%a", v);
        lines_ << k << " = " << buf << "\n";
    }
    void add(const std::string& k, const std::string& v) { lines_ << k << " = '" << v << "'\n"; }
    void add(const std::string& k, bool v) { lines_ << k << " = " << (v ? "true" : "false") << "\n"; }
    void add(const std::string& k, long long v) { lines_ << k << " = " << v << "\n"; }
    void add(const std::string& k, const std::optional<double>& v) {
        if (v) add(k, *v);
        else lines_ << k << " = (absent)\n";
    }
    std::string str() const { return lines_.str(); }

private:
    std::ostringstream lines_;
};

void addMech(Fields& f, const std::string& p, const MechanicalParams& m) {
    f.add(p + "H", m.hS);
    f.add(p + "KD", m.kdPu);
    f.add(p + "omega0", m.omega0);
}
void addSaturation(Fields& f, const std::string& p, const SaturationParams& s) {
    f.add(p + "sat.enabled", s.enabled);
    f.add(p + "sat.Asat", s.aSat);
    f.add(p + "sat.Bsat", s.bSat);
    f.add(p + "sat.psiT1", s.psiT1);
    f.add(p + "sat.form", static_cast<long long>(s.form));
    f.add(p + "sat.S10", s.s10);
    f.add(p + "sat.S12", s.s12);
}
// Every field of the standard stabilizers, listed apart from the writer.
void addStandardPss(Fields& f, const std::string& p, const stabnet::control::StandardPssParams& params) {
    namespace ctl = stabnet::control;
    f.add(p + "variant", static_cast<long long>(params.index()));
    if (const auto* a = std::get_if<ctl::Pss1aParams>(&params)) {
        f.add(p + "input", static_cast<long long>(a->input));
        for (double v : {a->ks, a->t5S, a->t6S, a->a1S, a->a2S2, a->a3S, a->a4S2, a->a5S, a->a6S2, a->t1S, a->t2S, a->t3S,
                         a->t4S, a->vstMaxPu, a->vstMinPu})
            f.add(p + "pss1a", v);
    } else if (const auto* b = std::get_if<ctl::Pss2bParams>(&params)) {
        f.add(p + "M", static_cast<long long>(b->m));
        f.add(p + "N", static_cast<long long>(b->n));
        for (double v : {b->tw1S, b->tw2S, b->t6S, b->tw3S, b->tw4S, b->t7S, b->ks2, b->ks3, b->t8S, b->t9S, b->ks1, b->t1S,
                         b->t2S, b->t3S, b->t4S, b->t10S, b->t11S, b->vsi1MaxPu, b->vsi1MinPu, b->vsi2MaxPu, b->vsi2MinPu,
                         b->vstMaxPu, b->vstMinPu})
            f.add(p + "pss2b", v);
    } else if (const auto* e = std::get_if<ctl::IeeestParams>(&params)) {
        f.add(p + "input", static_cast<long long>(e->input));
        for (double v : {e->a1S, e->a2S2, e->a3S, e->a4S2, e->a5S, e->a6S2, e->t1S, e->t2S, e->t3S, e->t4S, e->t5S, e->t6S,
                         e->ks, e->lsMaxPu, e->lsMinPu, e->vcuPu, e->vclPu})
            f.add(p + "ieeest", v);
    }
}
void addLeadLag(Fields& f, const std::string& p, const stabnet::control::LeadLagPssParams& l) {
    f.add(p + "K", l.gain);
    f.add(p + "Tw", l.tWashoutS);
    f.add(p + "T1", l.t1S);
    f.add(p + "T2", l.t2S);
    f.add(p + "T3", l.t3S);
    f.add(p + "T4", l.t4S);
    f.add(p + "VSmax", l.vsMaxPu);
    f.add(p + "VSmin", l.vsMinPu);
}

std::string fieldsOf(const Scenario& s) {
    Fields f;
    f.add("name", s.name);
    f.add("description", s.description);
    f.add("frequency_Hz", s.frequencyHz);
    f.add("baseMva", s.baseMva);
    f.add("baseKv", s.baseKv);
    f.add("op.P", s.operatingPoint.pPu);
    f.add("op.Et", s.operatingPoint.etPu);
    f.add("op.Q", s.operatingPoint.qPu);
    f.add("op.Vinf", s.operatingPoint.vInfPu);
    f.add("machine.index", static_cast<long long>(s.machine.index()));
    if (const auto* m = std::get_if<GenclsParams>(&s.machine)) {
        addMech(f, "gencls.", m->mech);
        f.add("gencls.Ra", m->ra);
        f.add("gencls.Xdp", m->xdp);
    }
    if (const auto* m = std::get_if<FieldCircuitParams>(&s.machine)) {
        addMech(f, "fc.", m->mech);
        f.add("fc.Ra", m->ra);
        f.add("fc.Ladu", m->ladu);
        f.add("fc.Laqu", m->laqu);
        f.add("fc.Ll", m->ll);
        f.add("fc.Lfd", m->lfd);
        f.add("fc.Rfd", m->rfd);
        addSaturation(f, "fc.", m->saturation);
        f.add("fc.saturationFrozen", m->saturationFrozen);
    }
    if (const auto* m = std::get_if<TwoAxisParams>(&s.machine)) {
        addMech(f, "2ax.", m->mech);
        f.add("2ax.Ra", m->ra);
        f.add("2ax.Xd", m->xd);
        f.add("2ax.Xq", m->xq);
        f.add("2ax.Xdp", m->xdp);
        f.add("2ax.Xqp", m->xqp);
        f.add("2ax.Tdop", m->tdop);
        f.add("2ax.Tqop", m->tqop);
    }
    if (const auto* m = std::get_if<GenrouParams>(&s.machine)) {
        addMech(f, "genrou.", m->mech);
        f.add("genrou.Ra", m->ra);
        f.add("genrou.Xd", m->xd);
        f.add("genrou.Xq", m->xq);
        f.add("genrou.Xdp", m->xdp);
        f.add("genrou.Xqp", m->xqp);
        f.add("genrou.Xdpp", m->xdpp);
        f.add("genrou.Xqpp", m->xqpp);
        f.add("genrou.Xl", m->xl);
        f.add("genrou.Tdop", m->tdop);
        f.add("genrou.Tqop", m->tqop);
        f.add("genrou.Tdopp", m->tdopp);
        f.add("genrou.Tqopp", m->tqopp);
        addSaturation(f, "genrou.", m->saturation);
    }
    if (const auto* m = std::get_if<GensalParams>(&s.machine)) {
        addMech(f, "gensal.", m->mech);
        f.add("gensal.Ra", m->ra);
        f.add("gensal.Xd", m->xd);
        f.add("gensal.Xq", m->xq);
        f.add("gensal.Xdp", m->xdp);
        f.add("gensal.Xdpp", m->xdpp);
        f.add("gensal.Xl", m->xl);
        f.add("gensal.Tdop", m->tdop);
        f.add("gensal.Tdopp", m->tdopp);
        f.add("gensal.Tqopp", m->tqopp);
        addSaturation(f, "gensal.", m->saturation);
    }
    f.add("exciter.index", static_cast<long long>(s.exciter.index()));
    if (const auto* e = std::get_if<StaticExciterParams>(&s.exciter)) {
        f.add("static.KA", e->ka);
        f.add("static.TR", e->trS);
        f.add("static.TA", e->taS);
        f.add("static.TB", e->tbS);
        f.add("static.Efd_max", e->efdMaxPu);
        f.add("static.Efd_min", e->efdMinPu);
    }
    if (const auto* e = std::get_if<SexsParams>(&s.exciter)) {
        f.add("sexs.TA_TB", e->taOverTb);
        f.add("sexs.TB", e->tbS);
        f.add("sexs.K", e->k);
        f.add("sexs.TE", e->teS);
        f.add("sexs.EMIN", e->eMinPu);
        f.add("sexs.EMAX", e->eMaxPu);
    }
    if (const auto* e = std::get_if<St1aParams>(&s.exciter)) {
        f.add("st1a.TR", e->trS);
        f.add("st1a.VIMAX", e->viMaxPu);
        f.add("st1a.VIMIN", e->viMinPu);
        f.add("st1a.TC", e->tcS);
        f.add("st1a.TB", e->tbS);
        f.add("st1a.TC1", e->tc1S);
        f.add("st1a.TB1", e->tb1S);
        f.add("st1a.KA", e->ka);
        f.add("st1a.TA", e->taS);
        f.add("st1a.VAMAX", e->vaMaxPu);
        f.add("st1a.VAMIN", e->vaMinPu);
        f.add("st1a.VRMAX", e->vrMaxPu);
        f.add("st1a.VRMIN", e->vrMinPu);
        f.add("st1a.KC", e->kc);
        f.add("st1a.KF", e->kf);
        f.add("st1a.TF", e->tfS);
        f.add("st1a.KLR", e->klr);
        f.add("st1a.ILR", e->ilrPu);
    }
    if (const auto* e = std::get_if<Ac4aParams>(&s.exciter)) {
        f.add("ac4a.TR", e->trS);
        f.add("ac4a.VIMAX", e->viMaxPu);
        f.add("ac4a.VIMIN", e->viMinPu);
        f.add("ac4a.TC", e->tcS);
        f.add("ac4a.TB", e->tbS);
        f.add("ac4a.KA", e->ka);
        f.add("ac4a.TA", e->taS);
        f.add("ac4a.VRMAX", e->vrMaxPu);
        f.add("ac4a.VRMIN", e->vrMinPu);
        f.add("ac4a.KC", e->kc);
    }
    if (const auto* e = std::get_if<Esdc1aParams>(&s.exciter)) {
        f.add("esdc1a.TR", e->trS);
        f.add("esdc1a.KA", e->ka);
        f.add("esdc1a.TA", e->taS);
        f.add("esdc1a.TB", e->tbS);
        f.add("esdc1a.TC", e->tcS);
        f.add("esdc1a.VRMAX", e->vrMaxPu);
        f.add("esdc1a.VRMIN", e->vrMinPu);
        f.add("esdc1a.KE", e->ke);
        f.add("esdc1a.TE", e->teS);
        f.add("esdc1a.KF", e->kf);
        f.add("esdc1a.TF", e->tfS);
        f.add("esdc1a.E1", e->saturation.e1Pu);
        f.add("esdc1a.SE1", e->saturation.se1);
        f.add("esdc1a.E2", e->saturation.e2Pu);
        f.add("esdc1a.SE2", e->saturation.se2);
    }
    f.add("governor.index", static_cast<long long>(s.governor.index()));
    if (const auto* g = std::get_if<Tgov1Params>(&s.governor)) {
        f.add("tgov1.R", g->r);
        f.add("tgov1.T1", g->t1S);
        f.add("tgov1.VMAX", g->vMaxPu);
        f.add("tgov1.VMIN", g->vMinPu);
        f.add("tgov1.T2", g->t2S);
        f.add("tgov1.T3", g->t3S);
        f.add("tgov1.Dt", g->dt);
    }
    if (const auto* g = std::get_if<Ieeeg1Params>(&s.governor)) {
        f.add("ieeeg1.K", g->k);
        f.add("ieeeg1.T1", g->t1S);
        f.add("ieeeg1.T2", g->t2S);
        f.add("ieeeg1.T3", g->t3S);
        f.add("ieeeg1.UO", g->uoPuPerS);
        f.add("ieeeg1.UC", g->ucPuPerS);
        f.add("ieeeg1.PMAX", g->pMaxPu);
        f.add("ieeeg1.PMIN", g->pMinPu);
        f.add("ieeeg1.T4", g->t4S);
        f.add("ieeeg1.T5", g->t5S);
        f.add("ieeeg1.T6", g->t6S);
        f.add("ieeeg1.T7", g->t7S);
        for (std::size_t i = 0; i < g->kStage.size(); ++i) f.add("ieeeg1.K" + std::to_string(i + 1), g->kStage[i]);
    }
    f.add("pss.index", static_cast<long long>(s.pss.index()));
    if (const auto* p = std::get_if<stabnet::control::LeadLagPssParams>(&s.pss)) addLeadLag(f, "pss.", *p);
    std::visit(
        [&](const auto& p) {
            using T = std::decay_t<decltype(p)>;
            if constexpr (std::is_constructible_v<stabnet::control::StandardPssParams, T>) addStandardPss(f, "pss.", p);
        },
        s.pss);
    f.add("net.Rt", s.network.rTransformer);
    f.add("net.Xt", s.network.xTransformer);
    f.add("net.circuits", static_cast<long long>(s.network.circuits.size()));
    for (std::size_t i = 0; i < s.network.circuits.size(); ++i) {
        const auto& c = s.network.circuits[i];
        const std::string p = "net.circuit" + std::to_string(i) + ".";
        f.add(p + "R", c.r);
        f.add(p + "X", c.x);
        f.add(p + "B", c.b);
        f.add(p + "in_service", c.inService);
    }
    f.add("net.loadP", s.network.loadP);
    f.add("net.loadQ", s.network.loadQ);
    f.add("events", static_cast<long long>(s.events.size()));
    for (std::size_t i = 0; i < s.events.size(); ++i) {
        const Event& e = s.events[i];
        const std::string p = "event" + std::to_string(i) + ".";
        f.add(p + "t", e.tS);
        f.add(p + "type", static_cast<long long>(e.type));
        f.add(p + "fault.kind", static_cast<long long>(e.fault.location.kind));
        f.add(p + "fault.circuit", static_cast<long long>(e.fault.location.circuit));
        f.add(p + "fault.position", e.fault.location.position);
        f.add(p + "fault.R", e.fault.impedance.real());
        f.add(p + "fault.X", e.fault.impedance.imag());
        f.add(p + "trip", e.tripFaultedCircuit);
        f.add(p + "circuit", static_cast<long long>(e.circuit));
        f.add(p + "dP_percent", e.dpPercent);
        f.add(p + "dQ_percent", e.dqPercent);
        f.add(p + "delta", e.deltaPu);
    }
    f.add("sim.t_end", s.simulation.tEndS);
    f.add("sim.output_step", s.simulation.outputStepS);
    f.add("sim.rtol", s.simulation.tolerances.relative);
    f.add("sim.atol", s.simulation.tolerances.absolute);
    f.add("sim.pole_slip", s.simulation.poleSlipAngleDeg);
    const CosimSettings& c = s.cosim;
    f.add("cosim.exchange_step", c.exchangeStepS);
    f.add("cosim.delay", static_cast<long long>(c.computationDelaySteps));
    f.add("cosim.output_limit", c.outputLimitPu);
    f.add("cosim.policy", static_cast<long long>(c.badValuePolicy));
    f.add("cosim.timeout", c.stabilizerTimeoutS);
    f.add("cosim.retransmit_after", c.retransmitAfterS);
    f.add("cosim.on_stabilizer_lost", static_cast<long long>(c.onStabilizerLost));
    f.add("cosim.fallback", c.fallbackStabilizer.has_value());
    if (c.fallbackStabilizer) {
        f.add("fb.kind", c.fallbackStabilizer->kind);
        f.add("fb.leadLag", c.fallbackStabilizer->leadLag.has_value());
        if (c.fallbackStabilizer->leadLag) addLeadLag(f, "fb.", *c.fallbackStabilizer->leadLag);
        f.add("fb.standard", c.fallbackStabilizer->standardPss.has_value());
        if (c.fallbackStabilizer->standardPss) addStandardPss(f, "fb.", *c.fallbackStabilizer->standardPss);
    }
    const auto& st = c.stabilizer;
    f.add("st.kind", st.kind);
    f.add("st.leadLag", st.leadLag.has_value());
    if (st.leadLag) addLeadLag(f, "st.", *st.leadLag);
    f.add("st.standard", st.standardPss.has_value());
    if (st.standardPss) addStandardPss(f, "st.", *st.standardPss);
    f.add("st.modelDir", st.annModelDir);
    f.add("st.modelId", st.annModelId);
    const ann::AssuranceSettings& a = st.assurance;
    f.add("st.as.rate_limit", a.rateLimitPuPerS);
    f.add("st.as.supervisor", a.supervisorEnabled);
    f.add("st.as.residual_sigmas", a.residualSigmas);
    f.add("st.as.residual_hold", a.residualHoldS);
    f.add("st.as.envelope_margin", a.envelopeMargin);
    f.add("st.as.envelope_hold", a.envelopeHoldS);
    f.add("st.as.saturation_hold", a.saturationHoldS);
    f.add("st.as.transfer_time", a.transferTimeS);
    f.add("st.excitation", st.excitation.has_value());
    if (st.excitation) {
        const ann::ExcitationSignal& x = *st.excitation;
        f.add("st.x.kind", static_cast<long long>(x.kind));
        f.add("st.x.band_low", x.bandLowHz);
        f.add("st.x.band_high", x.bandHighHz);
        f.add("st.x.ms.min", x.multisine.levelMinPu);
        f.add("st.x.ms.max", x.multisine.levelMaxPu);
        f.add("st.x.ms.sinusoids", static_cast<long long>(x.multisine.sinusoids));
        f.add("st.x.ms.trials", static_cast<long long>(x.multisine.trials));
        f.add("st.x.ms.gridSkip", static_cast<long long>(x.multisine.gridSkip));
        f.add("st.x.ms.seed", static_cast<long long>(x.multisine.seed));
        f.add("st.x.ms.bandLow", x.multisine.bandLow);
        f.add("st.x.ms.bandHigh", x.multisine.bandHigh);
        f.add("st.x.prbs.min", x.prbs.levelMinPu);
        f.add("st.x.prbs.max", x.prbs.levelMaxPu);
        f.add("st.x.prbs.bandHigh", x.prbs.bandHigh);
        f.add("st.x.prbs.register", static_cast<long long>(x.prbs.registerLength));
    }
    f.add("st.excitationSamples", static_cast<long long>(st.excitationSamples));
    f.add("st.training", st.onlineTraining.has_value());
    if (st.onlineTraining) {
        f.add("st.tr.horizon", static_cast<long long>(st.onlineTraining->horizon));
        f.add("st.tr.learning_rate", st.onlineTraining->learningRate);
        f.add("st.tr.effort_weight", st.onlineTraining->effortWeight);
        f.add("st.tr.omega_ref", st.onlineTraining->omegaRefPu);
        f.add("st.tr.gradient_clip", st.onlineTraining->gradientClip);
    }
    f.add("st.publishModelId", st.publishModelId);
    return f.str();
}

// The scenario written out and read back.
Scenario writtenAndRead(const Scenario& s) { return parseScenario(emitYaml(toYaml(s)), s.sourceFile); }

void expectRoundTrip(const Scenario& s) {
    const Scenario back = writtenAndRead(s);
    EXPECT_EQ(fieldsOf(back), fieldsOf(s)) << s.sourceFile << " written as:\n" << emitYaml(toYaml(s));
}

std::vector<std::string> shippedScenarioFiles() {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(kScenarios))
        if (e.path().extension() == ".yaml" && !isExperimentFile(e.path().string())) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

// Test texts whose every value is away from the reader's default, so a key
// a writer leaves out reads back as a different value.
std::vector<std::string> testTexts() {
    std::vector<std::string> texts;
    ScenarioText t;
    t.machine = ScenarioText::genrou();
    t.events = "\n  - {t: 0.2, type: fault, location: circuit, circuit: 2, position: 0.3, R: 0.01, X: 0.02}"
               "\n  - {t: 0.3, type: clear_fault, trip: true}"
               "\n  - {t: 0.4, type: reclose, circuit: 2}"
               "\n  - {t: 0.5, type: trip, circuit: 1}"
               "\n  - {t: 0.6, type: load_step, dP_percent: 10, dQ_percent: -5}"
               "\n  - {t: 0.7, type: pm_step, dP: 0.05}"
               "\n  - {t: 0.8, type: vref_step, dV: -0.02}"
               "\n  - {t: 0.9, type: fault, location: terminal_bus}"
               "\n  - {t: 1.0, type: clear_fault}"
               "\n  - {t: 1.1, type: fault, location: hv_bus, X: 0.5}"
               "\n  - {t: 1.2, type: clear_fault}";
    t.network = "{transformer: {R: 0.001, X: 0.15}, circuits: [{R: 0.01, X: 0.5, B: 0.02}, "
                "{R: 0.02, X: 0.93, B: 0.01, in_service: false}], load: {P: 0.2, Q: -0.05}}";
    t.simulation = "{t_end: 10.5, output_step: 0.02, rtol: 1e-7, atol: 1e-9, pole_slip_angle_deg: 270}";
    t.operatingPoint = "{P: 0.9, Q: 0.3, Et: 1.0}";
    texts.push_back("description: every key\n" + t.str());
    // Machine MVA and kV, Vinf instead of Q, a 50 Hz machine.
    t.operatingPoint = "{P: 0.7, Et: 1.02, Vinf: 0.98}";
    t.machine = "{model: genrou, MVA: 2220, kV: 24, H: 3.7, KD: 0.5, Ra: 0.003, Xd: 1.81, Xq: 1.76, Xdp: 0.30, "
                "Xqp: 0.65, Xdpp: 0.23, Xqpp: 0.25, Xl: 0.16, Tdop: 8.0, Tqop: 1.0, Tdopp: 0.03, Tqopp: 0.07}";
    std::string y = t.str();
    y.replace(y.find("frequency_Hz: 60"), 16, "frequency_Hz: 50");
    texts.push_back(y);
    ScenarioText two;
    two.machine = ScenarioText::twoAxis();
    two.exciter = "{model: SEXS, TA_TB: 0.2, TB: 8, K: 150, TE: 0.04, EMIN: -4, EMAX: 4.5}";
    two.governor = "{model: constant}";
    two.pss = "{model: CPSS, K: 12, Tw: 2, T1: 0.15, T2: 0.03, T3: 0.2, T4: 0.05, VSmax: 0.12, VSmin: -0.09}";
    texts.push_back(two.str());
    for (const std::string mode : {"frozen", "dynamic"}) {
        ScenarioText fc;
        fc.machine = ScenarioText::fieldCircuit(mode);
        fc.exciter = "{model: STATIC, KA: 150, TR: 0.015, TA: 1.0, TB: 10.0, Efd_max: 6.0, Efd_min: -5.0}";
        fc.governor = "{model: TGOV1, R: 0.04, T1: 0.4, VMAX: 1.1, VMIN: 0.1, T2: 2.0, T3: 8.0, Dt: 0.1}";
        texts.push_back(fc.str());
    }
    ScenarioText cls;
    cls.machine = ScenarioText::gencls();
    cls.exciter = cls.pss = "{model: none}";
    texts.push_back(cls.str());
    // cosim with each stabilizer kind, every setting away from its default.
    ScenarioText ext;
    ext.pss = "{model: none}";
    const std::string cosim = "cosim: {exchange_step: 0.02, computation_delay_steps: 2, output_limit: 0.5, "
                              "bad_value_policy: hold_last, timeout: 5, retransmit_after: 0.05, stabilizer: ";
    texts.push_back(ext.str() + cosim +
                    "{kind: cpss, K: 8, Tw: 1.5, T1: 0.16, T2: 0.04, T3: 0.1, T4: 0.02, VSmax: 0.09, VSmin: -0.08, "
                    "excitation: {kind: prbs, band_low_Hz: 0.2, band_high_Hz: 2.5, min: -0.04, max: 0.06, "
                    "sinusoids: 20, trials: 5, seed: 7}}}\n");
    texts.push_back(ext.str() + cosim +
                    "{kind: ann, model: /models/m1, "
                    "fallback: {K: 8, Tw: 1.5, T1: 0.16, T2: 0.04, VSmax: 0.09, VSmin: -0.08}, "
                    "training: {horizon: 5, learning_rate: 0.01, effort_weight: 0.2, omega_ref: 1.001, "
                    "gradient_clip: 3, publish_model_id: learnt}, "
                    "assurance: {rate_limit: 4, supervisor: false, residual_sigmas: 5, residual_hold: 0.4, "
                    "envelope_margin: 0.8, envelope_hold: 0.3, saturation_hold: 1.5, transfer_time: 0.1}}}\n");
    texts.push_back(ext.str() + cosim + "{kind: ann, model_id: published_7}}\n");
    // A lost stabilizer's policy, with the plant's own fallback.
    texts.push_back(ext.str() + "cosim: {on_stabilizer_lost: fallback, stabilizer: {kind: cpss, K: 9, Tw: 1.4, T1: 0.15, T2: 0.03, "
                    "VSmax: 0.1, VSmin: -0.1}, fallback_stabilizer: {kind: cpss, K: 7, Tw: 1.2, T1: 0.14, T2: 0.02, "
                    "VSmax: 0.08, VSmin: -0.09}}\n");
    texts.push_back(ext.str() + "cosim: {on_stabilizer_lost: abort, stabilizer: {kind: cpss, K: 9, Tw: 1.4, T1: 0.15, T2: 0.03, "
                    "VSmax: 0.1, VSmin: -0.1}}\n");
    texts.push_back(ext.str() + cosim +
                    "{kind: none, excitation: {band_low_Hz: 0.15, band_high_Hz: 2.0, min: -0.03, max: 0.04, "
                    "sinusoids: 25, trials: 3, seed: 4}}}\n");
    // No cosim, and a run shorter than the default exchange step: cosim
    // must stay out of the written file.
    ScenarioText brief;
    brief.simulation = "{t_end: 0.005, output_step: 0.001}";
    texts.push_back(brief.str());
    // The standard stabilizers embedded and sampled, every key away from its default.
    const std::string pss1a = "input: electrical_power, Ks: -1.5, T5: 3, T6: 0.02, A1: 0.06, A2: 0.0017, A3: 0.01, "
                              "A4: 0.0002, A5: 0.004, A6: 0.0001, T1: 0.2, T2: 0.04, T3: 0.1, T4: 0.03, VSTmax: 0.09, "
                              "VSTmin: -0.08";
    const std::string pss2b = "Tw1: 3, Tw2: 4, T6: 0.01, Tw3: 5, Tw4: 6, T7: 7, Ks2: 1.1, Ks3: 0.9, T8: 0.6, T9: 0.15, "
                              "M: 4, N: 2, Ks1: 11, T1: 0.16, T2: 0.02, T3: 0.17, T4: 0.03, T10: 0.05, T11: 0.01, "
                              "VSI1max: 0.2, VSI1min: -0.3, VSI2max: 2.5, VSI2min: -1.5, VSTmax: 0.12, VSTmin: -0.11";
    const std::string ieeest = "input: electrical_power, A1: 0.06, A2: 0.0017, A3: 0.01, A4: 0.0002, A5: 0.004, "
                               "A6: 0.0001, T1: 0.2, T2: 0.04, T3: 0.1, T4: 0.03, T5: 2.5, T6: 1.2, Ks: -2, Lsmax: 0.08, "
                               "Lsmin: -0.07, Vcu: 1.3, Vcl: 0.7";
    for (const auto& [model, keys] : {std::pair{"PSS1A", pss1a}, {"PSS2B", pss2b}, {"IEEEST", ieeest}}) {
        ScenarioText embedded;
        embedded.pss = "{model: " + std::string(model) + ", " + keys + "}";
        texts.push_back(embedded.str());
        texts.push_back(ext.str() + cosim + "{kind: " + stabnet::config::lowerCase(model) + ", " + keys + "}}\n");
    }
    // GENSAL with and without saturation, and PSS/E's quadratic saturation
    // in GENROU and FIELD_CIRCUIT (both modes).
    ScenarioText gensal;
    gensal.machine = ScenarioText::gensal();
    texts.push_back(gensal.str());
    gensal.machine = "{model: GENSAL, H: 4.1, KD: 0.2, Ra: 0.002, Xd: 1.02, Xq: 0.7, Xdp: 0.25, Xdpp: 0.18, Xl: 0.13, "
                     "Tdop: 6.5, Tdopp: 0.04, Tqopp: 0.07}";
    texts.push_back(gensal.str());
    ScenarioText quadratic;
    quadratic.machine = ScenarioText::genrou();
    quadratic.machine.replace(quadratic.machine.find("{Asat"), std::string::npos, "{S10: 0.11, S12: 0.39}}");
    texts.push_back(quadratic.str());
    for (const std::string mode : {"frozen", "dynamic"}) {
        quadratic.machine = "{model: FIELD_CIRCUIT, H: 3.5, Ra: 0.003, Ladu: 1.65, Laqu: 1.60, Ll: 0.16, Lfd: 0.153, "
                            "Rfd: 0.0006, saturation: {S10: 0.09, S12: 0.32, mode: " + mode + "}}";
        texts.push_back(quadratic.str());
    }
    // The IEEE 421.5 exciters and IEEEG1, every key away from its default.
    ScenarioText st1a;
    st1a.exciter = "{model: ST1A, TR: 0.015, VIMAX: 0.4, VIMIN: -0.3, TC: 1.5, TB: 9, TC1: 0.2, TB1: 0.05, KA: 190, "
                   "TA: 0.03, VAMAX: 8, VAMIN: -7, VRMAX: 6.2, VRMIN: -5.5, KC: 0.05, KF: 0.02, TF: 0.8, KLR: 4, ILR: 4.2}";
    st1a.governor = "{model: IEEEG1, K: 18, T1: 0.25, T2: 0.1, T3: 0.12, UO: 0.4, UC: -0.6, PMAX: 1.1, PMIN: 0.05, "
                    "T4: 0.35, T5: 6, T6: 0.5, T7: 0.2, K1: 0.25, K2: 0.01, K3: 0.35, K4: 0.02, K5: 0.2, K6: 0.03, "
                    "K7: 0.1, K8: 0.04}";
    texts.push_back(st1a.str());
    ScenarioText ac4a;
    ac4a.exciter = "{model: AC4A, TR: 0.01, VIMAX: 9, VIMIN: -8, TC: 1.2, TB: 11, KA: 210, TA: 0.02, VRMAX: 5.5, "
                   "VRMIN: -4.4, KC: 0.07}";
    texts.push_back(ac4a.str());
    ScenarioText dc;
    dc.machine = ScenarioText::twoAxis();
    dc.exciter = "{model: ESDC1A, TR: 0.01, KA: 40, TA: 0.05, TB: 2, TC: 0.5, VRMAX: 5.5, VRMIN: -4.5, KE: 0.9, "
                 "TE: 0.5, KF: 0.08, TF: 1.1, E1: 3.2, SE1: 0.3, E2: 2.4, SE2: 0.09}";
    texts.push_back(dc.str());
    return texts;
}

}  // namespace

TEST(ScenarioYaml, EveryShippedScenarioWrittenOutReadsBackFieldByField) {
    const auto files = shippedScenarioFiles();
    ASSERT_GE(files.size(), 10u);  // scenarios/ holds ten scenarios besides the experiment
    for (const auto& f : files) {
        SCOPED_TRACE(f);
        expectRoundTrip(loadScenario(f));
    }
}

TEST(ScenarioYaml, EveryTestTextWrittenOutReadsBackFieldByField) {
    for (const auto& text : testTexts()) {
        SCOPED_TRACE(text);
        expectRoundTrip(parseScenario(text, kScenarios + "test.yaml"));
    }
}

TEST(ScenarioYaml, TheTestTextsSetEveryKeyAwayFromItsDefault) {
    // The round trip above catches a key a writer drops only where its value
    // is not the reader's default: the test texts differ from a scenario read
    // with the optional keys left out in every optional field.
    const auto texts = testTexts();
    const Scenario full = parseScenario(texts[0], "t.yaml");
    const Scenario sparse = parseScenario(ScenarioText{}.str(), "t.yaml");
    EXPECT_NE(full.network.rTransformer, sparse.network.rTransformer);
    EXPECT_NE(full.network.circuits[0].b, sparse.network.circuits[0].b);
    EXPECT_FALSE(full.network.circuits[1].inService);
    EXPECT_NE(full.simulation.tolerances.relative, sparse.simulation.tolerances.relative);
    EXPECT_NE(full.simulation.poleSlipAngleDeg, sparse.simulation.poleSlipAngleDeg);
    const Scenario mva = parseScenario(texts[1], "t.yaml");
    EXPECT_EQ(mva.baseMva, 2220.0);
    EXPECT_EQ(mva.frequencyHz, 50.0);
    EXPECT_FALSE(mva.operatingPoint.qPu.has_value());
    const Scenario cosim = parseScenario(texts[7], "t.yaml");
    EXPECT_EQ(cosim.cosim.badValuePolicy, CosimSettings::BadValuePolicy::HoldLast);
    EXPECT_EQ(cosim.cosim.computationDelaySteps, 2u);
    ASSERT_TRUE(cosim.cosim.stabilizer.onlineTraining.has_value());
    EXPECT_EQ(cosim.cosim.stabilizer.onlineTraining->omegaRefPu, 1.001);
    EXPECT_FALSE(cosim.cosim.stabilizer.assurance.supervisorEnabled);
}

TEST(ScenarioYaml, TheIeeeModelTextsSetEveryOptionalKeyAwayFromItsDefault) {
    const auto texts = testTexts();
    const auto parsed = [](const std::string& exciter, const std::string& governor) {
        ScenarioText t;
        t.exciter = exciter;
        if (!governor.empty()) t.governor = governor;
        return parseScenario(t.str(), "t.yaml");
    };
    ASSERT_GE(texts.size(), 3u);  // the ST1A + IEEEG1, AC4A and ESDC1A texts come last
    const Scenario n = parseScenario(texts[texts.size() - 3], "t.yaml");
    const Scenario sparse = parsed("{model: ST1A, TR: 0.015, TC: 1.5, TB: 9, KA: 190, TA: 0.03, VRMAX: 6.2, VRMIN: -5.5, KC: 0.05}",
                                   "{model: IEEEG1, K: 18, T3: 0.12, UO: 0.4, UC: -0.6, PMAX: 1.1, PMIN: 0.05, T4: 0.35, K1: 1}");
    const auto& a = std::get<St1aParams>(n.exciter);
    const auto& b = std::get<St1aParams>(sparse.exciter);
    for (auto [x, y] : {std::pair{a.viMaxPu, b.viMaxPu}, {a.viMinPu, b.viMinPu}, {a.tc1S, b.tc1S}, {a.tb1S, b.tb1S},
                        {a.vaMaxPu, b.vaMaxPu}, {a.vaMinPu, b.vaMinPu}, {a.kf, b.kf}, {a.tfS, b.tfS}, {a.klr, b.klr},
                        {a.ilrPu, b.ilrPu}})
        EXPECT_NE(x, y);
    const auto& g = std::get<Ieeeg1Params>(n.governor);
    const auto& h = std::get<Ieeeg1Params>(sparse.governor);
    for (auto [x, y] : {std::pair{g.t1S, h.t1S}, {g.t2S, h.t2S}, {g.t5S, h.t5S}, {g.t6S, h.t6S}, {g.t7S, h.t7S}})
        EXPECT_NE(x, y);
    for (std::size_t i = 0; i < g.kStage.size(); ++i) EXPECT_NE(g.kStage[i], 0.0) << "K" << i + 1;  // the default
    const auto c = std::get<Ac4aParams>(parseScenario(texts[texts.size() - 2], "t.yaml").exciter);
    const auto d = std::get<Ac4aParams>(
        parsed("{model: AC4A, TR: 0.01, TC: 1.2, TB: 11, KA: 210, TA: 0.02, VRMAX: 5.5, VRMIN: -4.4}", "").exciter);
    EXPECT_NE(c.viMaxPu, d.viMaxPu);
    EXPECT_NE(c.viMinPu, d.viMinPu);
    EXPECT_NE(c.kc, d.kc);
    const auto e = std::get<Esdc1aParams>(parseScenario(texts.back(), "t.yaml").exciter);
    const auto f = std::get<Esdc1aParams>(
        parsed("{model: ESDC1A, KA: 40, TA: 0.05, VRMAX: 5.5, VRMIN: -4.5, KE: 0.9, TE: 0.5, KF: 0.08, TF: 1.1}", "").exciter);
    for (auto [x, y] : {std::pair{e.trS, f.trS}, {e.tbS, f.tbS}, {e.tcS, f.tcS}, {e.saturation.e1Pu, f.saturation.e1Pu},
                        {e.saturation.se1, f.saturation.se1}, {e.saturation.e2Pu, f.saturation.e2Pu},
                        {e.saturation.se2, f.saturation.se2}})
        EXPECT_NE(x, y);
}

TEST(ScenarioYaml, DoublesComeBackBitForBit) {
    ScenarioText t;
    t.operatingPoint = "{P: 0.1234567890123456789, Q: 0.30000000000000004, Et: 1.0000000000000002}";
    const Scenario s = parseScenario(t.str(), "t.yaml");
    const Scenario back = writtenAndRead(s);
    EXPECT_EQ(back.operatingPoint.pPu, s.operatingPoint.pPu);
    EXPECT_EQ(*back.operatingPoint.qPu, 0.30000000000000004);
    EXPECT_NE(*back.operatingPoint.qPu, 0.3);
    EXPECT_EQ(back.operatingPoint.etPu, 1.0000000000000002);
}

TEST(ScenarioYaml, ARelativeModelDirectoryIsReadAsAnAbsolutePathAndWrittenSo) {
    // Relative to the file, which is itself named relative to the working directory.
    ScenarioText t;
    t.pss = "{model: none}";
    const Scenario s = parseScenario(t.str() + "cosim: {stabilizer: {kind: ann, model: ../out/model}}\n", "scenarios/x.yaml");
    EXPECT_EQ(s.cosim.stabilizer.annModelDir, (fs::current_path() / "scenarios/../out/model").string());
    EXPECT_EQ(writtenAndRead(s).cosim.stabilizer.annModelDir, s.cosim.stabilizer.annModelDir);
}

TEST(WithStabilizer, TheEditIsOnTheStructAndTheTextReadsBackToIt) {
    const Scenario s = loadScenario(kScenarios + "kharrazi2015_identification.yaml");
    stabnet::stabilizers::StabilizerConfig cfg;
    cfg.kind = "ann";
    cfg.annModelDir = "relative/model";
    cfg.leadLag = stabnet::control::LeadLagPssParams{};
    cfg.leadLag->gain = 7.25;
    ann::ExcitationSignal x;
    x.multisine.seed = 9;
    x.bandHighHz = 2.75;
    cfg.excitation = x;
    cfg.excitationSamples = 3;  // the caller's count is not the run's
    ann::ControllerTrainingSettings tr;
    tr.horizon = 12;
    tr.effortWeight = 0.125;
    cfg.onlineTraining = tr;
    cfg.publishModelId = "episode_1";
    const Scenario w = withStabilizer(s, cfg, "(training episode)");
    EXPECT_EQ(w.sourceFile, s.sourceFile + " (training episode)");
    EXPECT_EQ(w.cosim.stabilizer.kind, "ann");
    EXPECT_EQ(w.cosim.stabilizer.leadLag->gain, 7.25);
    EXPECT_EQ(w.cosim.stabilizer.annModelDir, fs::absolute("relative/model").string());
    EXPECT_EQ(w.cosim.stabilizer.excitationSamples,
              static_cast<std::size_t>(std::llround(s.simulation.tEndS / s.cosim.exchangeStepS)) + 1);
    EXPECT_EQ(w.cosim.stabilizer.onlineTraining->horizon, 12);
    // Everything else is the scenario's own.
    EXPECT_EQ(w.events.size(), s.events.size());
    EXPECT_EQ(w.simulation.tEndS, s.simulation.tEndS);
    // What travels is what the struct says.
    const Scenario back = parseScenario(w.text, w.sourceFile);
    EXPECT_EQ(fieldsOf(back), fieldsOf(w)) << w.text;
}

TEST(WithStabilizer, ReplacingWithNoneDropsTheExcitation) {
    const Scenario s = loadScenario(kScenarios + "kharrazi2015_identification.yaml");
    const Scenario w = withStabilizer(s, stabnet::stabilizers::StabilizerConfig{}, "plain");
    EXPECT_EQ(w.cosim.stabilizer.kind, "none");
    EXPECT_FALSE(w.cosim.stabilizer.excitation.has_value());
    EXPECT_EQ(w.cosim.stabilizer.excitationSamples, 0u);
    EXPECT_EQ(fieldsOf(parseScenario(w.text, w.sourceFile)), fieldsOf(w)) << w.text;
}

TEST(WithStabilizer, AStabilizerBesideTheEmbeddedPssOrAnOverlongIdIsAnError) {
    const Scenario s = parseScenario(ScenarioText{}.str(), "embedded.yaml");  // pss: CPSS
    stabnet::stabilizers::StabilizerConfig cfg;
    cfg.kind = "cpss";
    cfg.leadLag = stabnet::control::LeadLagPssParams{};
    try {
        withStabilizer(s, cfg, "as run x");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("embedded.yaml as run x: cosim.stabilizer: the plant already has an embedded PSS"),
                  std::string::npos)
            << e.what();
    }
    Scenario plain = s;
    plain.pss = NoPss{};
    cfg.kind = "ann";
    cfg.annModelId = std::string(65, 'm');
    try {
        withStabilizer(plain, cfg, "as run y");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("embedded.yaml as run y: cosim.stabilizer.model_id: must be at most 64"),
                  std::string::npos)
            << e.what();
    }
}

TEST(ComposeScenario, SweepValuesAndTheStabilizerAreInTheStructAndItsText) {
    const std::string file = kScenarios + "kharrazi2015_a.yaml";
    SweepPoint point;
    point.label = "weak";
    point.set = {{"operating_point.P", 0.8125}, {"exciter.KA", 150.0}, {"network.circuits.1.X", 1.2}};
    StabilizerEntry cpss;
    cpss.kind = "cpss";
    cpss.name = "cpss";
    cpss.leadLag = stabnet::control::LeadLagPssParams{};
    cpss.leadLag->t1S = 0.2;
    const Scenario sc = composeScenario(file, point, "a_cpss_weak", &cpss);
    EXPECT_EQ(sc.name, "a_cpss_weak");
    EXPECT_EQ(sc.sourceFile, file + " as run a_cpss_weak");
    EXPECT_EQ(sc.operatingPoint.pPu, 0.8125);
    EXPECT_EQ(std::get<StaticExciterParams>(sc.exciter).ka, 150.0);
    EXPECT_EQ(sc.network.circuits.at(1).x, 1.2);
    EXPECT_TRUE(std::holds_alternative<NoPss>(sc.pss));
    EXPECT_EQ(sc.cosim.stabilizer.kind, "cpss");
    EXPECT_EQ(sc.cosim.stabilizer.leadLag->t1S, 0.2);
    EXPECT_EQ(fieldsOf(parseScenario(sc.text, sc.sourceFile)), fieldsOf(sc)) << sc.text;

    // An ann by directory and by published id; without a stabilizer, the file's own.
    StabilizerEntry nn;
    nn.kind = "ann";
    nn.name = "nn";
    nn.leadLag = cpss.leadLag;
    nn.assurance.residualSigmas = 4.5;
    for (const Scenario& s : {composeScenario(file, point, "a_nn", &nn, "/models/nn"),
                              composeScenario(file, point, "a_nn_dds", &nn, "", "published_1"),
                              composeScenario(file, point, "a_own")}) {
        SCOPED_TRACE(s.name);
        EXPECT_EQ(fieldsOf(parseScenario(s.text, s.sourceFile)), fieldsOf(s)) << s.text;
        EXPECT_EQ(s.operatingPoint.pPu, 0.8125);
    }
    const Scenario byId = composeScenario(file, point, "a_nn_dds", &nn, "", "published_1");
    EXPECT_EQ(byId.cosim.stabilizer.annModelId, "published_1");
    EXPECT_EQ(byId.cosim.stabilizer.assurance.residualSigmas, 4.5);
    EXPECT_TRUE(byId.cosim.stabilizer.annModelDir.empty());
}

TEST(ComposeScenario, APathTheScenarioLacksNamesThePoint) {
    SweepPoint point;
    point.label = "typo";
    point.set = {{"exciter.KAA", 150.0}};
    try {
        composeScenario(kScenarios + "kharrazi2015_a.yaml", point, "x");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("(operating point typo): 'exciter.KAA': the scenario has no 'KAA' to set"),
                  std::string::npos)
            << e.what();
    }
}

TEST(LoadScenario, AMissingFileIsAScenarioErrorNamingIt) {
    try {
        loadScenario("/no/such/scenario.yaml");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_STREQ(e.what(), "/no/such/scenario.yaml: cannot open the file");
    }
    try {
        loadExperiment("/no/such/experiment.yaml");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_STREQ(e.what(), "/no/such/experiment.yaml: cannot open the file");
    }
}

namespace {

// An experiment file in the test's temporary folder with the given variants.
std::string experimentWith(const std::string& variants) {
    const fs::path dir = fs::temp_directory_path() / ("stabnet_cfg_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    fs::create_directories(dir);
    const std::string path = (dir / "x.yaml").string();
    std::ofstream(path) << "experiment: x\n"
                           "identification: {scenario: " << kScenarios << "kharrazi2015_identification.yaml}\n"
                           "controller:\n"
                           "  training: [" << kScenarios << "kharrazi2015_training.yaml]\n"
                           "  variants:\n"
                        << variants
                        << "validation:\n"
                           "  scenarios: [" << kScenarios << "kharrazi2015_a.yaml]\n"
                           "  stabilizers: [{name: none, kind: none}]\n";
    return path;
}

std::string experimentError(const std::string& variants) {
    const std::string path = experimentWith(variants);
    try {
        loadExperiment(path);
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

// Sweep values, a YAML syntax error: every refusal names the file, line and field.
TEST(ExperimentFile, BadSweepValuesAndASyntaxErrorNameTheFileLineAndField) {
    const std::string base = experimentWith("    - {name: a}\n");
    const std::string text = stabnet::readTextFile(base);
    const auto errorWith = [&](const std::string& tail) {
        const std::string path = base + ".bad.yaml";
        std::ofstream(path) << text << tail;
        try {
            loadExperiment(path);
        } catch (const ScenarioError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const int sweepLine = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 3;  // the grid's list
    for (const char* bad : {".nan", ".inf", "heavy"}) {
        const std::string msg = errorWith(std::string("sweep:\n  grid:\n    operating_point.P: [0.8, ") + bad + "]\n");
        EXPECT_NE(msg.find(".bad.yaml:" + std::to_string(sweepLine) + ":"), std::string::npos) << bad << ": " << msg;
        EXPECT_NE(msg.find("sweep.grid.operating_point.P: values must be"), std::string::npos) << bad << ": " << msg;
    }
    std::string msg = errorWith("sweep:\n  points: [{label: x, set: {operating_point.P: .nan}}]\n");
    EXPECT_NE(msg.find("sweep.points[1].set: values must be finite numbers"), std::string::npos) << msg;
    // Not a mapping of names, not a list of points: refused by field, never yaml-cpp's bad conversion.
    msg = errorWith("sweep:\n  points: [{label: x, set: [operating_point.P, 0.8]}]\n");
    EXPECT_NE(msg.find("sweep.points[1].set: must be a mapping"), std::string::npos) << msg;
    msg = errorWith("sweep:\n  points: [{label: x, set: {[operating_point.P]: 0.8}}]\n");
    EXPECT_NE(msg.find("sweep.points[1].set: a key must be a plain name"), std::string::npos) << msg;
    msg = errorWith("sweep:\n  grid: [operating_point.P, 0.8]\n");
    EXPECT_NE(msg.find("sweep.grid: must be a mapping"), std::string::npos) << msg;
    msg = errorWith("sweep:\n  grid: {{a: 1}: [0.8]}\n");
    EXPECT_NE(msg.find("sweep.grid: a key must be a plain name"), std::string::npos) << msg;
    msg = errorWith("sweep:\n  points: {label: x}\n");
    EXPECT_NE(msg.find("sweep.points: must be a list of operating points"), std::string::npos) << msg;
    msg = errorWith("sweep: {grid: {operating_point.P: [0.8, 0.9}\n");
    EXPECT_NE(msg.find(".bad.yaml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(ExperimentVariants, ReadTheScenarioTrainingKeys) {
    const Experiment x = loadExperiment(experimentWith(
        "    - {name: a}\n"
        "    - {name: b, horizon: 30, learning_rate: 0.02, effort_weight: 0.1, omega_ref: 1.002, gradient_clip: 4}\n"));
    ASSERT_EQ(x.variants.size(), 2u);
    const ann::ControllerTrainingSettings defaults;
    EXPECT_EQ(x.variants[0].training.horizon, defaults.horizon);
    EXPECT_EQ(x.variants[0].training.learningRate, defaults.learningRate);
    EXPECT_EQ(x.variants[0].training.effortWeight, defaults.effortWeight);
    EXPECT_EQ(x.variants[0].training.gradientClip, defaults.gradientClip);
    EXPECT_EQ(x.variants[1].name, "b");
    EXPECT_EQ(x.variants[1].training.horizon, 30);
    EXPECT_EQ(x.variants[1].training.learningRate, 0.02);
    EXPECT_EQ(x.variants[1].training.effortWeight, 0.1);
    EXPECT_EQ(x.variants[1].training.omegaRefPu, 1.002);
    EXPECT_EQ(x.variants[1].training.gradientClip, 4.0);
}

TEST(ExperimentVariants, TheOldKeyEffortNamesItsNewName) {
    const std::string msg = experimentError("    - {name: a}\n    - {name: b, horizon: 30, effort: 0.1}\n");
    EXPECT_NE(msg.find("x.yaml:7:38:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("controller.variants[2].effort: renamed to effort_weight"), std::string::npos) << msg;
}

TEST(ExperimentVariants, TheOldKeyClipNamesItsNewName) {
    const std::string msg = experimentError("    - {name: a, clip: 2}\n");
    EXPECT_NE(msg.find("x.yaml:6:23:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("controller.variants[1].clip: renamed to gradient_clip"), std::string::npos) << msg;
}

TEST(ExperimentVariants, KeepTheirRulesAndTheTrainingSectionsRules) {
    EXPECT_NE(experimentError("    - {name: a, horizon: 1001}\n").find("controller.variants[1].horizon: must be in 1..1000"),
              std::string::npos);
    EXPECT_NE(experimentError("    - {name: a, learning_rate: 0}\n").find("controller.variants[1].learning_rate: must be > 0"),
              std::string::npos);
    EXPECT_NE(experimentError("    - {name: a, effort_weight: -1}\n").find("controller.variants[1].effort_weight: must be >= 0"),
              std::string::npos);
    EXPECT_NE(experimentError("    - {horizon: 3}\n").find("controller.variants[1].name: missing"), std::string::npos);
    EXPECT_NE(experimentError("    - {name: a, publish_model_id: p}\n").find("controller.variants[1].publish_model_id: unknown key"),
              std::string::npos);
}

// validation.run_attempts: how often a run whose service is lost is started.
TEST(ExperimentValidation, RunAttemptsDefaultAndRange) {
    EXPECT_EQ(loadExperiment(experimentWith("    - {name: a}\n")).runAttempts, 3);
    const fs::path dir = fs::path(experimentWith("    - {name: a}\n")).parent_path();
    std::ifstream in(dir / "x.yaml");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("validation:\n");
    ASSERT_NE(at, std::string::npos) << text;
    for (const auto& [value, ok] : std::vector<std::pair<std::string, bool>>{{"1", true}, {"0", false}, {"11", false}}) {
        std::string t = text;
        t.insert(at + 12, "  run_attempts: " + value + "\n");
        const fs::path f = dir / ("attempts_" + value + ".yaml");
        std::ofstream(f) << t;
        if (ok) {
            EXPECT_EQ(loadExperiment(f.string()).runAttempts, 1);
        } else {
            try {
                loadExperiment(f.string());
                ADD_FAILURE() << "run_attempts " << value << " accepted";
            } catch (const ScenarioError& e) {
                EXPECT_NE(std::string(e.what()).find("validation.run_attempts: must be in 1..10"), std::string::npos) << e.what();
            }
        }
    }
}

// The horizon method's imitation restarts and the identifier's extra
// records (identify_with_teacher, identifier_refit): read, defaulted, and
// out of range named at the key.
TEST(ExperimentVariants, HorizonImitationRestartsAndRefitKeys) {
    const Experiment x = loadExperiment(experimentWith(
        "    - {name: a, method: horizon}\n"
        "    - {name: b, method: horizon, imitation_restarts: 5, identifier_refit: true, identify_with_teacher: true}\n"));
    ASSERT_EQ(x.variants.size(), 2u);
    ASSERT_TRUE(x.variants[0].horizonMethod && x.variants[1].horizonMethod);
    const HorizonVariant defaults;
    EXPECT_EQ(x.variants[0].horizonMethod->imitationRestarts, defaults.imitationRestarts);
    EXPECT_FALSE(x.variants[0].horizonMethod->refitIdentifier);
    EXPECT_FALSE(x.variants[0].horizonMethod->identifyWithTeacher);
    EXPECT_EQ(x.variants[1].horizonMethod->imitationRestarts, 5);
    EXPECT_TRUE(x.variants[1].horizonMethod->refitIdentifier);
    EXPECT_TRUE(x.variants[1].horizonMethod->identifyWithTeacher);
    const std::string msg = experimentError("    - {name: a, method: horizon, imitation_restarts: 21}\n");
    EXPECT_NE(msg.find("controller.variants[1].imitation_restarts: must be in 0..20"), std::string::npos) << msg;
    const std::string flag = experimentError("    - {name: a, method: horizon, identifier_refit: maybe}\n");
    EXPECT_NE(flag.find("controller.variants[1].identifier_refit"), std::string::npos) << flag;
}

TEST(ExperimentVariants, HorizonSpeedWashoutAndImitationRecordKeys) {
    const Experiment x = loadExperiment(experimentWith(
        "    - {name: a, method: horizon}\n"
        "    - {name: b, method: horizon, speed_washout: 1.4, imitate_on_training_runs: true}\n"));
    ASSERT_EQ(x.variants.size(), 2u);
    EXPECT_EQ(x.variants[0].horizonMethod->speedWashoutS, 0.0) << "no washout unless asked";
    EXPECT_FALSE(x.variants[0].horizonMethod->imitateOnTrainingRuns);
    EXPECT_EQ(x.variants[1].horizonMethod->speedWashoutS, 1.4);
    EXPECT_TRUE(x.variants[1].horizonMethod->imitateOnTrainingRuns);
    EXPECT_FALSE(x.variants[1].horizonMethod->imitationLowestItae) << "first_passing unless asked";
    EXPECT_EQ(x.variants[1].horizonMethod->controllerSpeedDelays, 2);
    EXPECT_EQ(x.variants[1].horizonMethod->controllerOutputDelays, 2);
    const Experiment d = loadExperiment(
        experimentWith("    - {name: a, method: horizon, controller_speed_delays: 4, controller_output_delays: 0}\n"));
    EXPECT_EQ(d.variants[0].horizonMethod->controllerSpeedDelays, 4);
    EXPECT_EQ(d.variants[0].horizonMethod->controllerOutputDelays, 0);
    EXPECT_EQ(x.variants[1].horizonMethod->imitationSwings, 0);
    EXPECT_EQ(loadExperiment(experimentWith("    - {name: a, method: horizon, imitation_swings: 40}\n")).variants[0].horizonMethod->imitationSwings, 40);
    const std::string swings = experimentError("    - {name: a, method: horizon, imitation_swings: -1}\n");
    EXPECT_NE(swings.find("controller.variants[1].imitation_swings: must be in 0..10000"), std::string::npos) << swings;
    const std::string delays = experimentError("    - {name: a, method: horizon, controller_output_delays: 51}\n");
    EXPECT_NE(delays.find("controller.variants[1].controller_output_delays: must be in 0..50"), std::string::npos) << delays;
    const std::string msg = experimentError("    - {name: a, method: horizon, speed_washout: -1}\n");
    EXPECT_NE(msg.find("controller.variants[1].speed_washout: must be a time >= 0 s"), std::string::npos) << msg;
    EXPECT_TRUE(loadExperiment(experimentWith("    - {name: a, method: horizon, imitation_choice: lowest_itae}\n"))
                    .variants[0]
                    .horizonMethod->imitationLowestItae);
    const std::string choice = experimentError("    - {name: a, method: horizon, imitation_choice: best}\n");
    EXPECT_NE(choice.find("controller.variants[1].imitation_choice: must be first_passing or lowest_itae, got 'best'"), std::string::npos)
        << choice;
    EXPECT_FALSE(std::isfinite(x.variants[0].horizonMethod->imitationMaxUNrmse));  // no bound unless asked
    EXPECT_EQ(loadExperiment(experimentWith("    - {name: a, method: horizon, imitation_max_u_nrmse: 0.1}\n"))
                  .variants[0]
                  .horizonMethod->imitationMaxUNrmse,
              0.1);
    const std::string bound = experimentError("    - {name: a, method: horizon, imitation_max_u_nrmse: 0}\n");
    EXPECT_NE(bound.find("controller.variants[1].imitation_max_u_nrmse: must be > 0"), std::string::npos) << bound;
    // Where the updates come from: the identifier's free runs unless asked.
    using Gradient = ann::HorizonSettings::Gradient;
    EXPECT_EQ(x.variants[0].horizonMethod->horizon.gradient, Gradient::IdentifierRollout);
    const Experiment g = loadExperiment(
        experimentWith("    - {name: a, method: horizon, gradient: plant_trajectory, trajectory_damping: 3}\n"));
    EXPECT_EQ(g.variants[0].horizonMethod->horizon.gradient, Gradient::PlantTrajectory);
    EXPECT_EQ(g.variants[0].horizonMethod->horizon.trajectoryDamping, 3.0);
    const std::string gradient = experimentError("    - {name: a, method: horizon, gradient: plant}\n");
    EXPECT_NE(gradient.find("controller.variants[1].gradient: must be identifier_rollout or plant_trajectory, got 'plant'"), std::string::npos)
        << gradient;
    EXPECT_FALSE(g.variants[0].horizonMethod->horizon.backtrackByDamping) << "halve unless asked";
    EXPECT_TRUE(loadExperiment(experimentWith("    - {name: a, method: horizon, gradient: plant_trajectory, trajectory_backtrack: damp}\n"))
                    .variants[0]
                    .horizonMethod->horizon.backtrackByDamping);
    const std::string backtrack = experimentError("    - {name: a, method: horizon, trajectory_backtrack: shrink}\n");
    EXPECT_NE(backtrack.find("controller.variants[1].trajectory_backtrack: must be halve or damp, got 'shrink'"), std::string::npos)
        << backtrack;
    const std::string damping = experimentError("    - {name: a, method: horizon, trajectory_damping: 0}\n");
    EXPECT_NE(damping.find("controller.variants[1].trajectory_damping: must be > 0"), std::string::npos) << damping;
    // The sensitivity window: the whole segment unless asked; a whole number of samples.
    EXPECT_EQ(g.variants[0].horizonMethod->horizon.trajectoryWindow, 0);
    EXPECT_EQ(loadExperiment(experimentWith("    - {name: a, method: horizon, gradient: plant_trajectory, trajectory_window: 25}\n"))
                  .variants[0]
                  .horizonMethod->horizon.trajectoryWindow,
              25);
    for (const char* bad : {"2.5", "-1", "1e12"}) {
        const std::string window = experimentError(std::string("    - {name: a, method: horizon, trajectory_window: ") + bad + "}\n");
        EXPECT_NE(window.find("controller.variants[1].trajectory_window: must be a whole number of samples in 0..100000"), std::string::npos)
            << bad << ": " << window;
    }
}

// The controller's power input (power_delays): none unless asked; its
// washout and scale checked; and refused, naming the field and what to
// change, where nothing can feed it or train it.
TEST(ExperimentVariants, HorizonPowerInputKeys) {
    const Experiment none = loadExperiment(experimentWith("    - {name: a, method: horizon}\n"));
    EXPECT_EQ(none.variants[0].horizonMethod->powerDelays, -1);
    const Experiment p = loadExperiment(experimentWith(
        "    - {name: a, method: horizon, gradient: plant_trajectory, power_delays: 1, power_washout: 5, power_scale: 0.2}\n"));
    EXPECT_EQ(p.variants[0].horizonMethod->powerDelays, 1);
    EXPECT_EQ(p.variants[0].horizonMethod->powerWashoutS, 5.0);
    EXPECT_EQ(p.variants[0].horizonMethod->powerScalePu, 0.2);
    const std::pair<const char*, const char*> bad[] = {
        {"gradient: plant_trajectory, power_delays: 1.5", "power_delays: must be a whole number in 0..50"},
        {"gradient: plant_trajectory, power_delays: 51", "power_delays: must be a whole number in 0..50"},
        {"gradient: plant_trajectory, power_delays: 1, power_washout: 0", "power_washout: must be a finite time > 0 s"},
        {"gradient: plant_trajectory, power_delays: 1, power_scale: -1", "power_scale: must be > 0 pu"},
        {"power_delays: 1", "power_delays: a power input is trained along the plant's trajectories: set gradient: plant_trajectory"},
        {"gradient: plant_trajectory, power_delays: 1, imitation_swings: 5", "power_delays: the synthetic swings of imitation_swings"},
        {"gradient: plant_trajectory, power_delays: 1, channels: [omega, vt]", "power_delays: a power input needs the identifier's pe channel"},
    };
    for (const auto& [keys, want] : bad) {
        const std::string msg = experimentError(std::string("    - {name: a, method: horizon, ") + keys + "}\n");
        EXPECT_NE(msg.find(std::string("controller.variants[1].") + want), std::string::npos) << keys << ": " << msg;
    }
}

TEST(ScenarioTraining, TheOldKeyEffortNamesItsNewName) {
    ScenarioText t;
    t.pss = "{model: none}";
    const std::string y = t.str() + "cosim:\n  stabilizer:\n    kind: ann\n    model: /m\n"
                                    "    training: {publish_model_id: p, effort: 0.1}\n";
    try {
        parseScenario(y, "bad.yaml");
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.yaml:15:"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cosim.stabilizer.training.effort: renamed to effort_weight"), std::string::npos)
            << e.what();
    }
}
