// The owner of the precompiled OpenCV header (drl_opencv_pch in the top-level CMakeLists.txt):
// an empty translation unit; the header itself is CMake's cmake_pch.hxx.
