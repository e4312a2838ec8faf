# host/camera: drl-camera, the program that scripts scenes for the synthetic overhead camera
# (the renderer itself is the library drl_camera in sim/camera).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc videoio imgcodecs)
add_executable(drl-camera drl_camera.cpp)
target_include_directories(drl-camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drl-camera PRIVATE drl_camera drl_cli drl_lcmtypes opencv_videoio
                      opencv_imgcodecs)
drl_use_opencv_pch(drl-camera)
