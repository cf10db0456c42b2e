// A controller whose RunControl has larger bounds than idl/stabnet.idl's
// (tests/services/rogue_oversized.idl), for tests/services/oversized_test.sh.
// It sends one PREPARE addressed to a plant and a stabilizer, with the
// scenario file padded (a YAML comment) to SCENARIO_BYTES and the stabilizer
// listed with IDS - 1 made-up ones after it, then prints, for SECONDS, every
// status either service announces for that run:
//   status SERVICE_ID STATE message: TEXT
// and at the end "statuses N". Raw Fast DDS on purpose: it must not share
// stabnet's generated types.
//
// Usage: stabnet_rogue_oversized_controller QOS DOMAIN PARTITION RUN_ID PLANT_ID STABILIZER_ID
//                                           SCENARIO_FILE SCENARIO_BYTES IDS SECONDS
#include "rogue_oversizedPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

using namespace eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

int main(int argc, char** argv) {
    if (argc != 11) {
        std::fprintf(stderr,
                     "usage: %s QOS DOMAIN PARTITION RUN_ID PLANT_ID STABILIZER_ID SCENARIO_FILE SCENARIO_BYTES IDS SECONDS\n",
                     argv[0]);
        return 2;
    }
    const int domain = std::atoi(argv[2]);
    const std::string partition = argv[3], runId = argv[4], plantId = argv[5], stabilizerId = argv[6];
    const std::size_t scenarioBytes = std::strtoul(argv[8], nullptr, 10), ids = std::strtoul(argv[9], nullptr, 10);
    const auto seconds = std::chrono::seconds(std::atoi(argv[10]));
    std::ifstream file(argv[7]);
    std::stringstream text;
    text << file.rdbuf();
    std::string yaml = text.str();
    if (!file || yaml.empty()) {
        std::fprintf(stderr, "rogue: cannot read %s\n", argv[7]);
        return 2;
    }
    if (scenarioBytes > yaml.size() + 3) yaml += "\n#" + std::string(scenarioBytes - yaml.size() - 3, 'x') + "\n";

    auto* factory = DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(argv[1]) != ReturnCode::RETCODE_OK) return 2;
    DomainParticipantQos pq;
    factory->get_participant_qos_from_profile("stabnet_participant_local", pq);
    pq.name("rogue-oversized");
    DomainParticipant* p = factory->create_participant(domain, pq);
    if (!p) return 2;
    TypeSupport control(new stabnet::cosim::RunControlPubSubType), status(new stabnet::cosim::ServiceStatusPubSubType);
    control.register_type(p);
    status.register_type(p);
    Topic* controlTopic = p->create_topic("stabnet/run_control", control.get_type_name(), TOPIC_QOS_DEFAULT);
    Topic* statusTopic = p->create_topic("stabnet/service_status", status.get_type_name(), TOPIC_QOS_DEFAULT);
    PublisherQos pubq = PUBLISHER_QOS_DEFAULT;
    pubq.partition().push_back(partition.c_str());
    SubscriberQos subq = SUBSCRIBER_QOS_DEFAULT;
    subq.partition().push_back(partition.c_str());
    Publisher* pub = p->create_publisher(pubq);
    Subscriber* sub = p->create_subscriber(subq);
    DataWriterQos wq;
    pub->get_datawriter_qos_from_profile("state_writer", wq);
    DataReaderQos rq;
    sub->get_datareader_qos_from_profile("state_reader", rq);
    DataWriter* out = pub->create_datawriter(controlTopic, wq);
    DataReader* in = sub->create_datareader(statusTopic, rq);
    if (!out || !in) return 2;

    // Until both services are matched (bounded), so that the PREPARE is not
    // sent into the void.
    const auto matchDeadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    PublicationMatchedStatus matched;
    do {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        out->get_publication_matched_status(matched);
    } while (matched.current_count < 2 && std::chrono::steady_clock::now() < matchDeadline);

    stabnet::cosim::RunControl c;
    c.run_id(runId);
    c.command(stabnet::cosim::RUN_PREPARE);
    c.plant_id(plantId);
    c.stabilizer_ids().push_back(stabilizerId);
    for (std::size_t i = 1; i < ids; ++i) c.stabilizer_ids().push_back("made-up-" + std::to_string(i));
    c.exchange_step_s(0.01);
    c.computation_delay_steps(0);
    c.scenario_yaml().assign(yaml.begin(), yaml.end());
    const bool written = out->write(&c);
    std::printf("sent PREPARE %s to %d readers: %zu bytes of scenario, %zu stabilizer ids%s\n", runId.c_str(),
                matched.current_count, yaml.size(), c.stabilizer_ids().size(), written ? "" : " (write failed)");
    std::fflush(stdout);

    int statuses = 0;
    const auto deadline = std::chrono::steady_clock::now() + seconds;
    while (std::chrono::steady_clock::now() < deadline) {
        stabnet::cosim::ServiceStatus s;
        SampleInfo info;
        while (in->take_next_sample(&s, &info) == ReturnCode::RETCODE_OK) {
            if (!info.valid_data || s.run_id() != runId) continue;
            static const char* const names[] = {"IDLE", "READY", "BUSY", "OFFLINE"};
            std::printf("status %s %s message: %s\n", s.service_id().c_str(), names[s.state() & 3], s.message().c_str());
            std::fflush(stdout);
            ++statuses;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::printf("statuses %d\n", statuses);
    p->delete_contained_entities();
    factory->delete_participant(p);
    return 0;
}
