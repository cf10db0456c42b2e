#include "services/liveliness.h"

#include <cstring>

namespace stabnet::services {

ServiceLiveliness::ServiceLiveliness(dds::Participant& participant)
    : reader_(participant, topic::kServiceHeartbeat, "heartbeat_reader") {
    reader_.setHandler([this] { takeAndReport(); });
    reader_.setLivelinessHandler([this](const eprosima::fastdds::dds::LivelinessChangedStatus& s) { onChange(s); });
}

ServiceLiveliness::~ServiceLiveliness() {
    reader_.setLivelinessHandler({});
    reader_.setHandler({});
}

ServiceLiveliness::WriterKey ServiceLiveliness::keyOf(const eprosima::fastdds::dds::InstanceHandle_t& h) {
    WriterKey k{};
    const eprosima::fastrtps::rtps::octet* bytes = h.value;
    std::memcpy(k.data(), bytes, k.size());
    return k;
}

void ServiceLiveliness::setHandler(Handler handler) {
    std::lock_guard<std::mutex> lock(handlerMutex_);
    handler_ = std::move(handler);
}

// Outside m_: Fast DDS calls the reader's listener with the reader's own
// lock held (intraprocess delivery does), and the listener then takes m_; a
// take() under m_ would be the other order, a deadlock (seen: two test
// suites at once, a controller in findIdle and a delivery thread stuck on
// each other's lock).
std::vector<std::pair<ServiceLiveliness::WriterKey, std::string>> ServiceLiveliness::drain() {
    std::vector<std::pair<WriterKey, std::string>> samples;
    cosim::ServiceStatus s;
    eprosima::fastdds::dds::InstanceHandle_t writer;
    while (reader_.take(s, writer)) samples.emplace_back(keyOf(writer), s.service_id().to_string());
    return samples;
}

void ServiceLiveliness::merge(const std::vector<std::pair<WriterKey, std::string>>& samples) {
    for (const auto& [key, id] : samples) {
        idOfWriter_[key] = id;
        // Lost before its sample came: name it now.
        if (lostWriters_.count(key)) lateLost_.push_back(id);
    }
}

void ServiceLiveliness::takeAndReport() {
    std::vector<std::string> late;
    const auto samples = drain();
    {
        std::lock_guard<std::mutex> lock(m_);
        merge(samples);
        late.swap(lateLost_);
    }
    std::lock_guard<std::mutex> lock(handlerMutex_);
    if (handler_)
        for (const auto& id : late) handler_(id, false);
}

void ServiceLiveliness::onChange(const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
    // A lease that ran out raises not_alive_count; a writer deleted without
    // its participant saying goodbye properly only lowers alive_count. Both
    // mean the service is gone; a writer that asserts again is back.
    const bool gone = status.not_alive_count_change > 0 || (status.alive_count_change < 0 && status.not_alive_count_change == 0);
    const bool back = status.alive_count_change > 0 && status.not_alive_count_change < 0;
    if (!gone && !back) return;
    std::string id;
    const auto samples = drain();
    {
        std::lock_guard<std::mutex> lock(m_);
        merge(samples);
        const WriterKey key = keyOf(status.last_publication_handle);
        if (gone) lostWriters_.insert(key);
        else lostWriters_.erase(key);
        const auto it = idOfWriter_.find(key);
        if (it == idOfWriter_.end()) return;  // its heartbeat never arrived: nothing to name
        id = it->second;
    }
    std::lock_guard<std::mutex> lock(handlerMutex_);
    if (handler_) handler_(id, back);
}

bool ServiceLiveliness::lost(const std::string& serviceId) {
    const auto samples = drain();
    std::lock_guard<std::mutex> lock(m_);
    merge(samples);
    bool anyAlive = false, anyLost = false;
    for (const auto& [key, id] : idOfWriter_)
        if (id == serviceId) (lostWriters_.count(key) ? anyLost : anyAlive) = true;
    // A restarted service has a new writer under the same id: alive wins.
    return anyLost && !anyAlive;
}

}  // namespace stabnet::services
