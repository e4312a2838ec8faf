# firmware/: the one build description of the robot side, read twice.
#
# - As part of the host build (added by the top-level CMakeLists.txt): the host libraries
#   (drl_proto, drl_qeval, drl_fw_app on the POSIX board), drl-robot-emu, the simavr harness
#   drl-avrsim and the profiler drl-avrprof; and, as an ExternalProject, this same file again
#   with the avr-gcc toolchain (cmake/avr-gcc.cmake), which builds the AVR images into
#   <build>/firmware/atmega64/ and <build>/firmware/atmega128-sim/.
# - On its own with the toolchain file (the AVR configure):
#     cmake -S firmware -B DIR -DCMAKE_TOOLCHAIN_FILE=cmake/avr-gcc.cmake [-DDRL_FW_OUT=OUT]
#           [-DDRL_FW_BAKED_POLICY=policy.c] [-DDRL_FW_PROFILE_DATA=DIR] [-DDRL_FW_EXTRA_CFLAGS=..]
#   drl-fw (ATmega64: ELF, HEX, map, size.txt; the size check fails the build), drl-fw-sim (the
#   same sources for simavr's ATmega128), and the variants named by the options: drl-fw-baked
#   and drl-fw-sim-baked (a policy C file from drl-export --c-source in slot 0: make flash-isp,
#   tests/firmware/export_cli.sh), drl-fw-profile (drl-avr-profile).
cmake_minimum_required(VERSION 3.20)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(drl_firmware C ASM)
endif()
set(DRL_FW_AVR OFF)
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "avr")
  set(DRL_FW_AVR ON)
endif()

# The sources, once for every build. The evaluator's inner loops (qeval/mac.h) are assembly on
# the AVR (qeval/mac_avr.S) and C on the host (qeval/mac_host.c).
set(FW_PROTO_SRCS common/crc.c proto/proto.c proto/proto_msg.c)
if(DRL_FW_AVR)
  set(FW_MAC_SRC qeval/mac_avr.S)
else()
  set(FW_MAC_SRC qeval/mac_host.c)
endif()
set(FW_QEVAL_SRCS qeval/open.c qeval/core.c qeval/grid.c qeval/fast.c ${FW_MAC_SRC}
    qeval/gauss_table.c)
set(FW_APP_SRCS store/store.c app/app.c)

if(NOT DRL_FW_AVR)
  # ---- host build ----
  add_library(drl_proto STATIC ${FW_PROTO_SRCS})
  target_include_directories(drl_proto PUBLIC include)

  add_library(drl_qeval STATIC ${FW_QEVAL_SRCS})
  target_link_libraries(drl_qeval PUBLIC drl_proto)

  add_library(drl_pty STATIC board/host/pty.c)
  target_include_directories(drl_pty PUBLIC board/host)

  add_library(drl_board_host STATIC board/host/hal_host.c)
  target_include_directories(drl_board_host PUBLIC board/host)
  target_link_libraries(drl_board_host PUBLIC drl_proto drl_pty)

  add_library(drl_fw_app STATIC ${FW_APP_SRCS})
  target_link_libraries(drl_fw_app PUBLIC drl_qeval drl_proto drl_board_host)

  add_executable(drl-robot-emu board/host/emu_main.c)
  target_link_libraries(drl-robot-emu PRIVATE drl_fw_app drl_cli)

  # The simavr harness and the cycle profiler: libsimavr and libelf (Debian simavr,
  # libsimavr-dev, libelf-dev).
  find_library(SIMAVR_LIB simavr REQUIRED)
  find_path(SIMAVR_INCLUDE simavr/sim_avr.h REQUIRED)
  find_library(ELF_LIB elf REQUIRED)
  add_executable(drl-avrsim avrsim/avrsim.c avrsim/elfcheck.c)
  target_include_directories(drl-avrsim PRIVATE ${SIMAVR_INCLUDE}/simavr)
  target_link_libraries(drl-avrsim PRIVATE ${SIMAVR_LIB} ${ELF_LIB} drl_proto drl_pty drl_cli
                        Threads::Threads)
  add_executable(drl-avrprof avrsim/avrprof.c avrsim/elfcheck.c)
  target_include_directories(drl-avrprof PRIVATE ${SIMAVR_INCLUDE}/simavr)
  target_link_libraries(drl-avrprof PRIVATE ${SIMAVR_LIB} ${ELF_LIB} drl_cli)

  # The AVR images: this file again, configured with the avr-gcc toolchain.
  include(ExternalProject)
  set(DRL_FW_OUT ${CMAKE_BINARY_DIR}/firmware)
  set(DRL_FW_SIM_ELF ${DRL_FW_OUT}/atmega128-sim/drl-fw.elf CACHE INTERNAL
      "the simavr firmware image")
  ExternalProject_Add(drl_fw_avr
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/firmware-avr
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-gcc.cmake
               -DDRL_FW_OUT=${DRL_FW_OUT}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${DRL_FW_OUT}/atmega64/drl-fw.elf ${DRL_FW_OUT}/atmega64/drl-fw.hex
                     ${DRL_FW_OUT}/atmega64/size.txt ${DRL_FW_SIM_ELF}
                     ${DRL_FW_OUT}/selftest/drl-fw.elf
    USES_TERMINAL_BUILD ON)
  return()
