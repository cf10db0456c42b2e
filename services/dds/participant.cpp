#include "services/dds/participant.h"

#include "services/dds/security.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

namespace stabnet::services::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

ReturnCode_t Participant::ReturnOk() { return ReturnCode_t::RETCODE_OK; }

std::string qosFileInUse(const ConnectionSettings& s) {
    if (!s.qosFile.empty()) return s.qosFile;
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE")) return env;
    return STABNET_DEFAULT_QOS_FILE;
}

namespace {
// Fast DDS keeps loaded profiles process-wide: load each file once.
void loadProfiles(const std::string& file) {
    static std::mutex m;
    static std::set<std::string> loaded;
    std::lock_guard<std::mutex> lock(m);
    if (loaded.count(file)) return;
    if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
        throw DdsError("cannot load the QoS profiles file " + file);
    loaded.insert(file);
}

// Fast DDS's shared-memory transport and its data sharing keep their
// segments in /dev/shm. Some containers mount it read-only, or not writable
// for this user: Fast DDS then logs errors and a writer fails with the OS's
// bare "Read-only file system" or "Permission denied". Probed once per
// process by creating and removing a small segment.
struct SharedMemoryProbe {
    bool usable = true;
    std::string why;
};

const SharedMemoryProbe& sharedMemory() {
    static const SharedMemoryProbe probe = [] {
        SharedMemoryProbe p;
        const std::string name = "/stabnet_probe_" + std::to_string(::getpid());
        const int fd = ::shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
        if (fd < 0) {
            p.usable = false;
            p.why = std::strerror(errno);
            return p;
        }
        if (::ftruncate(fd, 4096) != 0) {
            p.usable = false;
            p.why = std::strerror(errno);
        }
        ::close(fd);
        ::shm_unlink(name.c_str());
        return p;
    }();
    return probe;
}

// Without shared memory: UDP only (127.0.0.1 with --local), with one
// warning per process that names /dev/shm and the fix.
void withoutSharedMemory(DomainParticipantQos& pq) {
    static std::once_flag warned;
    std::call_once(warned, [] {
        std::fprintf(stderr,
                     "warning: /dev/shm is not usable (%s): DDS runs over UDP only, without Fast DDS's shared "
                     "memory; give this process a writable /dev/shm (in a container: docker run --shm-size=256m, or "
                     "--ipc=host) for the faster path\n",
                     sharedMemory().why.c_str());
    });
    auto& t = pq.transport();
    if (t.use_builtin_transports) {
        t.use_builtin_transports = false;
        t.user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    t.user_transports.erase(
        std::remove_if(t.user_transports.begin(), t.user_transports.end(),
                       [](const auto& d) {
                           return std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(d) != nullptr;
                       }),
        t.user_transports.end());
}
// In the secure mode a writer or reader is refused when this identity's
// permissions do not list its topic: say so beside Fast DDS's bare failure.
std::string permissionsHint(const ConnectionSettings& s, const char* what) {
    if (s.securityDir.empty()) return "";
    return std::string(" (DDS Security: the permissions of ") + s.securityDir + " may not allow " + what +
           " this topic in this partition)";
}
}  // namespace

Participant::Participant(const ConnectionSettings& settings, const std::string& name) : settings_(settings) {
    if (settings.domainId < 0 || settings.domainId > 232) throw DdsError("domain id must lie in 0..232");
    loadProfiles(qosFileInUse(settings));
    auto* factory = DomainParticipantFactory::get_instance();
    DomainParticipantQos pq;
    const std::string profile = settings.localOnly ? "stabnet_participant_local" : "stabnet_participant";
    if (factory->get_participant_qos_from_profile(profile, pq) != ReturnCode_t::RETCODE_OK)
        throw DdsError("QoS profile '" + profile + "' not found in " + qosFileInUse(settings));
    pq.name(name);
    if (!sharedMemory().usable) withoutSharedMemory(pq);
    if (!settings.securityDir.empty()) applySecurity(settings.securityDir, pq);
    if (settings.adjustParticipantQos) settings.adjustParticipantQos(pq);
    discoveryLog_ = std::make_unique<DiscoveryLog>(name);
    // The discovery callbacks do not depend on the mask; none of the
    // entities' statuses falls through to this listener.
    participant_ = factory->create_participant(static_cast<DomainId_t>(settings.domainId), pq, discoveryLog_.get(),
                                               StatusMask::none());
    if (!participant_) {
        if (!settings.securityDir.empty())  // Fast DDS logged why (a certificate or a document refused)
            throw DdsError("create_participant failed on domain " + std::to_string(settings.domainId) +
                           " with DDS Security from " + settings.securityDir +
                           ": a certificate, key or signed document was refused (Fast DDS's log above says which), or "
                           "this identity's permissions do not allow this domain");
        throw DdsError("create_participant failed on domain " + std::to_string(settings.domainId));
    }
    PublisherQos pubQos = PUBLISHER_QOS_DEFAULT;
    pubQos.partition().push_back(settings.partition.c_str());
    SubscriberQos subQos = SUBSCRIBER_QOS_DEFAULT;
    subQos.partition().push_back(settings.partition.c_str());
    publisher_ = participant_->create_publisher(pubQos);
    subscriber_ = participant_->create_subscriber(subQos);
    if (!publisher_ || !subscriber_) {
        participant_->delete_contained_entities();
        factory->delete_participant(participant_);
        throw DdsError("create_publisher/create_subscriber failed");
    }
}

namespace {
// "; with DDS Security, discovered but never authenticated ...: 'a', 'b'" for
// the pending peers that `keep` keeps, or "".
template <class Keep>
std::string pendingHandshakesText(const std::vector<DiscoveryLog::PendingPeer>& peers, const Keep& keep) {
    std::string text;
    for (const auto& p : peers)
        if (keep(p)) text += (text.empty() ? "'" : ", '") + p.name + "'";
    if (text.empty()) return "";
    return "; with DDS Security, discovered but never authenticated (the handshake did not complete): " + text;
}
}  // namespace

std::string Participant::unfinishedHandshakes() const {
    if (settings_.securityDir.empty()) return "";
    // A handshake takes milliseconds, or a resend of 1 s when the first
    // message came before the other side knew us: 3 s is beyond both.
    return pendingHandshakesText(discoveryLog_->unauthenticatedPeers(std::chrono::seconds(3)),
                                 [](const DiscoveryLog::PendingPeer&) { return true; });
}

std::string Participant::stalledHandshakes() const {
    if (settings_.securityDir.empty()) return "";
    std::ostringstream own;
    own << participant_->guid().guidPrefix;
    return pendingHandshakesText(discoveryLog_->unauthenticatedPeers(kHandshakeGiveUpSmaller),
                                 [&](const DiscoveryLog::PendingPeer& p) {
                                     return givesUpOnHandshake(own.str(), p.guidPrefix, p.pendingFor);
                                 });
}

bool Participant::writerParticipantGone(const eprosima::fastdds::dds::InstanceHandle_t& writer) const {
    if (!writer.isDefined()) return false;
    std::ostringstream prefix;
    prefix << eprosima::fastrtps::rtps::iHandle2GUID(writer).guidPrefix;
    return discoveryLog_->gone(prefix.str());
}

Participant::~Participant() {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

DataWriter* Participant::createWriter(Topic* t, const std::string& profile) {
    DataWriter* w = nullptr;
    if (sharedMemory().usable) {
        w = publisher_->create_datawriter_with_profile(t, profile);
    } else {  // the profile, without data sharing (its segments live in /dev/shm too)
        DataWriterQos q;
        if (publisher_->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
            throw DdsError("QoS profile '" + profile + "' not found");
        q.data_sharing().off();
        w = publisher_->create_datawriter(t, q);
    }
    if (!w)
        throw DdsError("create_datawriter_with_profile('" + profile + "') failed on " + t->get_name() +
                       permissionsHint(settings_, "publishing"));
    return w;
}

DataReader* Participant::createReader(Topic* t, const std::string& profile, DataReaderListener* listener) {
    // Data, and liveliness changes (only readers with a finite lease, the
    // heartbeat's, ever see one).
    const StatusMask mask = StatusMask::data_available() << StatusMask::liveliness_changed();
    DataReader* r = nullptr;
    if (sharedMemory().usable) {
        r = subscriber_->create_datareader_with_profile(t, profile, listener, mask);
    } else {
        DataReaderQos q;
        if (subscriber_->get_datareader_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
            throw DdsError("QoS profile '" + profile + "' not found");
        q.data_sharing().off();
        r = subscriber_->create_datareader(t, q, listener, mask);
    }
    if (!r)
        throw DdsError("create_datareader_with_profile('" + profile + "') failed on " + t->get_name() +
                       permissionsHint(settings_, "reading"));
    return r;
}

void Participant::deleteReader(DataReader* r) {
    // Called from destructors: a reader that cannot be deleted now (it has
    // loans out) is left to delete_contained_entities() in ~Participant.
    if (r) (void)subscriber_->delete_datareader(r);
}

}  // namespace stabnet::services::dds
