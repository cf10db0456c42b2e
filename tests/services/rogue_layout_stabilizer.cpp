// A stabilizer built from another layout of the IDL (tests/services/
// rogue_layout.idl: StabilizerOutput with time_s and upss_pu swapped), for
// tests/services/rogue_layout_test.sh. It answers every state of every run in
// its partition under the id it is given, with a constant output, as fast as
// it can: beside a real stabilizer of the same id it races it for every step.
// Raw Fast DDS on purpose: it must not share stabnet's generated types.
//
// Usage: stabnet_rogue_layout_stabilizer QOS_FILE DOMAIN PARTITION ID UPSS SECONDS
// Prints "ready" once its reader and writer exist, and at the end how many
// states it answered. Ends on a final state, or after SECONDS.
#include "rogue_layoutPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

using namespace eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

class Answerer : public DataReaderListener {
public:
    Answerer(DataWriter* out, const std::string& id, double upss) : out_(out) {
        answer_.stabilizer_id(id);
        answer_.upss_pu(upss);
    }
    void on_data_available(DataReader* r) override {
        stabnet::cosim::PlantState s;
        SampleInfo info;
        while (r->take_next_sample(&s, &info) == ReturnCode::RETCODE_OK) {
            if (!info.valid_data) continue;
            if (s.final_step()) {
                ended = true;
                continue;
            }
            answer_.run_id(s.run_id());
            answer_.step(s.step());
            answer_.time_s(s.time_s());
            out_->write(&answer_);
            ++answered;
        }
    }
    std::atomic<unsigned long> answered{0};
    std::atomic<bool> ended{false};

private:
    DataWriter* out_;
    stabnet::cosim::StabilizerOutput answer_;
};

}  // namespace

int main(int argc, char** argv) {
    if (argc != 7) {
        std::fprintf(stderr, "usage: %s QOS_FILE DOMAIN PARTITION ID UPSS SECONDS\n", argv[0]);
        return 2;
    }
    const int domain = std::atoi(argv[2]);
    const std::string partition = argv[3], id = argv[4];
    const double upss = std::atof(argv[5]);
    const auto limit = std::chrono::seconds(std::atoi(argv[6]));
    auto* factory = DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(argv[1]) != ReturnCode::RETCODE_OK) {
        std::fprintf(stderr, "rogue: cannot load %s\n", argv[1]);
        return 2;
    }
    DomainParticipantQos pq;
    factory->get_participant_qos_from_profile("stabnet_participant_local", pq);
    pq.name("rogue-layout");
    DomainParticipant* p = factory->create_participant(domain, pq);
    if (!p) return 2;
    TypeSupport state(new stabnet::cosim::PlantStatePubSubType), output(new stabnet::cosim::StabilizerOutputPubSubType);
    state.register_type(p);
    output.register_type(p);
    Topic* stateTopic = p->create_topic("stabnet/plant_state", state.get_type_name(), TOPIC_QOS_DEFAULT);
    Topic* outputTopic = p->create_topic("stabnet/stabilizer_output", output.get_type_name(), TOPIC_QOS_DEFAULT);
    PublisherQos pubq = PUBLISHER_QOS_DEFAULT;
    pubq.partition().push_back(partition.c_str());
    SubscriberQos subq = SUBSCRIBER_QOS_DEFAULT;
    subq.partition().push_back(partition.c_str());
    Publisher* pub = p->create_publisher(pubq);
    Subscriber* sub = p->create_subscriber(subq);
    DataWriterQos wq;
    pub->get_datawriter_qos_from_profile("step_writer", wq);
    DataReaderQos rq;
    sub->get_datareader_qos_from_profile("lockstep_reader", rq);
    DataWriter* out = pub->create_datawriter(outputTopic, wq);
    if (!stateTopic || !outputTopic || !out) return 2;
    Answerer answerer(out, id, upss);
    DataReader* in = sub->create_datareader(stateTopic, rq, &answerer);
    if (!in) return 2;
    std::printf("ready\n");
    std::fflush(stdout);
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!answerer.ended && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    in->set_listener(nullptr);
    std::printf("rogue answered %lu states as '%s'%s\n", answerer.answered.load(), id.c_str(),
                answerer.ended ? ", up to the final state" : ", then its time ran out");
    p->delete_contained_entities();
    factory->delete_participant(p);
    return 0;
}
