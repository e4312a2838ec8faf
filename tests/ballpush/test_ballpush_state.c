/* Unit tests of the ball-pushing features, reward and preset (sim/ballpush_state.h,
 * sim/ballpush_preset.h) against hand-computed values. Plain C, no Box2D. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include "sim/status.h"
#include "sim/ballpush_preset.h"
#include "sim/ballpush_state.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define NEAR(a, b, tol) assert_true(fabs((a) - (b)) <= (tol))

static const field_point_t goal = {0.75, 0.0};

static ballpush_state_t at(double rx, double ry, double rth, double bx, double by)
{
    field_pose_t r = {rx, ry, rth};
    field_point_t b = {bx, by};
    return ballpush_state_compute(&r, &b, &goal);
}

/* Ball straight ahead, robot behind it on the goal line: everything aligned. */
static void test_state_straight_ahead_aligned(void **unused)
{
    ballpush_state_t s = at(0.25, 0.0, 0.0, 0.55, 0.0);
    NEAR(s.rho, 0.30, 1e-12);
    NEAR(s.gamma, 0.0, 1e-12);
    NEAR(s.phi, 0.0, 1e-12);
}

/* Robot at the origin facing +x, ball at (0.3, 0.3): ball 45 deg to the LEFT (gamma > 0); the
 * goal direction from the ball is atan2(-0.3, 0.45) = -33.69 deg, so phi = -33.69 - 45 deg
 * (the goal is to the right of the robot->ball line). */
static void test_state_ball_left(void **unused)
{
    ballpush_state_t s = at(0.0, 0.0, 0.0, 0.3, 0.3);
    NEAR(s.rho, sqrt(0.18), 1e-12);
    NEAR(s.gamma, 45 * DEG, 1e-12);
    NEAR(s.phi, atan2(-0.3, 0.45) - 45 * DEG, 1e-12);
    NEAR(s.phi, -78.690067525979785 * DEG, 1e-9);
}

/* The mirror image: ball to the right, goal to the left of the push line. */
static void test_state_ball_right(void **unused)
{
    ballpush_state_t s = at(0.0, 0.0, 0.0, 0.3, -0.3);
    NEAR(s.gamma, -45 * DEG, 1e-12);
    NEAR(s.phi, 78.690067525979785 * DEG, 1e-9);
}

/* Heading matters for gamma, not for phi: facing +y, a ball at +x is 90 deg to the right. */
static void test_state_heading(void **unused)
{
    ballpush_state_t s = at(0.25, 0.0, PI / 2, 0.55, 0.0);
    NEAR(s.gamma, -PI / 2, 1e-12);
    NEAR(s.phi, 0.0, 1e-12);
    /* Facing 20 deg to the right of the ball: the ball appears 20 deg to the left. */
    s = at(0.25, 0.0, -20 * DEG, 0.55, 0.0);
    NEAR(s.gamma, 20 * DEG, 1e-12);
}

/* Robot behind the ball but below the goal axis: robot->ball runs at +45 deg, ball->goal at 0,
 * so the goal is clockwise of the push line: phi = -45 deg. Facing the ball: gamma = 0. */
static void test_state_behind_off_axis(void **unused)
{
    ballpush_state_t s = at(0.25, -0.3, 45 * DEG, 0.55, 0.0);
    NEAR(s.rho, sqrt(0.18), 1e-12);
    NEAR(s.gamma, 0.0, 1e-12);
    NEAR(s.phi, -45 * DEG, 1e-12);
    s = at(0.25, 0.1, 0.0, 0.55, 0.0);
    NEAR(s.gamma, -atan2(0.1, 0.3), 1e-12);
    NEAR(s.phi, atan2(0.1, 0.3), 1e-12);
}

/* Angles wrap across +-pi: heading 3.0 rad, ball at bearing atan2(-0.1, -1) = -3.0419 rad. */
static void test_state_wraps(void **unused)
{
    ballpush_state_t s = at(0.0, 0.0, 3.0, -1.0, -0.1);
    NEAR(s.gamma, atan2(-0.1, -1.0) - 3.0 + 2 * PI, 1e-12);
    assert_true(s.gamma > 0 && s.gamma < 0.25);
    NEAR(ballpush_wrap_angle(3 * PI / 2), -PI / 2, 1e-12);
    NEAR(ballpush_wrap_angle(-3 * PI / 2), PI / 2, 1e-12);
    NEAR(ballpush_wrap_angle(0.5), 0.5, 0);
}

/* Observations are clipped to Table 1's ranges. */
static void test_state_vector_clips(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    double x[BALLPUSH_NSTATE];
    ballpush_state_vector((ballpush_state_t){1.5, 80 * DEG, -60 * DEG}, 0.5, &p, x);
    NEAR(x[BALLPUSH_RHO], 1.0, 0);
    NEAR(x[BALLPUSH_GAMMA], 45 * DEG, 1e-15);
    NEAR(x[BALLPUSH_PHI], -45 * DEG, 1e-15);
    NEAR(x[BALLPUSH_VW], 10 * DEG, 1e-15);
    ballpush_state_vector((ballpush_state_t){0.3, -0.1, 0.2}, -0.05, &p, x);
    NEAR(x[0], 0.3, 0);
    NEAR(x[1], -0.1, 0);
    NEAR(x[2], 0.2, 0);
    NEAR(x[3], -0.05, 0);
}

