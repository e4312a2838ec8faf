# Every test: CMocka executables (one per module) and program-level tests (shell scripts driving
# the programs in bin/, the AVR image in simavr, the fuzzer). CTest runs them; make test runs the
# whole suite twice, in the Release tree and in the sanitizer tree (DRL_SANITIZE=ON: ASan, UBSan,
# float-cast-overflow), where the programs the scripts start are sanitized too. Labels: unit,
# integration, fuzz, and the part. Each part keeps its tests in tests/<part>/.

# Sanitizer settings for every test (and every program a test starts): a report is an error
# with a non-zero exit, leaks included.
set(DRL_TEST_ENV "")
set(DRL_TIMEOUT_SCALE 1)
if(DRL_SANITIZE)
  set(DRL_TIMEOUT_SCALE 3) # sanitized programs run 2-5 times slower
  set(DRL_TEST_ENV
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=86:strict_string_checks=1"
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=87"
      "LSAN_OPTIONS=exitcode=88"
      "DRL_TEST_SANITIZED=1") # a test may leave out cases that only repeat others' code at length
endif()

# drl_add_unit_test(NAME SOURCES file.c... LIBS lib... [LABELS more...])
function(drl_add_unit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} PkgConfig::CMOCKA)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  math(EXPR timeout "300 * ${DRL_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES LABELS "unit;${T_LABELS}" TIMEOUT ${timeout}
                       ENVIRONMENT "${DRL_TEST_ENV}")
endfunction()

# drl_add_program_test(NAME SCRIPT file.sh ARGS arg... PROGRAMS target... [LABELS more...]
#                      [TIMEOUT s])
# A bash script in this folder run with ARGS; PROGRAMS are the build's programs it starts (a
# missing one is a configure error, not a skipped test).
function(drl_add_program_test name)
  cmake_parse_arguments(T "" "SCRIPT;TIMEOUT" "ARGS;PROGRAMS;LABELS" ${ARGN})
  foreach(p ${T_PROGRAMS})
    if(NOT TARGET ${p})
      message(FATAL_ERROR "${name}: program ${p} is not built by this tree")
    endif()
  endforeach()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_test(NAME ${name} COMMAND ${DRL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/${T_SCRIPT} ${T_ARGS})
  math(EXPR timeout "${T_TIMEOUT} * ${DRL_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES LABELS "integration;${T_LABELS}" TIMEOUT ${timeout}
                       ENVIRONMENT "${DRL_TEST_ENV}")
endfunction()

add_subdirectory(cli)
add_subdirectory(rl)
add_subdirectory(mcar3d)
add_subdirectory(ballpush)
add_subdirectory(train)
add_subdirectory(dribbling)
add_subdirectory(firmware)
add_subdirectory(link)
add_subdirectory(track)
# The libFuzzer harnesses are clang builds with their own sanitizers, the same binaries in every
# tree: built and run in the main tree only (make fuzz uses that one too).
if(NOT DRL_SANITIZE)
  add_subdirectory(fuzz)
endif()
