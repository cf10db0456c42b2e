/* stabnet client: a C API for outside simulators and controllers.
 *
 * It lets a program take the plant role or a stabilizer role in a stabnet
 * co-simulation run without writing DDS code: the library speaks the
 * protocol of docs/PROTOCOL.md (topics, QoS, run ids, the lockstep) over
 * Fast DDS. docs/INTEGRATION.md shows how to use it; python/stabnet/ wraps it
 * with ctypes.
 *
 * Conventions, for every function below:
 *  - C only at the boundary: opaque handles, plain structs of doubles and
 *    64-bit integers, NUL-terminated UTF-8 strings. Nothing throws across it
 *    and nothing aborts: every function returns a stabnet_status.
 *  - A negative status is an error; stabnet_last_error() then says what
 *    failed, naming the function and the reason. STABNET_OK (0) is success;
 *    the positive codes STABNET_TIMEOUT and STABNET_RUN_ENDED are outcomes,
 *    not errors (stabnet_last_error() says why the run ended).
 *  - Timeouts are in seconds (double). 0 means "poll": look at what has
 *    arrived and return at once, never blocking. A wait never lasts longer
 *    than its timeout (plus one DDS write).
 *  - Strings the library returns (const char*) stay owned by the library,
 *    valid until the next call on the same handle (or, without a handle, the
 *    next call on the same thread). Copy them to keep them.
 *  - Handles are checked: a handle that was never returned by this library,
 *    or was already closed, gives STABNET_E_BAD_HANDLE, never a crash.
 *  - Thread-safety: one handle is used by one thread at a time (calls on the
 *    same handle from two threads at once are refused with
 *    STABNET_E_BUSY). Different handles may be used from different threads
 *    at the same time. stabnet_version, stabnet_last_error and the
 *    stabnet_scenario_* functions are safe from any thread. Every DDS read
 *    and write of a role happens on the thread that calls the library (the
 *    simulator's own thread): the library runs no user code on DDS threads.
 *
 * Lifecycle of a run, plant side (the plant is the time master):
 *   stabnet_participant_open -> stabnet_plant_create (announces IDLE)
 *   stabnet_plant_wait_run   (a controller's PREPARE for this plant: the
 *                             scenario text and the exchange step)
 *   stabnet_plant_start      (READY, the controller's START, stabilizers
 *                             matched: BUSY)   or stabnet_plant_refuse
 *   for k = 0 .. N-1: stabnet_plant_exchange (state k out, u(k) in), or
 *                     stabnet_plant_publish_state + stabnet_plant_poll_output
 *   stabnet_plant_finish     (the final state N, the record, the result, IDLE)
 * Stabilizer side:
 *   stabnet_stabilizer_create (announces IDLE with its kind)
 *   stabnet_stabilizer_wait_run (a PREPARE naming this stabilizer)
 *   stabnet_stabilizer_accept (READY)   or stabnet_stabilizer_refuse
 *   loop: stabnet_stabilizer_next_state -> stabnet_stabilizer_answer,
 *         until STABNET_RUN_ENDED
 *   stabnet_stabilizer_finish (IDLE)
 */
#ifndef STABNET_STABNET_CLIENT_H
#define STABNET_STABNET_CLIENT_H

#include <stddef.h>
#include <stdint.h>

#if defined(STABNET_CLIENT_BUILD)
#define STABNET_API __attribute__((visibility("default")))
#else
#define STABNET_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The version of this header; stabnet_version() gives the library's. The
 * ABI is the major version (the shared library's SONAME is
 * libstabnet_client.so.0): a program built against 0.x runs with any 0.y
 * library with y >= x. */
#define STABNET_CLIENT_VERSION_MAJOR 0
#define STABNET_CLIENT_VERSION_MINOR 1
#define STABNET_CLIENT_VERSION_PATCH 0
#define STABNET_CLIENT_VERSION "0.3.0"

