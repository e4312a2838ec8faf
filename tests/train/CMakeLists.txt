# drl-train's problems: what each scheme of each preset is configured with.
drl_add_unit_test(test_problems SOURCES test_problems.c LIBS drl_train_core)
