// The C API of include/stabnet/stabnet_client.h: C++ inside (stabnet's own
// DDS participant, the types fastddsgen generates from idl/stabnet.idl, the
// QoS XML profiles), C at the boundary. Every exported function runs its body
// through `guarded`, which turns every exception into a status and a message
// (stabnet_last_error); nothing leaves as an exception, nothing aborts.
#include "stabnet/stabnet_client.h"

#include <dlfcn.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/stabnetPubSubTypes.h"
#include "services/dds/participant.h"
#include "services/idl_bounds.h"
#include "services/protocol_time.h"

namespace sdds = stabnet::services::dds;
namespace cosim = stabnet::cosim;
using Clock = std::chrono::steady_clock;

// The handles' common part, in a named namespace: the handle structs below
// have external linkage (they are the C API's opaque types), so their base
// must not live in an anonymous namespace (a unity build warns otherwise).
namespace stabnet::capi {
// ---- handles: every live one is in the registry, with its type ----
enum class Kind { Participant, Plant, Stabilizer };
inline const char* kindName(Kind k) {
    switch (k) {
        case Kind::Participant: return "stabnet_participant";
        case Kind::Plant: return "stabnet_plant";
        case Kind::Stabilizer: return "stabnet_stabilizer";
    }
    return "?";
}

struct HandleBase {
    explicit HandleBase(Kind k) : kind(k) {}
    virtual ~HandleBase() = default;
    Kind kind;
    std::atomic<bool> inUse{false};
};

}  // namespace stabnet::capi
using stabnet::capi::HandleBase;
using stabnet::capi::Kind;
using stabnet::capi::kindName;

namespace {

// The contract's names (docs/PROTOCOL.md; services/topics.h holds the same).
const char* const kPlantState = "stabnet/plant_state";
const char* const kPlantRecord = "stabnet/plant_record";
const char* const kStabilizerOutput = "stabnet/stabilizer_output";
const char* const kRunControl = "stabnet/run_control";
const char* const kServiceStatus = "stabnet/service_status";
const char* const kRunResult = "stabnet/run_result";
// The protocol version services announce (services/topics.h kStabnetVersion):
// stabnet's controller refuses services of another version.
const char* const kProtocolVersion = "0.3.0";

// A failure with its status; the message names the call and the reason.
struct ApiError {
    int code;
    std::string message;
};
[[noreturn]] void fail(int code, std::string message) { throw ApiError{code, std::move(message)}; }

thread_local std::string lastMessage;

int record(int code, const char* function, const std::string& message) {
    lastMessage = std::string(function) + ": " + message;
    return code;
}

// The body of every exported call: a status, never an exception.
template <class F>
int guarded(const char* function, F&& body) noexcept {
    try {
        lastMessage.clear();
        return body();
    } catch (const ApiError& e) {
        return record(e.code, function, e.message);
    } catch (const sdds::DdsError& e) {
        return record(STABNET_E_DDS, function, e.what());
    } catch (const std::invalid_argument& e) {
        return record(STABNET_E_INVALID_ARGUMENT, function, e.what());
    } catch (const std::exception& e) {
        return record(STABNET_E_INTERNAL, function, e.what());
    } catch (...) {
        return record(STABNET_E_INTERNAL, function, "unknown exception");
    }
}

// An outcome that is not an error (timeout, run ended), with its note.
int note(int code, const std::string& message) {
    lastMessage = message;
    return code;
}

std::chrono::nanoseconds seconds(double s) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

void checkTimeout(double t) {
    if (!(t >= 0.0) || !std::isfinite(t)) fail(STABNET_E_INVALID_ARGUMENT, "timeout_s must be a finite number >= 0, got " + std::to_string(t));
}

std::string checkedId(const char* id, const char* what) {
    if (!id) fail(STABNET_E_INVALID_ARGUMENT, std::string(what) + " is NULL");
    const std::string s(id);
    if (s.empty() || s.size() > 64) fail(STABNET_E_INVALID_ARGUMENT, std::string(what) + " must be 1 to 64 characters: '" + s + "'");
    return s;
}

template <class T>
void notNull(const T* p, const char* what) {
    if (!p) fail(STABNET_E_INVALID_ARGUMENT, std::string(what) + " is NULL");
}

std::mutex registryMutex;
std::set<const void*>& registry() {
    static std::set<const void*> live;
    return live;
}

void registerHandle(const HandleBase* h) {
    std::lock_guard<std::mutex> lock(registryMutex);
    registry().insert(h);
}

// Holds a handle for the duration of one call: refuses an unknown (never
// returned, or closed) handle and one in use by another thread.
template <class T>
class Use {
public:
    Use(T* h, Kind kind) {
        std::lock_guard<std::mutex> lock(registryMutex);
        if (!h || !registry().count(static_cast<const HandleBase*>(h)) || static_cast<HandleBase*>(h)->kind != kind)
            fail(STABNET_E_BAD_HANDLE, std::string("not a live ") + kindName(kind) + " handle (" +
                                           (h ? "unknown or already closed" : "NULL") + ")");
        bool expected = false;
        if (!h->inUse.compare_exchange_strong(expected, true))
            fail(STABNET_E_BUSY, std::string("the ") + kindName(kind) + " handle is in use by another thread");
        h_ = h;
    }
    ~Use() {
        if (h_) h_->inUse.store(false);
    }
    Use(const Use&) = delete;
    Use& operator=(const Use&) = delete;
    T* operator->() const { return h_; }
    T& operator*() const { return *h_; }
    // Takes it out of the registry (close): later calls see a bad handle.
    T* release() {
        std::lock_guard<std::mutex> lock(registryMutex);
        registry().erase(static_cast<const HandleBase*>(h_));
        T* h = h_;
        h_ = nullptr;
        return h;
    }

private:
    T* h_ = nullptr;
};

// Where the QoS file is when the caller names none.
std::string defaultQosFile() {
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env) return env;
    Dl_info info;
    if (dladdr(reinterpret_cast<void*>(&stabnet_version), &info) && info.dli_fname) {
        std::error_code ec;
        const auto beside = std::filesystem::absolute(std::filesystem::path(info.dli_fname), ec).parent_path() / "stabnet_qos.xml";
        if (std::filesystem::exists(beside, ec)) return beside.string();
    }
    return STABNET_DEFAULT_QOS_FILE;
}

