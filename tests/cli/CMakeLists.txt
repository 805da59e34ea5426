reflo_add_test(cli_test SOURCES cli_test.cc LIBS)
add_dependencies(cli_test reflo)

# The brief: Ceres stays out of the online path. The vehicle's binary (reflo:
# localize, run, CAN) must carry no Ceres code and load no CHOLMOD; the same
# check on reflo-refine shows that the pattern would find it.
add_test(NAME cli_online_binary_has_no_ceres
  COMMAND sh -c "if nm -C '$<TARGET_FILE:reflo>' | grep -q 'ceres::'; then echo 'reflo contains Ceres code'; exit 1; fi; \
if ldd '$<TARGET_FILE:reflo>' | grep -qi cholmod; then echo 'reflo loads CHOLMOD'; exit 1; fi; \
if ! nm -C '$<TARGET_FILE:reflo-refine>' | grep -q 'ceres::Solve'; then echo 'no Ceres in reflo-refine: the check is blind'; exit 1; fi; \
echo 'reflo: no Ceres, no CHOLMOD; reflo-refine: Ceres'")

# The summary lines' per-reason counts: a unit test of the reflo command's own helper.
reflo_add_test(cli_reason_counts_test SOURCES reason_counts_test.cc ${CMAKE_SOURCE_DIR}/tools/reflo/reason_counts.cc
               LIBS reflo_core)
target_include_directories(cli_reason_counts_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/reflo)

# evaluate --truth with a plain stamp,x,y,theta file.
reflo_add_test(cli_evaluate_truth_test SOURCES evaluate_truth_test.cc LIBS)
add_dependencies(cli_evaluate_truth_test reflo)

# reflo soak: a short drive through its own acceptance checks (the 72-hour run is tools/soak.sh).
reflo_add_test(cli_soak_cli_test SOURCES soak_cli_test.cc LIBS)
add_dependencies(cli_soak_cli_test reflo)