typedef enum stabnet_status {
    STABNET_OK = 0,
    STABNET_TIMEOUT = 1,            /* nothing within the timeout (a poll found nothing yet) */
    STABNET_RUN_ENDED = 2,          /* the run is over: final state, result or STOP */
    STABNET_E_INVALID_ARGUMENT = -1, /* a NULL pointer, a bad number, a string too long */
    STABNET_E_BAD_HANDLE = -2,       /* not a live handle of this library */
    STABNET_E_STATE = -3,            /* the call does not fit where the run is (e.g. answering before a state came) */
    STABNET_E_DDS = -4,              /* DDS refused (QoS file, participant, writer, reader) */
    STABNET_E_BUSY = -5,             /* the handle is in use by another thread, or has roles still open */
    STABNET_E_NOT_FOUND = -6,        /* stabnet_scenario_*: no such key */
    STABNET_E_CALLBACK = -7,         /* stabnet_stabilizer_serve: the control law returned nonzero */
    STABNET_E_VERSION = -8,          /* *_wait_run: a service on the partition runs another protocol version (both named) */
    STABNET_E_INTERNAL = -99         /* anything else; the message says what */
} stabnet_status;

/* The library's version, "MAJOR.MINOR.PATCH". */
STABNET_API const char *stabnet_version(void);
/* The message of the last failed call (status < 0) or of the last
 * STABNET_TIMEOUT / STABNET_RUN_ENDED on this thread; "" if none.
 * Thread-local; valid until the next call of this library on this thread. */
STABNET_API const char *stabnet_last_error(void);
/* A short name for a status ("STABNET_E_BAD_HANDLE"); never NULL. */
STABNET_API const char *stabnet_status_name(int status);

/* ---- participant: one DDS participant on a domain and partition ---- */
typedef struct stabnet_participant stabnet_participant;

/* domain_id 0..232; partition NULL or "" for "stabnet"; local_only != 0:
 * this host only (shared memory and UDP on 127.0.0.1, as `--local`);
 * qos_file NULL or "": FASTRTPS_DEFAULT_PROFILES_FILE if set, else
 * stabnet_qos.xml beside the library, else the one of the source tree it was
 * built from (stabnet_participant_qos_file says which). name: the
 * participant's name for DDS tools (NULL: "stabnet-client"). */
STABNET_API int stabnet_participant_open(int domain_id, const char *partition, int local_only, const char *qos_file,
                                         const char *name, stabnet_participant **out);
/* The QoS file in use; owned by the handle. */
STABNET_API int stabnet_participant_qos_file(stabnet_participant *p, const char **path);
/* Deletes the participant. STABNET_E_BUSY if a plant or stabilizer created
 * on it is still open (close those first). */
STABNET_API int stabnet_participant_close(stabnet_participant *p);

/* ---- what the roles exchange ---- */

/* One plant state: the fields of PlantState (idl/stabnet.idl), per unit on
 * the machine base, radians, seconds. */
typedef struct stabnet_plant_state {
    int64_t step;      /* k */
    double time_s;     /* k h */
    double omega_pu, dw_pu, delta_rad, pe_pu, qe_pu, vt_pu, efd_pu, ifd_pu, pm_pu, te_pu;
    double upss_pu;    /* the stabilizer signal applied over the step just ended */
    int32_t final_step; /* nonzero: the run ends here, no answer expected */
} stabnet_plant_state;

/* A run as the controller's PREPARE gave it. */
typedef struct stabnet_run_info {
    char run_id[65];
    char plant_id[65];
    double exchange_step_s;            /* h */
    int64_t computation_delay_steps;   /* d: the plant applies u(k - d) over step k */
    int64_t stabilizer_count;          /* stabilizers in the run (the plant waits for all) */
    int64_t scenario_size;             /* bytes of the scenario text */
} stabnet_run_info;

/* ---- plant role ---- */
typedef struct stabnet_plant stabnet_plant;

