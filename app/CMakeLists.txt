add_executable(stabnet main.cpp trace_csv.cpp cosim_commands.cpp bench_cosim.cpp ann_commands.cpp)
target_include_directories(stabnet PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet PRIVATE stabnet_plant stabnet_analysis stabnet_services stabnet_phases CLI11::CLI11 nlohmann_json::nlohmann_json stabnet_warnings)
set_target_properties(stabnet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
