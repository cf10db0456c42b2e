#include "services/dds/discovery_log.h"

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace stabnet::services::dds {

using namespace eprosima::fastrtps::rtps;

namespace {
const auto kProcessStart = std::chrono::steady_clock::now();

template <class Guid>
std::string str(const Guid& g) {
    std::ostringstream s;
    s << g;
    return s.str();
}
}  // namespace

DiscoveryLog::DiscoveryLog(const std::string& participantName) : name_(participantName) {
    const char* where = std::getenv("STABNET_DDS_DISCOVERY_LOG");
    if (!where || !*where || std::strcmp(where, "0") == 0) return;
    if (std::strcmp(where, "1") == 0 || std::strcmp(where, "stderr") == 0) {
        out_ = stderr;
        return;
    }
    out_ = std::fopen(where, "a");
    if (!out_)
        throw std::runtime_error(std::string("STABNET_DDS_DISCOVERY_LOG=") + where + ": cannot open for appending: " +
                                 std::strerror(errno));
    ownsFile_ = true;
}

DiscoveryLog::~DiscoveryLog() {
    if (ownsFile_) std::fclose(out_);
}

std::vector<DiscoveryLog::PendingPeer> DiscoveryLog::unauthenticatedPeers(std::chrono::steady_clock::duration olderThan) const {
    const auto now = std::chrono::steady_clock::now();
    std::vector<PendingPeer> peers;
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [guid, peer] : peers_)
        if (!peer.answered && now - peer.discovered >= olderThan) peers.push_back({guid, peer.name, now - peer.discovered});
    return peers;
}

bool DiscoveryLog::gone(const std::string& guidPrefix) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gone_.count(guidPrefix) > 0;
}

void DiscoveryLog::line(const std::string& text) {
    if (!out_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - kProcessStart).count();
    std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(out_, "[dds %9.3f s] %s: %s\n", t, name_.c_str(), text.c_str());
    std::fflush(out_);
}

void DiscoveryLog::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                            ParticipantDiscoveryInfo&& info) {
    const char* what = "participant ?";
    switch (info.status) {
        case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT: what = "participant discovered"; break;
        case ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: what = "participant changed its QoS"; break;
        case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT: what = "participant removed (it left)"; break;
        case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT: what = "participant dropped (its lease ran out)"; break;
    }
    {
        const std::string prefix = str(info.info.m_guid.guidPrefix);
        std::lock_guard<std::mutex> lock(mutex_);
        if (info.status == ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT)
            peers_.emplace(prefix, Peer{info.info.m_participantName.to_string(), std::chrono::steady_clock::now()});
        else if (info.status != ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
            peers_.erase(prefix);
            gone_.insert(prefix);
        }
    }
    line(std::string(what) + " " + str(info.info.m_guid) + " '" + info.info.m_participantName.to_string() + "'");
}

#if HAVE_SECURITY
void DiscoveryLog::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                               ParticipantAuthenticationInfo&& info) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = peers_.find(str(info.guid.guidPrefix));
        // Refused (another CA, bad permissions) is an answer, not a stall.
        if (it != peers_.end()) it->second.answered = true;
    }
    line(std::string(info.status == ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT
                         ? "participant authenticated "
                         : "participant refused by authentication ") +
         str(info.guid));
}
#endif

void DiscoveryLog::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*, ReaderDiscoveryInfo&& info) {
    const char* what = "reader ?";
    switch (info.status) {
        case ReaderDiscoveryInfo::DISCOVERED_READER: what = "reader discovered"; break;
        case ReaderDiscoveryInfo::CHANGED_QOS_READER: what = "reader changed its QoS"; break;
        case ReaderDiscoveryInfo::REMOVED_READER: what = "reader removed"; break;
    }
    line(std::string(what) + " " + str(info.info.guid()) + " on " + info.info.topicName().to_string());
}

void DiscoveryLog::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*, WriterDiscoveryInfo&& info) {
    const char* what = "writer ?";
    switch (info.status) {
        case WriterDiscoveryInfo::DISCOVERED_WRITER: what = "writer discovered"; break;
        case WriterDiscoveryInfo::CHANGED_QOS_WRITER: what = "writer changed its QoS"; break;
        case WriterDiscoveryInfo::REMOVED_WRITER: what = "writer removed"; break;
    }
    line(std::string(what) + " " + str(info.info.guid()) + " on " + info.info.topicName().to_string());
}

}  // namespace stabnet::services::dds
