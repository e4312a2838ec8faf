/* The small robot-soccer field of the ball-pushing problem: one frame for the simulator, the
 * synthetic camera, the tracker and the robot link.
 *
 * Field frame: origin at the centre of the field, x along the long side towards the goal,
 * y to the left of x, z up; angles counter-clockwise from +x, in radians. Units: metres.
 * The goal is in the middle of the short side at x = +FIELD_LENGTH/2, its posts at
 * y = +-FIELD_GOAL_HALF_WIDTH. */
#ifndef SIM_FIELD_H
#define SIM_FIELD_H

#define FIELD_LENGTH 1.5           /* m, along x */
#define FIELD_WIDTH 1.0            /* m, along y */
#define FIELD_GOAL_HALF_WIDTH 0.075 /* m, centre to post (the paper's gpSize) */

/* A pose on the field: position (m) and heading (rad, CCW from +x). */
typedef struct {
    double x, y, theta;
} field_pose_t;

/* A point on the field (m). */
typedef struct {
    double x, y;
} field_point_t;

#endif
