// A transport of the tests' own that reorders datagrams as a network can:
// Fast DDS's UDPv4 transport under a ChainingTransport (Fast DDS 2.9's hook
// for transports that wrap another) which, on each receiving channel, holds
// every `period`-th datagram back and delivers it right after the next one
// that arrives on that channel (the two swapped). Nothing is lost or
// added: every datagram is delivered once, some out of order. This
// machine's kernel has no netem, and nftables cannot delay (docs/BAD_INPUT.md).
// The counters are shared by every participant the descriptor makes.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace stabnet::services::testing {

struct ReorderCounters {
    std::atomic<std::uint64_t> received{0};  // datagrams that reached a channel
    std::atomic<std::uint64_t> swapped{0};   // delivered after the one that came after them
};

class ReorderingTransportDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
public:
    ReorderingTransportDescriptor(std::shared_ptr<ReorderCounters> sharedCounters, unsigned everyNth)
        : ChainingTransportDescriptor(udpOnLoopback()), counters(std::move(sharedCounters)), period(everyNth) {}
    eprosima::fastdds::rtps::TransportInterface* create_transport() const override;

    std::shared_ptr<ReorderCounters> counters;
    unsigned period;

private:
    static std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udpOnLoopback() {
        auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
        udp->interfaceWhiteList.push_back("127.0.0.1");
        // As the shipped profile's loopback transport: unicast discovery
        // reaches participant ids 0..127 (Fast DDS numbers participants per
        // process without reuse; a test process makes many).
        udp->maxInitialPeersRange = 128;
        return udp;
    }
};

class ReorderingTransport : public eprosima::fastdds::rtps::ChainingTransport {
public:
    explicit ReorderingTransport(const ReorderingTransportDescriptor& d) : ChainingTransport(d), descriptor_(d) {}

    eprosima::fastdds::rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

    bool send(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* buffer, uint32_t size,
              eprosima::fastrtps::rtps::LocatorsIterator* begin, eprosima::fastrtps::rtps::LocatorsIterator* end,
              const std::chrono::steady_clock::time_point& timeout) override {
        return low->send(buffer, size, begin, end, timeout);
    }

    // One receiving thread per channel calls this for its channel, so a
    // channel's held datagram is touched by that thread alone; the map of
    // channels is shared, hence its lock (not held while delivering).
    void receive(eprosima::fastdds::rtps::TransportReceiverInterface* next, const eprosima::fastrtps::rtps::octet* buffer,
                 uint32_t size, const eprosima::fastrtps::rtps::Locator_t& local,
                 const eprosima::fastrtps::rtps::Locator_t& remote) override {
        Channel* channel = nullptr;
        {
            std::lock_guard<std::mutex> lock(m_);
            channel = &channels_[next];
        }
        descriptor_.counters->received++;
        if (channel->holding) {
            next->OnDataReceived(buffer, size, local, remote);
            channel->holding = false;
            descriptor_.counters->swapped++;
            next->OnDataReceived(channel->held.data(), static_cast<uint32_t>(channel->held.size()), channel->local, channel->remote);
            return;
        }
        if (++channel->count % descriptor_.period == 0) {
            channel->held.assign(buffer, buffer + size);
            channel->local = local;
            channel->remote = remote;
            channel->holding = true;
            return;
        }
        next->OnDataReceived(buffer, size, local, remote);
    }

private:
    struct Channel {
        std::uint64_t count = 0;
        bool holding = false;
        std::vector<eprosima::fastrtps::rtps::octet> held;
        eprosima::fastrtps::rtps::Locator_t local, remote;
    };
    ReorderingTransportDescriptor descriptor_;
    std::mutex m_;
    std::map<eprosima::fastdds::rtps::TransportReceiverInterface*, Channel> channels_;
};

inline eprosima::fastdds::rtps::TransportInterface* ReorderingTransportDescriptor::create_transport() const {
    return new ReorderingTransport(*this);
}

// For ConnectionSettings::adjustParticipantQos: this transport alone (no
// shared memory, no built-in UDP), so every datagram goes through it.
inline auto reorderingTransport(std::shared_ptr<ReorderCounters> counters, unsigned period) {
    return [counters, period](eprosima::fastdds::dds::DomainParticipantQos& qos) {
        qos.transport().use_builtin_transports = false;
        qos.transport().user_transports.clear();
        qos.transport().user_transports.push_back(std::make_shared<ReorderingTransportDescriptor>(counters, period));
    };
}

// Participants of one process meet without any transport (Fast DDS's
// intra-process delivery): while one of these lives, they go through their
// transports as separate processes do. Declared before the participants, so
// that it outlives them.
class NoIntraprocessDelivery {
public:
    NoIntraprocessDelivery() : saved_(eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings()) {
        eprosima::fastrtps::LibrarySettingsAttributes off = saved_;
        off.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
        eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(off);
    }
    ~NoIntraprocessDelivery() { eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(saved_); }
    NoIntraprocessDelivery(const NoIntraprocessDelivery&) = delete;
    NoIntraprocessDelivery& operator=(const NoIntraprocessDelivery&) = delete;

private:
    const eprosima::fastrtps::LibrarySettingsAttributes saved_;
};

}  // namespace stabnet::services::testing
