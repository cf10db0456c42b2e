# Types generated from the IDL by fastddsgen at build time (never committed).
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated/idl)
set(IDL_SOURCES ${IDL_OUT}/stabnet.cxx ${IDL_OUT}/stabnetPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${IDL_SOURCES} ${IDL_OUT}/stabnet.h ${IDL_OUT}/stabnetPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${IDL_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${IDL_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/stabnet.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stabnet.idl
  COMMENT "fastddsgen: idl/stabnet.idl"
  VERBATIM)
add_library(stabnet_idl STATIC ${IDL_SOURCES})
# Generated code: no -Werror; includes as "idl/stabnet.h".
target_include_directories(stabnet_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated ${IDL_OUT})
target_link_libraries(stabnet_idl PUBLIC fastrtps fastcdr)
set_target_properties(stabnet_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
