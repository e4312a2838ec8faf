# sim/world2d: a kinematic robot and a ball on a top-down Box2D 2.4 field behind a C API, the
# physics sim/ballpush and sim/dribbling share.
find_package(box2d 2.4 CONFIG REQUIRED)
add_library(drl_world2d STATIC world2d.cpp)
target_include_directories(drl_world2d PUBLIC include)
target_link_libraries(drl_world2d PUBLIC drl_simcore PRIVATE box2d::box2d)
