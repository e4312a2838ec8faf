# drl-train and drl-eval: the training host programs (problems plug in through problem.h).
add_library(drl_train_core STATIC event_out.c train_log.c train_stats.c problems.c run_pool.c problem_mcar3d.c
            problem_ballpush.c problem_dribbling.c train_coord.c train_features.c train_settings.c manifest.c train_resume.c)
target_include_directories(drl_train_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# cJSON (Debian libcjson-dev) writes and reads the experiment manifest (manifest.c).
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
target_link_libraries(drl_train_core PUBLIC drl_rl drl_mcar3d drl_ballpush drl_dribbling drl_lcmtypes
                      drl_cli PkgConfig::CJSON Threads::Threads)
# What the manifest records as the code and library versions (taken at configure time; a
# working tree with uncommitted changes says "-dirty").
execute_process(COMMAND git describe --always --dirty --abbrev=12
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE DRL_CODE_VERSION
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(box2d 2.4 CONFIG REQUIRED)
if(NOT DRL_CODE_VERSION)
  set(DRL_CODE_VERSION "unknown")
endif()
set_source_files_properties(manifest.c PROPERTIES COMPILE_DEFINITIONS
  "DRL_CODE_VERSION=\"${DRL_CODE_VERSION}\";DRL_LCM_VERSION=\"${LCM_VERSION}\";DRL_BOX2D_VERSION=\"${box2d_VERSION}\"")
add_executable(drl-train drl_train.c)
target_link_libraries(drl-train PRIVATE drl_train_core Threads::Threads)
add_executable(drl-eval drl_eval.c)
target_link_libraries(drl-eval PRIVATE drl_train_core)
# Speed figure for tools/bench.d/20-ballpush-sim.sh: simulated control steps per second.
add_executable(ballpush_bench bench/ballpush_bench.c)
target_link_libraries(ballpush_bench PRIVATE drl_train_core)
