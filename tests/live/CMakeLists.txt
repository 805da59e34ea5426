# One test executable per *_test.cc file. Only the pipeline and end-to-end
# tests need the simulator and the file formats (and, through the binary,
# everything else); the protocol tests link reflo_live alone, so that they
# build quickly (also under the sanitizers).
file(GLOB REFLO_LIVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${REFLO_LIVE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(libs reflo_live)
  if(name STREQUAL "pipeline_test" OR name MATCHES "^run_" OR name STREQUAL "pipeline_can_input_test"
     OR name STREQUAL "recorder_test" OR name STREQUAL "loop_source_test")
    foreach(extra reflo_sim reflo_io)
      if(TARGET ${extra})
        list(APPEND libs ${extra})
      endif()
    endforeach()
  endif()
  if(name STREQUAL "pipeline_can_input_test" OR name STREQUAL "run_segments_test"
     OR name STREQUAL "pipeline_can_outage_test")
    list(APPEND libs reflo_can)  # CAN input frames through the pipeline
  endif()
  if(name MATCHES "^recorder_" OR name STREQUAL "sd_notifier_test")
    list(APPEND libs reflo_live_run)  # the recordings and the systemd adapter of `reflo run`
  endif()
  reflo_add_test(live_${name} SOURCES ${src} LIBS ${libs})
endforeach()