cosim::ServiceStatus status(const std::string& id, const char* role, const std::string& kind, cosim::ServiceState state,
                            const std::string& runId, const std::string& message) {
    cosim::ServiceStatus s;
    s.service_id(id.c_str());
    s.role(role);
    s.kind(kind.substr(0, 32).c_str());
    s.version(kProtocolVersion);
    s.capabilities().push_back("lockstep");
    s.state(state);
    s.run_id(runId.c_str());
    s.message(message.substr(0, 255).c_str());
    return s;
}

void fillInfo(const cosim::RunControl& c, stabnet_run_info* info) {
    std::memset(info, 0, sizeof *info);
    std::snprintf(info->run_id, sizeof info->run_id, "%s", c.run_id().c_str());
    std::snprintf(info->plant_id, sizeof info->plant_id, "%s", c.plant_id().c_str());
    info->exchange_step_s = c.exchange_step_s();
    info->computation_delay_steps = c.computation_delay_steps();
    info->stabilizer_count = static_cast<int64_t>(c.stabilizer_ids().size());
    info->scenario_size = static_cast<int64_t>(c.scenario_yaml().size());
}

template <class Sample>
void setFields(Sample& m, const stabnet_plant_state& s) {
    m.step(static_cast<unsigned long long>(s.step));
    m.time_s(s.time_s);
    m.omega_pu(s.omega_pu);
    m.dw_pu(s.dw_pu);
    m.delta_rad(s.delta_rad);
    m.pe_pu(s.pe_pu);
    m.qe_pu(s.qe_pu);
    m.vt_pu(s.vt_pu);
    m.efd_pu(s.efd_pu);
    m.ifd_pu(s.ifd_pu);
    m.pm_pu(s.pm_pu);
    m.te_pu(s.te_pu);
    m.upss_pu(s.upss_pu);
    m.final_step(s.final_step != 0);
}

void getFields(const cosim::PlantState& m, stabnet_plant_state* s) {
    s->step = static_cast<int64_t>(m.step());
    s->time_s = m.time_s();
    s->omega_pu = m.omega_pu();
    s->dw_pu = m.dw_pu();
    s->delta_rad = m.delta_rad();
    s->pe_pu = m.pe_pu();
    s->qe_pu = m.qe_pu();
    s->vt_pu = m.vt_pu();
    s->efd_pu = m.efd_pu();
    s->ifd_pu = m.ifd_pu();
    s->pm_pu = m.pm_pu();
    s->te_pu = m.te_pu();
    s->upss_pu = m.upss_pu();
    s->final_step = m.final_step() ? 1 : 0;
}

