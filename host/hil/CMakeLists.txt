# host/hil: the hardware-in-the-loop harness. drl-field (simulated field: Box2D world driven
# by the firmware's wheel commands, rendered by the synthetic camera) and drl-hil (the harness
# that runs field, tracker, link and firmware as processes in a private network namespace).
add_executable(drl-field field_main.c field_jpeg.cpp)
target_include_directories(drl-field PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(drl-field SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drl-field PRIVATE drl_cli drl_ballpush drl_link drl_camera drl_lcmtypes opencv_imgcodecs m)

# The harness is Python (process management, lcm-logger, matplotlib); it lands beside the
# programs it starts.
configure_file(drl_hil.py ${CMAKE_BINARY_DIR}/bin/drl-hil @ONLY)
