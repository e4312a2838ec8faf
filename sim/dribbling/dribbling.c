#include "sim/dribbling.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/world2d.h"
#include "sim/status.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

dribbling_preset_t dribbling_default_preset(void)
{
    dribbling_preset_t p;
    memset(&p, 0, sizeof p);
    /* The authors' 6 m course from x = 0 to 6 m with the target at 8 m, scaled by 0.2 to this
     * field: start -0.6 m, success line +0.6 m, target 1.0 m; |y| <= 0.5 m (the field). */
    p.start_x = -0.6;
    p.success_x = 0.6;
    p.target_x = 1.0;
    p.target_y = 0.0;
    p.half_width = 0.5;
    p.ball_start_gap = 0.2475;  /* the authors' ball start, 247.5 mm ahead */
    p.robot_radius = 0.05;
    p.ball_radius = 0.0325;     /* a 65 mm ball */
    p.ball_mass = 0.055;
    p.ball_decel = 0.15;        /* the authors' ball friction, 150 mm/s^2 */
    p.ball_restitution = 0.2;
    p.control_period = 0.2;     /* the authors' Ts */
    p.substeps = 10;
    p.max_steps = 1000;         /* 200 s (the authors' 1000 s over a 5x longer course) */
    p.vx_max = 0.1;
    p.dv_max[0] = 0.0333;       /* the authors' per-step limits: 33.3 mm/s, 13.3 mm/s, 20 deg/s */
    p.dv_max[1] = 0.0133;
    p.dv_max[2] = 20.0 * DEG;
    p.noise = 1;
    p.noise_rel = 0.05;
    p.th_rho = 0.25;
    p.th_angle = 15.0 * DEG;
    p.v_star = 0.09;
    p.fine_angle = 4.5 * DEG;
    p.fail_gamma = 90.0 * DEG;
    p.fail_phi = 150.0 * DEG;
    p.state_hi[0] = 0.6;
    p.state_hi[1] = 40.0 * DEG;
    p.state_hi[2] = 40.0 * DEG;
    return p;
}

struct dribbling {
    dribbling_preset_t p;
    w2d_t *w;
    double vel[3];       /* actual robot-frame speeds */
    int steps;
    int done, goal;
    int timed_out;       /* failed only by reaching max_steps */
    double speed_part;   /* sum over the episode of 50 max(vx, 0) / vx_max */
};

static int preset_ok(const dribbling_preset_t *p)
{
    return p->success_x > p->start_x && p->half_width > 0 && p->robot_radius > 0 &&
           p->ball_radius > 0 && p->ball_mass > 0 && p->ball_decel >= 0 &&
           p->control_period > 0 && p->substeps >= 1 && p->max_steps >= 1 && p->vx_max > 0 &&
           p->v_star > 0 && p->th_rho > 0 && p->th_angle > 0 && p->fine_angle > 0 &&
           p->ball_start_gap > p->robot_radius + p->ball_radius;
}

static void start_poses(const dribbling_preset_t *p, field_pose_t *r, field_point_t *b)
{
    r->x = p->start_x;
    r->y = 0.0;
    r->theta = 0.0;
    b->x = p->start_x + p->ball_start_gap;
    b->y = 0.0;
}

int dribbling_create(const dribbling_preset_t *p, dribbling_t **out)
{
    if (!out)
        return RL_ERR_ARG;
    *out = NULL;
    dribbling_preset_t dp = p ? *p : dribbling_default_preset();
    if (!preset_ok(&dp))
        return RL_ERR_ARG;
    dribbling_t *d = calloc(1, sizeof *d);
    if (!d)
        return RL_ERR_NOMEM;
    d->p = dp;
    field_pose_t r;
    field_point_t b;
    start_poses(&dp, &r, &b);
    w2d_def_t wd = {.robot_disc = 1,
                    .robot_size = dp.robot_radius,
                    .robot_restitution = dp.ball_restitution,
                    .ball_radius = dp.ball_radius,
                    .ball_mass = dp.ball_mass,
                    .ball_restitution = dp.ball_restitution,
                    .restitution_threshold = 0.005,
                    .ground_force = dp.ball_mass * dp.ball_decel,
                    .velocity_iterations = 8,
                    .position_iterations = 3}; /* frictionless contact, no spin torque */
    d->w = w2d_create(&wd, &r, &b);
    if (!d->w) {
        free(d);
        return RL_ERR_NOMEM;
    }
    *out = d;
    return RL_OK;
}

void dribbling_destroy(dribbling_t *d)
{
    if (!d)
        return;
    w2d_destroy(d->w);
    free(d);
}

int dribbling_place(dribbling_t *d, const field_pose_t *robot, const field_point_t *ball)
{
    if (w2d_place(d->w, robot, ball) != 0)
        return -1;
    memset(d->vel, 0, sizeof d->vel);
    d->steps = 0;
    d->done = d->goal = d->timed_out = 0;
    d->speed_part = 0.0;
    return 0;
}

