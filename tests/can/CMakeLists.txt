# C++ tests of the CAN module, and Python checks (python-can, canmatrix,
# can-utils) of the logs and the DBC.
reflo_add_test(can_test
  SOURCES quantize_test.cc sorla_frames_test.cc cycle_encoder_test.cc can_log_test.cc candump_test.cc
          socketcan_test.cc input_frames_test.cc can_output_test.cc
  LIBS reflo_can)