// A scenario's node at a dotted path ("cosim.stabilizer.K", "events.0.t");
// an undefined node if there is none.
YAML::Node nodeAt(const YAML::Node& root, const std::string& path) {
    YAML::Node cur = root;
    std::size_t start = 0;
    while (start <= path.size()) {
        const std::size_t dot = path.find('.', start);
        const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (key.empty()) fail(STABNET_E_INVALID_ARGUMENT, "empty key in path '" + path + "'");
        // Copy-constructed, never assigned: assigning a node writes into the
        // tree, and a missing key is a "zombie" node that cannot be assigned.
        auto child = [&]() -> YAML::Node {
            if (cur.IsSequence()) {
                char* end = nullptr;
                const unsigned long i = std::strtoul(key.c_str(), &end, 10);
                if (*end != '\0' || i >= cur.size()) return YAML::Node(YAML::NodeType::Undefined);
                return cur[i];
            }
            if (cur.IsMap()) {
                const YAML::Node& constCur = cur;  // const: a lookup never inserts
                YAML::Node n(constCur[key]);
                if (!n.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
                return n;
            }
            return YAML::Node(YAML::NodeType::Undefined);
        };
        YAML::Node next(child());
        if (!next.IsDefined()) return next;
        cur.reset(next);  // rebinds; `cur = next` would assign into the tree
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    return cur;
}

YAML::Node scalarAt(const char* yaml, const char* path) {
    notNull(yaml, "yaml");
    notNull(path, "path");
    YAML::Node root;
    try {
        root = YAML::Load(yaml);
    } catch (const YAML::Exception& e) {
        fail(STABNET_E_INVALID_ARGUMENT, std::string("the scenario is not valid YAML: ") + e.what());
    }
    YAML::Node n = nodeAt(root, path);
    if (!n.IsDefined() || n.IsNull()) fail(STABNET_E_NOT_FOUND, std::string("no key '") + path + "' in the scenario");
    if (!n.IsScalar()) fail(STABNET_E_INVALID_ARGUMENT, std::string("'") + path + "' is a map or a list, not a value");
    return n;
}

double numberAt(const char* yaml, const char* path) {
    const std::string text = scalarAt(yaml, path).Scalar();
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0') fail(STABNET_E_INVALID_ARGUMENT, std::string("'") + path + "' is not a number: '" + text + "'");
    return v;
}

// A cosim setting with stabnet's default when the scenario has none.
double cosimNumber(const std::string& yaml, const char* key, double fallback) {
    try {
        return numberAt(yaml.c_str(), (std::string("cosim.") + key).c_str());
    } catch (const ApiError& e) {
        if (e.code == STABNET_E_NOT_FOUND) return fallback;
        throw;
    }
}

}  // namespace

// ---- the handles ----
struct stabnet_participant : HandleBase {
    stabnet_participant(const sdds::ConnectionSettings& s, const std::string& name)
        : HandleBase(Kind::Participant), participant(s, name), qosFile(s.qosFile) {}
    sdds::Participant participant;
    std::string qosFile;
    std::mutex rolesMutex;  // creating a role adds topics to the participant
    int roles = 0;
};

struct stabnet_plant : HandleBase {
    stabnet_plant(stabnet_participant& p, std::string id_, std::string kind_)
        : HandleBase(Kind::Plant),
          parent(p),
          id(std::move(id_)),
          kind(std::move(kind_)),
          statusWriter(p.participant, kServiceStatus, "state_writer"),
          control(p.participant, kRunControl, "state_reader"),
          states(p.participant, kPlantState, "step_writer"),
          outputs(p.participant, kStabilizerOutput, sdds::ConnectionSettings::lockstepReaderProfile()),
          recordWriter(p.participant, kPlantRecord, "record_writer"),
          results(p.participant, kRunResult, "state_writer"),
          peers(p.participant, kServiceStatus, "state_reader") {}

    enum class Phase { Idle, Prepared, Running };
    void announce(cosim::ServiceState st, const std::string& run = "", const std::string& text = "") {
        auto s = status(id, "plant", kind, st, run, text);
        statusWriter.write(s);
    }

    stabnet_participant& parent;
    std::string id, kind;
    sdds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> statusWriter;
    sdds::Reader<cosim::RunControl, cosim::RunControlPubSubType> control;
    sdds::Writer<cosim::PlantState, cosim::PlantStatePubSubType> states;
    sdds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs;
    sdds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType> recordWriter;
    sdds::Writer<cosim::RunResult, cosim::RunResultPubSubType> results;
    sdds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> peers;  // the protocol version check
    std::set<std::string> seenRuns;

    // The run.
    Phase phase = Phase::Idle;
    std::string runId, scenario;
    std::vector<std::string> stabilizerIds;
    double outputLimit = 1.0, retransmitAfterS = 0.02;
    double answerDeadlineS = 0.01;  // cosim.answer_deadline, the run's exchange step when 0 or absent
    double exchangeStepS = 0.01;    // the run's h (RunControl)
    bool holdLast = false;
    // The lockstep: the gate of the current step (as services/lockstep.cpp's OutputGate).
    int64_t lastPublished = -1;
    bool stepOpen = false;  // state lastPublished published, its answers not all in
    std::vector<bool> answered;
    std::vector<double> applied, lastGood;
    std::size_t answeredCount = 0;
    cosim::RunResult counters;  // the drop and retransmission counts
    cosim::PlantState message;
    cosim::StabilizerOutput sample;
    Clock::time_point lastSent, firstSent, started;
    cosim::PlantRecord chunk;
    Clock::time_point chunkStarted;
    double peakAbsDw = 0.0;

    void resetRun() {
        phase = Phase::Idle;
        runId.clear();
        scenario.clear();
        stabilizerIds.clear();
        lastPublished = -1;
        stepOpen = false;
        counters = cosim::RunResult();
        chunk = cosim::PlantRecord();
        peakAbsDw = 0.0;
    }

    void publishResult(const std::string& outcome, const std::string& reason, const stabnet_plant_state* last, double wallS) {
        cosim::RunResult r = counters;
        r.run_id(runId.c_str());
        r.outcome(outcome.substr(0, 15).c_str());
        r.reason(reason.substr(0, 511).c_str());
        if (last) {
            r.steps(static_cast<unsigned long long>(last->step));
            r.t_stop_s(last->time_s);
        }
        r.peak_abs_dw_pu(peakAbsDw);
        r.flagged(r.bad_values() > 0);
        r.lockstep_wall_s(wallS);
        // The record must reach the recorders before the result says "done".
        recordWriter.waitForAcknowledgments(std::chrono::seconds(5));
        results.write(r);
        results.waitForAcknowledgments(std::chrono::seconds(5));
    }

    void recordRow(const stabnet_plant_state& s, bool finalStep) {
        const auto now = Clock::now();
        if (chunk.rows().empty()) chunkStarted = now;
        cosim::PlantRecordRow row;
        setFields(row, s);
        row.final_step(finalStep);
        chunk.rows().push_back(row);
        if (finalStep || chunk.rows().size() >= 256 || now - chunkStarted >= std::chrono::milliseconds(50)) {
            chunk.run_id(runId.c_str());
            chunk.final_chunk(finalStep);
            recordWriter.write(chunk);
            chunk.rows().clear();
        }
    }

    void offer(const cosim::StabilizerOutput& o) {
        if (o.run_id().to_string() != runId) {
            counters.dropped_other_run(counters.dropped_other_run() + 1);
            return;
        }
        const auto it = std::find(stabilizerIds.begin(), stabilizerIds.end(), o.stabilizer_id().to_string());
        if (it == stabilizerIds.end()) {
            counters.dropped_unknown_sender(counters.dropped_unknown_sender() + 1);
            return;
        }
        const auto step = static_cast<int64_t>(o.step());
        if (!stepOpen || step < lastPublished) {
            // Closed step: a late copy of an answer already taken.
            if (step == lastPublished) counters.dropped_duplicate(counters.dropped_duplicate() + 1);
            else counters.dropped_stale(counters.dropped_stale() + 1);
            return;
        }
        if (step > lastPublished) {
            counters.dropped_future(counters.dropped_future() + 1);
            return;
        }
        if (!stabnet::services::sameProtocolTime(o.time_s(), message.time_s())) {
            counters.dropped_inconsistent(counters.dropped_inconsistent() + 1);
            return;
        }
        const auto i = static_cast<std::size_t>(it - stabilizerIds.begin());
        if (answered[i]) {
            counters.dropped_duplicate(counters.dropped_duplicate() + 1);
            return;
        }
        answered[i] = true;
        ++answeredCount;
        const double u = o.upss_pu();
        if (!std::isfinite(u) || std::abs(u) > outputLimit) {
            counters.bad_values(counters.bad_values() + 1);
            applied[i] = holdLast ? lastGood[i] : 0.0;
        } else {
            lastGood[i] = u;
            applied[i] = u;
        }
    }

    // One look: takes the answers that arrived, sends the state again if an
    // answer is overdue. True with *u once every stabilizer answered.
    bool poll(double* u) {
        while (outputs.take(sample)) offer(sample);
        if (answeredCount == stabilizerIds.size()) {
            // As the plant service: how long the answers took from the
            // state's first sending; later than the deadline is counted.
            const double answerS = std::chrono::duration<double>(Clock::now() - firstSent).count();
            if (answerS > answerDeadlineS) counters.deadline_misses(counters.deadline_misses() + 1);
            counters.slowest_answer_s(std::max(counters.slowest_answer_s(), answerS));
            double sum = 0.0;
            for (double a : applied) sum += a;
            *u = sum;
            stepOpen = false;
            return true;
        }
        const auto now = Clock::now();
        if (now - lastSent >= seconds(retransmitAfterS)) {
            states.write(message);
            lastSent = now;
            counters.retransmitted_states(counters.retransmitted_states() + 1);
        }
        return false;
    }

    // The final state (the last published step + 1, or that step again when
    // its answers are missing), the rest of the record, the result; IDLE.
    void finishRun(const stabnet_plant_state& last, const std::string& outcome, const std::string& reason) {
        stabnet_plant_state f = last;
        f.step = stepOpen ? lastPublished : lastPublished + 1;
        f.final_step = 1;
        peakAbsDw = std::max(peakAbsDw, std::abs(f.dw_pu));
        const auto now = Clock::now();
        if (lastPublished < 0) started = now;
        setFields(message, f);
        states.write(message);
        recordRow(f, true);
        publishResult(outcome, reason, &f, std::chrono::duration<double>(now - started).count());
        announce(cosim::SERVICE_IDLE, runId);
        resetRun();
    }

    std::string missing() const {
        std::string m;
        for (std::size_t i = 0; i < stabilizerIds.size(); ++i)
            if (!answered[i]) m += (m.empty() ? "" : ", ") + stabilizerIds[i];
        return m;
    }
};

struct stabnet_stabilizer : HandleBase {
    stabnet_stabilizer(stabnet_participant& p, std::string id_, std::string kind_)
        : HandleBase(Kind::Stabilizer),
          parent(p),
          id(std::move(id_)),
          kind(std::move(kind_)),
          statusWriter(p.participant, kServiceStatus, "state_writer"),
          control(p.participant, kRunControl, "state_reader"),
          states(p.participant, kPlantState, sdds::ConnectionSettings::lockstepReaderProfile()),
          outputs(p.participant, kStabilizerOutput, "step_writer"),
          results(p.participant, kRunResult, "state_reader"),
          peers(p.participant, kServiceStatus, "state_reader") {}

    enum class Phase { Idle, Prepared, Running, Ended };
    void announce(cosim::ServiceState st, const std::string& run = "", const std::string& text = "") {
        auto s = status(id, "stabilizer", kind, st, run, text);
        statusWriter.write(s);
    }

    stabnet_participant& parent;
    std::string id, kind;
    sdds::Writer<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> statusWriter;
    sdds::Reader<cosim::RunControl, cosim::RunControlPubSubType> control;
    sdds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> states;
    sdds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> outputs;
    sdds::Reader<cosim::RunResult, cosim::RunResultPubSubType> results;
    sdds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> peers;  // the protocol version check
    std::set<std::string> seenRuns;

    Phase phase = Phase::Idle;
    std::string runId, scenario;
    int64_t expected = 0;   // the next new step
    bool pending = false;   // a state returned, not answered yet
    bool haveAnswer = false;
    bool busyAnnounced = false;
    double exchangeStepS = 0.01;       // the run's h (RunControl)
    unsigned inconsistentStates = 0;   // states whose time was not k h: not returned
    cosim::StabilizerOutput out;
    cosim::PlantState state;

    void resetRun() {
        phase = Phase::Idle;
        runId.clear();
        scenario.clear();
        expected = 0;
        pending = haveAnswer = busyAnnounced = false;
        inconsistentStates = 0;
    }
};

namespace {

// Waits for a PREPARE addressed to `id` (as plant or as one of the
// stabilizers); false on timeout. `idle` runs between looks.
// A service of another protocol version on the partition: the run is not
// taken (as stabnet's own controller refuses such a service,
// services/run_controller.cpp), and the error names both versions.
template <class Role>
void refuseOtherProtocolVersions(Role& r) {
    cosim::ServiceStatus s;
    while (r.peers.take(s)) {
        const std::string peer = s.service_id().to_string();
        if (peer == r.id || s.state() == cosim::SERVICE_OFFLINE || s.version().to_string() == kProtocolVersion) continue;
        fail(STABNET_E_VERSION, "service " + peer + " on this partition runs stabnet protocol " +
                                    s.version().to_string() + ", this library " + kProtocolVersion +
                                    ": the protocol may differ; use one version");
    }
}

template <class Role, class Idle>
bool waitPrepare(Role& r, bool asPlant, double timeoutS, cosim::RunControl& c, Idle&& idle) {
    const auto deadline = Clock::now() + seconds(timeoutS);
    while (true) {
        idle();
        refuseOtherProtocolVersions(r);
        while (r.control.take(c)) {
            if (c.command() != cosim::RUN_PREPARE) continue;
            const std::string run = c.run_id().to_string();
            if (r.seenRuns.count(run)) continue;  // transient-local: old commands come back
            const auto& ids = c.stabilizer_ids();
            const bool mine = asPlant ? c.plant_id().to_string() == r.id
                                      : std::any_of(ids.begin(), ids.end(), [&](const auto& s) { return s.to_string() == r.id; });
            if (!mine) continue;
            r.seenRuns.insert(run);
            return true;
        }
        const auto now = Clock::now();
        if (now >= deadline) return false;
        r.control.wait(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(100)));
    }
}

// A STOP for the run among the commands that arrived.
template <class Role>
bool stopArrived(Role& r) {
    cosim::RunControl c;
    bool stop = false;
    while (r.control.take(c)) stop = stop || (c.run_id().to_string() == r.runId && c.command() == cosim::RUN_STOP);
    return stop;
}

}  // namespace

