# Ball-dribbling: the Box2D physics against formulas, the rewards and fitness by hand, and
# drl-train's determinism over --jobs with three agents.
if(TARGET drl_dribbling)
  drl_add_unit_test(test_dribbling SOURCES test_dribbling.c LIBS drl_dribbling)
  add_test(NAME test_dribbling_jobs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dribbling_jobs.sh ${CMAKE_BINARY_DIR}/bin
                   ${CMAKE_BINARY_DIR}/tests/dribbling_jobs)
  set_tests_properties(test_dribbling_jobs PROPERTIES LABELS "integration" TIMEOUT 120)
endif()
