/* Ball-pushing simulator (Leottau et al. 2016, section 3.2): a MiaBot Pro pushes a golf ball
 * towards the goal on a 1.5 m x 1.0 m field, simulated top-down with Box2D 2.4 behind this plain
 * C API, offered to the learners as an env_t (sim/env.h).
 *
 * Environment (numbers in sim/ballpush_preset.h, frame in sim/field.h, features and signs in
 * sim/ballpush_state.h):
 *   observation x = [rho (m), gamma (rad), phi (rad), v_w (rad/s)], clipped to the feature
 *     ranges, computed from the tracked poses (with Gaussian camera noise when noise is on);
 *   command cmd = [v_l (m/s, clipped to [vl_min, vl_max]), a_w (rad/s added to v_w this step)];
 *     v_w(k) = clip(v_w(k-1) + a_w, +-10 deg/s); the wheels are asked for
 *     v_r,l = v_l +- v_w * wheelbase / 2 (plus actuation noise when on), clipped to
 *     +-wheel_speed_max, and reach it at most wheel_accel_max fast;
 *   reward eq. (1), common: agent_reward[0] = agent_reward[1] = reward; non-goal rewards are
 *     computed from the true (noise-free) state after the step;
 *   an episode ends when the ball centre crosses the goal line x = field_length/2: between the
 *     posts (|y| < goal_half_width) it is a goal (goal = 1, the crossing y is kept), outside
 *     it is out; when the ball centre or the robot centre leaves the field; or after max_steps
 *     control steps. Events are checked after every physics sub-step.
 *
 * Physics (sim/world2d): top-down, no gravity, control_period / substeps = 10 ms physics
 * steps. The robot is a kinematic 75 mm square whose velocity is set before every physics step
 * from its two wheel speeds (v = (v_r + v_l) / 2 along the heading, omega = (v_r - v_l) /
 * wheelbase): wheels that grip and speed-controlled motors, so the ball neither slows nor turns
 * it and it never slides sideways. Each wheel's speed moves towards its target by at most
 * wheel_accel_max * dt per physics step and the body moves at the step's mean wheel speeds. The
 * ball is a dynamic disc (rolling mass ball_inertia_factor * m) with ground friction from a
 * b2FrictionJoint (rolling resistance) and Coulomb friction and restitution against the robot's
 * flat faces. There are no walls or goal posts: leaving the field ends the episode.
 *
 * Start of an episode (env reset): ball at rest at (ball_start_x, ball_start_y), robot at rest
 * behind it at a uniform random distance, bearing and heading offset (preset start_*), v_w = 0.
 * The Box2D world is rebuilt from scratch at every reset and set_poses, so an episode depends only
 * on its start and on the rng stream, not on earlier episodes: the same seed gives the same
 * episode bit for bit (with the same build and libraries). Memory is allocated by ballpush_create and at episode starts (the Box2D
 * world), never by a step. An instance is not thread-safe; use one per thread. */
#ifndef SIM_BALLPUSH_H
#define SIM_BALLPUSH_H

#include "sim/env.h"
#include "sim/rng.h"
#include "sim/ballpush_preset.h"
#include "sim/ballpush_state.h"
#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ballpush ballpush_t;

/* Creates a simulator for preset p (copied; NULL: the default preset) in *out, with the default
 * start (robot 0.4 m straight behind the ball, facing it) already set up, noise-free.
 * Returns RL_OK, RL_ERR_ARG (p fails ballpush_preset_check, out NULL) or RL_ERR_NOMEM. */
int ballpush_create(const ballpush_preset_t *p, ballpush_t **out);

/* Frees everything; NULL is allowed. */
void ballpush_destroy(ballpush_t *bp);

/* The preset in force (the simulator's copy). */
const ballpush_preset_t *ballpush_preset(const ballpush_t *bp);

/* The env_t view: nstate 4, ncmd 2, nrewards 2, ops reset/observe/step as described above.
 * The returned struct points at bp; it is valid while bp lives. */
env_t ballpush_env(ballpush_t *bp);

/* Env operations, also callable directly. reset draws the start pose (always) and the
 * observation noise (when on) from rng. step applies cmd (BALLPUSH_NCMD values) for one control
 * period, drawing actuation and observation noise from rng when noise is on (rng may be NULL
 * when noise is off). Stepping an episode that has ended does nothing and returns terminal = 1,
 * reward 0, goal as it ended. observe writes BALLPUSH_NSTATE values. */
void ballpush_reset(ballpush_t *bp, rl_rng_t *rng);
void ballpush_step(ballpush_t *bp, const double *cmd, rl_rng_t *rng, env_step_t *out);
void ballpush_observe(const ballpush_t *bp, double *x);

/* One control period driven by wheel speed targets (m/s, left and right wheel ground speed) as
 * the real robot's [=l,r] command takes them, instead of [v_l, a_w]; v_w is not changed.
 * Noise, limits, events and reward as ballpush_step. */
void ballpush_step_wheels(ballpush_t *bp, double v_left, double v_right, rl_rng_t *rng,
                          env_step_t *out);

/* Starts a new episode from set poses: robot pose and ball position at rest, wheels stopped,
 * v_w = 0, step count 0, noise-free observation. For tests and for evaluation from set start
 * poses. Returns RL_OK, or RL_ERR_ARG (robot centre or ball centre outside the field, or the
 * ball overlapping the robot's body) leaving the simulator unchanged. */
int ballpush_set_poses(ballpush_t *bp, const field_pose_t *robot, const field_point_t *ball);

/* Current true poses (either pointer may be NULL). */
void ballpush_get_poses(const ballpush_t *bp, field_pose_t *robot, field_point_t *ball);

/* True (noise-free, unclipped) [rho, gamma, phi] of the current poses. */
ballpush_state_t ballpush_true_state(const ballpush_t *bp);

/* Current commanded angular speed v_w (rad/s) and actual wheel speeds (m/s; may be NULL). */
double ballpush_vw(const ballpush_t *bp);
void ballpush_wheel_speeds(const ballpush_t *bp, double *v_left, double *v_right);

/* The y (field frame, m) where the ball centre crossed the goal line, if the current episode
 * ended in a goal (P_bg = this - target_y); NAN otherwise. */
double ballpush_last_goal_y(const ballpush_t *bp);

/* 1 if the current episode ended only because it reached max_steps (no goal, no ball or robot
 * leaving the field, no line crossing): a time limit, not a terminal state of the task. */
int ballpush_timed_out(const ballpush_t *bp);

/* Control steps taken in the current episode. */
int ballpush_steps(const ballpush_t *bp);

#ifdef __cplusplus
}
#endif

#endif
