# Synthetic camera and drl-track: unit tests (CMocka) and a program-level test.
drl_add_unit_test(test_camera SOURCES test_camera.c LIBS drl_camera LABELS track)
drl_add_unit_test(test_track SOURCES test_track.cpp LIBS drl_track_sim LABELS track)
target_compile_definitions(test_track PRIVATE DRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
drl_add_unit_test(test_track_lcm SOURCES test_track_lcm.cpp
                  LIBS drl_track_lcm drl_track_sim LABELS track)

drl_add_program_test(test_track_cli SCRIPT test_track_cli.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
                     PROGRAMS drl-track drl-camera drl-track-bench LABELS track TIMEOUT 300)
drl_add_program_test(test_track_video_still SCRIPT video_still.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
                          ${CMAKE_BINARY_DIR}/tests/track_video_still
                     PROGRAMS drl-track drl-camera LABELS track TIMEOUT 60)
drl_add_unit_test(test_track_camera SOURCES test_track_camera.cpp LIBS drl_track_sim LABELS track)

# drl-track --click on a virtual display, clicked with xdotool (Debian: xvfb, xdotool).
find_program(DRL_XVFB_RUN xvfb-run REQUIRED)
find_program(DRL_XDOTOOL xdotool REQUIRED)
drl_add_program_test(test_track_click SCRIPT click_xvfb.sh ARGS ${CMAKE_BINARY_DIR}/bin
                     PROGRAMS drl-track drl-camera LABELS track TIMEOUT 240)

# The style matrix: fields drawn unlike the project's, calibrated without --corners and tracked.
drl_add_unit_test(test_track_styles SOURCES test_track_styles.cpp LIBS drl_track_sim LABELS track)
drl_use_opencv_pch(test_track test_track_lcm test_track_camera test_track_styles)
# ctest -j starts the costliest tests first, but a fresh tree has no timings yet and would start
# these last, leaving one core idle while they finish: their measured seconds (Release) as COST.
set_tests_properties(test_track_cli PROPERTIES COST 70)
set_tests_properties(test_track_camera PROPERTIES COST 45)
set_tests_properties(test_track_styles test_track_click PROPERTIES COST 17)
set_tests_properties(test_track PROPERTIES COST 13)
