# Host build of the whole project. The AVR firmware image has its own cross build
# (firmware/, `make firmware`); this tree builds the host side and the host build of the firmware.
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
if(DRL_SANITIZE)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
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

# Each part owns its CMakeLists.txt; parts that are not there yet are skipped.
foreach(part host/cli lcmtypes host/rl sim/mcar3d sim/ballpush sim/dribbling sim/camera host/train host/export
             host/robot host/link host/track firmware tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
