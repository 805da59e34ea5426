reflo_add_test(cli_test SOURCES cli_test.cc LIBS)
add_dependencies(cli_test reflo)