extern "C" {

const char* stabnet_version(void) { return STABNET_CLIENT_VERSION; }

const char* stabnet_last_error(void) { return lastMessage.c_str(); }

const char* stabnet_status_name(int s) {
    switch (s) {
        case STABNET_OK: return "STABNET_OK";
        case STABNET_TIMEOUT: return "STABNET_TIMEOUT";
        case STABNET_RUN_ENDED: return "STABNET_RUN_ENDED";
        case STABNET_E_INVALID_ARGUMENT: return "STABNET_E_INVALID_ARGUMENT";
        case STABNET_E_BAD_HANDLE: return "STABNET_E_BAD_HANDLE";
        case STABNET_E_STATE: return "STABNET_E_STATE";
        case STABNET_E_DDS: return "STABNET_E_DDS";
        case STABNET_E_BUSY: return "STABNET_E_BUSY";
        case STABNET_E_NOT_FOUND: return "STABNET_E_NOT_FOUND";
        case STABNET_E_CALLBACK: return "STABNET_E_CALLBACK";
        case STABNET_E_VERSION: return "STABNET_E_VERSION";
        case STABNET_E_INTERNAL: return "STABNET_E_INTERNAL";
        default: return "unknown stabnet status";
    }
}

// ---- participant ----
int stabnet_participant_open(int domain_id, const char* partition, int local_only, const char* qos_file, const char* name,
                             stabnet_participant** out) {
    return guarded("stabnet_participant_open", [&]() -> int {
        notNull(out, "out");
        *out = nullptr;
        if (domain_id < 0 || domain_id > 232) fail(STABNET_E_INVALID_ARGUMENT, "domain_id must lie in 0..232, got " + std::to_string(domain_id));
        sdds::ConnectionSettings s;
        s.domainId = domain_id;
        if (partition && *partition) s.partition = partition;
        s.localOnly = local_only != 0;
        s.qosFile = qos_file && *qos_file ? std::string(qos_file) : defaultQosFile();
        std::error_code ec;
        if (!std::filesystem::exists(s.qosFile, ec)) fail(STABNET_E_DDS, "the QoS file " + s.qosFile + " does not exist");
        auto p = std::make_unique<stabnet_participant>(s, name && *name ? name : "stabnet-client");
        registerHandle(p.get());
        *out = p.release();
        return STABNET_OK;
    });
}

int stabnet_participant_qos_file(stabnet_participant* p, const char** path) {
    return guarded("stabnet_participant_qos_file", [&]() -> int {
        Use<stabnet_participant> h(p, Kind::Participant);
        notNull(path, "path");
        *path = h->qosFile.c_str();
        return STABNET_OK;
    });
}

int stabnet_participant_close(stabnet_participant* p) {
    return guarded("stabnet_participant_close", [&]() -> int {
        Use<stabnet_participant> h(p, Kind::Participant);
        {
            std::lock_guard<std::mutex> lock(h->rolesMutex);
            if (h->roles > 0)
                fail(STABNET_E_BUSY, std::to_string(h->roles) + " plant/stabilizer handle(s) created on it are still open: close them first");
        }
        delete h.release();
        return STABNET_OK;
    });
}

// ---- plant ----
int stabnet_plant_create(stabnet_participant* p, const char* plant_id, const char* kind, stabnet_plant** out) {
    return guarded("stabnet_plant_create", [&]() -> int {
        notNull(out, "out");
        *out = nullptr;
        Use<stabnet_participant> part(p, Kind::Participant);
        const std::string id = checkedId(plant_id, "plant_id");
        const std::string k = kind && *kind ? kind : "external";
        std::lock_guard<std::mutex> lock(part->rolesMutex);
        auto h = std::make_unique<stabnet_plant>(*part, id, k);
        h->announce(cosim::SERVICE_IDLE);
        ++part->roles;
        registerHandle(h.get());
        *out = h.release();
        return STABNET_OK;
    });
}

int stabnet_plant_close(stabnet_plant* plant) {
    return guarded("stabnet_plant_close", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        stabnet_participant& parent = h->parent;
        std::unique_ptr<stabnet_plant> doomed(h.release());
        try {
            // Closed in the middle of a run: the run ends, aborted, rather than
            // leaving its controller and stabilizers to time out.
            if (doomed->phase == stabnet_plant::Phase::Running) {
                stabnet_plant_state last{};
                getFields(doomed->message, &last);
                doomed->finishRun(last, "aborted", "the plant's handle was closed during the run");
            } else if (doomed->phase == stabnet_plant::Phase::Prepared) {
                doomed->announce(cosim::SERVICE_IDLE, doomed->runId, "the plant's handle was closed");
                doomed->publishResult("aborted", "the plant's handle was closed before the run started", nullptr, 0.0);
            }
            doomed->announce(cosim::SERVICE_OFFLINE);
        } catch (...) {
            // Closing: nothing more can be said.
        }
        std::lock_guard<std::mutex> lock(parent.rolesMutex);
        doomed.reset();
        --parent.roles;
        return STABNET_OK;
    });
}

