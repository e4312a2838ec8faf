/* Private to sim/dribbling: the Box2D world behind a C interface (SI units). */
#ifndef DRIBBLING_WORLD_H
#define DRIBBLING_WORLD_H

#include "sim/dribbling.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct db_world db_world_t;

db_world_t *db_world_create(const dribbling_preset_t *p, const field_pose_t *robot,
                            const field_point_t *ball);
void db_world_destroy(db_world_t *w);
/* Rebuilds the world with both bodies at rest; 0, or -1 (old world kept). */
int db_world_place(db_world_t *w, const field_pose_t *robot, const field_point_t *ball);
/* One physics step of dt with the robot moving at world-frame velocity (vx, vy), omega. */
void db_world_step(db_world_t *w, double vx, double vy, double omega, double dt);
void db_world_get(const db_world_t *w, field_pose_t *robot, field_point_t *ball);

#ifdef __cplusplus
}
#endif

#endif
