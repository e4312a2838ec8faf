# The whole project, host and robot. Every part is listed below and added from its own folder;
# every dependency is REQUIRED, so a missing one stops the configure with its name instead of
# leaving a program or a test out. The AVR images come from firmware/CMakeLists.txt configured a
# second time with the avr-gcc toolchain (cmake/avr-gcc.cmake), as an ExternalProject.
cmake_minimum_required(VERSION 3.20)
project(drl_robots C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(DRL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DRL_NATIVE "Tune the hot loops for this machine's CPU (-march=native)" ON)

add_compile_options(-Wall -Wextra -Werror -Wshadow -Wno-unused-parameter)
add_compile_options($<$<COMPILE_LANGUAGE:C>:-Wmissing-prototypes>)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(DRL_NATIVE AND NOT DRL_SANITIZE)
  add_compile_options(-march=native)
endif()
# float-cast-overflow (a float converted to an integer type that cannot hold it) is not in
# GCC's "undefined" group: it is named on its own.
set(DRL_SANITIZERS address,undefined,float-cast-overflow)
if(DRL_SANITIZE)
  add_compile_options(-O1 -fsanitize=${DRL_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DRL_SANITIZERS})
endif()

# The Python package (pyproject.toml, built by scikit-build-core) configures only what its
# extension module links (below). scikit-build-core puts the venv's site-packages on
# CMAKE_PREFIX_PATH, where PyPI's lcm wheel has a liblcm of its own: neither find_library nor
# pkg-config may look there, so the package links Debian's liblcm as drl-train does.
option(DRL_PYTHON_ONLY "Configure only the Python package's extension module and its libraries" OFF)
if(DRL_PYTHON_ONLY)
  set(CMAKE_PREFIX_PATH "")
  set(PKG_CONFIG_USE_CMAKE_PREFIX_PATH OFF)
endif()

enable_testing()
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# liblcm and lcm-gen from one source (Debian's liblcm-dev and liblcm-bin): lcm-gen is looked up
# only beside the library pkg-config reports, never on PATH (a pip-installed lcm-gen of another
# version may come first there).
pkg_check_modules(LCM REQUIRED lcm)
pkg_get_variable(LCM_PREFIX lcm prefix)
find_library(LCM_LIB lcm HINTS ${LCM_LIBRARY_DIRS} REQUIRED)
find_path(LCM_INCLUDE lcm/lcm.h HINTS ${LCM_INCLUDE_DIRS} REQUIRED)
find_program(LCM_GEN lcm-gen HINTS ${LCM_PREFIX}/bin NO_DEFAULT_PATH REQUIRED)
message(STATUS "LCM ${LCM_VERSION}: ${LCM_LIB}, ${LCM_GEN}")
# Python for the harness scripts the build installs (drl-hil): the venv `make deps` creates.
set(DRL_PYTHON "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "Python interpreter (with the packages of requirements.txt) for the build's Python programs")
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# The Python package: only what its extension module links, compiled position-independent.
if(DRL_PYTHON_ONLY)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_subdirectory(host/cli)
  add_subdirectory(lcmtypes)
  add_subdirectory(sim/core)
  add_subdirectory(sim/world2d)
  add_subdirectory(sim/mcar3d)
  add_subdirectory(sim/ballpush)
  add_subdirectory(sim/dribbling)
  add_subdirectory(host/rl)
  add_subdirectory(host/train)
  add_subdirectory(python)
  return()
endif()

# Tools the tests run (not linked): clang for libFuzzer, bash for the program-level tests.
find_program(DRL_CLANG clang REQUIRED)
find_program(DRL_BASH bash REQUIRED)

# OpenCV's headers are most of the compile time of each C++ file that includes them (about 3 s
# of a small file's 4): the C++ targets over OpenCV share one precompiled header of its core,
# imgproc and calib3d (drl_use_opencv_pch). Every target has the same flags, so one fits all.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
add_library(drl_opencv_pch OBJECT cmake/opencv_pch.cpp)
target_include_directories(drl_opencv_pch SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_precompile_headers(drl_opencv_pch PRIVATE <opencv2/core.hpp> <opencv2/imgproc.hpp>
                          <opencv2/calib3d.hpp>)
function(drl_use_opencv_pch)
  foreach(t ${ARGN})
    target_precompile_headers(${t} REUSE_FROM drl_opencv_pch)
  endforeach()
endfunction()

# Every part, each with its own CMakeLists.txt.
add_subdirectory(host/cli)      # command-line parsing shared by the programs
add_subdirectory(lcmtypes)      # LCM messages: generated C and Python
add_subdirectory(sim/core)      # env interface, rng, status codes, field frame: the bottom
add_subdirectory(sim/world2d)   # a robot and a ball on a Box2D field (ballpush, dribbling)
add_subdirectory(sim/mcar3d)    # 3-D mountain car
add_subdirectory(sim/ballpush)  # ball-pushing (Box2D)
add_subdirectory(sim/dribbling) # ball-dribbling with an omnidirectional robot (Box2D)
add_subdirectory(sim/camera)    # synthetic overhead camera (OpenCV), library drl_camera
add_subdirectory(host/rl)       # the learning library
add_subdirectory(host/train)    # drl-train, drl-eval
add_subdirectory(firmware)      # host libraries of the firmware, drl-robot-emu, drl-avrsim, AVR images
add_subdirectory(host/export)   # drl-export, drl-polgen
add_subdirectory(host/robot)    # the robot client: port and protocol
add_subdirectory(host/flash)    # drl-flash
add_subdirectory(host/link)     # drl-link
add_subdirectory(host/hil)      # drl-field, drl-hil
add_subdirectory(host/track)    # drl-track, drl-track-bench
add_subdirectory(host/camera)   # drl-camera (scripted scenes of the synthetic camera)
add_subdirectory(tests)
