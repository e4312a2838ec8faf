# host/track: drl-track, the overhead-camera tracker. Library drl_track (algorithm, no LCM),
# drl_track_lcm (image messages, publishing), the program (a dispatcher over one file per mode)
# and drl-track-bench.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d videoio imgcodecs highgui)
find_package(JPEG REQUIRED) # libjpeg-turbo: JPEG frames decoded straight into the tracker's buffer

add_library(drl_track STATIC src/track_config.cpp src/track_geometry.cpp src/tracker.cpp src/pose_fit.cpp
            src/calibrate.cpp src/border.cpp src/colours.cpp src/tools.cpp src/jpeg.cpp)
target_include_directories(drl_track PUBLIC include)
target_include_directories(drl_track SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drl_track PUBLIC drl_simcore opencv_core opencv_imgproc opencv_calib3d JPEG::JPEG m)

add_library(drl_track_lcm STATIC src/track_lcm.cpp)
target_link_libraries(drl_track_lcm PUBLIC drl_track drl_lcmtypes)

add_executable(drl-track src/main.cpp src/cli_track.cpp src/click.cpp src/mode_track.cpp
               src/mode_calibrate.cpp src/mode_check.cpp src/mode_colours.cpp
               src/mode_intrinsics.cpp)
target_link_libraries(drl-track PRIVATE drl_track_lcm drl_cli opencv_videoio opencv_imgcodecs opencv_highgui)

add_library(drl_track_sim STATIC src/track_sim.cpp)
target_link_libraries(drl_track_sim PUBLIC drl_track drl_camera)
add_executable(drl-track-bench src/bench.cpp)
target_link_libraries(drl-track-bench PRIVATE drl_track_sim drl_cli)
drl_use_opencv_pch(drl_track drl_track_lcm drl-track drl_track_sim drl-track-bench)
