drl_add_unit_test(test_mcar3d SOURCES test_mcar3d.c LIBS drl_mcar3d)
target_compile_definitions(test_mcar3d PRIVATE _DEFAULT_SOURCE) # M_PI
