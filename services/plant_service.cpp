#include "services/plant_service.h"

#include "stabilizers/registry.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <chrono>
#include <cstdio>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <vector>
#include <thread>

namespace stabnet::services {

using Clock = std::chrono::steady_clock;

namespace {

// Runs one lockstep from whichever thread has news. The service thread
// publishes step 0 and then only watches the clock (a silent stabilizer, a
// stop request); the outputs reader's handler takes the answers and, once
// step k is complete, advances the plant and publishes step k + 1. Between
// processes that is Fast DDS's receive thread; in one process the answer is
// delivered inside the stabilizer's write(), which the plant's own write()
// called, so the whole run turns in one thread without a context switch.
// One thread drives at a time; a call that finds another driving (or itself,
// re-entered from inside its write) only hands its samples to the gate.
// The step readers are best effort: the protocol is its own reliability. A
// state whose answers are missing after cosim.retransmit_after (default
// 20 ms) is published again (a stabilizer answers a repeated state with the
// same u(k), without stepping its model), until the run's stabilizer
// timeout ends the run.
Clock::duration clockDuration(double seconds) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The plant's record goes out from a thread of its own. A recorder that
// stopped acknowledging (a controller killed) makes the reliable record
// writer block once its history is full (64 chunks), until the dead
// participant is dropped or max_blocking_time (10 s) passes. Blocked in the
// lockstep's thread, often Fast DDS's receive thread, it stopped everything
// that thread delivers: measured, a session started on the same plant within
// 10 s of a killed orchestrator lost a chunk of its identification record
// ("the plant's record jumps from step 16384 to 16640") or had its
// stabilizer declared lost, and the dead participant was dropped only after
// the write gave up (12.8 s after the kill, against its 3 s lease). Here the
// lockstep only queues a chunk; a write that times out is tried again, so a
// live recorder loses nothing while a dead one is dropped.
class RecordSender {
public:
    using RecordWriter = dds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType>;
    // Chunks queued at most (256 steps each): beyond, the lockstep waits.
    static constexpr std::size_t kMaxQueued = 1024;
    // A chunk not delivered within this, in attempts of the writer's own
    // max_blocking_time, ends the run ("the record could not be delivered").
    static constexpr Clock::duration kGiveUpAfter = std::chrono::seconds(20);

    explicit RecordSender(RecordWriter& writer) : writer_(writer), thread_([this] { loop(); }) {}
    ~RecordSender() {
        {
            std::lock_guard<std::mutex> lock(m_);
            stop_ = true;
        }
        cv_.notify_all();
        thread_.join();
    }
    RecordSender(const RecordSender&) = delete;
    RecordSender& operator=(const RecordSender&) = delete;

    // From the lockstep. False (with the reason in failure()) when the
    // record can no longer be delivered.
    bool send(cosim::PlantRecord chunk) {
        std::unique_lock<std::mutex> lock(m_);
        if (!cv_.wait_for(lock, kGiveUpAfter, [this] { return queue_.size() < kMaxQueued || !failure_.empty(); }))
            failure_ = "no recorder took " + std::to_string(kMaxQueued) + " chunks in " +
                       std::to_string(std::chrono::duration_cast<std::chrono::seconds>(kGiveUpAfter).count()) + " s";
        if (!failure_.empty()) return false;
        queue_.push_back(std::move(chunk));
        cv_.notify_all();
        return true;
    }
    // Waits until every queued chunk is written (or the sender gave up).
    bool drain() {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [this] { return (queue_.empty() && !writing_) || !failure_.empty(); });
        return failure_.empty();
    }
    std::string failure() const {
        std::lock_guard<std::mutex> lock(m_);
        return failure_;
    }

private:
    void loop() {
        std::unique_lock<std::mutex> lock(m_);
        for (;;) {
            cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
            if (queue_.empty()) return;  // stopped, nothing left
            cosim::PlantRecord chunk = std::move(queue_.front());
            queue_.pop_front();
            writing_ = true;
            lock.unlock();
            std::string error;
            const auto giveUp = Clock::now() + kGiveUpAfter;
            for (;;) {
                try {
                    writer_.write(chunk);
                    error.clear();
                    break;
                } catch (const std::exception& e) {
                    error = e.what();
                }
                if (Clock::now() >= giveUp) break;
                {
                    std::lock_guard<std::mutex> stopping(m_);
                    if (stop_) break;
                }
                // A write that failed at once (not by blocking) is not tried
                // again in a hot loop.
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            }
            lock.lock();
            writing_ = false;
            if (!error.empty() && failure_.empty()) failure_ = error;
            cv_.notify_all();
            if (!failure_.empty()) queue_.clear();
        }
    }