/* Creates the plant's readers and writers and announces it (role "plant",
 * `kind` its model, e.g. "python-smib"; state IDLE). plant_id: 1..64 chars. */
STABNET_API int stabnet_plant_create(stabnet_participant *p, const char *plant_id, const char *kind, stabnet_plant **out);
/* Announces OFFLINE and deletes the plant's readers (its writers go with the
 * participant). Closed during a run, it ends the run first: the final state
 * and an aborted result, so the controller and stabilizers do not wait. */
STABNET_API int stabnet_plant_close(stabnet_plant *h);
/* Waits for a PREPARE addressed to this plant. STABNET_OK: *info is filled
 * and stabnet_plant_scenario gives the scenario text; STABNET_TIMEOUT:
 * none within timeout_s. Commands of runs it has already had are ignored.
 * A run whose scenario the library cannot read (not YAML, a bad
 * cosim.output_limit, bad_value_policy or retransmit_after, h <= 0) is
 * refused at once, as stabnet's plant does (IDLE with the reason, an aborted
 * result): STABNET_E_INVALID_ARGUMENT naming the run and the field. */
STABNET_API int stabnet_plant_wait_run(stabnet_plant *h, double timeout_s, stabnet_run_info *info);
/* The prepared run's scenario (YAML text, NUL-terminated); owned by the
 * handle until the next stabnet_plant_wait_run. */
STABNET_API int stabnet_plant_scenario(stabnet_plant *h, const char **yaml);
/* The caller cannot serve the prepared run (a scenario it does not
 * support): announces IDLE with the reason and publishes an aborted result. */
STABNET_API int stabnet_plant_refuse(stabnet_plant *h, const char *reason);
/* Announces READY, waits for the controller's START and for every
 * stabilizer of the run (and a recorder) on the step topics, then BUSY.
 * Blocks up to timeout_s (a setup call: make it in the simulator's
 * initialisation, not in a step). STABNET_TIMEOUT: not started in time (the
 * run is aborted with a result saying why); STABNET_RUN_ENDED: STOP. */
STABNET_API int stabnet_plant_start(stabnet_plant *h, double timeout_s);
/* Publishes state k (s->step must be 0 for the first, then the last + 1;
 * final_step must be 0: the final state goes through stabnet_plant_finish;
 * s->time_s must be s->step x the run's exchange step, within 1 us, else
 * STABNET_E_INVALID_ARGUMENT: the protocol's time, which stabilizers check).
 * It is also recorded (stabnet/plant_record). Does not block. */
STABNET_API int stabnet_plant_publish_state(stabnet_plant *h, const stabnet_plant_state *s);
/* u(k) for the state last published: the sum of the run's stabilizers'
 * answers (in the order of the run's stabilizer ids; a NaN/Inf or |u| >
 * cosim.output_limit is replaced by the scenario's bad_value_policy and
 * counted). STABNET_OK: *u is set; STABNET_TIMEOUT: not all answers in yet
 * (poll again). While waiting it sends the state again every
 * cosim.retransmit_after (20 ms by default), as stabnet's plant does. Each
 * step is answered once: a second call for the same step is STABNET_E_STATE. */
STABNET_API int stabnet_plant_poll_output(stabnet_plant *h, double *u);
STABNET_API int stabnet_plant_wait_output(stabnet_plant *h, double timeout_s, double *u);
/* publish_state + wait_output in one call: the per-step call of a plant. */
STABNET_API int stabnet_plant_exchange(stabnet_plant *h, const stabnet_plant_state *s, double timeout_s, double *u);
/* Ends the run: publishes the final state (final_step is set by the library;
 * its step is the last published + 1, or the last again for a run that
 * stops early), the rest of the record, and the RunResult with outcome
 * ("stable", "pole_slip", "aborted") and reason ("" or NULL if none); then
 * IDLE. The result counts the steps, the peak |dw|, the samples dropped and
 * the states sent again. Blocks until the recorders and controllers
 * acknowledged the record and the result (up to 5 s each). */
