# One test executable per *_test.cc file. Tests that need the simulator, the
# file formats, the localizer or the CAN output link them when they exist.
file(GLOB REFLO_LIVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${REFLO_LIVE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(libs reflo_live)
  foreach(extra reflo_sim reflo_io reflo_can reflo_config reflo_eval)
    if(TARGET ${extra})
      list(APPEND libs ${extra})
    endif()
  endforeach()
  reflo_add_test(live_${name} SOURCES ${src} LIBS ${libs})
endforeach()
