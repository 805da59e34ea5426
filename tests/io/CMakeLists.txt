# One test executable per *_test.cc file; test_util.h is shared.
file(GLOB REFLO_IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${REFLO_IO_TESTS})
  get_filename_component(name ${src} NAME_WE)
  reflo_add_test(io_${name} SOURCES ${src} LIBS reflo_io)
endforeach()
