# sim/camera: the synthetic overhead camera (C API over OpenCV drawing), library drl_camera.
# Its program, drl-camera, is in host/camera.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(drl_camera STATIC src/camera.cpp)
target_include_directories(drl_camera PUBLIC include)
target_link_libraries(drl_camera PUBLIC drl_simcore opencv_core opencv_imgproc opencv_imgcodecs m)
target_include_directories(drl_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The main build's shared OpenCV header (the Python package's build, which takes only this part,
# has none).
if(COMMAND drl_use_opencv_pch)
  drl_use_opencv_pch(drl_camera)
endif()