    RecordWriter& writer_;
    mutable std::mutex m_;
    std::condition_variable cv_;
    std::deque<cosim::PlantRecord> queue_;
    bool writing_ = false, stop_ = false;
    std::string failure_;
    std::thread thread_;  // last: it uses the members above
};

class LockstepDriver {
public:
    using StateWriter = dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType>;
    using OutputReader = dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType>;
    using RecordWriter = dds::Writer<cosim::PlantRecord, cosim::PlantRecordPubSubType>;
    // A record chunk goes out when it holds this many rows or is this old.
    static constexpr std::size_t kRecordRows = 256;
    static constexpr Clock::duration kRecordMaxAge = std::chrono::milliseconds(50);

    using LostPolicy = config::CosimSettings::LostStabilizerPolicy;

    // controllerGone: whether the run's controller has left the domain
    // (checked at every record chunk).
    LockstepDriver(const std::string& runId, LockstepPlant& plant, OutputGate& gate, StateWriter& states,
                   OutputReader& outputs, RecordWriter& record, std::function<bool()> controllerGone)
        : runId_(runId), plant_(plant), gate_(gate), states_(states), outputs_(outputs), record_(record),
          controllerGone_(std::move(controllerGone)),
          timeout_(clockDuration(plant.scenario().cosim.stabilizerTimeoutS)),
          retransmitAfter_(clockDuration(plant.scenario().cosim.retransmitAfterS)),
          answerDeadlineS_(plant.scenario().cosim.effectiveAnswerDeadlineS()),
          policy_(plant.scenario().cosim.onStabilizerLost) {
        chunk_.run_id(runId_.c_str());
        chunk_.rows().reserve(kRecordRows);
        const auto& cosim = plant.scenario().cosim;
        // Built before step 0 and stepped on every state, so that it takes
        // over with its filters where the lost stabilizer's would be.
        if (policy_ == LostPolicy::Fallback && cosim.fallbackStabilizer)
            fallback_ = stabilizers::makeStabilizer(*cosim.fallbackStabilizer, cosim.exchangeStepS);
    }

    // Wall time from state 0 to the final state.
    double wallSeconds() const { return std::chrono::duration<double>(finished_ - started_).count(); }
    // What happened to the run's stabilizers (lost, handed over, back), in order.
    const std::vector<std::string>& events() const { return events_; }

    // From the heartbeat watch, on Fast DDS's event thread: only noted here;
    // the service thread applies the policy (within its 5 ms wait).
    void onPeerLiveliness(const std::string& serviceId, bool alive) {
        if (alive) return;  // a stabilizer is back when it answers
        const auto& ids = gate_.stabilizerIds();
        if (std::find(ids.begin(), ids.end(), serviceId) == ids.end()) return;
        std::lock_guard<std::mutex> lock(m_);
        if (done_ || std::find(lostIds_.begin(), lostIds_.end(), serviceId) != lostIds_.end()) return;
        lostIds_.push_back(serviceId);
        pendingLost_.push_back({serviceId, Clock::now()});
        cv_.notify_all();
    }

    ~LockstepDriver() { outputs_.setHandler({}); }