/* Eq. (1) off the goal, with absolute angles and clipping. */
static void test_reward_step(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    double q = PI / 4;
    NEAR(ballpush_reward_step((ballpush_state_t){0.5, -0.2, 0.1}, &p),
         -(0.5 + 0.2 / q + 0.1 / q), 1e-12);
    NEAR(ballpush_reward_step((ballpush_state_t){0.0, 0.0, 0.0}, &p), 0.0, 0);
    NEAR(ballpush_reward_step((ballpush_state_t){2.0, -PI, PI}, &p), -3.0, 1e-12);
}

/* Eq. (1) at the goal: K (1.1 - |P_bg| / gpSize), K = 10, gpSize = 0.075 m. */
static void test_reward_goal(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    NEAR(ballpush_reward_goal(0.0, &p), 11.0, 1e-12);
    NEAR(ballpush_reward_goal(0.0375, &p), 6.0, 1e-12);
    NEAR(ballpush_reward_goal(-0.0375, &p), 6.0, 1e-12);
    NEAR(ballpush_reward_goal(0.075, &p), 1.0, 1e-12);
}

/* The preset carries the paper's numbers. */
static void test_preset_paper_values(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    assert_int_equal(ballpush_preset_check(&p), RL_OK);
    NEAR(p.field_length, 1.5, 0);
    NEAR(p.field_width, 1.0, 0);
    NEAR(p.ball_start_x, 0.55, 1e-15);
    NEAR(p.ball_start_y, 0.0, 0);
    NEAR(p.goal_half_width, 0.075, 0);
    NEAR(p.control_period, 0.2, 0);
    NEAR(p.robot_size, 0.075, 0);
    NEAR(p.robot_mass, 0.55, 0);
    NEAR(p.ball_diameter, 0.0427, 0);
    NEAR(p.ball_mass, 0.046, 0);
    NEAR(p.state_hi[BALLPUSH_RHO], 1.0, 0);
    NEAR(p.state_hi[BALLPUSH_GAMMA], 45 * DEG, 1e-15);
    NEAR(p.state_hi[BALLPUSH_VW], 10 * DEG, 1e-15);
    NEAR(p.reward_k, 10.0, 0);
    NEAR(p.reward_goal_offset, 1.1, 0);
    assert_int_equal(p.aw_levels, 3);
    assert_int_equal(p.noise, 1);
}

static void test_preset_action_levels(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    NEAR(ballpush_preset_vl_level(&p, 7, 0), 0.0, 0);
    NEAR(ballpush_preset_vl_level(&p, 7, 3), 0.05, 1e-15);
    NEAR(ballpush_preset_vl_level(&p, 7, 6), 0.1, 1e-15);
    NEAR(ballpush_preset_vl_level(&p, 5, 1), 0.025, 1e-15);
    NEAR(ballpush_preset_aw_level(&p, 0), -2 * DEG, 1e-15);
    NEAR(ballpush_preset_aw_level(&p, 1), 0.0, 0);
    NEAR(ballpush_preset_aw_level(&p, 2), 2 * DEG, 1e-15);
}

static void test_preset_check_rejects(void **unused)
{
    ballpush_preset_t p = ballpush_default_preset();
    assert_int_equal(ballpush_preset_check(NULL), RL_ERR_ARG);
    p.substeps = 0;
    assert_int_equal(ballpush_preset_check(&p), RL_ERR_ARG);
    p = ballpush_default_preset();
    p.substeps = 5; /* 1 m/s * 0.04 s = 4 cm per physics step: too far for Box2D */
    assert_int_equal(ballpush_preset_check(&p), RL_ERR_ARG);
    p = ballpush_default_preset();
    p.start_dist_max = 0.8; /* the robot could start outside the field */
    assert_int_equal(ballpush_preset_check(&p), RL_ERR_ARG);
    p = ballpush_default_preset();
    p.ball_mass = -1;
    assert_int_equal(ballpush_preset_check(&p), RL_ERR_ARG);
    p = ballpush_default_preset();
    p.state_lo[BALLPUSH_PHI] = p.state_hi[BALLPUSH_PHI];
    assert_int_equal(ballpush_preset_check(&p), RL_ERR_ARG);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_state_straight_ahead_aligned),
    cmocka_unit_test(test_state_ball_left),
    cmocka_unit_test(test_state_ball_right),
    cmocka_unit_test(test_state_heading),
    cmocka_unit_test(test_state_behind_off_axis),
    cmocka_unit_test(test_state_wraps),
    cmocka_unit_test(test_state_vector_clips),
    cmocka_unit_test(test_reward_step),
    cmocka_unit_test(test_reward_goal),
    cmocka_unit_test(test_preset_paper_values),
    cmocka_unit_test(test_preset_action_levels),
    cmocka_unit_test(test_preset_check_rejects))
