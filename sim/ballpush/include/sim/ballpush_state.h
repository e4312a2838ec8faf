/* Ball-pushing state geometry and reward (Leottau et al. 2016, Fig. 2, Table 1, eq. 1), plain C
 * without Box2D, so that the simulator and the robot link (poses from the camera tracker) compute
 * the same features the same way.
 *
 * Conventions (field frame of sim/field.h; angles in rad, CCW positive):
 *   rho   = |ball - robot|, robot centre to ball centre (m).
 *   gamma = robot-ball angle: bearing of the ball seen from the robot, relative to the robot's
 *           heading (its egocentric x axis, forwards), wrapped to [-pi, pi].
 *           gamma > 0: the ball is to the robot's LEFT; 0: straight ahead.
 *   phi   = robot-ball-target complementary angle: the angle at the ball from the direction
 *           robot->ball to the direction ball->target, wrapped to [-pi, pi]; 0 when robot, ball
 *           and target are aligned (pushing straight ahead would score).
 *           phi > 0: the target lies to the LEFT of the robot->ball line (turning the push
 *           direction CCW would align it).
 * Degenerate case: when two points coincide their direction is taken as atan2(0, 0) = 0. */
#ifndef SIM_BALLPUSH_STATE_H
#define SIM_BALLPUSH_STATE_H

#include "sim/ballpush_preset.h"
#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double rho;   /* m */
    double gamma; /* rad */
    double phi;   /* rad */
} ballpush_state_t;

/* a wrapped to [-pi, pi] (IEEE remainder by 2 pi). */
double ballpush_wrap_angle(double a);

/* Raw (unclipped) [rho, gamma, phi] of a robot pose, a ball position and a target point (the
 * goal centre: preset target_x, target_y). Pure function, no allocation. */
ballpush_state_t ballpush_state_compute(const field_pose_t *robot, const field_point_t *ball,
                                        const field_point_t *target);

/* s with each feature clipped to the preset's feature range [state_lo[d], state_hi[d]]. */
ballpush_state_t ballpush_state_clip(ballpush_state_t s, const ballpush_preset_t *p);

/* The observation vector x[BALLPUSH_NSTATE] = [rho, gamma, phi, v_w], clipped to the feature
 * ranges, from raw features s and the commanded angular speed vw (rad/s). */
void ballpush_state_vector(ballpush_state_t s, double vw, const ballpush_preset_t *p, double *x);

/* Eq. (1), not at the goal: -(rho/rho_max + |gamma|/gamma_max + |phi|/phi_max) with the maxima
 * state_hi[0..2]; s is clipped first, so the value is in [-3, 0]. */
double ballpush_reward_step(ballpush_state_t s, const ballpush_preset_t *p);

/* Eq. (1) at the goal: reward_k * (reward_goal_offset - |goal_y - target_y| / goal_half_width),
 * goal_y the y where the ball crossed the goal line (P_bg relative to the goal centre).
 * In [1, 11] for a ball between the posts with the defaults. */
double ballpush_reward_goal(double goal_y, const ballpush_preset_t *p);

#ifdef __cplusplus
}
#endif

#endif
