# What every layer may use: parameter errors, reading a file, bounded ids.
add_library(stabnet_common INTERFACE)
target_include_directories(stabnet_common INTERFACE ${PROJECT_SOURCE_DIR})
