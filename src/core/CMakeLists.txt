# The core: scan -> pose. Eigen only; no I/O, no gflags/glog.
file(GLOB REFLO_CORE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(REFLO_CORE_SRCS)
  add_library(reflo_core STATIC ${REFLO_CORE_SRCS})
  target_link_libraries(reflo_core PUBLIC Eigen3::Eigen)
else()
  add_library(reflo_core INTERFACE)
  target_link_libraries(reflo_core INTERFACE Eigen3::Eigen)
endif()
