# sim/core: what the simulators and the learners share, and nothing else: the environment
# interface (env.h), the seeded generator (rng.h), status codes (status.h) and the field frame
# (field.h). The bottom of the build: it depends on no other part of the project.
add_library(drl_simcore STATIC src/rng.c src/status.c)
target_include_directories(drl_simcore PUBLIC include)
target_link_libraries(drl_simcore PUBLIC m)
