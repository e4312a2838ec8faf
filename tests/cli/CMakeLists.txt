drl_add_unit_test(test_cli SOURCES test_cli.c LIBS drl_cli)
drl_add_unit_test(test_io SOURCES test_io.c LIBS drl_cli)
