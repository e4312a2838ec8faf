# sim/mcar3d: the extended 3-D mountain car in plain C.
add_library(drl_mcar3d STATIC mcar3d.c)
target_include_directories(drl_mcar3d PUBLIC include)
target_link_libraries(drl_mcar3d PUBLIC drl_simcore m)
target_compile_definitions(drl_mcar3d PRIVATE _DEFAULT_SOURCE) # M_PI
