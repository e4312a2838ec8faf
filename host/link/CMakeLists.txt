# host/link: drl-link (tracker poses -> ball-pushing state -> decisions, with the safety stops)
# and its library drl_link (the serial line and protocol are host/robot's drl_robot).
add_library(drl_link STATIC src/link.c src/policy.c)
target_include_directories(drl_link PUBLIC include)
target_link_libraries(drl_link PUBLIC drl_cli drl_robot drl_ballpush_state drl_rl drl_qeval drl_proto
                      drl_lcmtypes m)

add_executable(drl-link src/link_main.c)
target_link_libraries(drl-link PRIVATE drl_link drl_cli)

# Latency bench (tools/bench.d/50-link.sh): frame publication -> command bytes on the pty.
add_executable(drl-link-bench src/link_bench.c)
target_link_libraries(drl-link-bench PRIVATE drl_polexport drl_camera drl_lcmtypes drl_proto drl_pty
                      drl_cli m)