int stabnet_plant_wait_run(stabnet_plant* plant, double timeout_s, stabnet_run_info* info) {
    return guarded("stabnet_plant_wait_run", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        checkTimeout(timeout_s);
        notNull(info, "info");
        if (h->phase != stabnet_plant::Phase::Idle)
            fail(STABNET_E_STATE, "run " + h->runId + " is still prepared or running: finish or refuse it first");
        cosim::RunControl c;
        if (!waitPrepare(*h, true, timeout_s, c, [] {}))
            return note(STABNET_TIMEOUT, "stabnet_plant_wait_run: no PREPARE for plant " + h->id + " within " + std::to_string(timeout_s) + " s");
        h->resetRun();
        h->runId = c.run_id().to_string();
        h->scenario.assign(c.scenario_yaml().begin(), c.scenario_yaml().end());
        for (const auto& s : c.stabilizer_ids()) h->stabilizerIds.push_back(s.to_string());
        try {
            if (const std::string why = stabnet::services::beyondBounds(c); !why.empty()) fail(STABNET_E_INVALID_ARGUMENT, why);
            h->outputLimit = cosimNumber(h->scenario, "output_limit", 1.0);
            h->retransmitAfterS = cosimNumber(h->scenario, "retransmit_after", 0.02);
            std::string policy = "hold_zero";
            try {
                policy = scalarAt(h->scenario.c_str(), "cosim.bad_value_policy").Scalar();
                for (char& ch : policy) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));  // as config/scenario.cpp
            } catch (const ApiError& e) {
                if (e.code != STABNET_E_NOT_FOUND) throw;
            }
            if (policy != "hold_zero" && policy != "hold_last") fail(STABNET_E_INVALID_ARGUMENT, "cosim.bad_value_policy must be hold_zero or hold_last, got '" + policy + "'");
            h->holdLast = policy == "hold_last";
            if (!(h->retransmitAfterS >= 0.001)) fail(STABNET_E_INVALID_ARGUMENT, "cosim.retransmit_after must be >= 0.001 s");
            if (!(c.exchange_step_s() > 0.0)) fail(STABNET_E_INVALID_ARGUMENT, "the run's exchange step must be > 0 s");
            h->exchangeStepS = c.exchange_step_s();
            h->answerDeadlineS = cosimNumber(h->scenario, "answer_deadline", 0.0);
            if (!(h->answerDeadlineS >= 0.0)) fail(STABNET_E_INVALID_ARGUMENT, "cosim.answer_deadline must be >= 0 s");
            if (h->answerDeadlineS == 0.0) h->answerDeadlineS = c.exchange_step_s();
        } catch (const ApiError& e) {
            // A run it cannot serve is an answer: IDLE with the reason, an aborted result.
            const std::string why = "run " + h->runId + ": " + e.message;
            h->announce(cosim::SERVICE_IDLE, h->runId, why);
            h->publishResult("aborted", why, nullptr, 0.0);
            h->resetRun();
            fail(e.code, why + " (refused)");
        }
        fillInfo(c, info);
        h->phase = stabnet_plant::Phase::Prepared;
        return STABNET_OK;
    });
}

int stabnet_plant_scenario(stabnet_plant* plant, const char** yaml) {
    return guarded("stabnet_plant_scenario", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        notNull(yaml, "yaml");
        if (h->phase == stabnet_plant::Phase::Idle) fail(STABNET_E_STATE, "no run prepared (call stabnet_plant_wait_run)");
        *yaml = h->scenario.c_str();
        return STABNET_OK;
    });
}

