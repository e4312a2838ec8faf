# Tests of firmware/ (host build), host/export and host/flash. Names start with test_firmware_
# so `ctest -R firmware` selects them.
drl_add_unit_test(test_firmware_qeval SOURCES test_qeval.c LIBS drl_polexport drl_qeval m)
drl_add_unit_test(test_firmware_proto SOURCES test_proto.c LIBS drl_proto)
drl_add_unit_test(test_firmware_store SOURCES test_store.c LIBS drl_fw_app drl_polexport)
drl_add_unit_test(test_firmware_app SOURCES test_app.c LIBS drl_fw_app drl_polexport)
drl_add_unit_test(test_firmware_policy_check SOURCES test_policy_check.c
                  LIBS drl_robot drl_polexport)

# End to end with the real AVR image (drl_fw_avr, firmware/CMakeLists.txt) in simavr.
add_executable(e2e_avrsim e2e_avrsim.c)
target_link_libraries(e2e_avrsim PRIVATE drl_robot drl_polexport drl_qeval)
set_target_properties(e2e_avrsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(e2e_avrsim drl-avrsim drl-flash drl_fw_avr)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/tests/firmware_e2e)
add_test(NAME test_firmware_e2e_avrsim
         COMMAND e2e_avrsim ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                 ${CMAKE_BINARY_DIR}/tests/firmware_e2e 200)
math(EXPR timeout "120 * ${DRL_TIMEOUT_SCALE}")
set_tests_properties(test_firmware_e2e_avrsim PROPERTIES LABELS "integration;firmware"
                     TIMEOUT ${timeout} ENVIRONMENT "${DRL_TEST_ENV}")