    // Returns when the final state is published.
    void run() {
        outputs_.setHandler([this] { onOutputs(); });  // before m_: see onOutputs
        std::unique_lock<std::mutex> lock(m_);
        driving_ = true;
        started_ = Clock::now();
        publishLocked(lock, plant_.state());
        driveLocked(lock);
        while (!done_) {
            // Awake when the current state's retransmission falls due (its
            // delay follows the measured answer time), every 5 ms at most.
            cv_.wait_until(lock, std::min(Clock::now() + std::chrono::milliseconds(5), lastSent_ + retransmitDelay()));
            if (done_ || driving_) continue;  // a driver busy integrating is not a silent stabilizer
            if (!pendingLost_.empty() || waiting_) {
                applyLostPolicy(lock);
                if (done_ || driving_) continue;
            }
            const bool stop = stopRequested();
            const auto now = Clock::now();
            if (!stop && now - lastSent_ < retransmitDelay()) continue;
            if (!stop && now - stepStarted_ <= timeout_) {
                // Take whatever is there even if no handler ran (a missed
                // notification), then, if an answer is still missing, publish
                // state k again: the step readers are best effort, so a lost
                // sample costs one retransmission, never the run.
                lock.unlock();
                onOutputs();
                lock.lock();
                if (done_ || driving_ || gate_.complete()) continue;
                driving_ = true;
                gate_.countRetransmission();
                ++resentThisStep_;
                lastSent_ = Clock::now();
                const unsigned copies = copies_;
                redundantCopies_ += copies - 1;
                lock.unlock();
                for (unsigned c = 0; c < copies; ++c) states_.write(message_);
                lock.lock();
                driveLocked(lock);  // the answer may have come inside write()
                continue;
            }
            const std::string timeoutS = fmt("%g", plant_.scenario().cosim.stabilizerTimeoutS);
            if (stop) plant_.abort("plant service stopped");
            else if (waiting_)
                plant_.abort(waitingFor_ + " not back within " + timeoutS + " s (cosim.timeout) of step " +
                             std::to_string(plant_.state().step));
            else
                plant_.abort("stabilizer silent for " + timeoutS + " s at step " + std::to_string(plant_.state().step));
            endRunLocked(lock);
        }
        lock.unlock();
        outputs_.setHandler({});  // waits for a handler still running
        // The whole record is written before the run's result can go out.
        if (!record_.drain()) recordFailed();
    }

private:
    template <class... A>
    static std::string fmt(const char* f, A... a) {
        char b[64];
        std::snprintf(b, sizeof b, f, a...);
        return b;
    }

    // How long after sending a state its missing answer makes the plant send
    // it again: twice the median answer time of the last 31 states answered
    // at their first sending (Karn's rule), at least kMinRetransmit, at most
    // cosim.retransmit_after (also the value until the first answer); the
    // third sending waits twice that, the fourth and later four times. On
    // one host answers take tens of microseconds, so a lost sample costs
    // 0.1-1 ms instead of 20 ms.
    // Why not TCP's estimator (RFC 6298, smoothed time plus four mean
    // deviations, doubled at every timeout): a repeat here is harmless
    // (answered again, never applied twice), so a low delay costs little,
    // while one hiccup of this shared machine inflated TCP's deviation term
    // for many steps, and doubling at every timeout made the 1 in 20 steps
    // that lose 4-11 sendings in a row at 30 % loss wait 5-40 ms each: the
    // 30 % lockstep took 6.2-9.8x the loss-free one, against 3.8-5.8x with
    // this rule (alternated runs, docs/PERFORMANCE.md). The growth stops at
    // four times so that a slow stabilizer gets a repeat every few hundred
    // microseconds, not a flood. The median is taken anew at each of the
    // first 31 answers, then at every 8th: it runs on the lockstep's own
    // thread, and a selection of 31 values costs about 250 ns here, 1-2 %
    // of an embedded step; a delay 7 answers old is as good.
    void sampleAnswerTime(Clock::duration r) {
        recent_[recentNext_++ % recent_.size()] = r;
        if (recentNext_ > recent_.size() && recentNext_ % 8 != 0) return;
        const std::size_t n = std::min<std::size_t>(recentNext_, recent_.size());
        std::array<Clock::duration, 31> sorted{};
        std::copy_n(recent_.begin(), n, sorted.begin());
        std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
        rto_ = std::clamp<Clock::duration>(2 * sorted[n / 2], kMinRetransmit, retransmitAfter_);
    }
    Clock::duration retransmitDelay() const {
        // The first two sendings again after one delay each: a lost sample
        // is random, not congestion; then up to four times it, for a
        // stabilizer slower than its estimate.
        const unsigned doublings = resentThisStep_ < 2 ? 0u : std::min(resentThisStep_ - 1, 2u);
        return std::min<Clock::duration>(rto_ * (Clock::rep{1} << doublings), retransmitAfter_);
    }

