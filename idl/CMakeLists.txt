# Types generated from the IDL by fastddsgen at build time (never committed).
find_program(FASTDDSGEN fastddsgen REQUIRED)

# fastddsgen on IDL_FILE into OUT_DIR at build time; the generated sources
# (NAME.cxx, NAMEPubSubTypes.cxx) are returned in SOURCES_VAR. Also used by
# bench/ for its own types.
function(stabnet_generate_idl IDL_FILE OUT_DIR SOURCES_VAR)
  get_filename_component(name ${IDL_FILE} NAME_WE)
  file(RELATIVE_PATH shown ${PROJECT_SOURCE_DIR} ${IDL_FILE})
  set(sources ${OUT_DIR}/${name}.cxx ${OUT_DIR}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${sources} ${OUT_DIR}/${name}.h ${OUT_DIR}/${name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${OUT_DIR}
    COMMAND ${FASTDDSGEN} -replace -d ${OUT_DIR} ${IDL_FILE}
    DEPENDS ${IDL_FILE}
    COMMENT "fastddsgen: ${shown}"
    VERBATIM)
  set(${SOURCES_VAR} ${sources} PARENT_SCOPE)
endfunction()

set(IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated/idl)
stabnet_generate_idl(${CMAKE_CURRENT_SOURCE_DIR}/stabnet.idl ${IDL_OUT} IDL_SOURCES)
add_library(stabnet_idl STATIC ${IDL_SOURCES})
# Generated code: no -Werror; includes as "idl/stabnet.h".
target_include_directories(stabnet_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated ${IDL_OUT})
target_link_libraries(stabnet_idl PUBLIC fastrtps fastcdr)
set_target_properties(stabnet_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