# A flood of 15 000 stop commands at the AVR image in drl-avrsim, its output read by no one
# meanwhile: the robot answers within 1 s after it.
add_executable(flood_avrsim flood_avrsim.c)
target_link_libraries(flood_avrsim PRIVATE drl_cli)
set_target_properties(flood_avrsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(flood_avrsim drl-avrsim drl_fw_avr)
add_test(NAME test_firmware_flood_avrsim
         COMMAND flood_avrsim ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                 ${CMAKE_BINARY_DIR}/tests/firmware_flood 15000 ${DRL_TIMEOUT_SCALE})
math(EXPR timeout "90 * ${DRL_TIMEOUT_SCALE}")
set_tests_properties(test_firmware_flood_avrsim PROPERTIES LABELS "integration;firmware;robot"
                     TIMEOUT ${timeout} ENVIRONMENT "${DRL_TEST_ENV}")
# The same with a trained DRL-Lenient ball-pushing policy.
drl_add_program_test(test_firmware_e2e_avrsim_lenient SCRIPT e2e_coord.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests ${DRL_FW_SIM_ELF}
                          ${CMAKE_BINARY_DIR}/tests/firmware_e2e_lenient
                     PROGRAMS drl-train drl-export drl-avrsim drl-flash e2e_avrsim LABELS firmware
                     TIMEOUT 180)
# The same with a trained compact-support DRL policy (the AVR's compact grid pass).
drl_add_program_test(test_firmware_e2e_avrsim_compact SCRIPT e2e_compact.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests ${DRL_FW_SIM_ELF}
                          ${CMAKE_BINARY_DIR}/tests/firmware_e2e_compact
                     PROGRAMS drl-train drl-export drl-avrsim drl-flash e2e_avrsim LABELS firmware
                     TIMEOUT 180)

# The evaluator's assembly against its C on the chip itself (firmware/profile/qeval_selftest.c).
drl_add_program_test(test_firmware_avr_selftest SCRIPT avr_selftest.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/firmware/selftest/drl-fw.elf
                          ${CMAKE_BINARY_DIR}/tests/firmware_selftest
                     PROGRAMS drl-avrprof LABELS firmware TIMEOUT 120)

# Power cuts (SIGKILL of drl-avrsim --flash-image) at random points of uploads: 0 lost, 0 corrupt.
drl_add_program_test(test_firmware_powercut_avrsim SCRIPT powercut_avrsim.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                          ${CMAKE_BINARY_DIR}/tests/firmware_powercut 6 1
                     PROGRAMS drl-avrsim drl-flash LABELS firmware TIMEOUT 300)
set_tests_properties(test_firmware_powercut_avrsim PROPERTIES COST 22) # COST: see tests/track
# A reply an earlier drl-flash left on the line does not break the next session (10 of 10).
drl_add_program_test(test_firmware_stale_reply SCRIPT stale_reply.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                          ${CMAKE_BINARY_DIR}/tests/firmware_stale_reply 10
                     PROGRAMS drl-avrsim drl-flash LABELS firmware TIMEOUT 300)

# libFuzzer target for the frame parser, built with clang (its own ASan and UBSan) whatever the
# main compiler is, from the firmware's protocol sources. A short bounded run is a test;
# `make fuzz` runs it longer.
set(FW ${PROJECT_SOURCE_DIR}/firmware)
set(FUZZ_SRCS ${FW}/proto/proto.c ${FW}/proto/proto_msg.c ${FW}/common/crc.c)
set(FUZZ_BIN ${CMAKE_BINARY_DIR}/bin/fuzz_proto_parser)
add_custom_command(OUTPUT ${FUZZ_BIN}
  COMMAND ${DRL_CLANG} -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined,float-cast-overflow
          -D_POSIX_C_SOURCE=200809L -I${FW}/include -I${PROJECT_SOURCE_DIR}/tests/fuzz
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_proto_parser.c ${FUZZ_SRCS} -o ${FUZZ_BIN}
  DEPENDS fuzz_proto_parser.c ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_flags.h ${FUZZ_SRCS}
          ${FW}/include/fw/proto.h ${FW}/include/fw/proto_msg.h
  COMMENT "clang libFuzzer: fuzz_proto_parser")
add_custom_target(fuzz_proto_parser ALL DEPENDS ${FUZZ_BIN})
# The fuzz binary is the same in every tree (clang, its own sanitizers): the sanitizer tree
# builds it (for the Python tests of its command line) and leaves the run to the main one.
if(NOT DRL_SANITIZE)
  add_test(NAME test_firmware_fuzz_proto_short
           COMMAND ${FUZZ_BIN} -runs=2000000 -max_total_time=20 -max_len=1024 -seed=1
                   -print_final_stats=1)
  set_tests_properties(test_firmware_fuzz_proto_short PROPERTIES LABELS "fuzz;firmware" TIMEOUT 120
                       COST 21) # COST: see tests/track
endif()

# drl-export on the command line, and the baked-policy image (the flash-isp path) in simavr:
# the script configures firmware/ with the avr-gcc toolchain and DRL_FW_BAKED_POLICY.
drl_add_program_test(test_firmware_export_cli SCRIPT export_cli.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                          ${CMAKE_BINARY_DIR}/tests/firmware_export
                     PROGRAMS drl-polgen drl-train drl-export drl-avrsim drl-flash LABELS firmware)

# What drl-export and drl-eval refuse (bad weights, problem names, .pol inputs, outputs that are
# inputs, --states lines); qtab_patch makes the bad .qtab files.
add_executable(qtab_patch qtab_patch.c)
target_link_libraries(qtab_patch PRIVATE drl_rl)
set_target_properties(qtab_patch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
drl_add_program_test(test_firmware_export_refusals SCRIPT export_refusals.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests
                          ${CMAKE_BINARY_DIR}/tests/firmware_export_refusals
                     PROGRAMS drl-polgen drl-export drl-eval drl-train qtab_patch
                     LABELS firmware TIMEOUT 60)

# Environment variables checked like options (DRL_AVRSIM_LOG).
drl_add_program_test(test_firmware_env_checked SCRIPT env_checked.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                     PROGRAMS drl-avrsim LABELS firmware TIMEOUT 60)

# The robot emulator on its pseudo-terminal, driven by drl-flash and a bracket command.
drl_add_program_test(test_firmware_emu_cli SCRIPT emu_cli.sh
                     ARGS ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests/firmware_emu
                     PROGRAMS drl-robot-emu drl-flash LABELS firmware TIMEOUT 60)

# The image's size check (cmake/fw_size.cmake, run by the AVR build) on the built image: it
# passes the real budget and refuses one below the image (16 000 bytes).
find_program(DRL_AVR_SIZE avr-size REQUIRED)
set(FW_ELF ${CMAKE_BINARY_DIR}/firmware/atmega64/drl-fw.elf)
foreach(case fits:18432 refused:16000)
  string(REPLACE ":" ";" c ${case})
  list(GET c 0 what)
  list(GET c 1 appmax)
  add_test(NAME test_firmware_size_check_${what}
           COMMAND ${CMAKE_COMMAND} -DAVR_SIZE=${DRL_AVR_SIZE} -DELF=${FW_ELF}
                   -DOUT=${CMAKE_BINARY_DIR}/tests/size-${what}.txt -DAPP_MAX=${appmax}
                   -DBOOT_MAX=1024 -DRAM=4096 -DSTACK=512
                   -P ${PROJECT_SOURCE_DIR}/cmake/fw_size.cmake)
  set_tests_properties(test_firmware_size_check_${what} PROPERTIES LABELS "unit;firmware")
endforeach()
set_tests_properties(test_firmware_size_check_fits PROPERTIES
                     PASS_REGULAR_EXPRESSION "flash_app_bytes [0-9]+ of 18432")
set_tests_properties(test_firmware_size_check_refused PROPERTIES
                     PASS_REGULAR_EXPRESSION "FIRMWARE DOES NOT FIT")