int stabnet_plant_refuse(stabnet_plant* plant, const char* reason) {
    return guarded("stabnet_plant_refuse", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        if (h->phase != stabnet_plant::Phase::Prepared) fail(STABNET_E_STATE, "no run prepared and not started");
        const std::string why = reason && *reason ? reason : "refused by the plant";
        h->announce(cosim::SERVICE_IDLE, h->runId, why);
        h->publishResult("aborted", why, nullptr, 0.0);
        h->resetRun();
        return STABNET_OK;
    });
}

int stabnet_plant_start(stabnet_plant* plant, double timeout_s) {
    return guarded("stabnet_plant_start", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        checkTimeout(timeout_s);
        if (h->phase != stabnet_plant::Phase::Prepared) fail(STABNET_E_STATE, "no run prepared (call stabnet_plant_wait_run)");
        const auto deadline = Clock::now() + seconds(timeout_s);
        h->announce(cosim::SERVICE_READY, h->runId);
        auto giveUp = [&](int code, const std::string& why) {
            h->announce(cosim::SERVICE_IDLE, h->runId, why);
            h->publishResult("aborted", why, nullptr, 0.0);
            h->resetRun();
            return note(code, "stabnet_plant_start: " + why);
        };
        bool started = false;
        cosim::RunControl c;
        while (!started) {
            while (!started && h->control.take(c)) {
                if (c.run_id().to_string() != h->runId) continue;
                if (c.command() == cosim::RUN_STOP) return giveUp(STABNET_RUN_ENDED, "run " + h->runId + " stopped by its controller before START");
                started = c.command() == cosim::RUN_START;
            }
            if (started) break;
            const auto now = Clock::now();
            if (now >= deadline) return giveUp(STABNET_TIMEOUT, "no START received for run " + h->runId + " within " + std::to_string(timeout_s) + " s");
            h->control.wait(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(50)));
        }
        const int n = static_cast<int>(h->stabilizerIds.size());
        // ... and a recorder: the record is volatile, a recorder not matched yet would miss the first chunks.
        while (!(h->states.matchedReaders() >= n && h->outputs.matchedWriters() >= n && h->recordWriter.matchedReaders() >= 1)) {
            if (Clock::now() >= deadline)
                return giveUp(STABNET_TIMEOUT, "run " + h->runId + ": stabilizers not matched on the step topics, or no recorder on " +
                                                   kPlantRecord + ", within " + std::to_string(timeout_s) + " s");
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        cosim::StabilizerOutput leftover;
        while (h->outputs.take(leftover)) {
        }
        h->answered.assign(h->stabilizerIds.size(), false);
        h->applied.assign(h->stabilizerIds.size(), 0.0);
        h->lastGood.assign(h->stabilizerIds.size(), 0.0);
        h->message.run_id(h->runId.c_str());
        h->announce(cosim::SERVICE_BUSY, h->runId);
        h->phase = stabnet_plant::Phase::Running;
        return STABNET_OK;
    });
}

namespace {
void publishState(stabnet_plant& h, const stabnet_plant_state* s) {
    notNull(s, "state");
    if (h.phase != stabnet_plant::Phase::Running) fail(STABNET_E_STATE, "no run started (call stabnet_plant_start)");
    if (h.stepOpen)
        fail(STABNET_E_STATE, "step " + std::to_string(h.lastPublished) + " is still waiting for its answers (" + h.missing() + ")");
    if (s->step != h.lastPublished + 1)
        fail(STABNET_E_INVALID_ARGUMENT, "state for step " + std::to_string(s->step) + ", expected step " + std::to_string(h.lastPublished + 1));
    if (s->final_step) fail(STABNET_E_INVALID_ARGUMENT, "final_step is set: the final state goes through stabnet_plant_finish");
    if (!stabnet::services::stateTimeConsistent(static_cast<uint64_t>(s->step), s->time_s, h.exchangeStepS))
        fail(STABNET_E_INVALID_ARGUMENT, "state for step " + std::to_string(s->step) + " has time_s = " +
                                             std::to_string(s->time_s) + " s, not step x exchange step = " +
                                             std::to_string(static_cast<double>(s->step) * h.exchangeStepS) +
                                             " s (the protocol's time, docs/PROTOCOL.md)");
    setFields(h.message, *s);
    std::fill(h.answered.begin(), h.answered.end(), false);
    std::fill(h.applied.begin(), h.applied.end(), 0.0);
    h.answeredCount = 0;
    h.lastPublished = s->step;
    h.stepOpen = true;  // before the write: the answer may come at once
    const auto now = Clock::now();
    if (s->step == 0) h.started = now;
    h.lastSent = h.firstSent = now;
    h.peakAbsDw = std::max(h.peakAbsDw, std::abs(s->dw_pu));
    h.states.write(h.message);
    h.recordRow(*s, false);
}

int waitOutput(stabnet_plant& h, double timeout_s, double* u, const char* function) {
    checkTimeout(timeout_s);
    notNull(u, "u");
    if (h.phase != stabnet_plant::Phase::Running) fail(STABNET_E_STATE, "no run started (call stabnet_plant_start)");
    if (!h.stepOpen)
        fail(STABNET_E_STATE, h.lastPublished < 0 ? std::string("no state published yet")
                                                  : "step " + std::to_string(h.lastPublished) + " was already answered: publish the next state");
    const auto deadline = Clock::now() + seconds(timeout_s);
    while (!h.poll(u)) {
        const auto now = Clock::now();
        if (now >= deadline)
            return note(STABNET_TIMEOUT, std::string(function) + ": step " + std::to_string(h.lastPublished) + ": no answer within " +
                                             std::to_string(timeout_s) + " s from " + h.missing());
        const auto nextResend = h.lastSent + seconds(h.retransmitAfterS);
        h.outputs.wait(std::max<Clock::duration>(Clock::duration::zero(), std::min(deadline, nextResend) - now));
    }
    return STABNET_OK;
}
}  // namespace

int stabnet_plant_publish_state(stabnet_plant* plant, const stabnet_plant_state* s) {
    return guarded("stabnet_plant_publish_state", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        publishState(*h, s);
        return STABNET_OK;
    });
}

int stabnet_plant_poll_output(stabnet_plant* plant, double* u) {
    return guarded("stabnet_plant_poll_output", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        return waitOutput(*h, 0.0, u, "stabnet_plant_poll_output");
    });
}

