/* A robot and a ball on a top-down field, in Box2D 2.4, behind a C interface: the physics that
 * sim/ballpush and sim/dribbling share (the only C++ of either). Units at this interface are SI
 * (m, kg, s, rad, N).
 *
 * The robot is a kinematic body (a square or a disc) whose velocity is set before each physics
 * step, so the ball never slows or turns it; the ball is a dynamic disc held back by a
 * b2FrictionJoint to the static ground (rolling resistance against translation, a torque against
 * spin). Inside Box2D lengths are centimetres: its slop and skin are sized for metre-scale
 * bodies, and a 75 mm robot at 1 unit = 1 m would collide as a 95 mm one. The world is rebuilt
 * at every placement, so no contact cache or proxy numbering carries over: an episode is a
 * function of its start and its random stream only. */
#ifndef SIM_WORLD2D_H
#define SIM_WORLD2D_H

#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int robot_disc;               /* 0: a square of side robot_size; 1: a disc of radius robot_size */
    double robot_size;            /* m */
    double robot_friction;        /* Coulomb coefficient robot face - ball (Box2D mixes sqrt(a*b)) */
    double robot_restitution;     /* (Box2D takes the max of the two) */
    double ball_radius;           /* m */
    double ball_mass;             /* kg as Box2D sees it (a rolling ball's translational mass) */
    double ball_friction;
    double ball_restitution;
    double restitution_threshold; /* m/s: slower impacts do not bounce */
    double ground_force;          /* N: the friction joint's force against the ball's motion */
    double spin_force;            /* N: its torque against spin is spin_force * ball_radius */
    int velocity_iterations;      /* Box2D solver iterations */
    int position_iterations;
} w2d_def_t;

typedef struct w2d w2d_t;

/* Allocates a world for def (copied) with both bodies at rest at the given poses. Returns NULL
 * when out of memory. */
w2d_t *w2d_create(const w2d_def_t *def, const field_pose_t *robot, const field_point_t *ball);
void w2d_destroy(w2d_t *w);

/* Rebuilds the world from scratch with both bodies at rest at the given poses. Returns 0, or -1
 * when out of memory (the old world is then kept). */
int w2d_place(w2d_t *w, const field_pose_t *robot, const field_point_t *ball);

/* One physics step of dt seconds with the robot driven at speed v (m/s) along its current
 * heading and angular speed omega (rad/s): a differential-drive robot. */
void w2d_step_heading(w2d_t *w, double v, double omega, double dt);

/* One physics step of dt seconds with the robot at field-frame velocity (vx, vy) and omega: an
 * omnidirectional robot. */
void w2d_step_xy(w2d_t *w, double vx, double vy, double omega, double dt);

/* Current poses (either may be NULL); the heading in (-pi, pi]. */
void w2d_get(const w2d_t *w, field_pose_t *robot, field_point_t *ball);

#ifdef __cplusplus
}
#endif

#endif
