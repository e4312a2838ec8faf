# sim/dribbling: ball-dribbling with an omnidirectional robot (Box2D 2.4 through sim/world2d).
add_library(drl_dribbling STATIC dribbling.c)
target_include_directories(drl_dribbling PUBLIC include)
target_link_libraries(drl_dribbling PUBLIC drl_simcore m PRIVATE drl_world2d)
