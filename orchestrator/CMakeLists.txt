# The phases of the neural PSS (identification, controller training) run
# in-process without DDS; the orchestrator drives them.
add_library(stabnet_phases phases.cpp)
target_include_directories(stabnet_phases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_phases PUBLIC stabnet_lockstep stabnet_stabilizers PRIVATE stabnet_warnings)