    // Publishes the current state as the final one (an aborted run).
    void endRunLocked(std::unique_lock<std::mutex>& lock) {
        StepState last = plant_.state();
        last.finalStep = true;
        driving_ = true;
        publishLocked(lock, last);
        driving_ = false;
    }

    // The service thread, with m_ held and no driver: what the run does
    // about a stabilizer found dead (cosim.on_stabilizer_lost).
    void applyLostPolicy(std::unique_lock<std::mutex>& lock) {
        const StepState now = plant_.state();
        if (waiting_ && now.step > waitingSince_) {
            // The step it was waited for is done: every lost stabilizer answered.
            events_.push_back(waitingFor_ + " answered again at step " + std::to_string(waitingSince_) + ", " +
                              fmt("%.3f", std::chrono::duration<double>(Clock::now() - waitStarted_).count()) +
                              " s after it was found lost; the run went on from there");
            waiting_ = false;
            waitingFor_.clear();
        }
        if (pendingLost_.empty()) return;
        const auto lost = pendingLost_;
        pendingLost_.clear();
        for (const auto& [id, detected] : lost) {
            if (gate_.answered(id)) {
                // It answered the state it is said to have died on: a
                // heartbeat that did not come in time (a starved process),
                // not a death. Noted; it may be found lost again.
                events_.push_back("stabilizer '" + id + "': its DDS liveliness lease ran out at step " +
                                  std::to_string(now.step) + " but it had answered that state: not treated as lost");
                lostIds_.erase(std::find(lostIds_.begin(), lostIds_.end(), id));
                continue;
            }
            const std::string what = "stabilizer '" + id + "' lost at step " + std::to_string(now.step) + " (t = " +
                                     fmt("%.6g", now.outputs.tS) + " s): its DDS liveliness lease ran out " +
                                     fmt("%.0f", std::chrono::duration<double, std::milli>(detected - stepStarted_).count()) +
                                     " ms after state " + std::to_string(now.step) + " was sent";
            if (policy_ == LostPolicy::Abort) {
                plant_.abort(what + " (cosim.on_stabilizer_lost: abort)");
                events_.push_back(plant_.abortReason());
                endRunLocked(lock);
                return;
            }
            if (policy_ == LostPolicy::Fallback && fallback_) {
                gate_.handOver(id);
                events_.push_back(what + "; the plant's fallback " + plant_.scenario().cosim.fallbackStabilizer->kind +
                                  " answers for it from step " + std::to_string(now.step) + " to the end");
                continue;
            }
            events_.push_back(what + "; waiting up to " + fmt("%g", plant_.scenario().cosim.stabilizerTimeoutS) +
                              " s (cosim.timeout) for it or a restarted service with its id");
            if (!waiting_) {
                waiting_ = true;
                waitingSince_ = now.step;
                waitStarted_ = Clock::now();
            }
            waitingFor_ += (waitingFor_.empty() ? "stabilizer '" : ", '") + id + "'";
        }
        if (gate_.anyHandedOver() && !done_) {
            gate_.substitute(fallbackU_);
            driving_ = true;
            driveLocked(lock);
        }
    }

    // Lock order: the reader's own lock (held by Fast DDS around the
    // handler, and taken inside take()) before m_, never the other way
    // round. So samples are taken before m_ is locked, into a buffer of the
    // calling thread, and nothing is taken while m_ is held.
    void onOutputs() {
        thread_local std::vector<cosim::StabilizerOutput> taken;
        thread_local cosim::StabilizerOutput sample;
        taken.clear();
        while (outputs_.take(sample)) taken.push_back(sample);
        std::unique_lock<std::mutex> lock(m_);
        for (const auto& o : taken)
            if (gate_.offer(o.run_id().c_str(), o.stabilizer_id().c_str(), o.step(), o.time_s(), o.upss_pu()) ==
                OutputGate::Verdict::Inconsistent)
                noteInconsistentLocked(o);
        if (!driving_) {
            driving_ = true;
            driveLocked(lock);
        }
    }

