# host/rl: features, learners, action selection, schemes, policy files, experiment runner.
# No LCM, no simulator: everything problem-specific comes in through env_t.
find_library(Z_LIB z REQUIRED)
add_library(drl_rl STATIC
  src/rbf.c src/sarsa.c src/select.c src/scheme.c src/qtab.c
  src/experiment.c src/coord.c)
target_include_directories(drl_rl PUBLIC include)
target_link_libraries(drl_rl PUBLIC drl_simcore m ${Z_LIB} PRIVATE drl_cli)
# 8-float vectors passed between inline helpers: GCC warns about the AVX calling convention
# when AVX is off (sanitizer build); nothing crosses a library boundary this way.
target_compile_options(drl_rl PRIVATE -Wno-psabi)
add_executable(bench-sarsa bench/bench_sarsa.c)
target_link_libraries(bench-sarsa PRIVATE drl_rl drl_cli)
