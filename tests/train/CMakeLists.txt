# drl-train's problems: what each scheme of each preset is configured with.
drl_add_unit_test(test_problems SOURCES test_problems.c LIBS drl_train_core)
# A killed or interrupted training resumed gives the uninterrupted training's records; a second
# writer on an experiment folder is refused.
add_executable(log_records log_records.c)
target_link_libraries(log_records PRIVATE drl_lcmtypes)
set_target_properties(log_records PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
drl_add_program_test(test_train_resume SCRIPT resume.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests
                          ${CMAKE_BINARY_DIR}/tests/train_resume
                     PROGRAMS drl-train log_records LABELS train TIMEOUT 120)
