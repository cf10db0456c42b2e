#include "cyclone_common.h"

stabnet_dds stabnet_dds_open(dds_domainid_t domain, const char *partition) {
  stabnet_dds d;
  d.participant = dds_create_participant(domain, NULL, NULL);
  CHECK(d.participant);
  dds_qos_t *pq = dds_create_qos();
  dds_qset_partition1(pq, partition);
  d.publisher = dds_create_publisher(d.participant, pq, NULL);
  d.subscriber = dds_create_subscriber(d.participant, pq, NULL);
  dds_delete_qos(pq);
  CHECK(d.publisher);
  CHECK(d.subscriber);
  d.status_topic = dds_create_topic(d.participant, &stabnet_cosim_ServiceStatus_desc, "stabnet/service_status", NULL, NULL);
  d.control_topic = dds_create_topic(d.participant, &stabnet_cosim_RunControl_desc, "stabnet/run_control", NULL, NULL);
  d.state_topic = dds_create_topic(d.participant, &stabnet_cosim_PlantState_desc, "stabnet/plant_state", NULL, NULL);
  d.output_topic =
      dds_create_topic(d.participant, &stabnet_cosim_StabilizerOutput_desc, "stabnet/stabilizer_output", NULL, NULL);
  d.result_topic = dds_create_topic(d.participant, &stabnet_cosim_RunResult_desc, "stabnet/run_result", NULL, NULL);
  CHECK(d.status_topic);
  CHECK(d.control_topic);
  CHECK(d.state_topic);
  CHECK(d.output_topic);
  CHECK(d.result_topic);
  return d;
}

dds_qos_t *stabnet_state_qos(void) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

dds_qos_t *stabnet_step_writer_qos(void) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

dds_qos_t *stabnet_step_reader_qos(void) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

dds_entity_t stabnet_reader(dds_entity_t subscriber, dds_entity_t topic, dds_qos_t *qos) {
  const dds_entity_t r = dds_create_reader(subscriber, topic, qos, NULL);
  dds_delete_qos(qos);
  CHECK(r);
  return r;
}

dds_entity_t stabnet_writer(dds_entity_t publisher, dds_entity_t topic, dds_qos_t *qos) {
  const dds_entity_t w = dds_create_writer(publisher, topic, qos, NULL);
  dds_delete_qos(qos);
  CHECK(w);
  return w;
}
