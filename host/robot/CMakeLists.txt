# host/robot: the host side of the robot's serial line, one library for every program that talks
# to the robot (drl-flash, drl-link, the end-to-end tests): the port (termios, pty, reconnect,
# flush on open), the protocol client (request/reply, upload, info, mode), the host-side policy
# check and problem signature. Their command-line helpers are host/cli's.
add_library(drl_robot STATIC src/port.c src/client.c src/policy_check.c src/status.c)
target_include_directories(drl_robot PUBLIC include)
target_link_libraries(drl_robot PUBLIC drl_proto drl_qeval drl_cli)