void dribbling_reset(dribbling_t *d, rl_rng_t *rng)
{
    (void)rng; /* the start is fixed, as in the authors' problem */
    field_pose_t r;
    field_point_t b;
    start_poses(&d->p, &r, &b);
    dribbling_place(d, &r, &b);
}

static double wrap(double a) { return remainder(a, 2.0 * PI); }

/* rho, gamma, phi, unclipped. */
static void raw_state(const dribbling_t *d, double *s)
{
    field_pose_t r;
    field_point_t b;
    w2d_get(d->w, &r, &b);
    double dx = b.x - r.x, dy = b.y - r.y;
    double to_ball = atan2(dy, dx);
    s[0] = sqrt(dx * dx + dy * dy) - d->p.robot_radius - d->p.ball_radius;
    s[1] = wrap(to_ball - r.theta);
    s[2] = wrap(atan2(d->p.target_y - b.y, d->p.target_x - b.x) - to_ball);
}

static double clip(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

void dribbling_observe(const dribbling_t *d, double *x)
{
    double s[3];
    raw_state(d, s);
    x[0] = clip(s[0], 0.0, d->p.state_hi[0]);
    x[1] = clip(s[1], -d->p.state_hi[1], d->p.state_hi[1]);
    x[2] = clip(s[2], -d->p.state_hi[2], d->p.state_hi[2]);
}

int dribbling_timed_out(const dribbling_t *d) { return d->timed_out; }

void dribbling_get_poses(const dribbling_t *d, field_pose_t *robot, field_point_t *ball)
{
    dribbling_get(d, robot, ball, NULL);
}

void dribbling_get(const dribbling_t *d, field_pose_t *robot, field_point_t *ball, double *vel3)
{
    w2d_get(d->w, robot, ball);
    if (vel3)
        memcpy(vel3, d->vel, sizeof d->vel);
}

void dribbling_step(dribbling_t *d, const double *cmd, rl_rng_t *rng, env_step_t *out)
{
    const dribbling_preset_t *p = &d->p;
    memset(out, 0, sizeof *out);
    if (d->done) {
        out->terminal = 1;
        out->goal = d->goal;
        return;
    }
    for (int k = 0; k < 3; k++) {
        double dv = clip(cmd[k] - d->vel[k], -p->dv_max[k], p->dv_max[k]);
        d->vel[k] += dv;
    }
    double v[3];
    for (int k = 0; k < 3; k++)
        v[k] = d->vel[k] * (p->noise && rng ? 1.0 + p->noise_rel * rl_rng_normal(rng) : 1.0);
    double dt = p->control_period / p->substeps;
    for (int i = 0; i < p->substeps; i++) {
        field_pose_t r;
        w2d_get(d->w, &r, NULL);
        double c = cos(r.theta), s = sin(r.theta);
        w2d_step_xy(d->w, c * v[0] - s * v[1], s * v[0] + c * v[1], v[2], dt);
    }
    d->steps++;

    double st[3];
    raw_state(d, st);
    double rho = st[0], ag = fabs(st[1]), ap = fabs(st[2]);
    double vx = v[0];
    /* vx agent */
    double excess = 0.0;
    int fault = 0;
    if (rho > p->th_rho) { excess += rho / p->th_rho; fault = 1; }
    if (ag > p->th_angle) { excess += ag / p->th_angle; fault = 1; }
    if (ap > p->th_angle) { excess += ap / p->th_angle; fault = 1; }
    if (fault || vx < p->v_star)
        out->agent_reward[0] = -((1.0 - vx / p->v_star) + excess);
    else
        out->agent_reward[0] = vx / p->v_star;
    out->agent_reward[1] = ap > p->fine_angle ? -1.0 : 2.0 - ap / p->fine_angle;
    out->agent_reward[2] = (ag > p->fine_angle || ap > p->fine_angle)
                               ? -1.0
                               : 3.0 - ag / p->fine_angle - ap / p->fine_angle;
    out->agent_reward[3] = out->agent_reward[0] + out->agent_reward[1] + out->agent_reward[2];

    double speed = 50.0 * (vx > 0.0 ? vx : 0.0) / p->vx_max;
    d->speed_part += speed;
    out->reward = 50.0 + speed - 50.0 * fault;

    field_pose_t r;
    field_point_t b;
    w2d_get(d->w, &r, &b);
    int success = b.x > p->success_x;
    int lost = !success &&
               (fabs(r.y) > p->half_width || fabs(b.y) > p->half_width || r.x < p->start_x ||
                r.x > p->success_x || b.x < p->start_x || ag > p->fail_gamma || ap > p->fail_phi);
    d->timed_out = !success && !lost && d->steps >= p->max_steps;
    int fail = lost || d->timed_out;
    if (success || fail) {
        d->done = 1;
        d->goal = success;
        out->terminal = 1;
        out->goal = success;
        if (fail)
            out->reward -= d->speed_part; /* a failed episode scores no speed */
    }
}

ENV_OPS_DEFINE(dribbling, dribbling_t);

env_t dribbling_env(dribbling_t *d)
{
    env_t e = {&dribbling_env_ops, d, DRIBBLING_NSTATE, DRIBBLING_NCMD, DRIBBLING_NREWARDS};
    return e;
}
