# drl-link logic over memq:// with a driven clock and pty pairs (unit), and the HIL loop smoke
# test in a private network namespace (integration).
drl_add_unit_test(test_link SOURCES test_link.c LIBS drl_link drl_ballpush drl_polexport drl_pty)

drl_add_program_test(test_link_hil_smoke SCRIPT test_hil_smoke.sh ARGS ${CMAKE_BINARY_DIR}/bin
                     PROGRAMS drl-field drl-link drl-robot-emu drl-track drl-polgen drl-export LABELS link TIMEOUT 120)
set_tests_properties(test_link_hil_smoke PROPERTIES SKIP_RETURN_CODE 77 COST 15) # COST: tests/track
# Options that do not apply in the chosen mode are refused.
drl_add_program_test(test_link_modes SCRIPT link_modes.sh ARGS ${CMAKE_BINARY_DIR}/bin
                     PROGRAMS drl-link LABELS link TIMEOUT 30)
# The robot answers within 1 s after a flood of bad tracks through drl-link (udpm in a private
# network namespace, the AVR image in drl-avrsim): the flood part of tools/bench.d/51-link-robot.sh.
if(TARGET drl_fw_avr)
  drl_add_program_test(test_link_flood_robot SCRIPT link_flood_robot.sh
                       ARGS ${CMAKE_BINARY_DIR} ${DRL_TIMEOUT_SCALE}
                       PROGRAMS drl-link drl-link-bench drl-avrsim drl-flash drl-polgen drl-export
                                drl_fw_avr
                       LABELS link robot TIMEOUT 90)
  set_tests_properties(test_link_flood_robot PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()