    // Once per sender and run, in the run's events: the first answer whose
    // time was not its state's. The rest are counted (dropped_inconsistent).
    void noteInconsistentLocked(const cosim::StabilizerOutput& o) {
        const std::string id = o.stabilizer_id().to_string();
        if (std::find(inconsistentSenders_.begin(), inconsistentSenders_.end(), id) != inconsistentSenders_.end()) return;
        inconsistentSenders_.push_back(id);
        events_.push_back("stabilizer '" + id + "' answered step " + std::to_string(o.step()) + " with time_s = " +
                          fmt("%.9g", o.time_s()) + " s where that state's time is " + fmt("%.9g", message_.time_s()) +
                          " s: dropped, and every such answer after it (dropped_inconsistent). Its StabilizerOutput "
                          "may have another layout under the same type name (a service of another stabnet version?)");
    }

    // Called with driving_ set; clears it on return.
    void driveLocked(std::unique_lock<std::mutex>& lock) {
        while (!done_ && gate_.complete()) {
            // Karn's rule: a state sent again gives no answer time (which
            // copy was answered is not known).
            const Clock::duration answerTime = Clock::now() - stepStarted_;
            if (resentThisStep_ == 0) sampleAnswerTime(answerTime);
            gate_.noteAnswerTime(std::chrono::duration<double>(answerTime).count(), answerDeadlineS_);
            plant_.advance(gate_.combined());
            StepState s = plant_.state();
            if (stopRequested() && !s.finalStep) {
                plant_.abort("plant service stopped");
                s.finalStep = true;
            }
            publishLocked(lock, s);
        }
        driving_ = false;
        if (done_) cv_.notify_all();
    }

    // The gate moves to step k before the write: the answer may arrive, and
    // be offered, before write() returns. The lock is released around the
    // write so that such an answer can be taken.
    // Every published state also goes into the record, once.
    void publishLocked(std::unique_lock<std::mutex>& lock, const StepState& s) {
        unsigned copies = 1;
        if (s.finalStep) done_ = true;
        else {
            if (s.step > 0) noteRepeatsOfLastStep(s.step);
            gate_.beginStep(s.step, s.outputs.tS);
            resentThisStep_ = 0;
            copies = copies_;
            if (copies > 1) {
                // Either copy's answer is an answer to a state sent again.
                gate_.markSentInCopies();
                redundantCopies_ += copies - 1;
            }
            if (fallback_) {
                // Once per state, like a stabilizer service (never for a
                // state sent again), from the same inputs.
                const stabilizers::StabilizerInput in{s.step, s.outputs.tS, s.outputs.dwPu, s.outputs.pePu, s.outputs.vtPu};
                fallbackU_ = fallback_->step(in);
                if (gate_.anyHandedOver()) gate_.substitute(fallbackU_);
            }
        }
        stepStarted_ = lastSent_ = Clock::now();
        if (s.finalStep) finished_ = stepStarted_;
        message_ = toIdl(runId_, s);
        lock.unlock();
        for (unsigned c = 0; c < copies; ++c) states_.write(message_);
        record(s);
        lock.lock();
        if (s.finalStep && redundantCopies_ > 0)
            events_.push_back(std::to_string(redundantCopies_) + " extra copies of states sent (2 or 3 at once while " +
                              std::to_string(kRedundantOn) + " or more of the last 64 steps had needed a repeat: a lossy network)");
    }

