# One test executable per *_test.cc file; the CLI tests also need the binary.
file(GLOB REFLO_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${REFLO_SIM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  reflo_add_test(sim_${name} SOURCES ${src} LIBS reflo_sim reflo_io)
  if(name STREQUAL "simulate_cli_test" OR name STREQUAL "bench_accuracy_cli_test")
    add_dependencies(sim_${name} reflo)
  endif()
endforeach()
