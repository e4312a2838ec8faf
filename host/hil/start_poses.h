/* The 7 start poses of the real-robot protocol (Leottau et al. 2016, Table 3 "real": 7 start
 * poses x 10 trials). The paper does not list them; these spread over the start region of the
 * preset (robot 0.2..0.6 m behind the ball, bearing within +-45 deg of -x seen from the ball,
 * heading within +-30 deg of the ball direction), so that rho, gamma and phi all take small
 * and large values of both signs. The ball is at the preset's start (0.55, 0). */
#ifndef HIL_START_POSES_H
#define HIL_START_POSES_H

#include <math.h>

#include "sim/ballpush_preset.h"
#include "sim/field.h"

#define HIL_NPOSES 7

typedef struct {
    double dist;        /* m, robot centre to ball centre */
    double bearing_deg; /* robot's direction seen from the ball, CCW from -x: > 0 puts the
                           robot on the y < 0 side (right of the ball-goal line) */
    double heading_deg; /* robot heading minus the direction robot -> ball */
} hil_start_t;

static const hil_start_t hil_start_poses[HIL_NPOSES] = {
    {0.40, 0.0, 0.0},    /* straight behind, facing the ball */
    {0.30, 30.0, 0.0},   /* right of the line (y < 0), facing the ball */
    {0.30, -30.0, 0.0},  /* left of the line (y > 0) */
    {0.55, 45.0, -20.0}, /* far right, looking right of the ball */
    {0.55, -45.0, 20.0}, /* far left, looking left of the ball */
    {0.20, 15.0, 30.0},  /* close, ball well to the right */
    {0.50, -15.0, -30.0} /* far, ball well to the left */
};

/* Robot pose and ball position of start pose i for preset p. */
static inline void hil_start_pose(const ballpush_preset_t *p, int i, field_pose_t *robot,
                                  field_point_t *ball)
{
    const double deg = 3.14159265358979323846 / 180.0;
    const hil_start_t *s = &hil_start_poses[i];
    ball->x = p->ball_start_x;
    ball->y = p->ball_start_y;
    double b = (180.0 + s->bearing_deg) * deg; /* from +x */
    robot->x = ball->x + s->dist * cos(b);
    robot->y = ball->y + s->dist * sin(b);
    robot->theta = atan2(ball->y - robot->y, ball->x - robot->x) + s->heading_deg * deg;
}

#endif
