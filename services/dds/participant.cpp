#include "services/dds/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdlib>
#include <mutex>
#include <set>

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
    participant_ = factory->create_participant(static_cast<DomainId_t>(settings.domainId), pq);
    if (!participant_) throw DdsError("create_participant failed on domain " + std::to_string(settings.domainId));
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

Participant::~Participant() {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

DataWriter* Participant::createWriter(Topic* t, const std::string& profile) {
    DataWriter* w = publisher_->create_datawriter_with_profile(t, profile);
    if (!w) throw DdsError("create_datawriter_with_profile('" + profile + "') failed on " + t->get_name());
    return w;
}

DataReader* Participant::createReader(Topic* t, const std::string& profile, DataReaderListener* listener) {
    DataReader* r = subscriber_->create_datareader_with_profile(t, profile, listener, StatusMask::data_available());
    if (!r) throw DdsError("create_datareader_with_profile('" + profile + "') failed on " + t->get_name());
    return r;
}

void Participant::deleteReader(DataReader* r) {
    // Called from destructors: a reader that cannot be deleted now (it has
    // loans out) is left to delete_contained_entities() in ~Participant.
    if (r) (void)subscriber_->delete_datareader(r);
}

}  // namespace stabnet::services::dds