    // Redundancy on a lossy network (steps whose repeat brought a second,
    // late answer are not counted as lost: below): a lost state or answer costs a
    // retransmission delay, and at 30 % loss half the round trips fail
    // (1 - 0.7^2), so the lockstep took 3.8-5.8x the loss-free one. Copies
    // of each state sent at once (a stabilizer answers each; the plant takes
    // the first answer and counts the others) make a round trip fail far
    // less often. Two copies while at least kRedundantOn of the last 64
    // steps needed a repeat, three at kThreeCopiesOn or more with two;
    // back to two at kThreeCopiesOff or fewer, to one at kRedundantOff or
    // fewer, each no sooner than kCopiesHoldSteps after the last raise (a
    // descheduled process on a loss-free host repeats a state now and then:
    // 7-66 in 1,500 steps on a loaded machine; a repeat answered twice was
    // late, not lost, and is not counted: with DDS Security on a loaded
    // host the copies went out for late answers and only added load,
    // docs/DEPLOY.md). Measured at 30 % loss
    // (docs/PERFORMANCE.md): one copy 4.4-6.7x the loss-free lockstep,
    // two 2.3-3.6x, two then three 1.7-2.1x.
    void noteRepeatsOfLastStep(std::uint64_t step) {
        repeatHistory_ = (repeatHistory_ << 1) | (resentThisStep_ > 0 ? 1u : 0u);
        // A repeat whose state was not lost but late (a slow or busy
        // stabilizer; encryption on a loaded host) brings a second answer,
        // counted by the gate as an answer to a repeat; a lost one brings
        // none. Only while no copies go out (their answers count there too)
        // is that the evidence: copies are for loss, and would only add load
        // to a late stabilizer.
        const std::uint32_t lateAnswers = gate_.counters().answersToResentStates;
        lateHistory_ = (lateHistory_ << 1) | (copies_ == 1 && lateAnswers > lateAnswersSeen_ ? 1u : 0u);
        lateAnswersSeen_ = lateAnswers;
        const std::size_t late = std::bitset<64>(lateHistory_).count();
        const std::size_t repeated = std::bitset<64>(repeatHistory_).count();
        const std::size_t repeats = repeated > late ? repeated - late : 0;  // those that look lost
        // Copies hide the loss they answer for (few repeats while they go
        // out): a raised count holds for kCopiesHoldSteps before it may fall.
        const bool mayLower = step - copiesRaisedAt_ >= kCopiesHoldSteps;
        if ((repeats >= kThreeCopiesOn && copies_ == 2) || (repeats >= kRedundantOn && copies_ == 1)) {
            ++copies_;
            copiesRaisedAt_ = step;
        } else if (mayLower && repeats <= kThreeCopiesOff && copies_ == 3) {
            copies_ = 2;
        } else if (mayLower && repeats <= kRedundantOff) {
            copies_ = 1;
        }
    }

    // Only the driver calls it (driving_ set), so the chunk needs no lock.
    void record(const StepState& s) {
        if (chunk_.rows().empty()) chunkStarted_ = stepStarted_;
        cosim::PlantRecordRow row;
        setStepFields(row, s);
        chunk_.rows().push_back(row);
        if (s.finalStep || chunk_.rows().size() >= kRecordRows || stepStarted_ - chunkStarted_ >= kRecordMaxAge) {
            chunk_.final_chunk(s.finalStep);
            // A run whose controller was killed has nobody to record it:
            // it ends (within the controller's participant lease, 3 s).
            if (!s.finalStep && controllerGone_ && plant_.abortReason().empty() && controllerGone_())
                plant_.abort("its controller left during the run (its DDS participant was removed or its lease ran out)");
            // Queued, never blocking this (possibly Fast DDS's) thread: see
            // RecordSender. A record that cannot be delivered ends the run.
            cosim::PlantRecord full = chunk_;
            if (!record_.send(std::move(full))) recordFailed();
            chunk_.rows().clear();
        }
    }

    void recordFailed() {
        if (plant_.abortReason().empty())
            plant_.abort("the record could not be delivered: " + record_.failure() + " (a recorder on " +
                         topic::kPlantRecord + " stopped acknowledging)");
    }