int stabnet_plant_wait_output(stabnet_plant* plant, double timeout_s, double* u) {
    return guarded("stabnet_plant_wait_output", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        return waitOutput(*h, timeout_s, u, "stabnet_plant_wait_output");
    });
}

int stabnet_plant_exchange(stabnet_plant* plant, const stabnet_plant_state* s, double timeout_s, double* u) {
    return guarded("stabnet_plant_exchange", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        checkTimeout(timeout_s);
        notNull(u, "u");
        publishState(*h, s);
        return waitOutput(*h, timeout_s, u, "stabnet_plant_exchange");
    });
}

int stabnet_plant_finish(stabnet_plant* plant, const stabnet_plant_state* final_state, const char* outcome, const char* reason) {
    return guarded("stabnet_plant_finish", [&]() -> int {
        Use<stabnet_plant> h(plant, Kind::Plant);
        notNull(final_state, "final_state");
        if (h->phase != stabnet_plant::Phase::Running) fail(STABNET_E_STATE, "no run started (call stabnet_plant_start)");
        const std::string out = outcome && *outcome ? outcome : "stable";
        if (out.size() > 15) fail(STABNET_E_INVALID_ARGUMENT, "outcome must be at most 15 characters: '" + out + "'");
        h->finishRun(*final_state, out, reason ? reason : "");
        return STABNET_OK;
    });
}

// ---- stabilizer ----
int stabnet_stabilizer_create(stabnet_participant* p, const char* stabilizer_id, const char* kind, stabnet_stabilizer** out) {
    return guarded("stabnet_stabilizer_create", [&]() -> int {
        notNull(out, "out");
        *out = nullptr;
        Use<stabnet_participant> part(p, Kind::Participant);
        const std::string id = checkedId(stabilizer_id, "stabilizer_id");
        if (!kind || !*kind || std::strlen(kind) > 32) fail(STABNET_E_INVALID_ARGUMENT, "kind must be 1 to 32 characters");
        std::lock_guard<std::mutex> lock(part->rolesMutex);
        auto h = std::make_unique<stabnet_stabilizer>(*part, id, kind);
        h->announce(cosim::SERVICE_IDLE);
        ++part->roles;
        registerHandle(h.get());
        *out = h.release();
        return STABNET_OK;
    });
}

int stabnet_stabilizer_close(stabnet_stabilizer* stabilizer) {
    return guarded("stabnet_stabilizer_close", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        stabnet_participant& parent = h->parent;
        std::unique_ptr<stabnet_stabilizer> doomed(h.release());
        try {
            doomed->announce(cosim::SERVICE_OFFLINE);
        } catch (...) {
            // Closing: nothing more can be said.
        }
        std::lock_guard<std::mutex> lock(parent.rolesMutex);
        doomed.reset();
        --parent.roles;
        return STABNET_OK;
    });
}

int stabnet_stabilizer_wait_run(stabnet_stabilizer* stabilizer, double timeout_s, stabnet_run_info* info) {
    return guarded("stabnet_stabilizer_wait_run", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        checkTimeout(timeout_s);
        notNull(info, "info");
        if (h->phase != stabnet_stabilizer::Phase::Idle)
            fail(STABNET_E_STATE, "run " + h->runId + " is not finished: call stabnet_stabilizer_finish or _refuse first");
        cosim::RunControl c;
        cosim::PlantState discard;
        // While idle, drop other runs' states: a full KEEP_ALL reader would stall their plant.
        if (!waitPrepare(*h, false, timeout_s, c, [&] {
                while (h->states.take(discard)) {
                }
            }))
            return note(STABNET_TIMEOUT, "stabnet_stabilizer_wait_run: no PREPARE naming stabilizer " + h->id + " within " +
                                             std::to_string(timeout_s) + " s");
        h->resetRun();
        if (const std::string why = stabnet::services::beyondBounds(c); !why.empty()) {
            const std::string what = "run " + c.run_id().to_string() + ": " + why;
            h->announce(cosim::SERVICE_IDLE, c.run_id().to_string(), what);
            fail(STABNET_E_INVALID_ARGUMENT, what + " (refused)");
        }
        h->runId = c.run_id().to_string();
        h->exchangeStepS = c.exchange_step_s();
        h->scenario.assign(c.scenario_yaml().begin(), c.scenario_yaml().end());
        fillInfo(c, info);
        h->phase = stabnet_stabilizer::Phase::Prepared;
        return STABNET_OK;
    });
}

int stabnet_stabilizer_scenario(stabnet_stabilizer* stabilizer, const char** yaml) {
    return guarded("stabnet_stabilizer_scenario", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        notNull(yaml, "yaml");
        if (h->phase == stabnet_stabilizer::Phase::Idle) fail(STABNET_E_STATE, "no run prepared (call stabnet_stabilizer_wait_run)");
        *yaml = h->scenario.c_str();
        return STABNET_OK;
    });
}

int stabnet_stabilizer_accept(stabnet_stabilizer* stabilizer, double timeout_s) {
    return guarded("stabnet_stabilizer_accept", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        checkTimeout(timeout_s);
        if (h->phase != stabnet_stabilizer::Phase::Prepared) fail(STABNET_E_STATE, "no run prepared (call stabnet_stabilizer_wait_run)");
        const auto deadline = Clock::now() + seconds(timeout_s);
        while (h->states.matchedWriters() < 1 || h->outputs.matchedReaders() < 1) {
            if (Clock::now() >= deadline) {
                const std::string why = "no plant matched on the step topics within " + std::to_string(timeout_s) + " s";
                h->announce(cosim::SERVICE_IDLE, h->runId, why);
                h->resetRun();
                return note(STABNET_TIMEOUT, "stabnet_stabilizer_accept: " + why);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        cosim::RunResult old;
        while (h->results.take(old)) {  // results of runs before this one
        }
        h->out.run_id(h->runId.c_str());
        h->out.stabilizer_id(h->id.c_str());
        h->phase = stabnet_stabilizer::Phase::Running;
        h->announce(cosim::SERVICE_READY, h->runId);
        return STABNET_OK;
    });
}

int stabnet_stabilizer_refuse(stabnet_stabilizer* stabilizer, const char* reason) {
    return guarded("stabnet_stabilizer_refuse", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        if (h->phase != stabnet_stabilizer::Phase::Prepared) fail(STABNET_E_STATE, "no run prepared and not accepted");
        h->announce(cosim::SERVICE_IDLE, h->runId, reason && *reason ? reason : "refused by the stabilizer");
        h->resetRun();
        return STABNET_OK;
    });
}

