include(GoogleTest)
add_executable(stabnet_unit_tests
  control/blocks_test.cpp
  analysis/ringdown_test.cpp
  plant/plant_test.cpp
  plant/cvode_integrator_test.cpp
  plant/dense_lu_test.cpp
  config/scenario_test.cpp
  services/lockstep_test.cpp
  stabilizers/lead_lag_pss_test.cpp
  stabilizers/ann_network_test.cpp
  stabilizers/ann_pss_test.cpp
)
target_include_directories(stabnet_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_unit_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_unit_tests PRIVATE stabnet_config stabnet_plant stabnet_lockstep stabnet_stabilizers stabnet_phases stabnet_analysis GTest::gtest_main stabnet_warnings
                      SUNDIALS::cvode_shared SUNDIALS::sunmatrixdense_shared)  # dense_lu_test: SUNDIALS's own LU as the reference
gtest_discover_tests(stabnet_unit_tests DISCOVERY_TIMEOUT 60)

# The command line, end to end on the shipped scenarios.
add_test(NAME cli_simulate_fault_a COMMAND stabnet simulate ${PROJECT_SOURCE_DIR}/scenarios/kharrazi2015_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
set_tests_properties(cli_simulate_fault_a PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable")
add_test(NAME cli_modal_json COMMAND stabnet modal ${PROJECT_SOURCE_DIR}/scenarios/kundur_ex12_4.yaml --json)
set_tests_properties(cli_modal_json PROPERTIES PASS_REGULAR_EXPRESSION "\"damping_ratio\"")
add_test(NAME cli_bad_scenario_fails COMMAND stabnet simulate ${CMAKE_CURRENT_SOURCE_DIR}/plant/data/unknown_key.yaml)
set_tests_properties(cli_bad_scenario_fails PROPERTIES WILL_FAIL TRUE)

# Lockstep over Fast DDS on this host only (shared memory + 127.0.0.1).
add_executable(stabnet_dds_tests services/dds_test.cpp)
target_include_directories(stabnet_dds_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_dds_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_dds_tests PRIVATE stabnet_services yaml-cpp GTest::gtest_main stabnet_warnings)
gtest_discover_tests(stabnet_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

add_test(NAME multiprocess_lockstep
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/services/multiprocess_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml)
set_tests_properties(multiprocess_lockstep PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
# The throughput benchmark runs every measurement to the end (a short run:
# this checks that it works, not how fast; speed is docs/PERFORMANCE.md's).
add_test(NAME cli_bench_cosim COMMAND stabnet bench cosim --scenario ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml
         --t-end 2 --round-trips 200 --repetitions 2)
set_tests_properties(cli_bench_cosim PROPERTIES PASS_REGULAR_EXPRESSION "process to process \\(DDS\\) +[0-9]+.*targets: "
                     FAIL_REGULAR_EXPRESSION "measurement failed" TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME cli_run_embedded COMMAND stabnet run ${PROJECT_SOURCE_DIR}/scenarios/cosim_cpss_a.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run)
set_tests_properties(cli_run_embedded PROPERTIES PASS_REGULAR_EXPRESSION "outcome    stable" TIMEOUT 120)

# The neural PSS end to end from the command line, one process per service.
add_test(NAME ann_pipeline
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stabilizers/ann_pipeline_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(ann_pipeline PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# The orchestrator: metrics on known signals, experiments, a shortened study end to end.
add_executable(stabnet_orchestrator_tests orchestrator/metrics_test.cpp orchestrator/orchestrator_test.cpp)
target_include_directories(stabnet_orchestrator_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_orchestrator_tests PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_orchestrator_tests PRIVATE stabnet_orchestrator GTest::gtest_main stabnet_warnings)
gtest_discover_tests(stabnet_orchestrator_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# `stabnet run` with no argument: the shipped experiment, end to end.
add_test(NAME cli_run_default_experiment COMMAND stabnet run --out ${CMAKE_CURRENT_BINARY_DIR}/cli_default_experiment
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_run_default_experiment PROPERTIES PASS_REGULAR_EXPRESSION "report +[^\n]*report.html" TIMEOUT 300)
add_test(NAME orchestrator_external_services
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/orchestrator/external_services_test.sh $<TARGET_FILE:stabnet> ${PROJECT_SOURCE_DIR})
set_tests_properties(orchestrator_external_services PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# Another DDS implementation (Cyclone DDS) as a third-party stabilizer.
add_subdirectory(interop)

# The layers: no folder includes a folder that includes it back
# (scripts/include-graph.sh prints the graph; docs/ARCHITECTURE.md).
add_test(NAME include_graph_has_no_cycle COMMAND ${PROJECT_SOURCE_DIR}/scripts/include-graph.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(include_graph_has_no_cycle PROPERTIES PASS_REGULAR_EXPRESSION "no include cycle between folders")
