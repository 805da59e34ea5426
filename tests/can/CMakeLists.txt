# C++ tests of the CAN module, and Python checks (python-can, canmatrix,
# can-utils) of the logs and the DBC.
reflo_add_test(can_test
  SOURCES quantize_test.cc sorla_frames_test.cc cycle_encoder_test.cc can_log_test.cc candump_test.cc
          socketcan_test.cc input_frames_test.cc can_output_test.cc
  LIBS reflo_can)
# Its own executable: it replaces the global operator new to count allocations.
reflo_add_test(can_publish_alloc_test SOURCES publish_alloc_test.cc LIBS reflo_can)
# Applying the input frames in the live program (run's localize thread), and its allocation check.
reflo_add_test(can_input_applier_test SOURCES input_applier_test.cc LIBS reflo_can)
reflo_add_test(can_input_alloc_test SOURCES input_alloc_test.cc LIBS reflo_can)
reflo_add_test(can_cli_test SOURCES can_cli_test.cc LIBS)
add_dependencies(can_cli_test reflo)

add_executable(can_write_sample_logs write_sample_logs.cc)
target_link_libraries(can_write_sample_logs PRIVATE reflo_can)

set(REFLO_PYTHON /usr/bin/python3)
add_test(NAME can_python_dbc
  COMMAND ${REFLO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.py
          --dbc ${CMAKE_SOURCE_DIR}/calib/reflo.dbc
          --can_data ${REFLO_SHARED_DIR}/reference/data/CAN_data.txt
          --writer $<TARGET_FILE:can_write_sample_logs>
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/python_dbc)
set_tests_properties(can_python_dbc PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

# Needs `reflo simulate` and `reflo localize` (sim and core helpers).
add_test(NAME can_python_localize_log
  COMMAND ${REFLO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_localize_log.py
          --reflo $<TARGET_FILE:reflo>
          --dbc ${CMAKE_SOURCE_DIR}/calib/reflo.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/python_localize)
set_tests_properties(can_python_localize_log PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
