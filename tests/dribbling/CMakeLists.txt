# Ball-dribbling: the Box2D physics against formulas, the rewards and fitness by hand, and
# drl-train's determinism over --jobs with three agents.
drl_add_unit_test(test_dribbling SOURCES test_dribbling.c LIBS drl_dribbling)
drl_add_program_test(test_dribbling_jobs SCRIPT dribbling_jobs.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests/dribbling_jobs
                     PROGRAMS drl-train LABELS dribbling TIMEOUT 120)
