// Bad scenario input: every error names the file, the line and the field.
#include <gtest/gtest.h>

#include <algorithm>

#include "config/scenario.h"
#include "tests/config/scenario_text.h"

using namespace stabnet::plant;
using namespace stabnet::config;
using stabnet::testing::ScenarioText;

namespace {
std::string errorOf(const std::string& yaml) {
    try {
        parseScenario(yaml, "bad.yaml");
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}
// The line number of the first line containing `needle`, 1-based.
int lineOf(const std::string& text, const std::string& needle) {
    const auto pos = text.find(needle);
    return static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n')) + 1;
}
void expectError(const std::string& yaml, const std::string& field, const std::string& why, int line) {
    const std::string msg = errorOf(yaml);
    ASSERT_FALSE(msg.empty()) << "no error for " << field;
    EXPECT_NE(msg.find("bad.yaml:" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
}
}  // namespace

TEST(ScenarioFile, TheShippedTextParses) { EXPECT_NO_THROW(parseScenario(ScenarioText{}.str(), "ok.yaml")); }

TEST(ScenarioFile, UnknownKeyIsAnError) {
    ScenarioText t;
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4, Kaa: 3}";
    const std::string y = t.str();
    expectError(y, "exciter.Kaa", "unknown key", lineOf(y, "exciter:"));
}

// Found by the scenario fuzzer (CI, 2026-12-17): a list or a mapping used as
// a key escaped as yaml-cpp's own bad-conversion exception, naming no field.
TEST(ScenarioFile, AListOrAMappingAsAKeyIsRefusedAtItsLine) {
    for (const char* key : {"[KA, KB]", "{KA: 1}"}) {
        ScenarioText t;
        t.exciter = std::string("{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4, ") + key + ": 3}";
        const std::string y = t.str();
        expectError(y, "exciter", "a key must be a plain name, not a list or a mapping", lineOf(y, "exciter:"));
    }
    // Block style, the explicit key form.
    ScenarioText t;
    t.exciter = "\n    model: STATIC\n    KA: 200\n    TR: 0.02\n    Efd_max: 7.0\n    Efd_min: -6.4\n    ? [a, b]\n    : 3";
    const std::string y = t.str();
    expectError(y, "exciter", "a key must be a plain name", lineOf(y, "? [a, b]"));
}

TEST(ScenarioFile, AMisspeltKeyNamesTheNearestKeyOfItsSection) {
    ScenarioText t;
    // The optional keys are known too (TA, TB: the exciter's lead-lag).
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4, TAA: 0.1}";
    std::string y = t.str();
    expectError(y, "exciter.TAA", "unknown key (did you mean 'TA'?)", lineOf(y, "exciter:"));
    // Case and a swap of two letters count as one edit each.
    t = ScenarioText{};
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4, bt: 0.1}";
    y = t.str();
    expectError(y, "exciter.bt", "unknown key (did you mean 'TB'?)", lineOf(y, "exciter:"));
    // Nothing near: no suggestion.
    t = ScenarioText{};
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4, overexcitation: 3}";
    y = t.str();
    const std::string msg = errorOf(y);
    EXPECT_NE(msg.find("exciter.overexcitation: unknown key"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("did you mean"), std::string::npos) << msg;
}

TEST(ScenarioFile, AMissingKeyNamesAKeyOfTheSectionThatLooksLikeItMisspelt) {
    ScenarioText t;
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 7.0, Efd_mni: -6.4}";
    const std::string y = t.str();
    expectError(y, "exciter.Efd_min", "missing (required); is 'Efd_mni' at line " + std::to_string(lineOf(y, "exciter:")) +
                                          " a misspelling of it?",
                lineOf(y, "exciter:"));
    // Nothing near: just missing. A short key is near only by case or a
    // swap: a missing P is not taken for the Q beside it.
    for (const char* op : {"{Q: 0.3, Et: 1.0}", "{Q: 0.3, Et: 1.0, power: 0.9}"}) {
        ScenarioText u;
        u.operatingPoint = op;
        const std::string msg = errorOf(u.str());
        EXPECT_NE(msg.find("operating_point.P: missing (required)"), std::string::npos) << msg;
        EXPECT_EQ(msg.find("misspelling"), std::string::npos) << msg;
    }
    ScenarioText v;
    v.operatingPoint = "{p: 0.9, Q: 0.3, Et: 1.0}";
    const std::string msg = errorOf(v.str());
    EXPECT_NE(msg.find("operating_point.P: missing (required); is 'p' at line"), std::string::npos) << msg;
}

