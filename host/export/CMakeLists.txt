# host/export: quantisation of float policies (.qtab) into fixed-point policies (.pol) for the
# robot, the drl-export program, and drl-polgen (synthetic policies for tests and benchmarks).
add_library(drl_polexport STATIC src/polx.c src/polgen.c)
target_include_directories(drl_polexport PUBLIC include)
# drl_train_core: the problems' presets, so that polgen's shapes are drl-train's.
target_link_libraries(drl_polexport PUBLIC drl_rl drl_qeval drl_train_core drl_cli m)

add_executable(drl-export src/export_main.c)
target_link_libraries(drl-export PRIVATE drl_polexport drl_cli)
add_executable(drl-polgen src/polgen_main.c)
target_link_libraries(drl-polgen PRIVATE drl_polexport drl_cli)
