# sim/dribbling: ball-dribbling with an omnidirectional robot (Box2D 2.4 behind a C API).
find_package(box2d 2.4 CONFIG REQUIRED)
add_library(drl_dribbling STATIC dribbling.c dribbling_world.cpp)
target_include_directories(drl_dribbling PUBLIC include)
target_link_libraries(drl_dribbling PUBLIC drl_simcore m PRIVATE box2d::box2d)
