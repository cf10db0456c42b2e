# The lockstep protocol without transport (no DDS): shared by the plant
# service and the in-process reference mode.
add_library(stabnet_lockstep lockstep.cpp)
target_include_directories(stabnet_lockstep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_lockstep PUBLIC stabnet_config PRIVATE stabnet_warnings)

# The DDS services.
add_library(stabnet_services
  dds/discovery_log.cpp
  dds/participant.cpp
  dds/security.cpp
  service_base.cpp
  liveliness.cpp
  plant_service.cpp
  stabilizer_service.cpp
  run_controller.cpp
  training_client.cpp
)
target_include_directories(stabnet_services PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(stabnet_services PRIVATE
  STABNET_DEFAULT_QOS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/dds/stabnet_qos.xml")
target_link_libraries(stabnet_services PUBLIC stabnet_lockstep stabnet_idl fastrtps PRIVATE stabnet_warnings)
