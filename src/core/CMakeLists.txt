# The core: scan -> pose. Eigen only; no I/O, no gflags/glog.
file(GLOB REFLO_CORE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_core STATIC ${REFLO_CORE_SRCS})
target_link_libraries(reflo_core PUBLIC Eigen3::Eigen)
