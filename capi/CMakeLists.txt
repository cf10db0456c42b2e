# The C API for outside simulators and controllers (include/stabnet/stabnet_client.h):
# a shared library with only the stabnet_* C symbols exported, C++ inside
# (stabnet's DDS participant, the types generated from idl/stabnet.idl, the
# QoS XML profiles). docs/INTEGRATION.md.
add_library(stabnet_client SHARED stabnet_client.cpp ${PROJECT_SOURCE_DIR}/services/dds/discovery_log.cpp
            ${PROJECT_SOURCE_DIR}/services/dds/participant.cpp
            ${PROJECT_SOURCE_DIR}/services/dds/security.cpp)
target_include_directories(stabnet_client
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${PROJECT_SOURCE_DIR})
# The QoS file: the caller's, else FASTRTPS_DEFAULT_PROFILES_FILE, else
# stabnet_qos.xml beside the library (copied there below), else the source tree's.
target_compile_definitions(stabnet_client PRIVATE STABNET_CLIENT_BUILD
  STABNET_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml")
target_link_libraries(stabnet_client PRIVATE stabnet_idl fastrtps fastcdr yaml-cpp stabnet_warnings)
set_target_properties(stabnet_client PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stabnet_client.map)
target_link_options(stabnet_client PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/stabnet_client.map -Wl,--no-undefined)
configure_file(${PROJECT_SOURCE_DIR}/services/dds/stabnet_qos.xml ${CMAKE_CURRENT_BINARY_DIR}/stabnet_qos.xml COPYONLY)
