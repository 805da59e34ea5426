# SORLA CAN frames, the DBC's extension/input frames, and the sinks
# (SocketCAN, candump log, memory). No Ceres, no gflags; reflo_io only for
# AtomicFileWriter (the candump log is written atomically like every output).
file(GLOB REFLO_CAN_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_can STATIC ${REFLO_CAN_SRCS})
target_link_libraries(reflo_can PUBLIC reflo_core reflo_io Eigen3::Eigen)
