/* Ball-pushing features and reward from poses. Shared by the simulator and the robot link, so the
 * real robot is fed exactly what the learners saw in simulation. */
#include "sim/ballpush_state.h"

#include <math.h>

/* Strict C11 with _POSIX_C_SOURCE does not give M_PI. */
#define BP_PI 3.14159265358979323846

double ballpush_wrap_angle(double a)
{
    /* remainder() is exact and rounds to the nearest multiple, giving [-pi, pi] directly. */
    return remainder(a, 2 * BP_PI);
}

ballpush_state_t ballpush_state_compute(const field_pose_t *robot, const field_point_t *ball,
                                        const field_point_t *target)
{
    double dx = ball->x - robot->x, dy = ball->y - robot->y;
    double robot_to_ball = atan2(dy, dx);
    double ball_to_target = atan2(target->y - ball->y, target->x - ball->x);
    ballpush_state_t s;
    s.rho = hypot(dx, dy);
    s.gamma = ballpush_wrap_angle(robot_to_ball - robot->theta);
    s.phi = ballpush_wrap_angle(ball_to_target - robot_to_ball);
    return s;
}

static double clip(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

ballpush_state_t ballpush_state_clip(ballpush_state_t s, const ballpush_preset_t *p)
{
    s.rho = clip(s.rho, p->state_lo[BALLPUSH_RHO], p->state_hi[BALLPUSH_RHO]);
    s.gamma = clip(s.gamma, p->state_lo[BALLPUSH_GAMMA], p->state_hi[BALLPUSH_GAMMA]);
    s.phi = clip(s.phi, p->state_lo[BALLPUSH_PHI], p->state_hi[BALLPUSH_PHI]);
    return s;
}

void ballpush_state_vector(ballpush_state_t s, double vw, const ballpush_preset_t *p, double *x)
{
    s = ballpush_state_clip(s, p);
    x[BALLPUSH_RHO] = s.rho;
    x[BALLPUSH_GAMMA] = s.gamma;
    x[BALLPUSH_PHI] = s.phi;
    x[BALLPUSH_VW] = clip(vw, p->state_lo[BALLPUSH_VW], p->state_hi[BALLPUSH_VW]);
}

double ballpush_reward_step(ballpush_state_t s, const ballpush_preset_t *p)
{
    /* Absolute values as in the authors' code: the paper's eq. (1) prints signed gamma and phi,
     * which would reward a ball far to one side. */
    s = ballpush_state_clip(s, p);
    return -(s.rho / p->state_hi[BALLPUSH_RHO] + fabs(s.gamma) / p->state_hi[BALLPUSH_GAMMA] +
             fabs(s.phi) / p->state_hi[BALLPUSH_PHI]);
}

double ballpush_reward_goal(double goal_y, const ballpush_preset_t *p)
{
    return p->reward_k * (p->reward_goal_offset - fabs(goal_y - p->target_y) / p->goal_half_width);
}
