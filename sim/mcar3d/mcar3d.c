#include "sim/mcar3d.h"

#include <math.h>
#include <string.h>

mcar3d_params_t mcar3d_params_paper(void)
{
    mcar3d_params_t p = {
        .force = 0.001,
        .gravity = 0.0025,
        .friction = 0.999,
        .pos_min = -1.2,
        .pos_max = 0.6,
        .vel_max = 0.07,
        .goal = 0.5,
        .wall = MCAR3D_WALL_EITHER,
        .start_x = -M_PI / 6.0,
        .start_y = -M_PI / 6.0,
        .start_noise = 0.0,
        .normalise_command = 1,
    };
    return p;
}

mcar3d_params_t mcar3d_params_textbook(void)
{
    mcar3d_params_t p = mcar3d_params_paper();
    p.friction = 1.0;
    p.wall = MCAR3D_WALL_OUTWARD;
    return p;
}

void mcar3d_init(mcar3d_t *car, const mcar3d_params_t *p)
{
    memset(car, 0, sizeof *car);
    car->p = *p;
    car->x = p->start_x;
    car->y = p->start_y;
}

static double clip(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

/* One axis: velocity, move, wall, clip. */
static void axis(const mcar3d_params_t *p, double f, double *pos, double *vel)
{
    double v = (*vel + p->force * f - p->gravity * cos(3.0 * *pos)) * p->friction;
    v = clip(v, -p->vel_max, p->vel_max);
    double x = *pos + v;
    if (p->wall == MCAR3D_WALL_EITHER) {
        if (x <= p->pos_min || x >= p->pos_max)
            v = 0.0;
    } else {
        if ((x <= p->pos_min && v < 0.0) || (x >= p->pos_max && v > 0.0))
            v = 0.0;
    }
    *pos = clip(x, p->pos_min, p->pos_max);
    *vel = v;
}

void mcar3d_command(const mcar3d_params_t *p, double *fx, double *fy)
{
    if (p->normalise_command) {
        double n = sqrt(*fx * *fx + *fy * *fy);
        if (n > 0.0) {
            *fx /= n;
            *fy /= n;
        }
    }
}

int mcar3d_advance(mcar3d_t *car, double fx, double fy)
{
    const mcar3d_params_t *p = &car->p;
    axis(p, fx, &car->x, &car->xdot);
    axis(p, fy, &car->y, &car->ydot);
    return (car->x >= p->goal ? MCAR3D_GOAL_X : 0) | (car->y >= p->goal ? MCAR3D_GOAL_Y : 0);
}

void mcar3d_step(mcar3d_t *car, double fx, double fy, env_step_t *out)
{
    mcar3d_command(&car->p, &fx, &fy);
    int goals = mcar3d_advance(car, fx, fy);
    memset(out, 0, sizeof *out);
    for (int i = 0; i < 4; i++)
        out->agent_reward[i] = mcar3d_reward(goals, i);
    out->goal = out->terminal = goals == MCAR3D_GOAL_BOTH;
    out->reward = mcar3d_reward(goals, -1);
}

static void env_reset(void *self, rl_rng_t *rng)
{
    mcar3d_t *car = self;
    const mcar3d_params_t *p = &car->p;
    car->x = p->start_x;
    car->y = p->start_y;
    car->xdot = car->ydot = 0.0;
    if (p->start_noise > 0.0) {
        car->x += p->start_noise * (2.0 * rl_rng_uniform(rng) - 1.0);
        car->y += p->start_noise * (2.0 * rl_rng_uniform(rng) - 1.0);
    }
}

static void env_observe(const void *self, double *x)
{
    const mcar3d_t *car = self;
    x[0] = car->x;
    x[1] = car->xdot;
    x[2] = car->y;
    x[3] = car->ydot;
}

static void env_step(void *self, const double *cmd, rl_rng_t *rng, env_step_t *out)
{
    (void)rng;
    mcar3d_step(self, cmd[0], cmd[1], out);
}

static const env_ops_t mcar3d_ops = {env_reset, env_observe, env_step};

env_t mcar3d_env(mcar3d_t *car)
{
    env_t e = {&mcar3d_ops, car, 4, 2, 2};
    return e;
}
