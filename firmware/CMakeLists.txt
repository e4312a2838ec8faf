# firmware/ built with the host compiler: the protocol library for host programs (drl_proto),
# the evaluator (drl_qeval), the application and store (drl_fw_app) on the host board, the robot
# emulator drl-robot-emu, and the simavr harness drl-avrsim. The AVR images come from
# mk/firmware.mk (`make firmware`), which compiles the same sources with avr-gcc.
add_library(drl_proto STATIC common/crc.c proto/proto.c proto/proto_msg.c)
target_include_directories(drl_proto PUBLIC include)

add_library(drl_qeval STATIC qeval/qeval.c qeval/gauss_table.c)
target_link_libraries(drl_qeval PUBLIC drl_proto)

add_library(drl_pty STATIC board/host/pty.c)
target_include_directories(drl_pty PUBLIC board/host)

add_library(drl_board_host STATIC board/host/hal_host.c)
target_include_directories(drl_board_host PUBLIC board/host)
target_link_libraries(drl_board_host PUBLIC drl_proto drl_pty)

add_library(drl_fw_app STATIC store/store.c app/app.c)
target_link_libraries(drl_fw_app PUBLIC drl_qeval drl_proto drl_board_host)

add_executable(drl-robot-emu board/host/emu_main.c)
target_link_libraries(drl-robot-emu PRIVATE drl_fw_app)

# The simavr harness: needs libsimavr and libelf (Debian simavr, libsimavr-dev, libelf-dev).
find_library(SIMAVR_LIB simavr)
find_path(SIMAVR_INCLUDE simavr/sim_avr.h)
find_library(ELF_LIB elf)
if(SIMAVR_LIB AND SIMAVR_INCLUDE AND ELF_LIB AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/avrsim/avrsim.c)
  add_executable(drl-avrsim avrsim/avrsim.c avrsim/elfcheck.c)
  target_include_directories(drl-avrsim PRIVATE ${SIMAVR_INCLUDE}/simavr)
  target_link_libraries(drl-avrsim PRIVATE ${SIMAVR_LIB} ${ELF_LIB} drl_proto drl_pty drl_cli
                        Threads::Threads)
  # cycle profile of an AVR program (tools/avr_profile.py, firmware/profile/)
  add_executable(drl-avrprof avrsim/avrprof.c avrsim/elfcheck.c)
  target_include_directories(drl-avrprof PRIVATE ${SIMAVR_INCLUDE}/simavr)
  target_link_libraries(drl-avrprof PRIVATE ${SIMAVR_LIB} ${ELF_LIB} drl_cli)
endif()

# The AVR images (ATmega64 and the simavr ATmega128 build) through mk/firmware.mk, so that the
# end-to-end test has the real image; `make firmware` builds the same thing.
find_program(AVR_GCC avr-gcc)
find_program(DRL_MAKE NAMES make gmake)
if(AVR_GCC AND DRL_MAKE)
  get_filename_component(DRL_TOP ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
  add_custom_target(drl_fw_avr ALL
    COMMAND ${DRL_MAKE} -s -C ${DRL_TOP} --no-print-directory firmware-avr
            BUILD=${CMAKE_BINARY_DIR}
    COMMENT "avr-gcc: firmware images in ${CMAKE_BINARY_DIR}/firmware" VERBATIM)
  set(DRL_FW_SIM_ELF ${CMAKE_BINARY_DIR}/firmware/atmega128-sim/drl-fw.elf CACHE INTERNAL "")
endif()

# host/flash is not in the top-level list of parts; it belongs to this part.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../host/flash/CMakeLists.txt)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../host/flash ${CMAKE_BINARY_DIR}/host/flash)
endif()