TEST(ScenarioFile, NanOrInfinityAsAParameterIsRefusedBeforeAnyPlantIsBuilt) {
    for (const char* v : {".nan", ".NaN", ".inf", "-.inf"}) {
        ScenarioText t;
        t.machine = std::string("{model: GENCLS, H: ") + v + ", Xdp: 0.3}";
        t.exciter = t.pss = "{model: none}";
        const std::string y = t.str();
        expectError(y, "machine.H", "must be a finite number", lineOf(y, "machine:"));
    }
}

TEST(ScenarioFile, MissingFieldIsAnError) {
    ScenarioText t;
    t.exciter = "{model: STATIC, TR: 0.02, Efd_max: 7.0, Efd_min: -6.4}";
    const std::string y = t.str();
    expectError(y, "exciter.KA", "missing", lineOf(y, "exciter:"));
}

TEST(ScenarioFile, NonPositiveInertiaIsAnError) {
    ScenarioText t;
    t.machine = "{model: GENCLS, H: 0, Xdp: 0.3}";
    t.exciter = t.pss = "{model: none}";
    const std::string y = t.str();
    expectError(y, "machine.H", "must be > 0", lineOf(y, "machine:"));
}

TEST(ScenarioFile, NegativeTimeConstantIsAnError) {
    ScenarioText t;
    t.pss = "{model: CPSS, K: 9.5, Tw: 1.4, T1: -0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}";
    const std::string y = t.str();
    expectError(y, "pss.T1", "must be >= 0", lineOf(y, "pss:"));
}

TEST(ScenarioFile, TransientReactanceAboveSynchronousIsAnError) {
    ScenarioText t;
    t.machine = "{model: TWO_AXIS, H: 3.5, Ra: 0.003,\n  Xd: 1.81,\n  Xq: 1.76,\n  Xdp: 1.9,\n  Xqp: 0.65, Tdop: 8, Tqop: 1}";
    const std::string y = t.str();
    expectError(y, "machine.Xdp", "must be < Xd", lineOf(y, "Xdp: 1.9"));
}

TEST(ScenarioFile, ValueOfTheWrongTypeIsAnError) {
    ScenarioText t;
    t.operatingPoint = "{P: lots, Q: 0.3, Et: 1.0}";
    const std::string y = t.str();
    expectError(y, "operating_point.P", "must be a number", lineOf(y, "operating_point:"));
}

TEST(ScenarioFile, EventOnAMissingCircuitIsAnError) {
    ScenarioText t;
    t.events = "\n  - {t: 0.2, type: trip, circuit: 3}";
    const std::string y = t.str();
    expectError(y, "events[1].circuit", "from 1 to 2", lineOf(y, "type: trip"));
}

TEST(ScenarioFile, ClearingWithoutAFaultIsAnError) {
    ScenarioText t;
    t.events = "\n  - {t: 0.2, type: clear_fault}";
    const std::string y = t.str();
    expectError(y, "events[1].type", "no fault to clear", lineOf(y, "clear_fault"));
}

TEST(ScenarioFile, YamlSyntaxErrorNamesTheLine) {
    const std::string y = "name: x\nmachine: {model: GENCLS\n";
    const std::string msg = errorOf(y);
    EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(ScenarioFile, OperatingPointOutsideTheExciterCeilingIsReported) {
    ScenarioText t;
    t.exciter = "{model: STATIC, KA: 200, TR: 0.02, Efd_max: 2.0, Efd_min: -2.0}";
    try {
        buildPlant(parseScenario(t.str(), "bad.yaml"));
        FAIL() << "no error";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("outside the limits"), std::string::npos) << e.what();
    }
}

