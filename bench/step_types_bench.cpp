// What plain per-step types are worth (issue 17): the step topics' round trip
// with the types of today (a string<64> run id, stabnet::cosim::PlantState and
// StabilizerOutput) beside plain types of the same values with numeric keys
// (bench/step_types.idl), with and without sample loans (Fast DDS's zero-copy
// API), with a reliable and a best-effort writer, and with data-sharing on;
// threads in one process (the embedded mode) and two processes on this host.
//
// Everything else is stabnet's: the participant profile of `--local`
// (stabnet_participant_local), the step_writer and lockstep_reader profiles
// of services/dds/stabnet_qos.xml, and the answering pattern of the services
// (the echo answers from its reader's handler; the next state is written from
// the handler that takes the answer). Each variant changes only what its name
// says. The variants run in turn, --repetitions times, so a slow moment of
// this shared machine falls on all of them alike; the table gives medians and
// each one's ratio to today's types measured in the same run.
//
// Usage: stabnet_step_types_bench [--round-trips N] [--repetitions R]
//                                 [--domain D] [--qos FILE]
#include "step_typesPubSubTypes.h"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

namespace {

using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

struct Variant {
    const char* name;
    bool plain;             // bench/step_types.idl's plain types instead of today's
    bool loans;             // loan_sample() on write, loaned take() on read (plain only)
    bool bestEffortWriter;  // the step writer best effort instead of reliable
    bool dataSharing;       // data-sharing AUTOMATIC instead of OFF
};

const std::vector<Variant> kVariants = {
    {"today's types (string run id), as shipped", false, false, false, false},
    {"today's types, best-effort writer", false, false, true, false},
    {"today's types, data-sharing on", false, false, false, true},
    {"plain types, write() as today", true, false, false, false},
    {"plain types, loaned write and take", true, true, false, false},
    {"plain types, loans, best-effort writer", true, true, true, false},
    {"plain types, loans, data-sharing on", true, true, false, true},
};

class Handler : public DataReaderListener {
public:
    std::function<void(DataReader*)> onData;
    void on_data_available(DataReader* r) override {
        if (onData) onData(r);
    }
};

// One side: a participant with stabnet's local profile, a publisher and a
// subscriber in the partition, both topics.
class Side {
public:
    Side(int domain, const std::string& partition, const char* name, TypeSupport state, TypeSupport output) {
        auto* factory = DomainParticipantFactory::get_instance();
        DomainParticipantQos pq;
        if (factory->get_participant_qos_from_profile("stabnet_participant_local", pq) != ReturnCode::RETCODE_OK)
            fail("the QoS file has no profile stabnet_participant_local");
        pq.name(name);
        participant_ = factory->create_participant(domain, pq);
        if (!participant_) fail("could not create a participant");
        PublisherQos pubq = PUBLISHER_QOS_DEFAULT;
        pubq.partition().push_back(partition.c_str());
        SubscriberQos subq = SUBSCRIBER_QOS_DEFAULT;
        subq.partition().push_back(partition.c_str());
        publisher_ = participant_->create_publisher(pubq);
        subscriber_ = participant_->create_subscriber(subq);
        state.register_type(participant_);
        output.register_type(participant_);
        stateTopic_ = participant_->create_topic("bench/step_state", state.get_type_name(), TOPIC_QOS_DEFAULT);
        outputTopic_ = participant_->create_topic("bench/step_output", output.get_type_name(), TOPIC_QOS_DEFAULT);
        if (!publisher_ || !subscriber_ || !stateTopic_ || !outputTopic_) fail("could not create the topics");
    }
    ~Side() {
        participant_->delete_contained_entities();
        DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
    Side(const Side&) = delete;
    Side& operator=(const Side&) = delete;

    DataWriter* writer(bool stateTopic, const Variant& v) {
        DataWriterQos q;
        if (publisher_->get_datawriter_qos_from_profile("step_writer", q) != ReturnCode::RETCODE_OK)
            fail("the QoS file has no profile step_writer");
        if (v.bestEffortWriter) q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
        if (v.dataSharing) q.data_sharing().automatic();
        auto* w = publisher_->create_datawriter(stateTopic ? stateTopic_ : outputTopic_, q);
        if (!w) fail("could not create a writer");
        return w;
    }
    DataReader* reader(bool stateTopic, const Variant& v, DataReaderListener* listener) {
        DataReaderQos q;
        if (subscriber_->get_datareader_qos_from_profile("lockstep_reader", q) != ReturnCode::RETCODE_OK)
            fail("the QoS file has no profile lockstep_reader");
        if (v.dataSharing) q.data_sharing().automatic();
        auto* r = subscriber_->create_datareader(stateTopic ? stateTopic_ : outputTopic_, q, listener);
        if (!r) fail("could not create a reader");
        return r;
    }

    [[noreturn]] static void fail(const char* what) {
        std::fprintf(stderr, "stabnet_step_types_bench: %s\n", what);
        std::exit(2);
    }

private:
    DomainParticipant* participant_ = nullptr;
    Publisher* publisher_ = nullptr;
    Subscriber* subscriber_ = nullptr;
    Topic* stateTopic_ = nullptr;
    Topic* outputTopic_ = nullptr;
};

template <class State, class Output>
struct Types;
template <>
struct Types<step_types::StateToday, step_types::OutputToday> {
    using StatePS = step_types::StateTodayPubSubType;
    using OutputPS = step_types::OutputTodayPubSubType;
    static void name(step_types::StateToday& s, step_types::OutputToday& o) {
        // An id as long as the ones the services use (scenario name, '@', tag).
        s.run_id("cosim_cpss_a@551fe4ad");
        o.run_id("cosim_cpss_a@551fe4ad");
        o.stabilizer_id("bench-cpss");
    }
};
template <>
struct Types<step_types::StatePlain, step_types::OutputPlain> {
    using StatePS = step_types::StatePlainPubSubType;
    using OutputPS = step_types::OutputPlainPubSubType;
    static void name(step_types::StatePlain& s, step_types::OutputPlain& o) {
        s.run_key(0x551fe4adULL);
        o.run_key(0x551fe4adULL);
        o.stabilizer_key(1);
    }
};

// Writes `sample` with a loaned buffer or as today.
template <class T>
void writeSample(DataWriter* w, const T& sample, bool loan) {
    if (loan) {
        void* buffer = nullptr;
        if (w->loan_sample(buffer) != ReturnCode::RETCODE_OK) Side::fail("loan_sample failed");
        *static_cast<T*>(buffer) = sample;
        if (!w->write(buffer)) Side::fail("write of a loaned sample failed");
    } else if (!w->write(const_cast<T*>(&sample))) {
        Side::fail("write failed");
    }
}

// Takes every sample available, calling f on each.
template <class T, class F>
void takeAll(DataReader* r, bool loan, F&& f) {
    if (loan) {
        LoanableSequence<T> data;
        SampleInfoSeq infos;
        while (r->take(data, infos) == ReturnCode::RETCODE_OK) {
            for (LoanableCollection::size_type i = 0; i < data.length(); ++i)
                if (infos[i].valid_data) f(data[i]);
            r->return_loan(data, infos);
        }
    } else {
        T sample;
        SampleInfo info;
        while (r->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK)
            if (info.valid_data) f(sample);
    }
}

template <class Reader, class Writer>
bool waitMatched(Reader* r, Writer* w, std::chrono::seconds limit) {
    const auto deadline = Clock::now() + limit;
    for (;;) {
        SubscriptionMatchedStatus rs;
        PublicationMatchedStatus ws;
        r->get_subscription_matched_status(rs);
        w->get_publication_matched_status(ws);
        if (rs.current_count >= 1 && ws.current_count >= 1) return true;
        if (Clock::now() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

// The stabilizer's side: answers n states, from the reader's handler. Ends
// when n are answered or nothing has come for 5 s.
template <class State, class Output>
void echo(const Variant& v, int domain, const std::string& partition, int n) {
    using T = Types<State, Output>;
    Side side(domain, partition, "bench-echo", TypeSupport(new typename T::StatePS), TypeSupport(new typename T::OutputPS));
    Handler handler;
    DataWriter* out = side.writer(false, v);
    State unusedState;
    Output answer;
    T::name(unusedState, answer);
    std::mutex m;
    std::condition_variable cv;
    int answered = 0;
    handler.onData = [&](DataReader* r) {
        takeAll<State>(r, v.loans, [&](const State& s) {
            answer.step(s.step());
            answer.time_s(s.time_s());
            answer.upss_pu(s.values()[1]);
            writeSample(out, answer, v.loans);
            std::lock_guard<std::mutex> lock(m);
            if (++answered >= n) cv.notify_all();
        });
    };
    DataReader* in = side.reader(true, v, &handler);
    std::unique_lock<std::mutex> lock(m);
    int seen = -1;
    while (answered < n && answered != seen) {
        seen = answered;
        cv.wait_for(lock, std::chrono::seconds(5), [&] { return answered >= n; });
    }
    lock.unlock();
    in->set_listener(nullptr);
}

// Round trips per second, the plant's side; 0 if the ping-pong did not
// complete (no match in 10 s, or no answer for 2 s).
template <class State, class Output>
double pingPong(std::size_t variantIndex, int domain, const std::string& partition, int n, bool otherProcess,
                const char* self) {
    using T = Types<State, Output>;
    const Variant& v = kVariants[variantIndex];
    pid_t child = -1;
    std::thread echoThread;
    if (otherProcess) {
        const std::string index = std::to_string(variantIndex), dom = std::to_string(domain), count = std::to_string(n);
        child = ::fork();
        if (child == 0) {
            ::execl(self, self, "--echo", index.c_str(), "--domain", dom.c_str(), "--partition", partition.c_str(),
                    "--round-trips", count.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
    } else {
        echoThread = std::thread([&] { echo<State, Output>(v, domain, partition, n); });
    }
    double rate = 0.0;
    {
        Side side(domain, partition, "bench-plant", TypeSupport(new typename T::StatePS), TypeSupport(new typename T::OutputPS));
        Handler handler;
        DataWriter* out = side.writer(true, v);
        State state;
        Output unusedOutput;
        T::name(state, unusedOutput);
        for (std::size_t i = 0; i < state.values().size(); ++i) state.values()[i] = 0.1 * static_cast<double>(i);
        std::mutex m;
        std::condition_variable cv;
        bool driving = false;
        std::uint64_t published = 0, answered = 0;
        const auto total = static_cast<std::uint64_t>(n);
        // As the plant service (and app/bench_cosim.cpp's ddsPingPong, whose
        // pattern this repeats on raw Fast DDS entities so that a variant can
        // change one QoS or loan a sample): one thread drives at a time; a
        // handler re-entered from inside write() (delivery within the
        // process is synchronous) only counts the answer.
        auto driveLocked = [&](std::unique_lock<std::mutex>& lock) {
            while (answered == published && published < total) {
                state.step(published);
                state.time_s(0.01 * static_cast<double>(published));
                ++published;
                lock.unlock();
                writeSample(out, state, v.loans);
                lock.lock();
            }
            driving = false;
            if (answered >= total) cv.notify_all();
        };
        handler.onData = [&](DataReader* r) {
            std::uint64_t got = 0, last = 0;
            takeAll<Output>(r, v.loans, [&](const Output& o) {
                ++got;
                last = o.step();
            });
            std::unique_lock<std::mutex> lock(m);
            if (got > 0 && last == answered) ++answered;
            if (!driving) {
                driving = true;
                driveLocked(lock);
            }
        };
        DataReader* in = side.reader(false, v, &handler);
        if (!waitMatched(in, out, std::chrono::seconds(10))) {
            std::fprintf(stderr, "stabnet_step_types_bench: %s: the echo did not match within 10 s\n", v.name);
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            const auto t0 = Clock::now();
            std::unique_lock<std::mutex> lock(m);
            driving = true;
            driveLocked(lock);
            std::uint64_t seen = answered;
            auto lastProgress = Clock::now();
            while (answered < total && Clock::now() - lastProgress < std::chrono::seconds(2)) {
                cv.wait_for(lock, std::chrono::milliseconds(100));
                if (answered != seen) {
                    seen = answered;
                    lastProgress = Clock::now();
                }
            }
            if (answered == total)
                rate = static_cast<double>(total) / std::chrono::duration<double>(Clock::now() - t0).count();
            else
                std::fprintf(stderr, "stabnet_step_types_bench: %s: stalled after %llu of %llu round trips\n", v.name,
                             static_cast<unsigned long long>(answered), static_cast<unsigned long long>(total));
        }
        in->set_listener(nullptr);
    }
    if (otherProcess) {
        int status = 0;
        ::waitpid(child, &status, 0);
    } else {
        echoThread.join();
    }
    return rate;
}

double runVariant(std::size_t i, int domain, const std::string& partition, int n, bool otherProcess, const char* self) {
    if (kVariants[i].plain)
        return pingPong<step_types::StatePlain, step_types::OutputPlain>(i, domain, partition, n, otherProcess, self);
    return pingPong<step_types::StateToday, step_types::OutputToday>(i, domain, partition, n, otherProcess, self);
}

double median(std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x.empty() ? 0.0 : x[x.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int n = 20000, repetitions = 3, domain = 213, echoVariant = -1;
    std::string partition = "bench-steptypes-" + std::to_string(::getpid());
    std::string qos = STABNET_QOS_FILE;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        if (a == "--round-trips" && hasValue) n = std::atoi(argv[++i]);
        else if (a == "--repetitions" && hasValue) repetitions = std::atoi(argv[++i]);
        else if (a == "--domain" && hasValue) domain = std::atoi(argv[++i]);
        else if (a == "--qos" && hasValue) qos = argv[++i];
        else if (a == "--partition" && hasValue) partition = argv[++i];
        else if (a == "--echo" && hasValue) echoVariant = std::atoi(argv[++i]);
        else {
            std::fprintf(stderr, "usage: %s [--round-trips N] [--repetitions R] [--domain D] [--qos FILE]\n", argv[0]);
            return 2;
        }
    }
    if (n < 1 || repetitions < 1 || domain < 0 || domain > 232) {
        std::fprintf(stderr, "stabnet_step_types_bench: --round-trips and --repetitions must be >= 1, --domain 0-232\n");
        return 2;
    }
    if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(qos) != ReturnCode::RETCODE_OK) {
        std::fprintf(stderr, "stabnet_step_types_bench: could not load the QoS profiles %s\n", qos.c_str());
        return 2;
    }
    if (echoVariant >= 0) {
        if (static_cast<std::size_t>(echoVariant) >= kVariants.size()) return 2;
        const Variant& v = kVariants[static_cast<std::size_t>(echoVariant)];
        if (v.plain) echo<step_types::StatePlain, step_types::OutputPlain>(v, domain, partition, n);
        else echo<step_types::StateToday, step_types::OutputToday>(v, domain, partition, n);
        return 0;
    }

    std::printf("stabnet_step_types_bench: %d round trips per measurement, %d repetitions, QoS %s\n", n, repetitions,
                qos.c_str());
    const std::size_t count = kVariants.size();
    std::vector<std::vector<double>> threads(count), processes(count);
    int run = 0;
    bool failed = false;
    for (int rep = 0; rep < repetitions; ++rep) {
        for (std::size_t i = 0; i < count; ++i) {
            for (bool other : {false, true}) {
                const std::string part = partition + "-" + std::to_string(run++);
                const double r = runVariant(i, domain, part, n, other, argv[0]);
                if (r <= 0.0) failed = true;
                (other ? processes : threads)[i].push_back(r);
            }
        }
        std::printf("  repetition %d of %d done\n", rep + 1, repetitions);
        std::fflush(stdout);
    }
    std::printf("\n%-44s %12s %9s %8s   %12s %9s %8s\n", "step types (round trips per second, median)", "threads",
                "round trip", "vs today", "processes", "round trip", "vs today");
    const double t0 = median(threads[0]), p0 = median(processes[0]);
    for (std::size_t i = 0; i < count; ++i) {
        const double t = median(threads[i]), p = median(processes[i]);
        std::printf("%-44s %12.0f %7.2f us %7.2fx   %12.0f %7.2f us %7.2fx\n", kVariants[i].name, t,
                    t > 0 ? 1e6 / t : 0.0, t0 > 0 ? t / t0 : 0.0, p, p > 0 ? 1e6 / p : 0.0, p0 > 0 ? p / p0 : 0.0);
    }
    if (failed) std::printf("\nat least one measurement failed (reported as 0 above)\n");
    return failed ? 1 : 0;
}
