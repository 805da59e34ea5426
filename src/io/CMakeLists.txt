# File formats of interfaces.md sections 2-6, 8 and 9, and atomic output. Uses
# only the header-only value types of core (types.h, pose2.h, fail_reason.h), not its library.
find_package(yaml-cpp REQUIRED)
file(GLOB REFLO_IO_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_io STATIC ${REFLO_IO_SRCS})
target_link_libraries(reflo_io PUBLIC Eigen3::Eigen Threads::Threads PRIVATE yaml-cpp)
