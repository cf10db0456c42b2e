/* The C API's error path: bad handles, bad arguments, calls out of order and
 * timeouts return the documented status with a message naming the call and
 * what failed, and nothing aborts. Also the version and the scenario reader.
 * Linked to the library (the user-model test loads it with dlopen).
 *
 * Usage: capi_errors_test DOMAIN PARTITION SCENARIO_FILE (the partition used is
 * PARTITION-<pid>: two test suites at once on one host never share it). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "stabnet/stabnet_client.h"

static int failures = 0, checks = 0;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The call returned `want` and the message holds every one of the words. */
static void expect(const char *what, int got, int want, const char *word1, const char *word2) {
    ++checks;
    const char *msg = stabnet_last_error();
    int ok = got == want;
    if (word1 && !strstr(msg, word1)) ok = 0;
    if (word2 && !strstr(msg, word2)) ok = 0;
    printf("%s %s: %s (%d), \"%s\"\n", ok ? "ok  " : "FAIL", what, stabnet_status_name(got), got, msg);
    if (!ok) {
        printf("     wanted %s with \"%s\" and \"%s\"\n", stabnet_status_name(want), word1 ? word1 : "", word2 ? word2 : "");
        ++failures;
    }
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    static char buf[262145];
    const size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return buf;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: capi_errors_test DOMAIN PARTITION SCENARIO_FILE\n");
        return 2;
    }
    const int domain = atoi(argv[1]);
    char partition[200];
    snprintf(partition, sizeof partition, "%s-%ld", argv[2], (long)getpid());
    const char *yaml = read_file(argv[3]);
    if (!yaml) return 2;

    ++checks;
    if (strcmp(stabnet_version(), STABNET_CLIENT_VERSION) != 0) {
        printf("FAIL version: library %s, header %s\n", stabnet_version(), STABNET_CLIENT_VERSION);
        ++failures;
    } else {
        printf("ok   version %s\n", stabnet_version());
    }

    /* Handles: NULL, never issued, of the wrong type, closed. */
    stabnet_run_info info;
    stabnet_plant_state s;
    memset(&s, 0, sizeof s);
    double u = 0.0;
    expect("wait_run on NULL", stabnet_plant_wait_run(NULL, 0.1, &info), STABNET_E_BAD_HANDLE, "stabnet_plant_wait_run", "NULL");
    int not_a_handle = 42;
    expect("exchange on a stray pointer", stabnet_plant_exchange((stabnet_plant *)&not_a_handle, &s, 0.1, &u), STABNET_E_BAD_HANDLE,
           "stabnet_plant_exchange", "unknown or already closed");
    expect("next_state on a stray pointer", stabnet_stabilizer_next_state((stabnet_stabilizer *)&not_a_handle, 0.1, &s),
           STABNET_E_BAD_HANDLE, "stabnet_stabilizer_next_state", "stabnet_stabilizer");

    /* Arguments. */
    stabnet_participant *p = NULL;
    expect("open on domain 999", stabnet_participant_open(999, partition, 1, NULL, "t", &p), STABNET_E_INVALID_ARGUMENT, "domain_id", "999");
    expect("open with a missing QoS file", stabnet_participant_open(domain, partition, 1, "/nonexistent/qos.xml", "t", &p), STABNET_E_DDS,
           "stabnet_participant_open", "/nonexistent/qos.xml");
    expect("open without out", stabnet_participant_open(domain, partition, 1, NULL, "t", NULL), STABNET_E_INVALID_ARGUMENT, "out", "NULL");
    expect("open", stabnet_participant_open(domain, partition, 1, NULL, "capi-errors", &p), STABNET_OK, NULL, NULL);
    if (!p) return 1;
    const char *qos = NULL;
    expect("qos file", stabnet_participant_qos_file(p, &qos), STABNET_OK, NULL, NULL);
    printf("     QoS file %s\n", qos ? qos : "(null)");
    expect("a participant as a plant", stabnet_plant_start((stabnet_plant *)p, 0.1), STABNET_E_BAD_HANDLE, "stabnet_plant_start",
           "stabnet_plant handle");

    stabnet_plant *plant = NULL;
    expect("plant with an empty id", stabnet_plant_create(p, "", "x", &plant), STABNET_E_INVALID_ARGUMENT, "plant_id", "1 to 64");
    expect("plant", stabnet_plant_create(p, "capi-errors-plant", "test", &plant), STABNET_OK, NULL, NULL);
    expect("negative timeout", stabnet_plant_wait_run(plant, -1.0, &info), STABNET_E_INVALID_ARGUMENT, "timeout_s", NULL);

    /* Timeouts: bounded, a status (not an error) and a note. */
    double t0 = now_s();
    int rc = stabnet_plant_wait_run(plant, 0.3, &info);
    double waited = now_s() - t0;
    expect("wait_run times out", rc, STABNET_TIMEOUT, "no PREPARE", "capi-errors-plant");
    ++checks;
    if (waited < 0.25 || waited > 2.0) {
        printf("FAIL wait_run(0.3 s) took %.3f s\n", waited);
        ++failures;
    } else {
        printf("ok   wait_run(0.3 s) took %.3f s\n", waited);
    }
    t0 = now_s();
    rc = stabnet_plant_wait_run(plant, 0.0, &info);
    waited = now_s() - t0;
    expect("wait_run polls", rc, STABNET_TIMEOUT, "no PREPARE", NULL);
    ++checks;
    if (waited > 0.1) {
        printf("FAIL a poll took %.3f s\n", waited);
        ++failures;
    }

    /* Out of order. */
    expect("publish before start", stabnet_plant_publish_state(plant, &s), STABNET_E_STATE, "stabnet_plant_publish_state", "no run started");
    expect("poll before start", stabnet_plant_poll_output(plant, &u), STABNET_E_STATE, "no run started", NULL);
    expect("finish before start", stabnet_plant_finish(plant, &s, "stable", ""), STABNET_E_STATE, "stabnet_plant_finish", NULL);
    expect("start without a run", stabnet_plant_start(plant, 0.1), STABNET_E_STATE, "stabnet_plant_wait_run", NULL);
    const char *text = NULL;
    expect("scenario without a run", stabnet_plant_scenario(plant, &text), STABNET_E_STATE, "no run prepared", NULL);

    stabnet_stabilizer *stab = NULL;
    expect("stabilizer without a kind", stabnet_stabilizer_create(p, "capi-errors-stab", "", &stab), STABNET_E_INVALID_ARGUMENT, "kind", NULL);
    expect("stabilizer", stabnet_stabilizer_create(p, "capi-errors-stab", "none", &stab), STABNET_OK, NULL, NULL);
    expect("next_state before accept", stabnet_stabilizer_next_state(stab, 0.1, &s), STABNET_E_STATE, "no run accepted", NULL);
    expect("answer with no state", stabnet_stabilizer_answer(stab, 0, 0.0), STABNET_E_STATE, "stabnet_stabilizer_answer", "no state");
    expect("serve without a law", stabnet_stabilizer_serve(stab, NULL, NULL, 0.1), STABNET_E_INVALID_ARGUMENT, "law", NULL);
    expect("stabilizer wait_run times out", stabnet_stabilizer_wait_run(stab, 0.2, &info), STABNET_TIMEOUT, "capi-errors-stab", NULL);

    /* Closing in the wrong order, twice. */
    expect("close a participant with roles", stabnet_participant_close(p), STABNET_E_BUSY, "2 plant/stabilizer", "close them first");
    expect("close the plant", stabnet_plant_close(plant), STABNET_OK, NULL, NULL);
    expect("close the plant again", stabnet_plant_close(plant), STABNET_E_BAD_HANDLE, "stabnet_plant_close", "already closed");
    expect("use the closed plant", stabnet_plant_wait_run(plant, 0.1, &info), STABNET_E_BAD_HANDLE, "stabnet_plant_wait_run", NULL);
    expect("close the stabilizer", stabnet_stabilizer_close(stab), STABNET_OK, NULL, NULL);
    expect("close the participant", stabnet_participant_close(p), STABNET_OK, NULL, NULL);
    ++checks;
    if (strcmp(stabnet_last_error(), "") != 0) {
        printf("FAIL the message after a success is \"%s\"\n", stabnet_last_error());
        ++failures;
    }

    /* The scenario reader. */
    double v = 0.0;
    expect("t_end", stabnet_scenario_number(yaml, "simulation.t_end", &v), STABNET_OK, NULL, NULL);
    ++checks;
    if (v != 15.0) {
        printf("FAIL simulation.t_end = %.17g, the file says 15\n", v);
        ++failures;
    }
    expect("cosim.stabilizer.T1", stabnet_scenario_number(yaml, "cosim.stabilizer.T1", &v), STABNET_OK, NULL, NULL);
    ++checks;
    if (v != 0.154) {
        printf("FAIL cosim.stabilizer.T1 = %.17g, the file says 0.154\n", v);
        ++failures;
    }
    const char *str = NULL;
    expect("events.1.type", stabnet_scenario_string(yaml, "events.1.type", &str), STABNET_OK, NULL, NULL);
    ++checks;
    if (!str || strcmp(str, "clear_fault") != 0) {
        printf("FAIL events.1.type = %s\n", str ? str : "(null)");
        ++failures;
    }
    expect("a missing key", stabnet_scenario_number(yaml, "cosim.nothing_here", &v), STABNET_E_NOT_FOUND, "cosim.nothing_here", NULL);
    expect("an index past the end", stabnet_scenario_number(yaml, "events.9.t", &v), STABNET_E_NOT_FOUND, "events.9.t", NULL);
    expect("not a number", stabnet_scenario_number(yaml, "name", &v), STABNET_E_INVALID_ARGUMENT, "not a number", "cosim_cpss_a");
    expect("a map", stabnet_scenario_number(yaml, "cosim", &v), STABNET_E_INVALID_ARGUMENT, "a map or a list", NULL);
    expect("bad YAML", stabnet_scenario_number("a: [1, 2", "a", &v), STABNET_E_INVALID_ARGUMENT, "not valid YAML", NULL);
    expect("an empty key", stabnet_scenario_number(yaml, "cosim..timeout", &v), STABNET_E_INVALID_ARGUMENT, "empty key", NULL);

    printf("%d of %d checks failed\n", failures, checks);
    return failures == 0 ? 0 : 1;
}
