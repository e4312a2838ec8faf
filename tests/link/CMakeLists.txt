# drl-link logic over memq:// with a driven clock and pty pairs (unit), and the HIL loop smoke
# test in a private network namespace (integration).
if(TARGET drl_dlink)
  drl_add_unit_test(test_link SOURCES test_link.c LIBS drl_dlink drl_ballpush drl_polexport)
endif()
