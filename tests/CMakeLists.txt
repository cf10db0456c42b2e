include(GoogleTest)
add_executable(stabnet_unit_tests
  common/ids_test.cpp
  control/blocks_test.cpp
  analysis/ringdown_test.cpp
  analysis/cpss_tuning_test.cpp
  plant/plant_test.cpp
  plant/machine_test.cpp
  plant/exciter_test.cpp
  plant/governor_test.cpp
  plant/network_test.cpp
  plant/cvode_integrator_test.cpp
  plant/dense_lu_test.cpp
  plant/sampled_modal_test.cpp
  plant/standard_pss_test.cpp
  config/scenario_test.cpp
  config/scenario_yaml_test.cpp
  services/lockstep_test.cpp
  stabilizers/lead_lag_pss_test.cpp
  stabilizers/sampled_standard_pss_test.cpp
  stabilizers/ann_network_test.cpp
  stabilizers/ann_pss_test.cpp
  stabilizers/ann_horizon_test.cpp
  formats/comtrade_test.cpp
  formats/simulator_record_test.cpp
  formats/dyr_test.cpp
  config/dyr_import_test.cpp
)
target_include_directories(stabnet_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_unit_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_unit_tests PRIVATE stabnet_config stabnet_plant stabnet_lockstep stabnet_stabilizers stabnet_phases stabnet_analysis GTest::gtest_main stabnet_warnings
                      SUNDIALS::cvode_shared SUNDIALS::sunmatrixdense_shared)  # dense_lu_test: SUNDIALS's own LU as the reference
gtest_discover_tests(stabnet_unit_tests DISCOVERY_TIMEOUT 60)

