# File formats of interfaces.md sections 2-6, 8 and 9, and atomic output. Uses
# the value types of core (types.h, pose2.h) and, from its library, only
# fail_reason.cc (the pose CSV's reason words): a static library, so nothing
# else of the core is linked in.
find_package(yaml-cpp REQUIRED)
file(GLOB REFLO_IO_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_io STATIC ${REFLO_IO_SRCS})
target_link_libraries(reflo_io PUBLIC reflo_core Eigen3::Eigen PRIVATE yaml-cpp)
