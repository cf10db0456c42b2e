# Control blocks (lag, lead-lag, washout, limiter) and the lead-lag PSS
# chain's parameters: shared by the plant's models and the stabilizers.
add_library(stabnet_control INTERFACE)
target_include_directories(stabnet_control INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_control INTERFACE stabnet_common Eigen3::Eigen)  # discrete_state_space.h