namespace {
int nextState(stabnet_stabilizer& h, double timeout_s, stabnet_plant_state* s) {
    checkTimeout(timeout_s);
    notNull(s, "state");
    if (h.phase == stabnet_stabilizer::Phase::Ended) return note(STABNET_RUN_ENDED, "run " + h.runId + " has ended");
    if (h.phase != stabnet_stabilizer::Phase::Running) fail(STABNET_E_STATE, "no run accepted (call stabnet_stabilizer_accept)");
    if (h.pending) fail(STABNET_E_STATE, "state " + std::to_string(h.expected - 1) + " is not answered yet (stabnet_stabilizer_answer)");
    const auto deadline = Clock::now() + seconds(timeout_s);
    auto ended = [&](const std::string& why) {
        h.phase = stabnet_stabilizer::Phase::Ended;
        return note(STABNET_RUN_ENDED, "run " + h.runId + " ended: " + why);
    };
    while (true) {
        while (h.states.take(h.state)) {
            if (h.runId != h.state.run_id().c_str()) continue;  // another run
            const auto k = static_cast<int64_t>(h.state.step());
            // Not the final state: it may carry the time the plant stopped inside a step.
            if (!h.state.final_step() && !stabnet::services::stateTimeConsistent(h.state.step(), h.state.time_s(), h.exchangeStepS)) {
                ++h.inconsistentStates;  // never returned; the timeout's message says so
                continue;
            }
            if (h.expected > 0 && k + 1 == h.expected && !h.state.final_step()) {
                // The plant sent step k again: it lost the answer. The same one again.
                if (h.haveAnswer) h.outputs.write(h.out);
                continue;
            }
            if (k < h.expected && !h.state.final_step()) continue;  // old
            if (!h.busyAnnounced) {
                h.announce(cosim::SERVICE_BUSY, h.runId);
                h.busyAnnounced = true;
            }
            if (h.state.final_step()) return ended("final state, step " + std::to_string(k));
            h.expected = k + 1;
            h.pending = true;
            getFields(h.state, s);
            return STABNET_OK;
        }
        // The final state travels best effort; the result (reliable) or a STOP also end the run.
        cosim::RunResult r;
        bool resultIn = false;
        while (h.results.take(r)) resultIn = resultIn || r.run_id().to_string() == h.runId;
        if (resultIn) return ended("the plant's result arrived");
        if (stopArrived(h)) return ended("STOP from the controller");
        const auto now = Clock::now();
        if (now >= deadline)
            return note(STABNET_TIMEOUT, "stabnet_stabilizer_next_state: no state of run " + h.runId + " within " +
                                             std::to_string(timeout_s) + " s (next step " + std::to_string(h.expected) + ")" +
                                             (h.inconsistentStates > 0
                                                  ? "; " + std::to_string(h.inconsistentStates) +
                                                        " states of the run were not returned: their time_s was not "
                                                        "step x exchange step (a PlantState of another layout?)"
                                                  : std::string()));
        h.states.wait(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(20)));
    }
}

void answer(stabnet_stabilizer& h, int64_t step, double u) {
    if (h.phase != stabnet_stabilizer::Phase::Running || !h.pending) fail(STABNET_E_STATE, "no state waiting for an answer");
    if (step != h.expected - 1)
        fail(STABNET_E_INVALID_ARGUMENT, "answer for step " + std::to_string(step) + ", the state waiting is step " + std::to_string(h.expected - 1));
    h.out.step(static_cast<unsigned long long>(step));
    h.out.time_s(h.state.time_s());
    h.out.upss_pu(u);
    h.pending = false;
    h.haveAnswer = true;
    h.outputs.write(h.out);
}

void finish(stabnet_stabilizer& h) {
    if (h.phase != stabnet_stabilizer::Phase::Running && h.phase != stabnet_stabilizer::Phase::Ended)
        fail(STABNET_E_STATE, "no run accepted");
    h.outputs.waitForAcknowledgments(std::chrono::seconds(2));
    h.announce(cosim::SERVICE_IDLE, h.runId);
    h.resetRun();
}
}  // namespace

int stabnet_stabilizer_next_state(stabnet_stabilizer* stabilizer, double timeout_s, stabnet_plant_state* s) {
    return guarded("stabnet_stabilizer_next_state", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        return nextState(*h, timeout_s, s);
    });
}

int stabnet_stabilizer_answer(stabnet_stabilizer* stabilizer, int64_t step, double upss_pu) {
    return guarded("stabnet_stabilizer_answer", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        answer(*h, step, upss_pu);
        return STABNET_OK;
    });
}

int stabnet_stabilizer_serve(stabnet_stabilizer* stabilizer, stabnet_control_law law, void* user, double timeout_s) {
    return guarded("stabnet_stabilizer_serve", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        if (!law) fail(STABNET_E_INVALID_ARGUMENT, "law is NULL");
        stabnet_plant_state s;
        while (true) {
            const int rc = nextState(*h, timeout_s, &s);
            if (rc == STABNET_TIMEOUT) return rc;
            if (rc == STABNET_RUN_ENDED) {
                const std::string why = lastMessage;
                finish(*h);
                return note(STABNET_OK, why);
            }
            double u = 0.0;
            const int lawRc = law(user, &s, &u);
            if (lawRc != 0)
                fail(STABNET_E_CALLBACK, "the control law returned " + std::to_string(lawRc) + " at step " + std::to_string(s.step) +
                                             "; the state is left unanswered");
            answer(*h, s.step, u);
        }
    });
}

int stabnet_stabilizer_finish(stabnet_stabilizer* stabilizer) {
    return guarded("stabnet_stabilizer_finish", [&]() -> int {
        Use<stabnet_stabilizer> h(stabilizer, Kind::Stabilizer);
        finish(*h);
        return STABNET_OK;
    });
}

// ---- scenario text ----
int stabnet_scenario_number(const char* yaml, const char* path, double* out) {
    return guarded("stabnet_scenario_number", [&]() -> int {
        notNull(out, "out");
        *out = numberAt(yaml, path);
        return STABNET_OK;
    });
}

int stabnet_scenario_string(const char* yaml, const char* path, const char** out) {
    thread_local std::string value;
    return guarded("stabnet_scenario_string", [&]() -> int {
        notNull(out, "out");
        value = scalarAt(yaml, path).Scalar();
        *out = value.c_str();
        return STABNET_OK;
    });
}

}  // extern "C"
