# sim/camera: the synthetic overhead camera (C API over OpenCV drawing) and drl-camera.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc videoio imgcodecs)
add_library(drl_camera STATIC src/camera.cpp)
target_include_directories(drl_camera PUBLIC include)
target_link_libraries(drl_camera PUBLIC drl_simcore opencv_core opencv_imgproc opencv_imgcodecs m)
target_include_directories(drl_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(drl-camera src/drl_camera.cpp)
target_include_directories(drl-camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_include_directories(drl-camera PRIVATE ${PROJECT_SOURCE_DIR}/sim/include) # sim/cli_num.h
target_link_libraries(drl-camera PRIVATE drl_camera drl_lcmtypes opencv_videoio opencv_imgcodecs)
