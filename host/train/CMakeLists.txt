# drl-train and drl-eval: the training host programs (problems plug in through problem.h).
add_library(drl_train_core STATIC event_out.c train_log.c train_stats.c problems.c problem_mcar3d.c
  train_coord.c)
target_include_directories(drl_train_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drl_train_core PUBLIC drl_rl drl_mcar3d drl_lcmtypes)
if(TARGET drl_ballpush)
  target_sources(drl_train_core PRIVATE problem_ballpush.c)
  target_link_libraries(drl_train_core PUBLIC drl_ballpush)
  target_compile_definitions(drl_train_core PUBLIC DRL_HAVE_BALLPUSH)
endif()
add_executable(drl-train drl_train.c)
target_link_libraries(drl-train PRIVATE drl_train_core Threads::Threads)
add_executable(drl-eval drl_eval.c)
target_link_libraries(drl-eval PRIVATE drl_train_core)
