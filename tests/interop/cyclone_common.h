/* What the Cyclone DDS interop programs share: the participant in the run's
 * partition, stabnet's topics (docs/PROTOCOL.md), and the QoS of its table.
 * Every call is checked; a failure ends the program naming the call. */
#ifndef STABNET_CYCLONE_COMMON_H
#define STABNET_CYCLONE_COMMON_H

#include <stdio.h>
#include <stdlib.h>

#include "dds/dds.h"
#include "stabnet.h"

#define CHECK(x)                                                                       \
  do {                                                                                 \
    if ((x) < 0) {                                                                     \
      fprintf(stderr, "%s: %s failed: %s\n", program_name, #x, dds_strretcode(-(x)));  \
      exit(2);                                                                         \
    }                                                                                  \
  } while (0)

extern const char *program_name; /* for error messages */

typedef struct stabnet_dds {
  dds_entity_t participant, publisher, subscriber;
  dds_entity_t status_topic, control_topic, state_topic, output_topic, result_topic;
} stabnet_dds;

/* A participant on `domain` with a publisher and a subscriber in `partition`,
 * and the topics stabnet/service_status, run_control, plant_state,
 * stabilizer_output and run_result. */
stabnet_dds stabnet_dds_open(dds_domainid_t domain, const char *partition);

/* Run control, status and results: reliable, transient-local, keep last 1. */
dds_qos_t *stabnet_state_qos(void);
/* The per-step topics: written reliable and volatile, read best effort (the
 * lockstep is its own reliability), keep all. */
dds_qos_t *stabnet_step_writer_qos(void);
dds_qos_t *stabnet_step_reader_qos(void);

/* A reader or writer with that QoS (which it frees), checked. */
dds_entity_t stabnet_reader(dds_entity_t subscriber, dds_entity_t topic, dds_qos_t *qos);
dds_entity_t stabnet_writer(dds_entity_t publisher, dds_entity_t topic, dds_qos_t *qos);

#endif
