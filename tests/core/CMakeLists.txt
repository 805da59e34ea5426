# One test executable per *_test.cc file.
file(GLOB REFLO_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${REFLO_CORE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(libs reflo_core)
  # End-to-end core tests use the simulator and the config loader when they exist.
  foreach(extra reflo_sim reflo_config reflo_eval)
    if(TARGET ${extra})
      list(APPEND libs ${extra})
    endif()
  endforeach()
  reflo_add_test(core_${name} SOURCES ${src} LIBS ${libs})
endforeach()
