# sim/ballpush: the ball-pushing simulator (Box2D 2.4 through sim/world2d) and its features.

# Features, reward and preset in plain C without Box2D, for programs that get poses elsewhere
# (the robot link, from the camera tracker).
add_library(drl_ballpush_state STATIC ballpush_preset.c ballpush_state.c)
target_include_directories(drl_ballpush_state PUBLIC include)
target_link_libraries(drl_ballpush_state PUBLIC drl_simcore m)

add_library(drl_ballpush STATIC ballpush.c)
target_link_libraries(drl_ballpush PUBLIC drl_ballpush_state PRIVATE drl_world2d)