endif()

# ---- AVR build (cmake/avr-gcc.cmake) ----
set(DRL_FW_OUT ${CMAKE_BINARY_DIR} CACHE PATH "where the images go (one folder per image)")
set(DRL_FW_EXTRA_CFLAGS "" CACHE STRING "extra avr-gcc flags for every image (a ;-list)")
set(DRL_FW_BAKED_POLICY "" CACHE FILEPATH
    "a policy C file (drl-export --c-source) to bake into slot 0: adds drl-fw-baked, drl-fw-sim-baked")
set(DRL_FW_PROFILE_DATA "" CACHE PATH
    "a folder with profile_data.h (drl-avr-profile): adds drl-fw-profile")
find_path(SIMAVR_AVR_INCLUDE avr_mcu_section.h PATHS /usr/include/simavr/avr REQUIRED)

# The AVR flags, written once. -Os for the flash budget (and -mrelax at link: calls and jumps
# within reach become rcall/rjmp, 2 bytes and a cycle shorter each: 266 bytes); the
# evaluator's files raise themselves to -O2 (the decision path; firmware/qeval/internal.h).
set(FW_F_CPU 14745600UL)
set(FW_FLAGS -std=gnu11 -Os -DF_CPU=${FW_F_CPU} -Wall -Wextra -Werror -Wshadow
    -Wmissing-prototypes -Wno-unused-parameter -ffunction-sections -fdata-sections
    -fno-tree-loop-distribute-patterns ${DRL_FW_EXTRA_CFLAGS})
# Boot code (.bootloader, the SPM routine) in the last 1 KB of each chip; policy slot 0 at 0x4800.
set(FW_BOOT_atmega64 0xFC00)
set(FW_BOOT_atmega128 0x1FC00)
# Flash budget: the application must end below slot 0 (0x4800); RAM: .data + .bss must leave
# FW_STACK bytes of the 4 KB for the stack (the deepest path, a STATE frame, uses about 200).
set(FW_APP_MAX 18432)
set(FW_BOOT_MAX 1024)
set(FW_RAM 4096)
set(FW_STACK 512)
set(FW_HEX_FLAGS -O ihex -R .eeprom -R .fuse -R .lock -R .signature)

