// The one owner of DDS entities in a stabnet service: a participant on a
// domain, one publisher and one subscriber in the service's partition, its
// topics, and typed writers and readers created from the XML QoS profiles.
// Everything is deleted in the destructor (delete_contained_entities); no
// raw DDS pointer leaves this header's types.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "services/dds/discovery_log.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

namespace stabnet::services::dds {

class DdsError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct ConnectionSettings {
    int domainId = 0;
    std::string partition = "stabnet";  // experiments in other partitions never see each other
    std::string qosFile;                // empty: FASTRTPS_DEFAULT_PROFILES_FILE if set, else stabnet's own
    bool localOnly = false;             // this host only: shared memory and 127.0.0.1 (profile stabnet_participant_local)
    // DDS Security (services/dds/security.h): the directory of this
    // service's identity; empty: none.
    std::string securityDir;
    // A service writes its heartbeat (services/liveliness.h). Off for
    // services that share a process with their controller (the embedded
    // mode): they cannot die apart, and a dozen finite-lease writers
    // matched at once inside one process is where Fast DDS 2.9's liveliness
    // bookkeeping is weakest (one start of the shipped experiment crashed
    // there, 0.2 s in, while its services matched).
    bool heartbeat = true;
    // Tests only: a last change to the participant's QoS before it is
    // created, e.g. a transport of the test's own that reorders datagrams
    // (tests/services/reordering_transport.h). Empty: the profile's QoS.
    std::function<void(eprosima::fastdds::dds::DomainParticipantQos&)> adjustParticipantQos;
    // The plant's and the stabilizers' step readers: best effort always, the
    // lockstep retransmits a state whose answer is missing.
    static const char* lockstepReaderProfile() { return "lockstep_reader"; }
};

// Which QoS file a service loads, and why (for logs and --help).
std::string qosFileInUse(const ConnectionSettings& s);

class Participant {
public:
    Participant(const ConnectionSettings& settings, const std::string& name);
    ~Participant();
    Participant(const Participant&) = delete;
    Participant& operator=(const Participant&) = delete;

    template <class PubSubType>
    eprosima::fastdds::dds::Topic* topic(const std::string& name) {
        auto it = topics_.find(name);
        if (it != topics_.end()) return it->second;
        eprosima::fastdds::dds::TypeSupport type(new PubSubType());
        if (participant_->register_type(type) != ReturnOk())
            throw DdsError("register_type failed for " + std::string(type.get_type_name()));
        auto* t = participant_->create_topic(name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
        if (!t) throw DdsError("create_topic failed for " + name);
        topics_[name] = t;
        return t;
    }
    eprosima::fastdds::dds::DataWriter* createWriter(eprosima::fastdds::dds::Topic* t, const std::string& profile);
    eprosima::fastdds::dds::DataReader* createReader(eprosima::fastdds::dds::Topic* t, const std::string& profile,
                                                     eprosima::fastdds::dds::DataReaderListener* listener = nullptr);
    // Deletes a reader now; returns once no listener call on it is running
    // (Fast DDS holds the reader's lock around its listener calls).
    void deleteReader(eprosima::fastdds::dds::DataReader* r);
    const ConnectionSettings& settings() const { return settings_; }
    // With DDS Security: "; with DDS Security, discovered but never
    // authenticated ...: 'name', ..." for the remote participants whose
    // handshake has not completed 3 s after their discovery; else "". For
    // the errors that list the services seen.
    std::string unfinishedHandshakes() const;
    // With DDS Security: as unfinishedHandshakes, for the remote
    // participants whose handshake with this one has stalled for good
    // (givesUpOnHandshake), so that only a new participant of this process
    // (a new GUID, a new handshake) can reach them; "" for none.
    std::string stalledHandshakes() const;
    // Whether the participant of the writer with this handle (a sample's
    // publication_handle) has left the domain or been dropped: its lease
    // (3 s, the participant profiles) ran out, as when its process was
    // killed. False while it is there, and for a writer never discovered.
    bool writerParticipantGone(const eprosima::fastdds::dds::InstanceHandle_t& writer) const;

private:
    static eprosima::fastrtps::types::ReturnCode_t ReturnOk();
    ConnectionSettings settings_;
    // Outlives the participant (declared first, destroyed last).
    std::unique_ptr<DiscoveryLog> discoveryLog_;
    eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
    eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
    eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
    std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

inline eprosima::fastrtps::Duration_t toDuration(std::chrono::nanoseconds d) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(d);
    return eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                          static_cast<uint32_t>((d - s).count()));
}

template <class T, class PubSubType>
class Writer {
public:
    Writer(Participant& p, const std::string& topicName, const std::string& profile)
        : writer_(p.createWriter(p.topic<PubSubType>(topicName), profile)) {}
    void write(T& sample) {
        if (!writer_->write(&sample)) throw DdsError("DataWriter::write failed on " + writer_->get_topic()->get_name());
    }
    // Blocks until every matched reader acknowledged what was written (or
    // the timeout passes): call before a service exits, or the last samples
    // die with the writer.
    bool waitForAcknowledgments(std::chrono::nanoseconds timeout) {
        return writer_->wait_for_acknowledgments(toDuration(timeout)) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    }
    // Ends an instance (one run's samples): its slot in the writer's and the
    // readers' resource limits is freed once its samples are acknowledged.
    void unregister(T& keySample) { writer_->unregister_instance(&keySample, eprosima::fastdds::dds::HANDLE_NIL); }
    // For a MANUAL_BY_TOPIC writer: "still here" to every matched reader.
    void assertLiveliness() { writer_->assert_liveliness(); }
    // The lease this writer offers (its QoS profile).
    std::chrono::nanoseconds livelinessLease() const {
        const auto& d = writer_->get_qos().liveliness().lease_duration;
        if (d == eprosima::fastrtps::c_TimeInfinite) return std::chrono::nanoseconds::max();
        return std::chrono::seconds(d.seconds) + std::chrono::nanoseconds(d.nanosec);
    }
    int matchedReaders() const {
        eprosima::fastdds::dds::PublicationMatchedStatus s;
        writer_->get_publication_matched_status(s);
        return s.current_count;
    }

private:
    eprosima::fastdds::dds::DataWriter* writer_;
};

// Tells the reader's owner that data arrived, in two ways:
//  - wakes a thread blocked in wait() (run control, statuses, recorders);
//  - runs a handler, if one is set, on the thread that delivers the data:
//    Fast DDS's receive thread for a remote writer, or the writer's own
//    thread, inside its write(), for a writer in the same process. The
//    lockstep answers from the handler, so a step costs no thread switch in
//    one process and one per side between processes.
// The handler lock is recursive: a handler may write a sample whose delivery
// (in the same process) calls this listener again on the same thread.
class DataSignal : public eprosima::fastdds::dds::DataReaderListener {
public:
    void on_data_available(eprosima::fastdds::dds::DataReader*) override {
        {
            std::lock_guard<std::recursive_mutex> lock(handlerMutex_);
            if (handler_) handler_();
        }
        {
            std::lock_guard<std::mutex> lock(m_);
            arrivals_.fetch_add(1, std::memory_order_release);
        }
        cv_.notify_one();
    }
    // True if data arrived since the last call (or arrives within timeout).
    bool wait(std::chrono::nanoseconds timeout) {
        std::unique_lock<std::mutex> lock(m_);
        const bool got = cv_.wait_for(lock, timeout, [&] { return arrivals_.load(std::memory_order_acquire) != seen_; });
        seen_ = arrivals_.load(std::memory_order_acquire);
        return got;
    }
    // Sets (or, with an empty function, clears) the handler. Returns once no
    // call of the previous handler is running, so what it captured may go.
    void setHandler(std::function<void()> handler) {
        std::lock_guard<std::recursive_mutex> lock(handlerMutex_);
        handler_ = std::move(handler);
    }
    // A matched writer's DDS liveliness changed (its lease ran out, it came
    // back, or it was deleted): called on Fast DDS's event thread.
    void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
        std::lock_guard<std::mutex> lock(livelinessMutex_);
        if (livelinessHandler_) livelinessHandler_(status);
    }
    void setLivelinessHandler(std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)> handler) {
        std::lock_guard<std::mutex> lock(livelinessMutex_);
        livelinessHandler_ = std::move(handler);
    }

