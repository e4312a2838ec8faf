drl_add_unit_test(test_cli SOURCES test_cli.c LIBS drl_cli)
