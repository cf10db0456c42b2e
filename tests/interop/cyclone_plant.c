/* A third-party plant and controller on another DDS implementation (Cyclone
 * DDS, C, types from Cyclone's idlc on idl/stabnet.idl), driving one of
 * stabnet's stabilizer services through the protocol of docs/PROTOCOL.md:
 * PREPARE (with the scenario file) -> the stabilizer's READY -> the
 * lockstep -> the final state and a RunResult.
 *
 * The "plant" is a synthetic signal, not a power system: state k has
 * dw(k) = 0.01 sin(0.3 k) exp(-0.002 k), pe(k) = 0.9 + 2 dw(k) and
 * vt(k) = 1 - dw(k). What matters is what the stabilizer answers: every
 * (k, time, dw, pe, vt, u(k)) is written to RECORD_FILE with %.17g, and the
 * test recomputes u(k) with stabnet's stabilizer called in process
 * (cpss_replay.cpp). A missing answer is asked for again after 20 ms, as
 * stabnet's plant does; the run gives up after 10 s without one.
 *
 * Usage: cyclone_plant DOMAIN PARTITION STABILIZER_ID SCENARIO_FILE STEPS RECORD_FILE */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cyclone_common.h"

const char *program_name = "cyclone_plant";

/* Takes the stabilizer's statuses that arrived; the latest one's state and
   run id are left in *state and run_id (unchanged if none came). */
static int latest_status(dds_entity_t reader, const char *service_id, stabnet_cosim_ServiceState *state, char *run_id) {
  int found = 0;
  for (;;) {
    void *samples[8] = {NULL};
    dds_sample_info_t info[8];
    const dds_return_t n = dds_take(reader, samples, info, 8, 8);
    CHECK(n);
    if (n == 0) break;
    for (int i = 0; i < n; ++i) {
      const stabnet_cosim_ServiceStatus *s = samples[i];
      if (!info[i].valid_data || strcmp(s->service_id, service_id) != 0) continue;
      *state = s->state;
      snprintf(run_id, 65, "%s", s->run_id);
      found = 1;
    }
    dds_return_loan(reader, samples, n);
  }
  return found;
}

