// Who is still there: every stabnet service writes one sample on
// stabnet/service_heartbeat (its ServiceStatus, once) from a writer whose DDS
// liveliness is AUTOMATIC with a short lease (QoS profile heartbeat_writer,
// 100 ms by default). Fast DDS keeps the lease alive from its own thread, so
// the per-step topics pay nothing for it; when a process dies (SIGKILL, a
// crash, a cable) the lease runs out and every reader of the topic hears of
// it within the lease. This watch maps the writer that lost its liveliness
// back to the service id it wrote, and tells its owner.
//
// A service without a heartbeat writer (a third-party or older
// implementation) is never reported: its loss is still caught, later, by the
// run's stabilizer timeout.
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "services/dds/participant.h"
#include "services/topics.h"

namespace stabnet::services {

class ServiceLiveliness {
public:
    // alive = false: its lease ran out or its writer went without a goodbye
    // (the process died or was cut off); true: it came back (or is new).
    using Handler = std::function<void(const std::string& serviceId, bool alive)>;

    explicit ServiceLiveliness(dds::Participant& participant);
    ~ServiceLiveliness();
    ServiceLiveliness(const ServiceLiveliness&) = delete;
    ServiceLiveliness& operator=(const ServiceLiveliness&) = delete;

    // Called on Fast DDS's event thread: keep it short (set a flag, notify).
    // An empty function removes it; returns once no call of the old one runs.
    void setHandler(Handler handler);
    // The service's heartbeat writer lost its liveliness and has not regained it.
    bool lost(const std::string& serviceId);

private:
    using WriterKey = std::array<unsigned char, 16>;  // the writer's GUID
    static WriterKey keyOf(const eprosima::fastdds::dds::InstanceHandle_t& h);
    // The heartbeat samples waiting (writer, service id): taken without m_,
    // then merged with m_ held (always in that order: see drain()).
    std::vector<std::pair<WriterKey, std::string>> drain();
    void merge(const std::vector<std::pair<WriterKey, std::string>>& samples);
    void takeAndReport();  // the reader's data handler
    void onChange(const eprosima::fastdds::dds::LivelinessChangedStatus& status);

    std::mutex m_;
    std::map<WriterKey, std::string> idOfWriter_;
    std::set<WriterKey> lostWriters_;
    std::vector<std::string> lateLost_;  // lost before their sample was taken: to report
    Handler handler_;
    std::mutex handlerMutex_;  // held around handler_'s calls, never with m_
    // Last: its listener calls the members above, and it goes first.
    dds::Reader<cosim::ServiceStatus, cosim::ServiceStatusPubSubType> reader_;
};

}  // namespace stabnet::services
