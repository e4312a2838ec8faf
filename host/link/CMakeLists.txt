# host/link: drl-link (tracker poses -> ball-pushing state -> robot serial line) and its library.
# (Library target drl_dlink: host/flash already owns the name drl_link.)
add_library(drl_dlink STATIC src/link.c src/serial.c src/policy.c)
target_include_directories(drl_dlink PUBLIC include)
target_link_libraries(drl_dlink PUBLIC drl_ballpush_state drl_rl drl_qeval drl_proto drl_lcmtypes m)

add_executable(drl-link src/link_main.c)
target_link_libraries(drl-link PRIVATE drl_dlink)

# Latency bench (tools/bench.d/50-link.sh): frame publication -> command bytes on the pty.
add_executable(drl-link-bench src/link_bench.c)
target_link_libraries(drl-link-bench PRIVATE drl_polexport drl_camera drl_lcmtypes drl_proto m)
