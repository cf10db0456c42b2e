// Topic names of the contract (docs/PROTOCOL.md) and conversions between the
// IDL types and stabnet's own.
#pragma once

#include <algorithm>
#include <atomic>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/stabnetPubSubTypes.h"
#include <nlohmann/json.hpp>

#include "services/lockstep.h"
#include "stabilizers/ann/model_file.h"
#include "stabilizers/ann/neural_controller.h"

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
inline const std::string kStabilizerEvent = "stabnet/stabilizer_event";
inline const std::string kTrainingLog = "stabnet/training_log";
// ServiceStatus once per service, from a writer with a short liveliness
// lease: who is still there (services/liveliness.h).
inline const std::string kServiceHeartbeat = "stabnet/service_heartbeat";
}  // namespace topic

// 0.2.0: RunResult.deadline_misses, slowest_answer_s; 0.3.0: RunResult.dropped_inconsistent
inline const std::string kStabnetVersion = "0.3.0";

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

// A model on stabnet/model_parameters: its JSON document in metadata_json;
// weights stays empty (a training log has its own topic).
inline cosim::ModelParameters modelSample(const std::string& modelId, const std::string& kind, const nlohmann::json& doc) {
    const std::string text = doc.dump();
    cosim::ModelParameters m;
    m.model_id(modelId.c_str());
    m.kind(kind.c_str());
    m.format_version(static_cast<std::uint32_t>(stabilizers::ann::kModelVersion));
    m.metadata_json(std::vector<std::uint8_t>(text.begin(), text.end()));
    return m;
}

// A stabilizer's events of one run, as one stabnet/stabilizer_event sample,
// and back. Beyond the sequence's bound the last slot says how many were
// left out; a text beyond the string's bound is cut (the IDL's bounds:
// 64 texts of 1,024 characters).
constexpr std::size_t kMaxEventTexts = 64, kMaxEventTextSize = 1024;
inline cosim::StabilizerEvents eventsSample(const std::string& runId, const std::string& stabilizerId,
                                            const std::vector<std::string>& events) {
    cosim::StabilizerEvents m;
    m.run_id(runId.c_str());
    m.stabilizer_id(stabilizerId.c_str());
    const bool cut = events.size() > kMaxEventTexts;
    const std::size_t kept = cut ? kMaxEventTexts - 1 : events.size();
    for (std::size_t i = 0; i < kept; ++i) m.texts().push_back(events[i].substr(0, kMaxEventTextSize).c_str());
    if (cut) m.texts().push_back((std::to_string(events.size() - kept) + " more events not sent (the topic holds " +
                                  std::to_string(kMaxEventTexts) + ")").c_str());
    m.truncated(cut);
    return m;
}

inline std::vector<std::string> eventTexts(const cosim::StabilizerEvents& m) {
    std::vector<std::string> texts;
    for (const auto& t : m.texts()) texts.push_back(t.to_string());
    return texts;
}

// A training episode's log as stabnet/training_log chunks, and the log
// reassembled from them (in any order, each chunk once or again).
constexpr std::size_t kTrainingLogChunkRows = 1024;
inline std::vector<cosim::TrainingLog> trainingLogChunks(const std::string& modelId, const std::string& runId,
                                                         const std::vector<stabilizers::ann::TrainingStep>& log) {
    std::vector<cosim::TrainingLog> chunks;
    std::size_t k = 0;
    do {
        cosim::TrainingLog c;
        c.model_id(modelId.c_str());
        c.chunk(static_cast<std::uint32_t>(chunks.size()));
        c.run_id(runId.c_str());
        c.first_step(k);
        const std::size_t end = std::min(log.size(), k + kTrainingLogChunkRows);
        c.rows().reserve(end - k);
        for (; k < end; ++k) {
            cosim::TrainingLogRow r;
            r.upss_pu(log[k].upssPu);
            r.predicted_omega_pu(log[k].predictedOmegaPu);
            r.error_pu(log[k].errorPu);
            r.backpropagated_error(log[k].backpropagatedError);
            r.cost(log[k].cost);
            r.gradient_norm(log[k].gradientNorm);
            c.rows().push_back(r);
        }
        c.final_chunk(k == log.size());
        chunks.push_back(std::move(c));
    } while (k < log.size());
    return chunks;
}

class TrainingLogAssembly {
public:
    void add(const cosim::TrainingLog& c) {
        if (c.final_chunk()) finalChunk_ = c.chunk();
        chunks_[c.chunk()] = c;
    }
    // Every chunk up to the final one is in.
    bool complete() const { return finalChunk_ && chunks_.size() == *finalChunk_ + 1 && chunks_.rbegin()->first == *finalChunk_; }
    // Throws std::runtime_error when a chunk does not start where the last
    // ended (a writer that broke the protocol).
    std::vector<stabilizers::ann::TrainingStep> steps(const std::string& what) const {
        std::vector<stabilizers::ann::TrainingStep> log;
        for (const auto& [n, c] : chunks_) {
            if (c.first_step() != log.size())
                throw std::runtime_error(what + ": chunk " + std::to_string(n) + " starts at step " + std::to_string(c.first_step()) +
                                         ", the chunks before it end at " + std::to_string(log.size()));
            for (const auto& r : c.rows()) {
                stabilizers::ann::TrainingStep s;
                s.upssPu = r.upss_pu();
                s.predictedOmegaPu = r.predicted_omega_pu();
                s.errorPu = r.error_pu();
                s.backpropagatedError = r.backpropagated_error();
                s.cost = r.cost();
                s.gradientNorm = r.gradient_norm();
                log.push_back(s);
            }
        }
        return log;
    }

private:
    std::map<std::uint32_t, cosim::TrainingLog> chunks_;
    std::optional<std::uint32_t> finalChunk_;
};

inline void setCounters(cosim::RunResult& r, const SampleCounters& c) {
    r.dropped_other_run(c.droppedOtherRun);
    r.dropped_stale(c.droppedStale);
    r.dropped_future(c.droppedFuture);
    r.dropped_duplicate(c.droppedDuplicate);
    r.dropped_unknown_sender(c.droppedUnknownSender);
    r.dropped_inconsistent(c.droppedInconsistent);
    r.bad_values(c.badValues);
    r.retransmitted_states(c.retransmittedStates);
    r.deadline_misses(c.deadlineMisses);
    r.slowest_answer_s(c.slowestAnswerS);
    r.flagged(c.badValues > 0);
}

inline SampleCounters countersOf(const cosim::RunResult& r) {
    SampleCounters c;
    c.droppedOtherRun = r.dropped_other_run();
    c.droppedStale = r.dropped_stale();
    c.droppedFuture = r.dropped_future();
    c.droppedDuplicate = r.dropped_duplicate();
    c.droppedUnknownSender = r.dropped_unknown_sender();
    c.droppedInconsistent = r.dropped_inconsistent();
    c.badValues = r.bad_values();
    c.retransmittedStates = r.retransmitted_states();
    c.deadlineMisses = r.deadline_misses();
    c.slowestAnswerS = r.slowest_answer_s();
    return c;
}

// Set by SIGINT/SIGTERM in the command line; every service loop polls it.
std::atomic<bool>& stopRequested();

}  // namespace stabnet::services
