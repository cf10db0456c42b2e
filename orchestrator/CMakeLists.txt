# The phases of the neural PSS (identification, controller training) run
# in-process without DDS; the orchestrator drives them.
add_library(stabnet_phases phases.cpp metrics.cpp report.cpp)
target_include_directories(stabnet_phases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_phases PUBLIC stabnet_lockstep stabnet_stabilizers stabnet_analysis PRIVATE stabnet_warnings yaml-cpp)
# The versions the report states.
target_compile_definitions(stabnet_phases PRIVATE
  STABNET_VERSION_INFO="stabnet ${PROJECT_VERSION}, SUNDIALS ${SUNDIALS_VERSION}, Fast DDS ${fastrtps_VERSION}, Eigen ${Eigen3_VERSION}, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

# The orchestrator: the phases, and the validation runs over DDS services.
add_library(stabnet_orchestrator orchestrator.cpp)
target_include_directories(stabnet_orchestrator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_orchestrator PUBLIC stabnet_phases stabnet_services PRIVATE stabnet_warnings)
