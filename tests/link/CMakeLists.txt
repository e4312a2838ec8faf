# drl-link logic over memq:// with a driven clock and pty pairs (unit), and the HIL loop smoke
# test in a private network namespace (integration).
drl_add_unit_test(test_link SOURCES test_link.c LIBS drl_link drl_ballpush drl_polexport drl_pty)

drl_add_program_test(test_link_hil_smoke SCRIPT test_hil_smoke.sh ARGS ${CMAKE_BINARY_DIR}/bin
                     PROGRAMS drl-field drl-link drl-robot-emu drl-track drl-polgen drl-export LABELS link TIMEOUT 120)
set_tests_properties(test_link_hil_smoke PROPERTIES SKIP_RETURN_CODE 77)
# Options that do not apply in the chosen mode are refused.
drl_add_program_test(test_link_modes SCRIPT link_modes.sh ARGS ${CMAKE_BINARY_DIR}/bin
                     PROGRAMS drl-link LABELS link TIMEOUT 30)
