# host/cli: what every host program's command line shares (strict numbers, output folders,
# the progress line). No LCM, no learning.
add_library(drl_cli STATIC src/cli.c)
target_include_directories(drl_cli PUBLIC include)
target_link_libraries(drl_cli PUBLIC m)
