add_executable(stabnet_plant_bench plant_bench.cpp)
target_include_directories(stabnet_plant_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_plant_bench PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_plant_bench PRIVATE stabnet_config benchmark::benchmark stabnet_warnings)
set_target_properties(stabnet_plant_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(stabnet_ann_bench ann_bench.cpp)
target_include_directories(stabnet_ann_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_ann_bench PRIVATE STABNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stabnet_ann_bench PRIVATE stabnet_phases benchmark::benchmark stabnet_warnings)
set_target_properties(stabnet_ann_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Plain per-step types beside today's (issue 17): their own IDL, generated
# here by fastddsgen like idl/stabnet.idl, never part of the contract.
set(STEP_TYPES_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
stabnet_generate_idl(${CMAKE_CURRENT_SOURCE_DIR}/step_types.idl ${STEP_TYPES_OUT} STEP_TYPES_SOURCES)
add_executable(stabnet_step_types_bench step_types_bench.cpp ${STEP_TYPES_SOURCES})
target_include_directories(stabnet_step_types_bench PRIVATE ${STEP_TYPES_OUT})
target_compile_definitions(stabnet_step_types_bench PRIVATE
  STABNET_QOS_FILE="${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml")
target_link_libraries(stabnet_step_types_bench PRIVATE fastrtps fastcdr Threads::Threads)
set_target_properties(stabnet_step_types_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# It runs every variant to the end in both modes (a short run: that it
# works, not how fast). Its own domain; the partition holds its pid.
add_test(NAME bench_step_types_runs COMMAND stabnet_step_types_bench --round-trips 300 --repetitions 1 --domain 214)
set_tests_properties(bench_step_types_runs PROPERTIES
  PASS_REGULAR_EXPRESSION "plain types, loans, data-sharing on +[1-9][0-9]* .* [1-9][0-9]* "
  FAIL_REGULAR_EXPRESSION "failed|stalled|did not match" TIMEOUT 120 RUN_SERIAL TRUE)
