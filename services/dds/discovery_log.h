// What a participant learns about the others on its domain, as it learns
// it: participants discovered, authenticated or refused (DDS Security),
// lost; and their readers and writers.
//  - Always: which remote participants were discovered and, with DDS
//    Security, have not completed their authentication handshake, for the
//    errors that list the services seen ("why does the orchestrator not see
//    my service?"). Fast DDS 2.9.1 leaves a handshake unfinished now and
//    then when many secure participants start at once (docs/DEPLOY.md).
//  - With STABNET_DDS_DISCOVERY_LOG set ("1" or "stderr": to stderr;
//    anything else: a file to append to), a line per event: seconds since
//    the process started, this participant's name, the event, the remote
//    GUID and name or topic.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <map>
#include <vector>
#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <string>

namespace stabnet::services::dds {

// Whether a participant gives up on a handshake with `peerPrefix` that has
// been pending for `pendingFor`, to join the domain again with a new GUID.
// Of a stalled pair only one side should start again, or both would come
// back at once as they started: the side of the smaller GUID prefix gives
// up after kHandshakeGiveUpSmaller, the other after kHandshakeGiveUpAny
// (should the first not: a participant that is no stabnet service).
// Prefixes are compared as Fast DDS prints them (fixed-width hex octets).
inline constexpr std::chrono::seconds kHandshakeGiveUpSmaller{5}, kHandshakeGiveUpAny{12};
inline bool givesUpOnHandshake(const std::string& ownPrefix, const std::string& peerPrefix,
                               std::chrono::steady_clock::duration pendingFor) {
    return pendingFor >= kHandshakeGiveUpAny || (ownPrefix < peerPrefix && pendingFor >= kHandshakeGiveUpSmaller);
}

class DiscoveryLog : public eprosima::fastdds::dds::DomainParticipantListener {
public:
    // Logs if STABNET_DDS_DISCOVERY_LOG says so (throws if its file cannot
    // be opened).
    explicit DiscoveryLog(const std::string& participantName);
    ~DiscoveryLog() override;
    DiscoveryLog(const DiscoveryLog&) = delete;
    DiscoveryLog& operator=(const DiscoveryLog&) = delete;

    // Remote participants discovered at least `olderThan` ago, not gone
    // since, and neither authenticated nor refused: their handshake is
    // unfinished (meaningful with DDS Security only). With their GUID
    // prefixes and how long ago they were discovered.
    struct PendingPeer {
        std::string guidPrefix, name;
        std::chrono::steady_clock::duration pendingFor;
    };
    std::vector<PendingPeer> unauthenticatedPeers(std::chrono::steady_clock::duration olderThan) const;
    // Whether the remote participant with this GUID prefix was discovered
    // and has since left or been dropped (its lease ran out). A GUID is
    // never reused, so once gone it stays gone; an unknown one is not gone.
    bool gone(const std::string& guidPrefix) const;

    void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
    void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                     eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif
    void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                 eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
    void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

private:
    struct Peer {
        std::string name;
        std::chrono::steady_clock::time_point discovered;
        bool answered = false;  // authenticated, or refused
    };
    void line(const std::string& text);
    std::FILE* out_ = nullptr;  // null: no log lines
    bool ownsFile_ = false;
    std::string name_;
    mutable std::mutex mutex_;
    std::map<std::string, Peer> peers_;  // by GUID prefix
    std::set<std::string> gone_;         // GUID prefixes removed or dropped
};

}  // namespace stabnet::services::dds
