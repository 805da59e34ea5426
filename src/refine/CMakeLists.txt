# Offline refinement: the only target that links Ceres (refinement-notes.md section 9).
find_package(Ceres 2.1 REQUIRED)

# Which sparse Cholesky `reflo refine` uses unless the config says otherwise
# (refinement-notes.md sections 8-9). Debian's libceres is built with
# SuiteSparse, so a reflo binary links CHOLMOD whichever it calls; CHOLMOD is
# 2.6x faster on the site scenario. Turn this off for a licence-clean build
# against a Ceres without SuiteSparse.
if("SuiteSparse" IN_LIST CERES_COMPILED_COMPONENTS)
  set(reflo_suitesparse_default ON)
else()
  set(reflo_suitesparse_default OFF)
endif()
option(REFLO_REFINE_SUITESPARSE "reflo refine factorises with SuiteSparse (CHOLMOD) by default"
       ${reflo_suitesparse_default})

# Option validation alone, without Ceres: reflo_config checks a `refine:`
# section with it, and the online programs link reflo_config.
add_library(reflo_refine_options STATIC refine_options.cc)
target_link_libraries(reflo_refine_options PUBLIC reflo_core)
if(REFLO_REFINE_SUITESPARSE)
  target_compile_definitions(reflo_refine_options PUBLIC REFLO_REFINE_DEFAULT_SUITESPARSE=1)
endif()

file(GLOB REFLO_REFINE_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM REFLO_REFINE_SRCS ${CMAKE_CURRENT_SOURCE_DIR}/refine_options.cc)
add_library(reflo_refine STATIC ${REFLO_REFINE_SRCS})
target_link_libraries(reflo_refine PUBLIC reflo_core reflo_refine_options Ceres::ceres Eigen3::Eigen)
foreach(dep reflo_io reflo_eval)
  if(TARGET ${dep})
    target_link_libraries(reflo_refine PUBLIC ${dep})
  endif()
endforeach()