# The command line, end to end on the shipped scenarios.
add_test(NAME cli_simulate_fault_a COMMAND stabnet simulate ${PROJECT_SOURCE_DIR}/scenarios/kharrazi2015_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
set_tests_properties(cli_simulate_fault_a PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable")
# Their values are checked by tests/app/cli_test.cpp (in the orchestrator test binary, below).
add_test(NAME cli_modal_json COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.ModalJson*)
add_test(NAME cli_bound COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.Bound*)
add_test(NAME cli_bad_scenario_fails COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.AnUnknownKey*:Cli.AnOutOfRange*)
add_test(NAME cli_comtrade COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.Comtrade*)
add_test(NAME cli_import_dyr COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.ImportDyr*)
# A filter that selects nothing, or a skip, must not pass for a check.
set_tests_properties(cli_modal_json cli_bound cli_bad_scenario_fails cli_comtrade cli_import_dyr PROPERTIES FAIL_REGULAR_EXPRESSION "Running 0 tests|\\[  SKIPPED \\]")

# Lockstep over Fast DDS on this host only (shared memory + 127.0.0.1).
add_executable(stabnet_dds_tests services/dds_test.cpp services/security_files_test.cpp services/idl_bounds_test.cpp)
target_include_directories(stabnet_dds_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_dds_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_dds_tests PRIVATE stabnet_services yaml-cpp GTest::gtest_main stabnet_warnings)
gtest_discover_tests(stabnet_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

add_test(NAME multiprocess_lockstep
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/multiprocess_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(multiprocess_lockstep PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
# Two test suites at once on one host (two CI jobs, two users): two copies of
# stabnet_dds_tests started together, then two of multiprocess_test.sh; every
# copy must pass (partitions of each process's own, no std::terminate).
add_test(NAME two_test_suites_at_once
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/two_suites_test.sh $<TARGET_FILE:stabnet_dds_tests> $<TARGET_FILE:stabnet>
                 ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(two_test_suites_at_once PROPERTIES TIMEOUT 330 RUN_SERIAL TRUE)
# A stabilizer killed (SIGKILL) mid-run, under each cosim.on_stabilizer_lost
# policy: abort within the heartbeat lease, the plant's fallback (trace
# identical to the reference), wait for a restarted stabilizer; then the
# plant killed, then the controller: the survivors serve the next run; last,
# the plant paused 0.5 s (SIGSTOP): its run goes on, the trace unchanged.
add_test(NAME services_killed_mid_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/services_killed_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(services_killed_mid_run PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
# A slow stabilizer (every 100th step answered 15 ms late): deadline misses
# counted, the trace identical to the reference.
add_test(NAME slow_stabilizer_counted
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/slow_stabilizer_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(slow_stabilizer_counted PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
# A stabilizer built from another layout of the IDL (same type names): its
# answers are dropped as inconsistent, the run says so, the trace is the
# reference's. Raw Fast DDS with its own generated types (never stabnet's).
stabnet_generate_idl(${CMAKE_CURRENT_SOURCE_DIR}/services/rogue_layout.idl ${CMAKE_CURRENT_BINARY_DIR}/generated/rogue
                     ROGUE_LAYOUT_SOURCES)
add_executable(stabnet_rogue_layout_stabilizer services/rogue_layout_stabilizer.cpp ${ROGUE_LAYOUT_SOURCES})
target_include_directories(stabnet_rogue_layout_stabilizer PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/rogue)
target_link_libraries(stabnet_rogue_layout_stabilizer PRIVATE fastrtps fastcdr)
add_test(NAME stabilizer_of_another_layout_dropped
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/rogue_layout_test.sh $<TARGET_FILE:stabnet>
                 $<TARGET_FILE:stabnet_rogue_layout_stabilizer> ${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml
                 ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(stabilizer_of_another_layout_dropped PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
# Sequences beyond the IDL's bounds (a controller built with larger ones):
# refused naming the field; the services then serve a run.
stabnet_generate_idl(${CMAKE_CURRENT_SOURCE_DIR}/services/rogue_oversized.idl ${CMAKE_CURRENT_BINARY_DIR}/generated/oversized
                     ROGUE_OVERSIZED_SOURCES)
add_executable(stabnet_rogue_oversized_controller services/rogue_oversized_controller.cpp ${ROGUE_OVERSIZED_SOURCES})
target_include_directories(stabnet_rogue_oversized_controller PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/oversized)
target_link_libraries(stabnet_rogue_oversized_controller PRIVATE fastrtps fastcdr)
add_test(NAME sequences_beyond_their_bounds_refused
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/oversized_test.sh $<TARGET_FILE:stabnet>
                 $<TARGET_FILE:stabnet_rogue_oversized_controller> ${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml
                 ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(sequences_beyond_their_bounds_refused PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
add_test(NAME scenario_too_large_for_the_wire
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/scenario_too_large_test.sh $<TARGET_FILE:stabnet>
                 ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(scenario_too_large_for_the_wire PROPERTIES TIMEOUT 120)
# Packet loss by nftables (0, 1, 10, 30 %) on the loopback of the test's own
# network namespace, UDP only: traces byte-identical. Needs root: 77 = skipped.
add_test(NAME packet_loss_keeps_the_trace
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/packet_loss_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml
                 ${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml)
set_tests_properties(packet_loss_keeps_the_trace PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# An ann service killed (SIGKILL) while it trains the identifier for the
# orchestrator: the job is re-queued on the other ann service, the
# experiment completes, the identifier equals the embedded run's.
add_test(NAME training_requeued_when_its_service_dies
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/training_requeue_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(training_requeued_when_its_service_dies PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
# An ann service killed (SIGKILL) in the middle of a 1-step controller
# training episode: the episode is run again from the same weights on the
# other ann service; the controller equals the embedded run's.
add_test(NAME training_episode_requeued_when_its_service_dies
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/episode_requeue_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(training_episode_requeued_when_its_service_dies PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
# Secure mode (DDS Security, scripts/make-security.sh) over UDP on the
# loopback of the test's own network namespace: trace byte-identical, the
# run's name and partition captured in plain text without it and nowhere
# with it; intruders (another CA, forged permissions, an observer posing as a
# stabilizer, a rogue orchestrator) never accepted. Needs root and openssl:
# 77 = skipped.
add_test(NAME secure_mode_keeps_intruders_out
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/security_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(secure_mode_keeps_intruders_out PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Discovery through a Fast DDS Discovery Server (fastdds discovery) in the
# test's own network namespace, multi-host profile: trace identical; without
# the server nothing is found. Needs root and fastdds-tools: 77 = skipped.
add_test(NAME discovery_server
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/discovery_server_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(discovery_server PROPERTIES TIMEOUT 200 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Four namespace hosts (plant, CPSS, neural PSS, orchestrator; each its own
# /dev/shm, a bridge, 198.18.0.1-4, multicast discovery): a shortened shipped
# experiment, phases and validation, byte-identical to the embedded run.
# Needs root: 77 = skipped.
add_test(NAME multi_host_namespaces
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/multi_host_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(multi_host_namespaces PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Three namespace hosts (plant, CPSS, controller): `stabnet run --mode
# external` equals --mode direct; the CPSS killed mid-run is detected through
# its heartbeat within the lease (the figure is printed, checked against 1 s).
add_test(NAME stabilizer_killed_across_namespace_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/kill_across_hosts_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(stabilizer_killed_across_namespace_hosts PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Packet loss between three namespace hosts, made by nftables in each (0, 1,
# 10, 30 % of the packets entering its interface): every trace byte-identical
# to --mode direct; the lockstep's wall time against the loss-free run is
# printed, not asserted (a benchmark's figure: docs/PERFORMANCE.md).
add_test(NAME packet_loss_between_namespace_hosts
         COMMAND ${PROJECT_SOURCE_DIR}/bench/namespace_loss.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR} 0 1 10 30)
set_tests_properties(packet_loss_between_namespace_hosts PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# A secure service whose handshake cannot complete (nftables drops unicast
# into its namespace host; the announcements, multicast, pass) joins the
# domain again with a new participant, and then serves a run whose trace is
# --mode direct's.
add_test(NAME handshake_rejoin_across_namespace_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/handshake_rejoin_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(handshake_rejoin_across_namespace_hosts PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The same in the secure mode: every process with an identity of its own
# (scripts/make-security.sh), the shortened shipped experiment across the four
# hosts for the legitimate services, its records, models and traces those of
# the embedded run. Fast DDS 2.9.1 leaves a DDS Security handshake unfinished
# now and then; the orchestrator's controllers and (since 2026-12-18) the
# services join the domain again then (docs/DEPLOY.md, which has the measured
# pass rates).
add_test(NAME secure_experiment_across_namespace_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/multi_host_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR} --security)
set_tests_properties(secure_experiment_across_namespace_hosts PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Scale-out: three namespace hosts each with a plant and the none, cpss and
# ann stabilizers, the orchestrator (--mode external --jobs 3) on a fourth:
# runs spread over all three plants, traces identical to the embedded run;
# validation on 1, 2, 3 hosts timed; a plant killed mid-validation has its run
# started again elsewhere. Needs root: 77 = skipped.
add_test(NAME scale_out_work_queue
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/scale_out_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(scale_out_work_queue PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Without a usable /dev/shm (a read-only tmpfs in the test's own mount
# namespace): UDP with one warning, traces unchanged. Needs root: 77 = skipped.
add_test(NAME no_shared_memory_falls_back_to_udp
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/no_shm_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(no_shared_memory_falls_back_to_udp PROPERTIES TIMEOUT 200 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The throughput benchmark runs every measurement to the end (a short run:
# this checks that it works, not how fast; speed is docs/PERFORMANCE.md's).
add_test(NAME cli_bench_cosim COMMAND stabnet bench cosim --scenario ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml
         --t-end 2 --round-trips 200 --repetitions 2)
set_tests_properties(cli_bench_cosim PROPERTIES PASS_REGULAR_EXPRESSION "process to process \\(DDS\\) +[0-9]+.*targets \\(issue 17\\): embedded >= 0.6 of the in-process lockstep: [^(]*\\([0-9.]+\\)"
                     FAIL_REGULAR_EXPRESSION "measurement failed" TIMEOUT 180 RUN_SERIAL TRUE)
# Disturbance (a) with the PSS2B embedded (simulate) and sampled in lockstep (run).
# Disturbance (a) with the salient-pole GENSAL (PSS/E quadratic saturation).
add_test(NAME cli_simulate_gensal_a COMMAND stabnet simulate ${PROJECT_SOURCE_DIR}/scenarios/gensal_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_gensal)
set_tests_properties(cli_simulate_gensal_a PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable" TIMEOUT 120)
add_test(NAME cli_simulate_pss2b_a COMMAND stabnet simulate ${PROJECT_SOURCE_DIR}/scenarios/pss2b_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_pss2b)
add_test(NAME cli_run_pss2b_a COMMAND stabnet run ${PROJECT_SOURCE_DIR}/scenarios/cosim_pss2b_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_pss2b)
set_tests_properties(cli_simulate_pss2b_a cli_run_pss2b_a PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable" TIMEOUT 120)
add_test(NAME cli_run_embedded COMMAND stabnet run ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run)
set_tests_properties(cli_run_embedded PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable" TIMEOUT 120)

# The neural PSS end to end from the command line, one process per service.
add_test(NAME ann_pipeline
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stabilizers/ann_pipeline_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(ann_pipeline PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# The orchestrator: metrics on known signals, experiments, a shortened study end to end.
# The command line's tests (tests/app/cli_test.cpp, Cli.*) run the stabnet
# executable; they are the cli_* entries here, not discovered one by one.
add_executable(stabnet_orchestrator_tests orchestrator/metrics_test.cpp orchestrator/imitation_choice_test.cpp orchestrator/run_attempts_test.cpp orchestrator/orchestrator_test.cpp orchestrator/report_test.cpp
               orchestrator/cpss_tuning_test.cpp
               orchestrator/comparison_test.cpp app/cli_test.cpp)
target_include_directories(stabnet_orchestrator_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_orchestrator_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           STABNET_EXE="$<TARGET_FILE:stabnet>")
target_link_libraries(stabnet_orchestrator_tests PRIVATE stabnet_orchestrator stabnet_analysis GTest::gtest_main stabnet_warnings)
add_dependencies(stabnet_orchestrator_tests stabnet)
gtest_discover_tests(stabnet_orchestrator_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-Cli.*" PROPERTIES TIMEOUT 300)
# `stabnet run` with no argument: the shipped experiment, end to end; then
# its metrics.json, traces and report.md are checked.
add_test(NAME cli_run_default_experiment COMMAND stabnet run --out ${CMAKE_CURRENT_BINARY_DIR}/cli_default_experiment
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_run_default_experiment PROPERTIES PASS_REGULAR_EXPRESSION "report +[^\n]*report.html" TIMEOUT 300
                     FIXTURES_SETUP default_experiment)
add_test(NAME cli_default_experiment_values COMMAND stabnet_orchestrator_tests --gtest_filter=Cli.DefaultExperiment*)
set_tests_properties(cli_default_experiment_values PROPERTIES FIXTURES_REQUIRED default_experiment
                     FAIL_REGULAR_EXPRESSION "Running 0 tests|\\[  SKIPPED \\]"
                     ENVIRONMENT STABNET_DEFAULT_EXPERIMENT_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_default_experiment)
add_test(NAME orchestrator_external_services
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/orchestrator/external_services_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(orchestrator_external_services PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# Another DDS implementation (Cyclone DDS) as a third-party stabilizer.
add_subdirectory(interop)
add_subdirectory(capi)

# The layers: no folder includes a folder that includes it back
# (scripts/include-graph.sh prints the graph; docs/ARCHITECTURE.md).
add_test(NAME include_graph_has_no_cycle COMMAND ${PROJECT_SOURCE_DIR}/scripts/include-graph.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(include_graph_has_no_cycle PROPERTIES PASS_REGULAR_EXPRESSION "no include cycle between folders")
