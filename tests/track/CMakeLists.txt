# Synthetic camera and drl-track: unit tests (CMocka) and a program-level test.
if(NOT TARGET drl_track_sim)
  return()
endif()
drl_add_unit_test(test_camera SOURCES test_camera.c LIBS drl_camera LABELS track)
drl_add_unit_test(test_track SOURCES test_track.cpp LIBS drl_track_sim LABELS track)
target_compile_definitions(test_track PRIVATE DRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
drl_add_unit_test(test_track_lcm SOURCES test_track_lcm.cpp
                  LIBS drl_track_lcm drl_track_sim LABELS track)

add_test(NAME test_track_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_track_cli.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(test_track_cli PROPERTIES LABELS "integration;track" TIMEOUT 300)
drl_add_unit_test(test_track_camera SOURCES test_track_camera.cpp LIBS drl_track_sim LABELS track)
