# Tests of firmware/ (host build), host/export and host/flash. Names start with test_firmware_
# so `ctest -R firmware` selects them.
drl_add_unit_test(test_firmware_qeval SOURCES test_qeval.c LIBS drl_polexport drl_qeval m)
drl_add_unit_test(test_firmware_proto SOURCES test_proto.c LIBS drl_proto)
drl_add_unit_test(test_firmware_store SOURCES test_store.c LIBS drl_fw_app drl_polexport)
drl_add_unit_test(test_firmware_app SOURCES test_app.c LIBS drl_fw_app drl_polexport)

# End to end with the real AVR image in simavr (needs drl-avrsim and the image that
# firmware/CMakeLists.txt builds through mk/firmware.mk).
if(TARGET drl-avrsim AND TARGET drl_fw_avr)
  add_executable(e2e_avrsim e2e_avrsim.c)
  target_link_libraries(e2e_avrsim PRIVATE drl_robot drl_polexport drl_qeval)
  set_target_properties(e2e_avrsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(e2e_avrsim drl-avrsim drl-flash drl_fw_avr)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/tests/firmware_e2e)
  add_test(NAME test_firmware_e2e_avrsim
           COMMAND e2e_avrsim ${CMAKE_BINARY_DIR}/bin ${DRL_FW_SIM_ELF}
                   ${CMAKE_BINARY_DIR}/tests/firmware_e2e 200)
  set_tests_properties(test_firmware_e2e_avrsim PROPERTIES LABELS "integration;firmware"
                       TIMEOUT 120 RUN_SERIAL TRUE)
  # The same with a trained DRL-Lenient ball-pushing policy.
  if(TARGET drl-train)
    add_test(NAME test_firmware_e2e_avrsim_lenient
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e_coord.sh ${CMAKE_BINARY_DIR}/bin
                     ${CMAKE_BINARY_DIR}/tests ${DRL_FW_SIM_ELF}
                     ${CMAKE_BINARY_DIR}/tests/firmware_e2e_lenient)
    set_tests_properties(test_firmware_e2e_avrsim_lenient PROPERTIES
                         LABELS "integration;firmware" TIMEOUT 180 RUN_SERIAL TRUE)
  endif()
  # power cuts (SIGKILL of drl-avrsim --flash-image) at random points of uploads: 0 lost, 0 corrupt
  add_test(NAME test_firmware_powercut_avrsim
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/powercut_avrsim.sh ${CMAKE_BINARY_DIR}/bin
                   ${DRL_FW_SIM_ELF} ${CMAKE_BINARY_DIR}/tests/firmware_powercut 6 1)
  # a reply an earlier drl-flash left on the line does not break the next session (10 of 10)
  add_test(NAME test_firmware_stale_reply
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stale_reply.sh ${CMAKE_BINARY_DIR}/bin
                   ${DRL_FW_SIM_ELF} ${CMAKE_BINARY_DIR}/tests/firmware_stale_reply 10)
  set_tests_properties(test_firmware_powercut_avrsim test_firmware_stale_reply PROPERTIES
                       LABELS "integration;firmware" TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# libFuzzer target for the frame parser, built with clang whatever the main compiler is.
# A short bounded run is a test; `make fuzz` runs it longer.
find_program(DRL_CLANG clang)
if(DRL_CLANG AND NOT DRL_SANITIZE)
  get_filename_component(FW ${CMAKE_CURRENT_SOURCE_DIR}/../../firmware ABSOLUTE)
  set(FUZZ_BIN ${CMAKE_BINARY_DIR}/bin/fuzz_proto_parser)
  add_custom_command(OUTPUT ${FUZZ_BIN}
    COMMAND ${DRL_CLANG} -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined
            -D_POSIX_C_SOURCE=200809L -I${FW}/include
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_proto_parser.c ${FW}/proto/proto.c
            ${FW}/proto/proto_msg.c ${FW}/common/crc.c -o ${FUZZ_BIN}
    DEPENDS fuzz_proto_parser.c ${FW}/proto/proto.c ${FW}/proto/proto_msg.c ${FW}/common/crc.c
            ${FW}/include/fw/proto.h ${FW}/include/fw/proto_msg.h
    COMMENT "clang libFuzzer: fuzz_proto_parser")
  add_custom_target(fuzz_proto_parser ALL DEPENDS ${FUZZ_BIN})
  add_test(NAME test_firmware_fuzz_proto_short
           COMMAND ${FUZZ_BIN} -runs=2000000 -max_total_time=20 -max_len=1024 -seed=1
                   -print_final_stats=1)
  set_tests_properties(test_firmware_fuzz_proto_short PROPERTIES LABELS "fuzz;firmware" TIMEOUT 120)
endif()

# drl-export on the command line, and the baked-policy image (the flash-isp path) in simavr.
if(TARGET drl-avrsim)
  add_test(NAME test_firmware_export_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_cli.sh ${CMAKE_BINARY_DIR}/bin
                   ${CMAKE_CURRENT_SOURCE_DIR}/../.. ${CMAKE_BINARY_DIR}/tests/firmware_export)
  set_tests_properties(test_firmware_export_cli PROPERTIES LABELS "integration;firmware"
                       TIMEOUT 120)
endif()

# The robot emulator on its pseudo-terminal, driven by drl-flash and a bracket command.
add_test(NAME test_firmware_emu_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/emu_cli.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_BINARY_DIR}/tests/firmware_emu)
set_tests_properties(test_firmware_emu_cli PROPERTIES LABELS "integration;firmware" TIMEOUT 60)
