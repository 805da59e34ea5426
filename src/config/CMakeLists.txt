# LocalizerOptions <-> YAML (yaml-cpp). No gflags/glog.
find_package(yaml-cpp REQUIRED)
add_library(reflo_config STATIC localizer_config.cc)
target_link_libraries(reflo_config PUBLIC reflo_core PRIVATE yaml-cpp)
