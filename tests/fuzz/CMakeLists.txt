# libFuzzer targets, one per input reflo reads (REFLO_FUZZ=ON, clang; the
# libraries are built with -fsanitize=fuzzer-no-link,address,undefined by the
# top CMakeLists.txt). `reflo_fuzzers` builds them all; CTest runs each for
# REFLO_FUZZ_SECONDS on a copy of its seeds (tests/fuzz/corpus/<name>/), so that
# what it finds stays in the build folder. tools/fuzz.sh does both.
set(REFLO_FUZZ_SECONDS 15 CACHE STRING "seconds each fuzz target runs under CTest")
add_custom_target(reflo_fuzzers)

# reflo_add_fuzzer(NAME SOURCE CORPUS LIBS... [DEFS ...])
function(reflo_add_fuzzer name source corpus)
  cmake_parse_arguments(ARG "" "" "LIBS;DEFS" ${ARGN})
  add_executable(fuzz_${name} ${source})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_compile_definitions(fuzz_${name} PRIVATE ${ARG_DEFS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(reflo_fuzzers fuzz_${name})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  add_test(NAME fuzz_${name}
           COMMAND sh -c "mkdir -p '${work}' && exec \"$0\" -max_total_time=${REFLO_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 '${work}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}'"
                   $<TARGET_FILE:fuzz_${name}>)
  set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
endfunction()

reflo_add_fuzzer(scan_log fuzz_scan_log.cc scan_log LIBS reflo_io
                 DEFS REFLO_FUZZ_FILE_NAME="scans.log" REFLO_FUZZ_SCAN_FORMAT=kAuto)
reflo_add_fuzzer(sorla_scan_log fuzz_scan_log.cc sorla_scan_log LIBS reflo_io
                 DEFS REFLO_FUZZ_FILE_NAME="scans.txt" REFLO_FUZZ_SCAN_FORMAT=kSorla)
reflo_add_fuzzer(scan_part fuzz_scan_log.cc scan_part LIBS reflo_io
                 DEFS REFLO_FUZZ_FILE_NAME="scans.part" REFLO_FUZZ_SCAN_FORMAT=kAuto)
reflo_add_fuzzer(map_yaml fuzz_map.cc map_yaml LIBS reflo_io DEFS REFLO_FUZZ_FILE_NAME="map.yaml")
reflo_add_fuzzer(map_txt fuzz_map.cc map_txt LIBS reflo_io DEFS REFLO_FUZZ_FILE_NAME="map.txt")
reflo_add_fuzzer(map_imk fuzz_map.cc map_imk LIBS reflo_io DEFS REFLO_FUZZ_FILE_NAME="map.imk")
reflo_add_fuzzer(mount fuzz_mount.cc mount LIBS reflo_io)
reflo_add_fuzzer(config fuzz_config.cc config LIBS reflo_config)
reflo_add_fuzzer(odometry_csv fuzz_odometry_csv.cc odometry_csv LIBS reflo_io DEFS REFLO_FUZZ_FILE_NAME="odom.csv")
reflo_add_fuzzer(pose_csv fuzz_pose_csv.cc pose_csv LIBS reflo_io DEFS REFLO_FUZZ_FILE_NAME="poses.csv")
reflo_add_fuzzer(candump fuzz_can_log.cc candump LIBS reflo_can DEFS REFLO_FUZZ_CAN_FORMAT=kCandump)
reflo_add_fuzzer(sorla_can_text fuzz_can_log.cc sorla_can_text LIBS reflo_can DEFS REFLO_FUZZ_CAN_FORMAT=kSorlaText)
reflo_add_fuzzer(can_input_frames fuzz_can_input_frames.cc can_input_frames LIBS reflo_can)
reflo_add_fuzzer(r2000_packet fuzz_r2000_packet.cc r2000_packet LIBS reflo_live)
reflo_add_fuzzer(stream_reassembler fuzz_stream_reassembler.cc stream_reassembler LIBS reflo_live)
reflo_add_fuzzer(http_reply fuzz_http_reply.cc http_reply LIBS reflo_live)
if(TARGET reflo_rosbag)
  reflo_add_fuzzer(bag fuzz_bag.cc bag LIBS reflo_rosbag reflo_rosbag_storage)
endif()
if(TARGET reflo_monitor)
  reflo_add_fuzzer(monitor_request fuzz_monitor_request.cc monitor_request LIBS reflo_monitor)
endif()
