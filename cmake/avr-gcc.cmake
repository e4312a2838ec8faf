# CMake toolchain file for the robot's AVR firmware: avr-gcc, avr-libc and binutils-avr
# (Debian gcc-avr, avr-libc, binutils-avr). Used by firmware/CMakeLists.txt's AVR configure:
#
#   cmake -S firmware -B build/firmware-avr -DCMAKE_TOOLCHAIN_FILE=cmake/avr-gcc.cmake
#
# The top-level build does this itself (an ExternalProject); by hand it is only needed for the
# variants (a baked policy, the cycle profile).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR avr)

find_program(AVR_GCC avr-gcc)
find_program(AVR_OBJCOPY avr-objcopy)
find_program(AVR_SIZE avr-size)
foreach(tool AVR_GCC AVR_OBJCOPY AVR_SIZE)
  if(NOT ${tool})
    message(FATAL_ERROR "${tool}: not found; install the Debian packages gcc-avr, avr-libc and "
                        "binutils-avr (make deps)")
  endif()
endforeach()
set(CMAKE_C_COMPILER ${AVR_GCC})
set(CMAKE_ASM_COMPILER ${AVR_GCC})
# A bare-metal compiler links no test programs without an -mmcu: check it with a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_EXECUTABLE_SUFFIX_C .elf)
set(CMAKE_EXECUTABLE_SUFFIX_ASM .elf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
