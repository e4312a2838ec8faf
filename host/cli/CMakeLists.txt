# host/cli: what every host program's command line shares (strict numbers, output folders,
# the progress line) and its one file layer (io.h: whole-file reads, atomic writes, mkdir -p,
# checked closes, the monotonic clock). No LCM, no learning.
add_library(drl_cli STATIC src/cli.c src/io.c)
target_include_directories(drl_cli PUBLIC include)
target_link_libraries(drl_cli PUBLIC m)
