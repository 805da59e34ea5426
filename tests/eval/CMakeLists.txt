# Unit tests of the statistics, and the `reflo evaluate` command run as a
# subprocess (so the reflo executable must be built first).
reflo_add_test(eval_evaluate_test SOURCES evaluate_test.cc LIBS reflo_eval)
reflo_add_test(eval_evaluate_cli_test SOURCES evaluate_cli_test.cc LIBS reflo_io)
add_dependencies(eval_evaluate_cli_test reflo)
