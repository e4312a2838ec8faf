# host/flash: drl-flash, the upload / info / mode program (its client is host/robot).
add_executable(drl-flash src/flash_main.c)
target_link_libraries(drl-flash PRIVATE drl_robot drl_cli drl_qeval drl_polexport)