private:
    std::mutex m_;
    std::condition_variable cv_;
    std::atomic<std::uint64_t> arrivals_{0};
    std::uint64_t seen_ = 0;
    std::recursive_mutex handlerMutex_;
    std::function<void()> handler_;
    std::mutex livelinessMutex_;
    std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)> livelinessHandler_;
};

template <class T, class PubSubType>
class Reader {
public:
    Reader(Participant& p, const std::string& topicName, const std::string& profile)
        : participant_(p),
          signal_(std::make_unique<DataSignal>()),
          reader_(p.createReader(p.topic<PubSubType>(topicName), profile, signal_.get())) {}
    // The DDS reader goes first, and with it any listener call still
    // running on Fast DDS's thread; only then the listener it calls. (Only
    // detaching the listener left a running call on freed memory: a bench
    // run hung that way.)
    ~Reader() {
        reader_->set_listener(nullptr);
        participant_.deleteReader(reader_);
    }
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    // Waits up to `timeout` for data; true if some arrived. Callers take()
    // until it returns false before waiting again.
    bool wait(std::chrono::nanoseconds timeout) { return signal_->wait(timeout); }
    // Runs `handler` on the delivering thread at every arrival (see
    // DataSignal); an empty function removes it. The handler must take().
    void setHandler(std::function<void()> handler) { signal_->setHandler(std::move(handler)); }
    // Takes the next valid sample (skipping disposal notices); false if none.
    bool take(T& sample) {
        eprosima::fastdds::dds::InstanceHandle_t writer;
        return take(sample, writer);
    }
    // The same, with the handle of the writer that wrote it (the handle a
    // liveliness change names).
    bool take(T& sample, eprosima::fastdds::dds::InstanceHandle_t& writer) {
        eprosima::fastdds::dds::SampleInfo info;
        while (reader_->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
            if (info.valid_data) {
                writer = info.publication_handle;
                return true;
            }
        return false;
    }
    // See DataSignal::on_liveliness_changed; an empty function removes it.
    void setLivelinessHandler(std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)> handler) {
        signal_->setLivelinessHandler(std::move(handler));
    }
    int matchedWriters() const {
        eprosima::fastdds::dds::SubscriptionMatchedStatus s;
        reader_->get_subscription_matched_status(s);
        return s.current_count;
    }

private:
    Participant& participant_;
    std::unique_ptr<DataSignal> signal_;
    eprosima::fastdds::dds::DataReader* reader_;
};

}  // namespace stabnet::services::dds
