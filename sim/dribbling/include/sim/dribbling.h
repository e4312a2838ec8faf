/* Ball-dribbling with an omnidirectional robot (beyond the 2016 paper; the authors' later
 * problem, scaled to this project's 1.5 m x 1 m field): the robot drives a ball from the left of
 * the field past a line on the right, towards a target point beyond it, with three velocity
 * commands (vx forward, vy sideways, vtheta turning), one per DRL agent.
 *
 * Environment (all numbers in dribbling_preset_t; units SI):
 *   observation x = [rho (m), gamma (rad), phi (rad)]: rho the gap between robot and ball
 *     (centre distance minus both radii), gamma the ball's bearing in the robot frame, phi the
 *     angle from the robot-to-ball direction to the ball-to-target direction (both wrapped to
 *     (-pi, pi]); clipped to [0, 0.6] m, +-40 deg, +-40 deg for the features;
 *   command cmd = [vx (m/s), vy (m/s), vtheta (rad/s)] in the robot frame; each actual speed moves
 *     towards its command by at most dv_max per control step, and is multiplied by
 *     (1 + noise_rel * N(0, 1)) when noise is on;
 *   rewards (thresholds th = [0.25 m, 15 deg, 15 deg], V* = 0.09 m/s, vx the actual forward
 *     speed): vx agent (agent_reward[0]) vx/V* if rho, |gamma|, |phi| are all within th and
 *     vx >= V*, else -((1 - vx/V*) + sum over the exceeded thresholds of |x_i|/th_i); vy agent
 *     (agent_reward[1]) -1 if |phi| > 4.5 deg else 2 - |phi|/4.5 deg; vtheta agent
 *     (agent_reward[2]) -1 if |gamma| or |phi| > 4.5 deg else 3 - |gamma|/4.5 - |phi|/4.5 deg;
 *     agent_reward[3] the sum of the three (what a centralized learner is given);
 *   global reward: 50 (1 + max(vx, 0)/vx_max - fault) per step, with fault = 1 when any
 *     threshold is exceeded; on a failure the speed part of the whole episode is taken back, so
 *     an episode's global return / steps = 100 - fitness, fitness = (100 - % of max forward speed
 *     + % of steps with a fault) / 2 with the speed term 0 for a failed episode (lower better);
 *   end: success (goal = 1) when the ball centre passes success_x; failure when the episode
 *     reaches max_steps, the robot or ball leaves |y| <= half_width, the robot leaves
 *     [start_x, success_x] in x, the ball goes behind start_x, |gamma| > 90 deg or |phi| > 150 deg.
 * Physics (Box2D 2.4, sim/world2d): top-down, no gravity; the robot is a kinematic disc
 * moved at its actual speeds (it never slows for the ball), the ball a dynamic disc with ground
 * friction (deceleration ball_decel) and restitution against the robot. Start: robot at rest at
 * (start_x, 0) facing +x, ball at rest ball_start_gap in front of it. Memory is allocated at
 * create and at each reset (the world is rebuilt), never by a step. */
#ifndef SIM_DRIBBLING_H
#define SIM_DRIBBLING_H

#include "sim/env.h"
#include "sim/rng.h"
#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DRIBBLING_NSTATE 3
#define DRIBBLING_NCMD 3
#define DRIBBLING_NREWARDS 4

typedef struct {
    double start_x, success_x, target_x, target_y, half_width; /* m */
    double ball_start_gap;   /* m, centre distance robot-ball at the start */
    double robot_radius, ball_radius, ball_mass; /* m, m, kg */
    double ball_decel;       /* m/s^2, rolling deceleration of the free ball */
    double ball_restitution; /* against the robot */
    double control_period;   /* s */
    int substeps;            /* physics steps per control step */
    int max_steps;           /* control steps before the episode fails */
    double vx_max;           /* m/s, the fitness's "max forward speed" */
    double dv_max[3];        /* per control step: m/s, m/s, rad/s */
    int noise;
    double noise_rel;        /* relative actuator noise (sd) */
    double th_rho, th_angle; /* reward thresholds: m, rad */
    double v_star;           /* m/s */
    double fine_angle;       /* rad, the 4.5 deg of the vy and vtheta rewards */
    double fail_gamma, fail_phi; /* rad */
    double state_hi[3];      /* feature clip: rho in [0, hi], angles in [-hi, hi] */
} dribbling_preset_t;

dribbling_preset_t dribbling_default_preset(void);

typedef struct dribbling dribbling_t;

/* Returns RL_OK, RL_ERR_ARG or RL_ERR_NOMEM. */
int dribbling_create(const dribbling_preset_t *p, dribbling_t **out);
void dribbling_destroy(dribbling_t *d);
env_t dribbling_env(dribbling_t *d);
void dribbling_reset(dribbling_t *d, rl_rng_t *rng);
void dribbling_observe(const dribbling_t *d, double *x);
void dribbling_step(dribbling_t *d, const double *cmd, rl_rng_t *rng, env_step_t *out);

/* True poses (robot x, y, theta; ball x, y) and the robot's actual speeds (vx, vy, vtheta). */
void dribbling_get(const dribbling_t *d, field_pose_t *robot, field_point_t *ball, double *vel3);
/* The same without the velocities (the signature ballpush_get_poses has). */
void dribbling_get_poses(const dribbling_t *d, field_pose_t *robot, field_point_t *ball);

/* 1 if the current episode failed only by reaching max_steps (a time limit; the reward still
 * takes the speed part back, as for every failure). */
int dribbling_timed_out(const dribbling_t *d);

/* Places robot and ball at rest (rebuilds the world; the episode restarts). Returns 0 or -1. */
int dribbling_place(dribbling_t *d, const field_pose_t *robot, const field_point_t *ball);

#ifdef __cplusplus
}
#endif

#endif
