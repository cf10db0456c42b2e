/* A third-party recorder on another DDS implementation (Cyclone DDS, C):
 * reads stabnet/plant_record (reliable, keep all, volatile: docs/PROTOCOL.md)
 * for the first run it sees in its partition, until the chunk that ends the
 * run, and writes every row as "step time_s omega_pu dw_pu pe_pu qe_pu vt_pu
 * efd_pu ifd_pu pm_pu te_pu upss_pu" (%.17g), the order of stabnet's CSV
 * trace without its angle column. A gap or a repeat in the step index is an
 * error. Gives up after 60 s.
 *
 * Usage: cyclone_recorder DOMAIN PARTITION ROWS_FILE */
#include <string.h>

#include "cyclone_common.h"

const char *program_name = "cyclone_recorder";

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: cyclone_recorder DOMAIN PARTITION ROWS_FILE\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IONBF, 0);
  FILE *rows = fopen(argv[3], "w");
  if (!rows) {
    perror(argv[3]);
    return 2;
  }
  const stabnet_dds d = stabnet_dds_open((dds_domainid_t)atoi(argv[1]), argv[2]);
  const dds_entity_t record_topic =
      dds_create_topic(d.participant, &stabnet_cosim_PlantRecord_desc, "stabnet/plant_record", NULL, NULL);
  CHECK(record_topic);
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = stabnet_reader(d.subscriber, record_topic, q);
  const dds_time_t deadline = dds_time() + DDS_SECS(60);
  /* The record is volatile: say when a plant's record writer has matched,
     so that the run is started only then. */
  for (;;) {
    dds_subscription_matched_status_t m;
    CHECK(dds_get_subscription_matched_status(reader, &m));
    if (m.current_count >= 1) break;
    if (dds_time() > deadline) {
      fprintf(stderr, "cyclone_recorder: no plant_record writer matched within 60 s\n");
      return 1;
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  printf("cyclone_recorder: matched\n");

  char run_id[65] = "";
  unsigned long long next = 0;
  int done = 0;
  while (!done) {
    if (dds_time() > deadline) {
      fprintf(stderr, "cyclone_recorder: no end of run within 60 s (%llu rows)\n", next);
      return 1;
    }
    void *samples[4] = {NULL};
    dds_sample_info_t info[4];
    const dds_return_t n = dds_take(reader, samples, info, 4, 4);
    CHECK(n);
    for (int i = 0; i < n && !done; ++i) {
      const stabnet_cosim_PlantRecord *c = samples[i];
      if (!info[i].valid_data) continue;
      if (run_id[0] == '\0') snprintf(run_id, sizeof run_id, "%s", c->run_id);
      if (strcmp(c->run_id, run_id) != 0) continue;
      for (uint32_t r = 0; r < c->rows._length; ++r) {
        const stabnet_cosim_PlantRecordRow *w = &c->rows._buffer[r];
        /* The final state may repeat the last step (a run that ended early). */
        if (w->step != next && !(w->final_step && w->step + 1 == next)) {
          fprintf(stderr, "cyclone_recorder: run %s jumps from step %llu to %llu\n", run_id, next,
                  (unsigned long long)w->step);
          return 1;
        }
        next = w->step + 1;
        fprintf(rows, "%llu %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                (unsigned long long)w->step, w->time_s, w->omega_pu, w->dw_pu, w->pe_pu, w->qe_pu, w->vt_pu, w->efd_pu,
                w->ifd_pu, w->pm_pu, w->te_pu, w->upss_pu);
      }
      done = c->final_chunk;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    else dds_sleepfor(DDS_MSECS(1));
  }
  fclose(rows);
  printf("cyclone_recorder: run %s, %llu rows\n", run_id, next);
  /* Stay a moment so that our acknowledgment of the last chunk goes out:
     the plant waits for it (up to 5 s) before it publishes the result. */
  dds_sleepfor(DDS_MSECS(500));
  dds_delete(d.participant);
  return 0;
}
