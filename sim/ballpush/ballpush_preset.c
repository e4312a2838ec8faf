/* Default numbers of the ball-pushing problem. Where the paper gives a value it is used as is;
 * the rest (friction, noise, limits) are plausible values for a MiaBot Pro and a golf ball on a
 * felt field, named as such in the header. */
#include "sim/ballpush_preset.h"

#include <math.h>

#include "sim/status.h"
#include "sim/field.h"

/* Strict C11 with _POSIX_C_SOURCE does not give M_PI. */
#define BP_PI 3.14159265358979323846
#define BP_SQRT1_2 0.70710678118654752440

#define DEG (BP_PI / 180.0)

ballpush_preset_t ballpush_default_preset(void)
{
    /* Fields not named are zero. */
    return (ballpush_preset_t){
        .field_length = FIELD_LENGTH,
        .field_width = FIELD_WIDTH,
        .goal_half_width = FIELD_GOAL_HALF_WIDTH,
        .target_x = FIELD_LENGTH / 2,
        .target_y = 0.0,
        .ball_start_x = FIELD_LENGTH / 2 - 0.2,
        .ball_start_y = 0.0,

        .robot_size = 0.075,
        .robot_mass = 0.55,
        .wheel_diameter = 0.052,
        .wheelbase = 0.070,
        .wheel_speed_max = 1.0,
        .wheel_accel_max = 2.0,
        .robot_friction = 0.2,
        .robot_restitution = 0.0,

        .ball_diameter = 0.0427,
        .ball_mass = 0.046,
        .ball_inertia_factor = 1.4,
        .ball_rolling_mu = 0.05,
        .ball_spin_mu = 0.05,
        .ball_friction = 0.2,
        .ball_restitution = 0.3,
        .restitution_threshold = 0.01,
        .gravity = 9.81,

        .start_dist_min = 0.2,
        .start_dist_max = 0.6,
        .start_bearing_max = 45 * DEG,
        .start_heading_max = 30 * DEG,

        .control_period = 0.2,
        .substeps = 20,
        .velocity_iterations = 8,
        .position_iterations = 3,
        .max_steps = 500,

        .noise = 1,
        .obs_pos_sigma = 0.003,
        .obs_theta_sigma = 1.5 * DEG,
        .act_wheel_sigma = 0.001,
        .act_wheel_rel_sigma = 0.02,

        .vl_min = 0.0,
        .vl_max = 0.1,
        .aw_step = 2 * DEG,
        .aw_levels = 3,

        .state_lo[BALLPUSH_RHO] = 0.0,
        .state_hi[BALLPUSH_RHO] = 1.0,
        .state_lo[BALLPUSH_GAMMA] = -45 * DEG,
        .state_hi[BALLPUSH_GAMMA] = 45 * DEG,
        .state_lo[BALLPUSH_PHI] = -45 * DEG,
        .state_hi[BALLPUSH_PHI] = 45 * DEG,
        .state_lo[BALLPUSH_VW] = -10 * DEG,
        .state_hi[BALLPUSH_VW] = 10 * DEG,

        .reward_k = 10.0,
        .reward_goal_offset = 1.1,
    };
}

static int positive(double v) { return v > 0 && isfinite(v); }
static int nonneg(double v) { return v >= 0 && isfinite(v); }

int ballpush_preset_check(const ballpush_preset_t *p)
{
    if (!p)
        return RL_ERR_ARG;
    const double pos[] = {p->field_length, p->field_width, p->goal_half_width, p->robot_size,
                          p->robot_mass, p->wheel_diameter, p->wheelbase, p->wheel_speed_max,
                          p->wheel_accel_max, p->ball_diameter, p->ball_mass,
                          p->ball_inertia_factor, p->control_period, p->gravity,
                          p->restitution_threshold};
    for (unsigned i = 0; i < sizeof pos / sizeof pos[0]; i++)
        if (!positive(pos[i]))
            return RL_ERR_ARG;
    const double nn[] = {p->robot_friction, p->robot_restitution, p->ball_rolling_mu,
                         p->ball_spin_mu, p->ball_friction, p->ball_restitution,
                         p->start_dist_min, p->start_bearing_max, p->start_heading_max,
                         p->obs_pos_sigma, p->obs_theta_sigma, p->act_wheel_sigma,
                         p->act_wheel_rel_sigma, p->aw_step, p->reward_k};
    for (unsigned i = 0; i < sizeof nn / sizeof nn[0]; i++)
        if (!nonneg(nn[i]))
            return RL_ERR_ARG;
    if (p->ball_inertia_factor < 1.0 || p->robot_restitution > 1.0 || p->ball_restitution > 1.0)
        return RL_ERR_ARG;
    if (p->substeps < 1 || p->velocity_iterations < 1 || p->position_iterations < 0 ||
        p->max_steps < 1)
        return RL_ERR_ARG;
    /* Box2D moves a body at most 2 length units per step; the simulator works in centimetres
     * (see sim/world2d), so a wheel at full speed must stay well inside that. */
    if (p->wheel_speed_max * p->control_period / p->substeps > 0.01 + 1e-12)
        return RL_ERR_ARG;
    if (!(p->start_dist_max >= p->start_dist_min) || p->start_bearing_max > BP_PI / 2)
        return RL_ERR_ARG;
    double half_l = p->field_length / 2, half_w = p->field_width / 2;
    double robot_r = p->robot_size * BP_SQRT1_2, ball_r = p->ball_diameter / 2;
    if (fabs(p->ball_start_x) + ball_r >= half_l || fabs(p->ball_start_y) + ball_r >= half_w)
        return RL_ERR_ARG;
    /* Whole start region inside the field and clear of the ball. */
    if (p->ball_start_x - p->start_dist_max - robot_r <= -half_l ||
        fabs(p->ball_start_y) + p->start_dist_max * sin(p->start_bearing_max) + robot_r >= half_w ||
        p->start_dist_min <= robot_r + ball_r)
        return RL_ERR_ARG;
    if (!(p->vl_max >= p->vl_min) || p->aw_levels < 1)
        return RL_ERR_ARG;
    for (int d = 0; d < BALLPUSH_NSTATE; d++)
        if (!(p->state_hi[d] > p->state_lo[d]))
            return RL_ERR_ARG;
    for (int d = BALLPUSH_RHO; d <= BALLPUSH_PHI; d++)
        if (!positive(p->state_hi[d]))
            return RL_ERR_ARG; /* the reward divides by them */
    return RL_OK;
}

double ballpush_preset_vl_level(const ballpush_preset_t *p, int n, int i)
{
    return p->vl_min + (p->vl_max - p->vl_min) * i / (n - 1);
}

double ballpush_preset_aw_level(const ballpush_preset_t *p, int i)
{
    return (i - (p->aw_levels - 1) / 2.0) * p->aw_step;
}
