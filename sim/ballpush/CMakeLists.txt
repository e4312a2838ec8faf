# sim/ballpush: the ball-pushing simulator (Box2D 2.4 behind a plain C API) and its features.
find_package(box2d 2.4 CONFIG REQUIRED)

# Features, reward and preset in plain C without Box2D, for programs that get poses elsewhere
# (the robot link, from the camera tracker).
add_library(drl_ballpush_state STATIC ballpush_preset.c ballpush_state.c)
target_include_directories(drl_ballpush_state PUBLIC include)
target_link_libraries(drl_ballpush_state PUBLIC drl_simcore m)

add_library(drl_ballpush STATIC ballpush.c ballpush_world.cpp)
target_link_libraries(drl_ballpush PUBLIC drl_ballpush_state PRIVATE box2d::box2d)

