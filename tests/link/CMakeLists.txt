# drl-link logic over memq:// with a driven clock and pty pairs (unit), and the HIL loop smoke
# test in a private network namespace (integration).
if(TARGET drl_link)
  drl_add_unit_test(test_link SOURCES test_link.c LIBS drl_link drl_ballpush drl_polexport drl_pty)
endif()

if(TARGET drl-field AND TARGET drl-link AND TARGET drl-robot-emu AND TARGET drl-track)
  add_test(NAME test_link_hil_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_hil_smoke.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(test_link_hil_smoke PROPERTIES LABELS "integration;link" TIMEOUT 120
                       SKIP_RETURN_CODE 77)
endif()
