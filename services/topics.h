// Topic names of the contract (docs/PROTOCOL.md) and conversions between the
// IDL types and stabnet's own.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>

#include "idl/stabnetPubSubTypes.h"
#include <nlohmann/json.hpp>

#include "services/lockstep.h"
#include "stabilizers/ann/model_file.h"

namespace stabnet::services {

namespace topic {
inline const std::string kPlantState = "stabnet/plant_state";
inline const std::string kPlantRecord = "stabnet/plant_record";
inline const std::string kStabilizerOutput = "stabnet/stabilizer_output";
inline const std::string kRunControl = "stabnet/run_control";
inline const std::string kServiceStatus = "stabnet/service_status";
inline const std::string kModelParameters = "stabnet/model_parameters";
inline const std::string kRunResult = "stabnet/run_result";
inline const std::string kTrainingJob = "stabnet/training_job";
}  // namespace topic

inline const std::string kStabnetVersion = "0.1.0";

// Ids travel as bounded strings: refuse what would be truncated.
inline void checkId(const std::string& id, const char* what) {
    if (id.empty() || id.size() > 64) throw std::invalid_argument(std::string(what) + " must be 1 to 64 characters: '" + id + "'");
}

// PlantState and PlantRecordRow carry the same fields under the same names.
template <class Sample>
void setStepFields(Sample& m, const StepState& s) {
    m.step(s.step);
    m.time_s(s.outputs.tS);
    m.omega_pu(s.outputs.omegaPu);
    m.dw_pu(s.outputs.dwPu);
    m.delta_rad(s.outputs.deltaRad);
    m.pe_pu(s.outputs.pePu);
    m.qe_pu(s.outputs.qePu);
    m.vt_pu(s.outputs.vtPu);
    m.efd_pu(s.outputs.efdPu);
    m.ifd_pu(s.outputs.ifdPu);
    m.pm_pu(s.outputs.pmPu);
    m.te_pu(s.outputs.tePu);
    m.upss_pu(s.outputs.upssPu);
    m.final_step(s.finalStep);
}

template <class Sample>
StepState stepFields(const Sample& m) {
    StepState s;
    s.step = m.step();
    s.outputs.tS = m.time_s();
    s.outputs.omegaPu = m.omega_pu();
    s.outputs.dwPu = m.dw_pu();
    s.outputs.deltaRad = m.delta_rad();
    s.outputs.pePu = m.pe_pu();
    s.outputs.qePu = m.qe_pu();
    s.outputs.vtPu = m.vt_pu();
    s.outputs.efdPu = m.efd_pu();
    s.outputs.ifdPu = m.ifd_pu();
    s.outputs.pmPu = m.pm_pu();
    s.outputs.tePu = m.te_pu();
    s.outputs.upssPu = m.upss_pu();
    s.finalStep = m.final_step();
    return s;
}

inline cosim::PlantState toIdl(const std::string& runId, const StepState& s) {
    cosim::PlantState m;
    m.run_id(runId.c_str());
    setStepFields(m, s);
    return m;
}

inline StepState fromIdl(const cosim::PlantState& m) { return stepFields(m); }

// A model on stabnet/model_parameters: its JSON document in metadata_json
// and any numbers that go with it (a training log) in weights.
inline cosim::ModelParameters modelSample(const std::string& modelId, const std::string& kind, const nlohmann::json& doc,
                                          std::vector<double> weights = {}) {
    const std::string text = doc.dump();
    cosim::ModelParameters m;
    m.model_id(modelId.c_str());
    m.kind(kind.c_str());
    m.format_version(static_cast<std::uint32_t>(stabilizers::ann::kModelVersion));
    m.metadata_json(std::vector<std::uint8_t>(text.begin(), text.end()));
    m.weights(std::move(weights));
    return m;
}

inline void setCounters(cosim::RunResult& r, const SampleCounters& c) {
    r.dropped_other_run(c.droppedOtherRun);
    r.dropped_stale(c.droppedStale);
    r.dropped_future(c.droppedFuture);
    r.dropped_duplicate(c.droppedDuplicate);
    r.dropped_unknown_sender(c.droppedUnknownSender);
    r.bad_values(c.badValues);
    r.retransmitted_states(c.retransmittedStates);
    r.flagged(c.badValues > 0);
}

inline SampleCounters countersOf(const cosim::RunResult& r) {
    SampleCounters c;
    c.droppedOtherRun = r.dropped_other_run();
    c.droppedStale = r.dropped_stale();
    c.droppedFuture = r.dropped_future();
    c.droppedDuplicate = r.dropped_duplicate();
    c.droppedUnknownSender = r.dropped_unknown_sender();
    c.badValues = r.bad_values();
    c.retransmittedStates = r.retransmitted_states();
    return c;
}

// Set by SIGINT/SIGTERM in the command line; every service loop polls it.
std::atomic<bool>& stopRequested();

}  // namespace stabnet::services
