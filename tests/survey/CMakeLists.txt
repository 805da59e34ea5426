# Tests of reflo survey: the front end alone (no Ceres, fast), the command end to end.
reflo_add_test(survey_front_end_test SOURCES front_end_test.cc LIBS reflo_survey_front)
if(TARGET reflo_survey AND TARGET reflo_sim AND TARGET reflo_io)
  reflo_add_test(survey_cli_test SOURCES cli_test.cc LIBS reflo_sim reflo_io)
endif()
if(TARGET reflo_survey)
  reflo_add_test(survey_warnings_test SOURCES warnings_test.cc LIBS reflo_survey)
endif()
