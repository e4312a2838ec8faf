# host/flash: the host side of the robot's serial protocol (drl_link) and drl-flash.
add_library(drl_link STATIC src/link.c)
target_include_directories(drl_link PUBLIC include)
target_link_libraries(drl_link PUBLIC drl_proto)

add_executable(drl-flash src/flash_main.c)
target_link_libraries(drl-flash PRIVATE drl_link drl_qeval)
