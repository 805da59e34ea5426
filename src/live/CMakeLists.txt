# Live path: R2000 driver, fake scanner, live pipeline. No Ceres.
# cpp-httplib is used header-only (no SSL/zlib defines), so only Threads is needed.
file(GLOB REFLO_LIVE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_live STATIC ${REFLO_LIVE_SRCS})
target_link_libraries(reflo_live PUBLIC reflo_core Threads::Threads)
