# sim/ballpush: the ball-pushing simulator (Box2D 2.4 behind a plain C API) and its features.
find_package(box2d 2.4 CONFIG REQUIRED)

# Features, reward and preset in plain C without Box2D, for programs that get poses elsewhere
# (the robot link, from the camera tracker).
add_library(drl_ballpush_state STATIC ballpush_preset.c ballpush_state.c)
target_include_directories(drl_ballpush_state PUBLIC ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(drl_ballpush_state PUBLIC drl_rl m)

add_library(drl_ballpush STATIC ballpush.c ballpush_world.cpp)
target_include_directories(drl_ballpush PUBLIC ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(drl_ballpush PUBLIC drl_ballpush_state drl_rl PRIVATE box2d::box2d)

# Speed figure for tools/bench.d/20-ballpush-sim.sh: simulated control steps per second.
add_executable(ballpush_bench ballpush_bench.c)
target_link_libraries(ballpush_bench PRIVATE drl_ballpush drl_cli)
