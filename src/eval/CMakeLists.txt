# Error statistics (Eigen only, no I/O).
file(GLOB REFLO_EVAL_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(reflo_eval STATIC ${REFLO_EVAL_SRCS})
target_link_libraries(reflo_eval PUBLIC Eigen3::Eigen)
