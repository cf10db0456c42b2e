add_library(stabnet_analysis ringdown.cpp)
target_include_directories(stabnet_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabnet_analysis PUBLIC Eigen3::Eigen PRIVATE stabnet_warnings)
