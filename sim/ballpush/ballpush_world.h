/* Private to sim/ballpush: the Box2D world of the ball-pushing simulator behind a C interface,
 * so that C++ stays in ballpush_world.cpp. Units at this interface are SI (m, kg, s, rad). */
#ifndef BALLPUSH_WORLD_H
#define BALLPUSH_WORLD_H

#include "sim/ballpush_preset.h"
#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bp_world bp_world_t;

/* Allocates a world for preset p (read at creation and at every bp_world_place) with the
 * bodies at the given poses. Returns NULL when out of memory. */
bp_world_t *bp_world_create(const ballpush_preset_t *p, const field_pose_t *robot,
                            const field_point_t *ball);
void bp_world_destroy(bp_world_t *w);

/* Rebuilds the Box2D world from scratch with both bodies at rest at the given poses, so nothing
 * (contact caches, broad-phase proxy ids) carries over from before. Returns 0, or -1 when out
 * of memory (the old world is then kept). */
int bp_world_place(bp_world_t *w, const field_pose_t *robot, const field_point_t *ball);

/* One physics step of dt seconds with the robot body driven at linear speed v (m/s, along its
 * heading) and angular speed omega (rad/s) at the start of the step. */
void bp_world_step(bp_world_t *w, double v, double omega, double dt);

/* Current poses (either may be NULL). */
void bp_world_get(const bp_world_t *w, field_pose_t *robot, field_point_t *ball);

#ifdef __cplusplus
}
#endif

#endif
