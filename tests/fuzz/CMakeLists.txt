# libFuzzer harnesses past the frame parser: the robot's policy checks and the .pol reader
# (qeval_open), the policy store, and the .qtab reader with the export behind it. Each is built
# with clang (its own ASan, UBSan and float-cast-overflow) from the sources it exercises,
# whatever the main compiler is. A short bounded run of each is a test (label fuzz); `make fuzz`
# runs them longer with corpora seeded from real policies (tools/fuzz_run.sh).
set(FW ${PROJECT_SOURCE_DIR}/firmware)
set(FUZZ_QEVAL_SRCS ${FW}/qeval/open.c ${FW}/qeval/core.c ${FW}/qeval/grid.c ${FW}/qeval/fast.c
    ${FW}/qeval/mac_host.c ${FW}/qeval/gauss_table.c ${FW}/common/crc.c)
set(FUZZ_FLAGS -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined,float-cast-overflow
    -fno-sanitize-recover=all -D_POSIX_C_SOURCE=200809L -Wno-unknown-attributes -Wno-psabi)

# drl_add_fuzzer(NAME SOURCES file... INCLUDES dir... [LIBS -lx...])
function(drl_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;INCLUDES;LIBS" ${ARGN})
  set(bin ${CMAKE_BINARY_DIR}/bin/${name})
  set(incs "")
  foreach(d ${F_INCLUDES})
    list(APPEND incs -I${d})
  endforeach()
  add_custom_command(OUTPUT ${bin}
    COMMAND ${DRL_CLANG} ${FUZZ_FLAGS} ${incs} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.c
            ${F_SOURCES} ${F_LIBS} -o ${bin}
    DEPENDS ${name}.c fuzz_flags.h ${F_SOURCES}
    COMMENT "clang libFuzzer: ${name}")
  add_custom_target(${name} ALL DEPENDS ${bin})
  # A short deterministic run: no crash in 20 000 inputs.
  add_test(NAME test_${name}_short
           COMMAND ${bin} -runs=20000 -max_total_time=30 -max_len=4096 -seed=1
                   -print_final_stats=1)
  set_tests_properties(test_${name}_short PROPERTIES LABELS "fuzz;firmware" TIMEOUT 120)
endfunction()

drl_add_fuzzer(fuzz_qeval_open SOURCES ${FUZZ_QEVAL_SRCS}
               INCLUDES ${FW}/include ${FW}/qeval)
drl_add_fuzzer(fuzz_store SOURCES ${FUZZ_QEVAL_SRCS} ${FW}/store/store.c ${FW}/proto/proto.c
               ${FW}/proto/proto_msg.c ${FW}/board/host/hal_host.c ${FW}/board/host/pty.c
               INCLUDES ${FW}/include ${FW}/qeval ${FW}/board/host)
file(GLOB FUZZ_RL_SRCS ${PROJECT_SOURCE_DIR}/host/rl/src/*.c)
file(GLOB FUZZ_SIM_SRCS ${PROJECT_SOURCE_DIR}/sim/core/src/*.c)
drl_add_fuzzer(fuzz_qtab SOURCES ${FUZZ_QEVAL_SRCS} ${FUZZ_RL_SRCS} ${FUZZ_SIM_SRCS}
               ${PROJECT_SOURCE_DIR}/host/export/src/polx.c ${PROJECT_SOURCE_DIR}/host/cli/src/io.c
               INCLUDES ${FW}/include ${FW}/qeval ${PROJECT_SOURCE_DIR}/host/rl/include
               ${PROJECT_SOURCE_DIR}/sim/core/include ${PROJECT_SOURCE_DIR}/host/cli/include
               ${PROJECT_SOURCE_DIR}/host/export/include
               LIBS -lz -lm)