    const std::string runId_;
    LockstepPlant& plant_;
    OutputGate& gate_;
    StateWriter& states_;
    OutputReader& outputs_;
    RecordSender record_;
    const std::function<bool()> controllerGone_;
    const Clock::duration timeout_;
    // An answer missing this long after the state was sent: send it again.
    // Loopback answers take tens of microseconds; a lost sample is rare.
    // Checked every 5 ms (the service thread's wait).
    const Clock::duration retransmitAfter_;
    const double answerDeadlineS_;  // cosim.answer_deadline (the exchange step by default)
    // Below this a retransmission would mostly repeat a state whose answer
    // is on its way (a descheduled process), not one that was lost; a
    // repeat is harmless (counted, never applied twice). 0.1 ms against
    // 1 ms: 10 % loss 1.6-2.5x the loss-free lockstep instead of 4.7-7.4x,
    // 30 % 9-27x instead of 35-61x (docs/PERFORMANCE.md, alternated runs).
    static constexpr Clock::duration kMinRetransmit = std::chrono::microseconds(100);
    Clock::duration rto_ = retransmitAfter_;
    std::array<Clock::duration, 31> recent_{};  // the last answer times at a first sending, a ring
    std::size_t recentNext_ = 0;
    unsigned resentThisStep_ = 0;  // times the current state was sent again
    static constexpr std::size_t kRedundantOn = 8, kRedundantOff = 1, kThreeCopiesOn = 16, kThreeCopiesOff = 4;
    static constexpr std::uint64_t kCopiesHoldSteps = 1000;
    std::uint64_t copiesRaisedAt_ = 0;
    std::uint64_t repeatHistory_ = 0;  // bit i: the step i steps back needed a repeat
    std::uint64_t lateHistory_ = 0;    // bit i: an answer to a repeated state came in that step (a late, not a lost, one)
    std::uint32_t lateAnswersSeen_ = 0;
    unsigned copies_ = 1;              // each state sent this many times at once
    std::uint64_t redundantCopies_ = 0;
    const LostPolicy policy_;
    std::unique_ptr<stabilizers::Stabilizer> fallback_;
    double fallbackU_ = 0.0;  // its output for the current state
    std::vector<std::string> lostIds_;
    std::vector<std::pair<std::string, Clock::time_point>> pendingLost_;  // found lost, policy not yet applied
    bool waiting_ = false;                                               // policy wait, for waitingFor_
    std::string waitingFor_;
    std::uint64_t waitingSince_ = 0;
    Clock::time_point waitStarted_;
    std::vector<std::string> events_;
    std::vector<std::string> inconsistentSenders_;
    std::mutex m_;
    std::condition_variable cv_;
    bool driving_ = false;
    bool done_ = false;
    Clock::time_point stepStarted_;  // state k first published
    Clock::time_point lastSent_;     // state k last published (retransmissions)
    cosim::PlantState message_;
    cosim::PlantRecord chunk_;
    Clock::time_point chunkStarted_, started_, finished_;
};

}  // namespace

PlantService::PlantService(const dds::ConnectionSettings& settings, const std::string& serviceId)
    : ServiceBase(settings, serviceId, "plant", "SMIB"),
      state_(participant_, topic::kPlantState, "step_writer"),
      outputs_(participant_, topic::kStabilizerOutput, settings.lockstepReaderProfile()),
      record_(participant_, topic::kPlantRecord, "record_writer"),
      results_(participant_, topic::kRunResult, "state_writer") {}

PlantService::~PlantService() = default;

bool PlantService::waitForPeers(std::size_t stabilizers, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline && !stopRequested()) {
        // ... and a recorder on plant_record: the record is volatile, so a
        // recorder this writer has not matched yet would miss the run's
        // first chunks (discovery matches the two sides at different times).
        if (static_cast<std::size_t>(state_.matchedReaders()) >= stabilizers &&
            static_cast<std::size_t>(outputs_.matchedWriters()) >= stabilizers && record_.matchedReaders() >= 1)
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
}

void PlantService::prepare(const cosim::RunControl& command) {
    // configure + initialise: a bad scenario is a result, not a crash.
    const std::string runId = command.run_id().to_string();
    plant_.reset();
    stabilizerIds_.clear();
    for (const auto& s : command.stabilizer_ids()) stabilizerIds_.push_back(s.to_string());
    try {
        requireDistinctStabilizerIds(stabilizerIds_);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("run " + runId + ": PREPARE: " + e.what());
    }
    config::Scenario sc = config::parseScenario(scenarioText(command), "run " + runId + " scenario");
    sc.cosim.exchangeStepS = command.exchange_step_s();
    sc.cosim.computationDelaySteps = command.computation_delay_steps();
    plant_ = std::make_unique<LockstepPlant>(sc);
}

void PlantService::refused(const std::string& runId, const std::string& why) {
    setResult(runId, "aborted", why, nullptr, SampleCounters{});
    publishResult();
}

