# The scan simulator and its scenarios: Eigen and the core value types; the
# scenario writer uses reflo_io's formats. No gflags/glog.
file(GLOB REFLO_SIM_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_sim STATIC ${REFLO_SIM_SRCS})
target_link_libraries(reflo_sim PUBLIC Eigen3::Eigen reflo_io)
