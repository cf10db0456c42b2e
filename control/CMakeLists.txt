add_library(stabnet_control INTERFACE)
target_include_directories(stabnet_control INTERFACE ${PROJECT_SOURCE_DIR})