TEST(ScenarioFile, InfiniteBusVoltageGivenInsteadOfReactivePower) {
    ScenarioText t;
    t.operatingPoint = "{P: 0.9, Et: 1.0, Vinf: 0.98}";
    auto p = buildPlant(parseScenario(t.str(), "ok.yaml"));
    EXPECT_NEAR(p->infiniteBusVoltage(), 0.98, 1e-10);
    t.operatingPoint = "{P: 0.9, Et: 1.0, Q: " + std::to_string(p->initialReactivePower()) + "}";
    auto q = buildPlant(parseScenario(t.str(), "ok.yaml"));
    EXPECT_NEAR(q->infiniteBusVoltage(), 0.98, 1e-6);
}

TEST(ScenarioFile, CosimStabilizerOfAnUnknownKindNamesTheAvailableOnes) {
    ScenarioText t;
    t.pss = "{model: none}";
    std::string y = t.str();
    y += "cosim: {exchange_step: 0.01, stabilizer: {kind: fuzzy}}\n";
    const std::string msg = errorOf(y);
    EXPECT_NE(msg.find("cosim.stabilizer.kind"), std::string::npos) << msg;
    EXPECT_NE(msg.find("available: none, cpss"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bad.yaml:" + std::to_string(lineOf(y, "cosim:")) + ":"), std::string::npos) << msg;
}

TEST(ScenarioFile, EmbeddedPssAndExternalStabilizerTogetherIsAnError) {
    std::string y = ScenarioText{}.str();  // its pss is the embedded CPSS
    y += "cosim: {stabilizer: {kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}}\n";
    const std::string msg = errorOf(y);
    EXPECT_NE(msg.find("cosim.stabilizer"), std::string::npos) << msg;
    EXPECT_NE(msg.find("embedded PSS"), std::string::npos) << msg;
}

TEST(ScenarioFile, CosimExchangeStepOutOfRangeIsAnError) {
    ScenarioText t;
    t.pss = "{model: none}";
    const std::string y = t.str() + "cosim: {exchange_step: 0.5}\n";
    expectError(y, "cosim.exchange_step", "must lie in [1e-4, 0.1]", lineOf(y, "cosim:"));
}

TEST(ScenarioFile, CosimRetransmitAfterIsReadAndMustBeShorterThanTheTimeout) {
    ScenarioText t;
    t.pss = "{model: none}";
    EXPECT_DOUBLE_EQ(parseScenario(t.str() + "cosim: {retransmit_after: 0.25}\n", "ok.yaml").cosim.retransmitAfterS, 0.25);
    EXPECT_DOUBLE_EQ(parseScenario(t.str() + "cosim: {exchange_step: 0.01}\n", "ok.yaml").cosim.retransmitAfterS, 0.02);
    const std::string y = t.str() + "cosim: {timeout: 1, retransmit_after: 2}\n";
    expectError(y, "cosim.retransmit_after", "must lie in [0.001 s, timeout)", lineOf(y, "cosim:"));
}

TEST(ScenarioFile, CosimAnswerDeadlineIsReadDefaultsToTheExchangeStepAndRoundTrips) {
    ScenarioText t;
    t.pss = "{model: none}";
    const Scenario plain = parseScenario(t.str() + "cosim: {exchange_step: 0.02}\n", "ok.yaml");
    EXPECT_EQ(plain.cosim.answerDeadlineS, 0.0);
    EXPECT_DOUBLE_EQ(plain.cosim.effectiveAnswerDeadlineS(), 0.02);
    const Scenario set = parseScenario(t.str() + "cosim: {answer_deadline: 0.005}\n", "ok.yaml");
    EXPECT_DOUBLE_EQ(set.cosim.effectiveAnswerDeadlineS(), 0.005);
    // What travels to the plant service is the scenario written back: the deadline with it.
    EXPECT_DOUBLE_EQ(parseScenarioTree(toYaml(set), "again.yaml").cosim.answerDeadlineS, 0.005);
    const std::string y = t.str() + "cosim: {timeout: 1, answer_deadline: -0.01}\n";
    expectError(y, "cosim.answer_deadline", "must lie in [0 s, timeout)", lineOf(y, "cosim:"));
}

TEST(ScenarioFile, ALostStabilizersPolicyIsReadAndAFallbackNeedsAStabilizerThatDamps) {
    ScenarioText t;
    t.pss = "{model: none}";
    using P = CosimSettings::LostStabilizerPolicy;
    EXPECT_EQ(parseScenario(t.str() + "cosim: {exchange_step: 0.01}\n", "ok.yaml").cosim.onStabilizerLost, P::Wait);
    EXPECT_EQ(parseScenario(t.str() + "cosim: {on_stabilizer_lost: Abort}\n", "ok.yaml").cosim.onStabilizerLost, P::Abort);
    const Scenario fb = parseScenario(
        t.str() + "cosim: {on_stabilizer_lost: fallback, fallback_stabilizer: {kind: cpss, K: 7, Tw: 1.2, T1: 0.14, T2: 0.02, "
                  "VSmax: 0.08, VSmin: -0.09}}\n",
        "ok.yaml");
    EXPECT_EQ(fb.cosim.onStabilizerLost, P::Fallback);
    ASSERT_TRUE(fb.cosim.fallbackStabilizer && fb.cosim.fallbackStabilizer->leadLag);
    EXPECT_DOUBLE_EQ(fb.cosim.fallbackStabilizer->leadLag->gain, 7.0);
    std::string y = t.str() + "cosim: {on_stabilizer_lost: retry}\n";
    expectError(y, "cosim.on_stabilizer_lost", "must be wait, fallback or abort, got 'retry'", lineOf(y, "cosim:"));
    y = t.str() + "cosim: {on_stabilizer_lost: fallback}\n";
    expectError(y, "cosim.on_stabilizer_lost", "fallback needs cosim.fallback_stabilizer", lineOf(y, "cosim:"));
    y = t.str() + "cosim: {on_stabilizer_lost: fallback, fallback_stabilizer: {kind: none}}\n";
    expectError(y, "cosim.fallback_stabilizer", "must be a stabilizer that damps", lineOf(y, "cosim:"));
    y = t.str() + "cosim: {fallback_stabilizer: {kind: ann, model_id: m}}\n";
    expectError(y, "cosim.fallback_stabilizer", "an ann fallback needs model_dir", lineOf(y, "cosim:"));
}

TEST(ScenarioFile, St1aRateFeedbackWithoutRegulatorLagIsAnErrorAtItsKey) {
    ScenarioText t;
    t.exciter = "{model: ST1A, TR: 0.02, TC: 0, TB: 0, KA: 210,\n  TA: 0, VRMAX: 6.43, VRMIN: -6, KC: 0.038,\n  KF: 0.1, TF: 1}";
    const std::string y = t.str();
    expectError(y, "exciter.KF", "algebraic loop", lineOf(y, "KF:"));
}

TEST(ScenarioFile, Esdc1aSaturationThatFallsWithEfdIsAnErrorAtItsKey) {
    ScenarioText t;
    t.exciter = "{model: ESDC1A, KA: 46, TA: 0.06, VRMAX: 5, VRMIN: -4, KE: 1, TE: 0.46, KF: 0.1, TF: 1,\n"
                "  E1: 3.1, SE1: 0.05,\n  E2: 2.3, SE2: 0.1}";
    const std::string y = t.str();
    expectError(y, "exciter.SE1", "must grow with Efd", lineOf(y, "SE1:"));
}

TEST(ScenarioFile, Ieeeg1ClosingRateMustBeNegative) {
    ScenarioText t;
    t.governor = "{model: IEEEG1, K: 20, T3: 0.1, UO: 0.5,\n  UC: 0.5, PMAX: 1.2, PMIN: 0, T4: 0.3, K1: 1}";
    const std::string y = t.str();
    expectError(y, "governor.UC", "must be < 0", lineOf(y, "UC:"));
}

TEST(ScenarioFile, Ieeet1PointsToEsdc1a) {
    ScenarioText t;
    t.exciter = "{model: IEEET1, KA: 46}";
    const std::string y = t.str();
    expectError(y, "exciter.model", "ESDC1A with TC = TB = 0", lineOf(y, "exciter:"));
}

// ------------------------------------------------------------------ standard stabilizers

namespace {
const char* kPss2bKeys = "Tw1: 2, Tw3: 2, T7: 2, Ks2: 0.2857, T8: 0.5, T9: 0.1, Ks1: 9.5, T1: 0.154, T2: 0.033, "
                         "VSI1max: 0.1, VSI1min: -0.1, VSI2max: 2, VSI2min: -2, VSTmax: 0.1, VSTmin: -0.1";
}  // namespace

TEST(ScenarioFile, StandardPssSectionsParse) {
    ScenarioText t;
    t.pss = std::string("{model: PSS2B, ") + kPss2bKeys + "}";
    EXPECT_TRUE(std::holds_alternative<stabnet::control::Pss2bParams>(parseScenario(t.str(), "ok.yaml").pss));
    t.pss = "{model: pss1a, Ks: 9.5, T5: 1.4, T1: 0.154, T2: 0.033, VSTmax: 0.1, VSTmin: -0.1}";
    EXPECT_TRUE(std::holds_alternative<stabnet::control::Pss1aParams>(parseScenario(t.str(), "ok.yaml").pss));
    t.pss = "{model: IEEEST, T1: 0.154, T2: 0.033, T5: 1.4, T6: 1.4, Ks: 9.5, Lsmax: 0.1, Lsmin: -0.1}";
    EXPECT_TRUE(std::holds_alternative<stabnet::control::IeeestParams>(parseScenario(t.str(), "ok.yaml").pss));
}

TEST(ScenarioFile, Pss2bRampFilterOrderMustBeWhole) {
    ScenarioText t;
    t.pss = std::string("{model: PSS2B, ") + kPss2bKeys + ",\n  M: 2.5}";
    const std::string y = t.str();
    expectError(y, "pss.M", "must be a whole number from 1 to 8, got 2.5", lineOf(y, "M: 2.5"));
}

TEST(ScenarioFile, Pss2bRampFilterTooLongIsAnErrorOnN) {
    ScenarioText t;
    t.pss = std::string("{model: PSS2B, ") + kPss2bKeys + ", M: 5,\n  N: 2}";
    const std::string y = t.str();
    expectError(y, "pss.N", "M N <= 8", lineOf(y, "N: 2"));
}

TEST(ScenarioFile, Pss2bZeroFirstWashoutIsAnError) {
    ScenarioText t;
    std::string keys = kPss2bKeys;
    keys.replace(keys.find("Tw1: 2"), 6, "\n  Tw1: 0");
    t.pss = "{model: PSS2B, " + keys + "}";
    const std::string y = t.str();
    expectError(y, "pss.Tw1", "must be > 0, got 0", lineOf(y, "Tw1: 0"));
}

TEST(ScenarioFile, Pss1aImproperFilterIsAnError) {
    ScenarioText t;
    t.pss = "{model: PSS1A, Ks: 9.5, T5: 1.4, T1: 0.154, T2: 0.033, VSTmax: 0.1, VSTmin: -0.1,\n  A6: 0.01}";
    const std::string y = t.str();
    expectError(y, "pss.A6", "must be 0 when A4 is 0", lineOf(y, "A6: 0.01"));
}

TEST(ScenarioFile, IeeestUnknownInputIsAnError) {
    ScenarioText t;
    t.pss = "{model: IEEEST, T5: 1.4, T6: 1.4, Ks: 9.5, Lsmax: 0.1, Lsmin: -0.1,\n  input: voltage}";
    const std::string y = t.str();
    expectError(y, "pss.input", "must be speed or electrical_power, got 'voltage'", lineOf(y, "input: voltage"));
}

TEST(ScenarioFile, IeeestMisspeltKeyIsAnError) {
    ScenarioText t;
    t.pss = "{model: IEEEST, T5: 1.4, T6: 1.4, Ks: 9.5, Lsmax: 0.1, Lsmin: -0.1,\n  VCU: 1.1}";
    const std::string y = t.str();
    expectError(y, "pss.VCU", "unknown key", lineOf(y, "VCU: 1.1"));
}

TEST(ScenarioFile, SampledPss2bLimitsOutOfOrderIsAnError) {
    ScenarioText t;
    t.pss = "{model: none}";
    std::string keys = kPss2bKeys;
    keys.replace(keys.find("VSTmin: -0.1"), 12, "\n    VSTmin: 0.2");
    const std::string y = t.str() + "cosim: {exchange_step: 0.01, stabilizer: {kind: pss2b, " + keys + "}}\n";
    expectError(y, "cosim.stabilizer.VSTmin", "must be < VSTmax", lineOf(y, "VSTmin: 0.2"));
}

TEST(ScenarioFile, GensalMisspeltKeyIsAnErrorAtItsKey) {
    ScenarioText t;
    t.machine = "{model: GENSAL, H: 3.5, Ra: 0.003, Xd: 1.0, Xq: 0.6, Xdp: 0.3, Xdpp: 0.2, Xl: 0.15,\n"
                "  Tdop: 5.0, Tdopp: 0.05, Tqop: 0.08, Tqopp: 0.08}";
    const std::string y = t.str();
    expectError(y, "machine.Tqop", "unknown key", lineOf(y, "Tqop:"));
}

TEST(ScenarioFile, GensalMissingKeyIsAnError) {
    ScenarioText t;
    t.machine = "{model: GENSAL, H: 3.5, Ra: 0.003, Xd: 1.0, Xq: 0.6, Xdp: 0.3, Xdpp: 0.2, Xl: 0.15, Tdop: 5.0, "
                "Tdopp: 0.05}";
    const std::string y = t.str();
    expectError(y, "machine.Tqopp", "missing", lineOf(y, "machine:"));
}

TEST(ScenarioFile, MisspeltQuadraticSaturationKeyIsAnError) {
    ScenarioText t;
    t.machine = ScenarioText::gensal();
    t.machine.replace(t.machine.find("{S10"), std::string::npos, "{S10: 0.1,\n  S12: 0.3, S13: 0.5}}");
    const std::string y = t.str();
    expectError(y, "machine.saturation.S13", "unknown key", lineOf(y, "S13:"));
}

TEST(ScenarioFile, MixingTheTwoSaturationFormsIsAnErrorNamingTheKeys) {
    ScenarioText t;
    t.machine = ScenarioText::genrou();
    t.machine.replace(t.machine.find("{Asat"), std::string::npos, "{Asat: 0.031,\n  S10: 0.1, S12: 0.3}}");
    const std::string y = t.str();
    expectError(y, "machine.saturation.S10", "cannot be mixed with the exponential form", lineOf(y, "S10:"));
    EXPECT_NE(errorOf(y).find("Asat is given too"), std::string::npos) << errorOf(y);
}

TEST(ScenarioFile, FallingQuadraticSaturationIsAnErrorAtS12) {
    ScenarioText t;
    t.machine = ScenarioText::gensal();
    t.machine.replace(t.machine.find("{S10"), std::string::npos, "{S10: 0.3,\n  S12: 0.1}}");
    const std::string y = t.str();
    expectError(y, "machine.saturation.S12", "must be >= S10", lineOf(y, "S12:"));
}

TEST(ScenarioFile, ExponentialSaturationErrorPointsAtItsKey) {
    ScenarioText t;
    t.machine = ScenarioText::genrou();
    t.machine.replace(t.machine.find("{Asat"), std::string::npos, "{Asat: 0.031,\n  Bsat: -6.93, psiT1: 0.8}}");
    const std::string y = t.str();
    expectError(y, "machine.saturation.Bsat: must be >= 0", "", lineOf(y, "Bsat:"));
}