void PlantService::serveRun(const cosim::RunControl& command) {
    const std::string runId = command.run_id().to_string();
    SampleCounters none;
    // Wait for the controller's START (or STOP) for this run.
    cosim::RunControl next;
    const auto startDeadline = Clock::now() + std::chrono::seconds(30);
    bool started = false;
    while (!started && Clock::now() < startDeadline && !stopRequested()) {
        if (controllerGone()) {
            setResult(runId, "aborted", "its controller left before START (its DDS participant was removed or its lease ran out)",
                      plant_.get(), none);
            return;
        }
        if (!nextCommand(next, std::chrono::milliseconds(50))) continue;
        if (next.run_id().to_string() != runId) continue;
        if (next.command() == cosim::RUN_STOP) break;
        started = next.command() == cosim::RUN_START;
    }
    if (!started) {
        setResult(runId, "aborted", "no START received for the run", plant_.get(), none);
        return;
    }
    if (!waitForPeers(stabilizerIds_.size(), kStepTopicMatchTimeout)) {
        setResult(runId, "aborted", "stabilizers not matched on the step topics, or no recorder on " + topic::kPlantRecord,
                  plant_.get(), none);
        return;
    }
    announce(cosim::SERVICE_BUSY, runId);

    // Leftovers from earlier runs are not this run's business.
    cosim::StabilizerOutput out;
    while (outputs_.take(out)) {
    }

    OutputGate gate(runId, stabilizerIds_, plant_->scenario().cosim);
    LockstepDriver driver(runId, *plant_, gate, state_, outputs_, record_, [this] { return controllerGone(); });
    liveliness_.setHandler([&driver](const std::string& id, bool alive) { driver.onPeerLiveliness(id, alive); });
    for (const auto& id : stabilizerIds_)
        if (liveliness_.lost(id)) driver.onPeerLiveliness(id, false);  // gone before the handler was set
    driver.run();
    liveliness_.setHandler({});
    const auto& summary = plant_->summary();
    const bool aborted = !plant_->abortReason().empty();
    const std::string outcome = aborted ? "aborted" : plant::toString(summary.outcome);
    // The reason, then whatever happened to the stabilizers on the way.
    std::string reason = aborted ? plant_->abortReason() : summary.reason;
    auto add = [&reason](const std::string& e) { reason += (reason.empty() ? "" : "; ") + e; };
    for (const auto& e : driver.events())
        if (e != reason) add(e);
    if (gate.counters().ignoredAfterHandOver > 0)
        add(std::to_string(gate.counters().ignoredAfterHandOver) + " answers of a handed-over stabilizer ignored");
    setResult(runId, outcome, reason, plant_.get(), gate.counters(), driver.wallSeconds());
}

void PlantService::finish(const std::string&) {
    // One line per run in the service's log: what an operator looks for.
    if (runLog_)
        *runLog_ << "run " << result_.run_id().to_string() << ": " << result_.outcome().to_string()
                 << (result_.reason().to_string().empty() ? "" : ": " + result_.reason().to_string()) << ", " << result_.steps()
                 << " steps" << std::endl;
    publishResult();
    plant_.reset();
}

void PlantService::setResult(const std::string& runId, const std::string& outcome, const std::string& reason,
                             const LockstepPlant* plant, const SampleCounters& c, double lockstepWallS) {
    cosim::RunResult r;
    r.run_id(runId.c_str());
    r.outcome(outcome.c_str());
    r.reason(reason.substr(0, 511).c_str());
    if (plant) {
        r.steps(plant->state().step);
        r.t_stop_s(plant->state().outputs.tS);
        r.peak_abs_dw_pu(plant->summary().peakAbsDwPu);
    }
    setCounters(r, c);
    r.lockstep_wall_s(lockstepWallS);
    result_ = r;
}

void PlantService::publishResult() {
    // The record must reach the recorders before the result says "done".
    record_.waitForAcknowledgments(std::chrono::seconds(5));
    results_.write(result_);
    // A --once plant leaves after this: the controller's result reader must
    // have matched first (ServiceBase::waitForMatchedReader; at 1 % loss it
    // had not, and the controller waited 60 s for a result that was gone).
    waitForMatchedReader(results_, std::chrono::seconds(10));
    results_.waitForAcknowledgments(std::chrono::seconds(5));
}

}  // namespace stabnet::services