# drl_fw_image(TARGET MCU atmega64|atmega128 DIR folder SOURCES ... [SIM] [BAKED file.c]
#              [FLAGS ...] [HEX] [SIZE])
function(drl_fw_image name)
  cmake_parse_arguments(I "SIM;HEX;SIZE" "MCU;DIR;BAKED" "SOURCES;FLAGS" ${ARGN})
  set(out ${DRL_FW_OUT}/${I_DIR})
  add_executable(${name} ${I_SOURCES})
  set_target_properties(${name} PROPERTIES OUTPUT_NAME drl-fw RUNTIME_OUTPUT_DIRECTORY ${out})
  target_include_directories(${name} PRIVATE include)
  target_compile_options(${name} PRIVATE -mmcu=${I_MCU} ${FW_FLAGS} ${I_FLAGS})
  set(link -mmcu=${I_MCU} -mrelax -Wl,--gc-sections -Wl,--section-start=.bootloader=${FW_BOOT_${I_MCU}})
  if(I_SIM)
    # simavr has no ATmega64: the ATmega128 has the same peripherals at the same addresses for
    # what the firmware uses; the .mmcu section (simavr's metadata) is moved out of the way,
    # or simavr loads .data wrongly.
    target_include_directories(${name} BEFORE PRIVATE ${SIMAVR_AVR_INCLUDE})
    target_compile_definitions(${name} PRIVATE BOARD_SIMAVR)
    list(APPEND link -Wl,--section-start=.mmcu=0x910000)
  endif()
  if(I_BAKED)
    target_sources(${name} PRIVATE ${I_BAKED})
    list(APPEND link -Wl,--section-start=.polslot0=0x4800 -Wl,--undefined=fw_baked_slot0)
  endif()
  if(I_SIZE)
    list(APPEND link -Wl,-Map=${out}/drl-fw.map)
  endif()
  target_link_options(${name} PRIVATE ${link})
  set(products "")
  if(I_HEX)
    add_custom_command(OUTPUT ${out}/drl-fw.hex
      COMMAND ${AVR_OBJCOPY} ${FW_HEX_FLAGS} $<TARGET_FILE:${name}> ${out}/drl-fw.hex
      DEPENDS ${name} COMMENT "avr-objcopy: ${out}/drl-fw.hex" VERBATIM)
    list(APPEND products ${out}/drl-fw.hex)
  endif()
  if(I_SIZE)
    # The size check: fails the build (and writes no size.txt) when the image does not fit.
    add_custom_command(OUTPUT ${out}/size.txt
      COMMAND ${CMAKE_COMMAND} -DAVR_SIZE=${AVR_SIZE} -DELF=$<TARGET_FILE:${name}>
              -DOUT=${out}/size.txt -DAPP_MAX=${FW_APP_MAX} -DBOOT_MAX=${FW_BOOT_MAX}
              -DRAM=${FW_RAM} -DSTACK=${FW_STACK}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/../cmake/fw_size.cmake
      DEPENDS ${name} ${CMAKE_CURRENT_SOURCE_DIR}/../cmake/fw_size.cmake
      COMMENT "size check: ${out}/size.txt" VERBATIM)
    list(APPEND products ${out}/size.txt)
  endif()
  if(products)
    add_custom_target(${name}-post ALL DEPENDS ${products})
  endif()
endfunction()

set(FW_IMAGE_SRCS ${FW_PROTO_SRCS} ${FW_QEVAL_SRCS} ${FW_APP_SRCS}
    board/atmega64/hal_avr.c board/atmega64/main.c)
drl_fw_image(drl-fw MCU atmega64 DIR atmega64 SOURCES ${FW_IMAGE_SRCS} HEX SIZE)
drl_fw_image(drl-fw-sim MCU atmega128 DIR atmega128-sim SOURCES ${FW_IMAGE_SRCS} SIM)

if(DRL_FW_BAKED_POLICY)
  drl_fw_image(drl-fw-baked MCU atmega64 DIR atmega64-baked SOURCES ${FW_IMAGE_SRCS}
               BAKED ${DRL_FW_BAKED_POLICY} HEX)
  drl_fw_image(drl-fw-sim-baked MCU atmega128 DIR atmega128-sim-baked SOURCES ${FW_IMAGE_SRCS}
               BAKED ${DRL_FW_BAKED_POLICY} SIM)
endif()

# The evaluator's assembly against its C on the chip (tests/firmware/avr_selftest.sh).
drl_fw_image(drl-fw-selftest MCU atmega128 DIR selftest
             SOURCES profile/qeval_selftest.c ${FW_QEVAL_SRCS} common/crc.c)

if(DRL_FW_PROFILE_DATA)
  # One policy and its states baked into a program that only decides (profile/qeval_profile.c),
  # with line information for the profile.
  drl_fw_image(drl-fw-profile MCU atmega128 DIR profile
               SOURCES profile/qeval_profile.c ${FW_QEVAL_SRCS} common/crc.c FLAGS -g)
  target_include_directories(drl-fw-profile PRIVATE ${DRL_FW_PROFILE_DATA})
endif()