int main(int argc, char **argv) {
  if (argc != 7) {
    fprintf(stderr, "usage: cyclone_plant DOMAIN PARTITION STABILIZER_ID SCENARIO_FILE STEPS RECORD_FILE\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IONBF, 0); /* progress lines reach the log even if the test kills us */
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char *partition = argv[2], *stabilizer_id = argv[3];
  const long steps = atol(argv[5]);
  FILE *scenario = fopen(argv[4], "rb");
  FILE *record = fopen(argv[6], "w");
  if (!scenario || !record || steps < 1) {
    fprintf(stderr, "cyclone_plant: cannot read %s or write %s, or STEPS < 1\n", argv[4], argv[6]);
    return 2;
  }
  static unsigned char yaml[262144];
  const size_t yaml_size = fread(yaml, 1, sizeof yaml, scenario);
  fclose(scenario);

  const stabnet_dds d = stabnet_dds_open(domain, partition);
  const dds_entity_t status_reader = stabnet_reader(d.subscriber, d.status_topic, stabnet_state_qos());
  const dds_entity_t control_writer = stabnet_writer(d.publisher, d.control_topic, stabnet_state_qos());
  const dds_entity_t result_writer = stabnet_writer(d.publisher, d.result_topic, stabnet_state_qos());
  const dds_entity_t state_writer = stabnet_writer(d.publisher, d.state_topic, stabnet_step_writer_qos());
  const dds_entity_t output_reader = stabnet_reader(d.subscriber, d.output_topic, stabnet_step_reader_qos());

  const dds_time_t deadline = dds_time() + DDS_SECS(60);
  char run_id[65];
  snprintf(run_id, sizeof run_id, "cyclone-plant@%08x", (unsigned)getpid()); /* new for every run */

  /* 1. The stabilizer is there and idle: PREPARE it. */
  stabnet_cosim_ServiceState state = stabnet_cosim_SERVICE_OFFLINE;
  char status_run[65] = "";
  for (;;) {
    latest_status(status_reader, stabilizer_id, &state, status_run);
    if (state == stabnet_cosim_SERVICE_IDLE) break;
    if (dds_time() > deadline) {
      fprintf(stderr, "cyclone_plant: stabilizer %s not idle within 60 s\n", stabilizer_id);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  stabnet_cosim_RunControl c;
  memset(&c, 0, sizeof c);
  snprintf(c.run_id, sizeof c.run_id, "%s", run_id);
  c.command = stabnet_cosim_RUN_PREPARE;
  snprintf(c.plant_id, sizeof c.plant_id, "cyclone-plant");
  char ids[1][65];
  snprintf(ids[0], sizeof ids[0], "%s", stabilizer_id);
  c.stabilizer_ids._length = c.stabilizer_ids._maximum = 1;
  c.stabilizer_ids._buffer = ids;
  c.exchange_step_s = 0.01;
  c.computation_delay_steps = 0;
  c.scenario_yaml._length = c.scenario_yaml._maximum = (uint32_t)yaml_size;
  c.scenario_yaml._buffer = yaml;
  CHECK(dds_write(control_writer, &c));
  printf("cyclone_plant: %s idle, PREPARE %s sent\n", stabilizer_id, run_id);

  /* 2. Its READY for this run, and the step topics matched both ways. */
  for (;;) {
    latest_status(status_reader, stabilizer_id, &state, status_run);
    dds_publication_matched_status_t pm;
    dds_subscription_matched_status_t sm;
    CHECK(dds_get_publication_matched_status(state_writer, &pm));
    CHECK(dds_get_subscription_matched_status(output_reader, &sm));
    if (state == stabnet_cosim_SERVICE_READY && strcmp(status_run, run_id) == 0 && pm.current_count >= 1 &&
        sm.current_count >= 1)
      break;
    if (dds_time() > deadline) {
      fprintf(stderr, "cyclone_plant: stabilizer %s not ready for %s within 60 s\n", stabilizer_id, run_id);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  c.command = stabnet_cosim_RUN_START;
  CHECK(dds_write(control_writer, &c));
  printf("cyclone_plant: %s ready for run %s\n", stabilizer_id, run_id);

  /* 3. The lockstep. */
  stabnet_cosim_PlantState st;
  memset(&st, 0, sizeof st);
  snprintf(st.run_id, sizeof st.run_id, "%s", run_id);
  long retransmissions = 0;
  for (long k = 0; k <= steps; ++k) {
    const double dw = 0.01 * sin(0.3 * (double)k) * exp(-0.002 * (double)k);
    st.step = (uint64_t)k;
    st.time_s = 0.01 * (double)k;
    st.dw_pu = dw;
    st.omega_pu = 1.0 + dw;
    st.pe_pu = 0.9 + 2.0 * dw;
    st.vt_pu = 1.0 - dw;
    st.final_step = k == steps;
    CHECK(dds_write(state_writer, &st));
    if (st.final_step) break;
    dds_time_t sent = dds_time();
    const dds_time_t give_up = sent + DDS_SECS(10);
    int answered = 0;
    double u = 0.0;
    while (!answered) {
      void *samples[8] = {NULL};
      dds_sample_info_t info[8];
      const dds_return_t n = dds_take(output_reader, samples, info, 8, 8);
      CHECK(n);
      for (int i = 0; i < n; ++i) {
        const stabnet_cosim_StabilizerOutput *o = samples[i];
        if (!info[i].valid_data || strcmp(o->run_id, run_id) != 0 || strcmp(o->stabilizer_id, stabilizer_id) != 0 ||
            o->step != (uint64_t)k)
          continue; /* other runs, old steps, duplicates */
        u = o->upss_pu;
        answered = 1;
      }
      if (n > 0) dds_return_loan(output_reader, samples, n);
      if (answered) break;
      const dds_time_t now = dds_time();
      if (now > give_up) {
        fprintf(stderr, "cyclone_plant: no answer for step %ld within 10 s\n", k);
        return 1;
      }
      if (now - sent > DDS_MSECS(20)) { /* lost: send state k again */
        CHECK(dds_write(state_writer, &st));
        sent = now;
        ++retransmissions;
      }
      dds_sleepfor(DDS_USECS(100));
    }
    fprintf(record, "%ld %.17g %.17g %.17g %.17g %.17g\n", k, st.time_s, st.dw_pu, st.pe_pu, st.vt_pu, u);
  }
  fclose(record);

  stabnet_cosim_RunResult r;
  memset(&r, 0, sizeof r);
  snprintf(r.run_id, sizeof r.run_id, "%s", run_id);
  snprintf(r.outcome, sizeof r.outcome, "stable");
  r.steps = (uint64_t)steps;
  r.t_stop_s = 0.01 * (double)steps;
  r.retransmitted_states = (uint32_t)retransmissions;
  CHECK(dds_write(result_writer, &r));

  /* The stabilizer goes back to IDLE once it has seen the end, as stabnet's
     controller expects (it waits for that note a few seconds, not longer).
     A service started with --once may go OFFLINE right after, and status is
     keep-last: then OFFLINE is what arrives. Neither is required here: the
     test checks that the service process ends by itself. */
  const dds_time_t note_deadline = dds_time() + DDS_SECS(5);
  const char *seen = "no status";
  while (dds_time() < note_deadline) {
    latest_status(status_reader, stabilizer_id, &state, status_run);
    if (state == stabnet_cosim_SERVICE_OFFLINE) {
      seen = "offline";
      break;
    }
    if (state == stabnet_cosim_SERVICE_IDLE && strcmp(status_run, run_id) == 0) {
      seen = "idle";
      break;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("cyclone_plant: run %s ended, %ld steps, %ld states sent again; stabilizer then %s\n", run_id, steps,
         retransmissions, seen);
  dds_delete(d.participant);
  return 0;
}
