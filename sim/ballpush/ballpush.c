/* Ball-pushing environment: wheel model, noise, episode events and reward around the Box2D world
 * of sim/world2d. Contracts in sim/ballpush.h. */
#include "sim/ballpush.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>

#include "sim/world2d.h"
#include "sim/status.h"

#define BP_PI 3.14159265358979323846 /* strict C11 gives no M_PI */

struct ballpush {
    ballpush_preset_t p;
    w2d_t *world;
    field_pose_t robot;  /* true poses after the last physics step */
    field_point_t ball;
    double vw;           /* commanded angular speed, rad/s (the env's own state) */
    double wl, wr;       /* actual wheel ground speeds, m/s */
    int steps;
    int done, goal;
    int timed_out;       /* the episode ended at max_steps with no other event */
    double goal_y;       /* NAN unless this episode scored */
    double obs[BALLPUSH_NSTATE];
};

static double clip(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static field_point_t target_of(const ballpush_preset_t *p)
{
    return (field_point_t){p->target_x, p->target_y};
}

/* The learners see the camera's view: noise goes on the tracked poses, not on the features, so
 * it has the geometry of real tracking (a far ball's bearing is steadier than a near one's).
 * rng NULL: noise-free (set-up and set poses have no generator). */
static void make_observation(ballpush_t *bp, rl_rng_t *rng)
{
    field_pose_t r = bp->robot;
    field_point_t b = bp->ball;
    if (bp->p.noise && rng) {
        r.x += bp->p.obs_pos_sigma * rl_rng_normal(rng);
        r.y += bp->p.obs_pos_sigma * rl_rng_normal(rng);
        r.theta += bp->p.obs_theta_sigma * rl_rng_normal(rng);
        b.x += bp->p.obs_pos_sigma * rl_rng_normal(rng);
        b.y += bp->p.obs_pos_sigma * rl_rng_normal(rng);
    }
    field_point_t t = target_of(&bp->p);
    ballpush_state_vector(ballpush_state_compute(&r, &b, &t), bp->vw, &bp->p, bp->obs);
}

static int inside_field(const ballpush_preset_t *p, double x, double y)
{
    return fabs(x) < p->field_length / 2 && fabs(y) < p->field_width / 2;
}

/* Distance from point (x, y) to the robot's square body (0 inside). */
static double distance_to_body(const field_pose_t *r, double size, double x, double y)
{
    double c = cos(r->theta), s = sin(r->theta);
    double dx = x - r->x, dy = y - r->y;
    double lx = fabs(c * dx + s * dy) - size / 2, ly = fabs(-s * dx + c * dy) - size / 2;
    lx = lx > 0 ? lx : 0;
    ly = ly > 0 ? ly : 0;
    return hypot(lx, ly);
}

/* The Box2D world of the preset: the MiaBot's square body, the golf ball rolling (its mass
 * times the inertia factor) against mu * m * g. */
static w2d_def_t world_def(const ballpush_preset_t *p)
{
    double weight = p->ball_mass * p->gravity; /* N */
    return (w2d_def_t){.robot_disc = 0,
                       .robot_size = p->robot_size,
                       .robot_friction = p->robot_friction,
                       .robot_restitution = p->robot_restitution,
                       .ball_radius = p->ball_diameter / 2,
                       .ball_mass = p->ball_mass * p->ball_inertia_factor,
                       .ball_friction = p->ball_friction,
                       .ball_restitution = p->ball_restitution,
                       .restitution_threshold = p->restitution_threshold,
                       .ground_force = p->ball_rolling_mu * weight,
                       .spin_force = p->ball_spin_mu * weight,
                       .velocity_iterations = p->velocity_iterations,
                       .position_iterations = p->position_iterations};
}

/* Episode state for a freshly built world. */
static void clear_episode(ballpush_t *bp)
{
    w2d_get(bp->world, &bp->robot, &bp->ball);
    bp->vw = 0;
    bp->wl = bp->wr = 0;
    bp->steps = 0;
    bp->done = bp->goal = bp->timed_out = 0;
    bp->goal_y = NAN;
}

static int start_episode(ballpush_t *bp, const field_pose_t *robot, const field_point_t *ball)
{
    if (w2d_place(bp->world, robot, ball) != 0)
        return RL_ERR_NOMEM;
    clear_episode(bp);
    return RL_OK;
}

int ballpush_create(const ballpush_preset_t *p, ballpush_t **out)
{
    if (!out)
        return RL_ERR_ARG;
    *out = NULL;
    ballpush_preset_t def = ballpush_default_preset();
    if (!p)
        p = &def;
    if (ballpush_preset_check(p) != RL_OK)
        return RL_ERR_ARG;
    ballpush_t *bp = calloc(1, sizeof *bp);
    if (!bp)
        return RL_ERR_NOMEM;
    bp->p = *p;
    field_point_t ball = {p->ball_start_x, p->ball_start_y};
    field_pose_t robot = {p->ball_start_x - 0.4, p->ball_start_y, 0.0};
    w2d_def_t wd = world_def(p);
    bp->world = w2d_create(&wd, &robot, &ball);
    if (!bp->world) {
        free(bp);
        return RL_ERR_NOMEM;
    }
    clear_episode(bp);
    make_observation(bp, NULL); /* no rng: noise-free */
    *out = bp;
    return RL_OK;
}

void ballpush_destroy(ballpush_t *bp)
{
    if (!bp)
        return;
    w2d_destroy(bp->world);
    free(bp);
}

const ballpush_preset_t *ballpush_preset(const ballpush_t *bp) { return &bp->p; }

void ballpush_reset(ballpush_t *bp, rl_rng_t *rng)
{
    assert(rng != NULL);
    const ballpush_preset_t *p = &bp->p;
    field_point_t ball = {p->ball_start_x, p->ball_start_y};
    double dist = p->start_dist_min + (p->start_dist_max - p->start_dist_min) * rl_rng_uniform(rng);
    double bearing = p->start_bearing_max * (2 * rl_rng_uniform(rng) - 1);
    double heading_off = p->start_heading_max * (2 * rl_rng_uniform(rng) - 1);
    /* Bearing 0 puts the robot straight behind the ball, along -x from it (the goal is at +x);
     * ballpush_preset_check keeps the whole start region inside the field. */
    double ang = BP_PI + bearing;
    field_pose_t robot;
    robot.x = ball.x + dist * cos(ang);
    robot.y = ball.y + dist * sin(ang);
    robot.theta = ballpush_wrap_angle(atan2(ball.y - robot.y, ball.x - robot.x) + heading_off);
    if (start_episode(bp, &robot, &ball) != RL_OK)
        abort(); /* out of memory building a three-body world: nothing sensible to go on with */
    make_observation(bp, rng);
}

/* Classifies the ball's move from prev to the current position against the field's edges.
 * Returns 1 if the episode ends (goal set when scored), 0 otherwise. */
static int check_events(ballpush_t *bp, const field_point_t *prev)
{
    const ballpush_preset_t *p = &bp->p;
    double line = p->field_length / 2;
    if (prev->x < line && bp->ball.x >= line) {
        /* Linear interpolation inside one 10 ms sub-step: the ball moves at most ~1 cm in it. */
        double f = (line - prev->x) / (bp->ball.x - prev->x);
        double y = prev->y + f * (bp->ball.y - prev->y);
        if (fabs(y - p->target_y) < p->goal_half_width) {
            bp->goal = 1;
            bp->goal_y = y;
        }
        return 1;
    }
    if (!inside_field(p, bp->ball.x, bp->ball.y))
        return 1;
    if (!inside_field(p, bp->robot.x, bp->robot.y))
        return 1;
    return 0;
}

static void finish_step(ballpush_t *bp, int ended, rl_rng_t *rng, env_step_t *out)
{
    bp->steps++;
    if (!ended && bp->steps >= bp->p.max_steps)
        ended = bp->timed_out = 1;
    bp->done = ended;
    double r;
    if (bp->goal) {
        r = ballpush_reward_goal(bp->goal_y, &bp->p);
    } else {
        field_point_t t = target_of(&bp->p);
        r = ballpush_reward_step(ballpush_state_compute(&bp->robot, &bp->ball, &t), &bp->p);
    }
    out->reward = r;
    for (int i = 0; i < ENV_MAX_REWARDS; i++)
        out->agent_reward[i] = i < BALLPUSH_NREWARDS ? r : 0.0;
    out->terminal = ended;
    out->goal = bp->goal;
    make_observation(bp, rng);
}

void ballpush_step_wheels(ballpush_t *bp, double v_left, double v_right, rl_rng_t *rng,
                          env_step_t *out)
{
    assert(isfinite(v_left) && isfinite(v_right));
    const ballpush_preset_t *p = &bp->p;
    if (bp->done) {
        *out = (env_step_t){.terminal = 1, .goal = bp->goal};
        return;
    }
    if (p->noise) {
        /* One draw per wheel per control step: the motor controllers' steady error over the
         * period, not high-frequency jitter (which the robot's mass would filter out). */
        assert(rng != NULL);
        v_left += (p->act_wheel_sigma + p->act_wheel_rel_sigma * fabs(v_left)) * rl_rng_normal(rng);
        v_right +=
            (p->act_wheel_sigma + p->act_wheel_rel_sigma * fabs(v_right)) * rl_rng_normal(rng);
    }
    v_left = clip(v_left, -p->wheel_speed_max, p->wheel_speed_max);
    v_right = clip(v_right, -p->wheel_speed_max, p->wheel_speed_max);

    double dt = p->control_period / p->substeps;
    double dv = p->wheel_accel_max * dt;
    int ended = 0;
    for (int i = 0; i < p->substeps && !ended; i++) {
        /* The body moves at the sub-step's mean wheel speeds (the ramp is linear inside it), so
         * a run from rest covers v t - v^2 / (2 a) for any sub-step length, to within
         * a dt^2 / 8 when the ramp ends inside a sub-step. */
        double wl0 = bp->wl, wr0 = bp->wr;
        bp->wl += clip(v_left - bp->wl, -dv, dv);
        bp->wr += clip(v_right - bp->wr, -dv, dv);
        double ml = 0.5 * (wl0 + bp->wl), mr = 0.5 * (wr0 + bp->wr);
        double v = 0.5 * (ml + mr);
        double omega = (mr - ml) / p->wheelbase;
        field_point_t prev = bp->ball;
        w2d_step_heading(bp->world, v, omega, dt);
        w2d_get(bp->world, &bp->robot, &bp->ball);
        ended = check_events(bp, &prev);
    }
    finish_step(bp, ended, rng, out);
}

void ballpush_step(ballpush_t *bp, const double *cmd, rl_rng_t *rng, env_step_t *out)
{
    const ballpush_preset_t *p = &bp->p;
    assert(isfinite(cmd[BALLPUSH_CMD_VL]) && isfinite(cmd[BALLPUSH_CMD_AW]));
    if (bp->done) {
        *out = (env_step_t){.terminal = 1, .goal = bp->goal};
        return;
    }
    double vl = clip(cmd[BALLPUSH_CMD_VL], p->vl_min, p->vl_max);
    /* The paper's v_w(k) = v_w(k-1) + a_w: a_w is what is added per control step. */
    bp->vw = clip(bp->vw + cmd[BALLPUSH_CMD_AW], p->state_lo[BALLPUSH_VW], p->state_hi[BALLPUSH_VW]);
    double half = bp->vw * p->wheelbase / 2;
    ballpush_step_wheels(bp, vl - half, vl + half, rng, out);
}

void ballpush_observe(const ballpush_t *bp, double *x)
{
    for (int i = 0; i < BALLPUSH_NSTATE; i++)
        x[i] = bp->obs[i];
}

int ballpush_set_poses(ballpush_t *bp, const field_pose_t *robot, const field_point_t *ball)
{
    const ballpush_preset_t *p = &bp->p;
    if (!robot || !ball || !isfinite(robot->theta) || !inside_field(p, robot->x, robot->y) ||
        !inside_field(p, ball->x, ball->y) ||
        distance_to_body(robot, p->robot_size, ball->x, ball->y) < p->ball_diameter / 2)
        return RL_ERR_ARG;
    int st = start_episode(bp, robot, ball);
    if (st != RL_OK)
        return st;
    make_observation(bp, NULL);
    return RL_OK;
}

void ballpush_get_poses(const ballpush_t *bp, field_pose_t *robot, field_point_t *ball)
{
    if (robot)
        *robot = bp->robot;
    if (ball)
        *ball = bp->ball;
}

ballpush_state_t ballpush_true_state(const ballpush_t *bp)
{
    field_point_t t = target_of(&bp->p);
    return ballpush_state_compute(&bp->robot, &bp->ball, &t);
}

double ballpush_vw(const ballpush_t *bp) { return bp->vw; }

void ballpush_wheel_speeds(const ballpush_t *bp, double *v_left, double *v_right)
{
    if (v_left)
        *v_left = bp->wl;
    if (v_right)
        *v_right = bp->wr;
}

double ballpush_last_goal_y(const ballpush_t *bp) { return bp->goal_y; }

int ballpush_timed_out(const ballpush_t *bp) { return bp->timed_out; }

int ballpush_steps(const ballpush_t *bp) { return bp->steps; }

ENV_OPS_DEFINE(ballpush, ballpush_t);

env_t ballpush_env(ballpush_t *bp)
{
    return (env_t){.ops = &ballpush_env_ops,
                   .self = bp,
                   .nstate = BALLPUSH_NSTATE,
                   .ncmd = BALLPUSH_NCMD,
                   .nrewards = BALLPUSH_NREWARDS};
}