STABNET_API int stabnet_plant_finish(stabnet_plant *h, const stabnet_plant_state *final_state, const char *outcome,
                                     const char *reason);

/* ---- stabilizer role ---- */
typedef struct stabnet_stabilizer stabnet_stabilizer;

/* Creates the stabilizer's readers and writers and announces it (role
 * "stabilizer", `kind` as a scenario's cosim.stabilizer.kind names it: a
 * controller picks an idle stabilizer of the scenario's kind). */
STABNET_API int stabnet_stabilizer_create(stabnet_participant *p, const char *stabilizer_id, const char *kind,
                                          stabnet_stabilizer **out);
STABNET_API int stabnet_stabilizer_close(stabnet_stabilizer *h);
/* Waits for a PREPARE naming this stabilizer (as wait_run for the plant).
 * While waiting it drops the plant states of other runs. */
STABNET_API int stabnet_stabilizer_wait_run(stabnet_stabilizer *h, double timeout_s, stabnet_run_info *info);
STABNET_API int stabnet_stabilizer_scenario(stabnet_stabilizer *h, const char **yaml);
/* Waits (up to timeout_s) until the plant is matched on the step topics,
 * then announces READY: from here on states come. STABNET_TIMEOUT: no
 * plant matched (announced IDLE with the reason). */
STABNET_API int stabnet_stabilizer_accept(stabnet_stabilizer *h, double timeout_s);
STABNET_API int stabnet_stabilizer_refuse(stabnet_stabilizer *h, const char *reason);
/* The next state of the run to answer. STABNET_OK: *s holds state k, answer
 * it with stabnet_stabilizer_answer before asking for the next one;
 * STABNET_TIMEOUT: none yet; STABNET_RUN_ENDED: the final state, the run's
 * result or a STOP came (then call stabnet_stabilizer_finish). A state the
 * plant sends again (it lost the answer) is answered inside this call with
 * the same u(k) as before; it is never returned twice. */
STABNET_API int stabnet_stabilizer_next_state(stabnet_stabilizer *h, double timeout_s, stabnet_plant_state *s);
/* u(k) for the state last returned; step must be that state's. */
STABNET_API int stabnet_stabilizer_answer(stabnet_stabilizer *h, int64_t step, double upss_pu);
/* The control law as a callback: called on the calling thread for every
 * state, returns u(k) in *u and 0, or nonzero to stop answering (the run is
 * then left to the plant's timeout). */
typedef int (*stabnet_control_law)(void *user, const stabnet_plant_state *s, double *u);
/* Answers every state of the accepted run with law() until the run ends,
 * then finishes it (IDLE) and returns STABNET_OK; STABNET_TIMEOUT if no
 * state came for timeout_s (the run is left open: call again, or finish).
 * The blocking, callback style of the loop above. */
STABNET_API int stabnet_stabilizer_serve(stabnet_stabilizer *h, stabnet_control_law law, void *user, double timeout_s);
/* After the run ended: answers acknowledged (up to 2 s), IDLE with the run id. */
STABNET_API int stabnet_stabilizer_finish(stabnet_stabilizer *h);

/* ---- reading the scenario text (no YAML parser needed by the caller) ---- */
/* path: keys separated by '.', sequence items by their index:
 * "simulation.t_end", "cosim.stabilizer.K", "events.0.t".
 * STABNET_E_NOT_FOUND if there is no such key; STABNET_E_INVALID_ARGUMENT if
 * the text is not YAML or the value is not a number. */
STABNET_API int stabnet_scenario_number(const char *yaml, const char *path, double *out);
/* The value as text (a scalar); owned by the library until the next
 * stabnet_scenario_string call on this thread. */
STABNET_API int stabnet_scenario_string(const char *yaml, const char *path, const char **out);

#ifdef __cplusplus
}
#endif

#endif /* STABNET_STABNET_CLIENT_H */
