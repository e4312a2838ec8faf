/* The 3-D mountain car step against its formulas, at the walls and at the goal. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>

#include "../near.h"
#include "sim/mcar3d.h"

/* A car under p put at (x, xdot, y, ydot) and stepped once with the command (cx, cy): returns
 * the car after the step, the step's result in out. */
static mcar3d_t step_from(const mcar3d_params_t *p, double x, double xdot, double y, double ydot,
                          double cx, double cy, env_step_t *out)
{
    mcar3d_t c;
    mcar3d_init(&c, p);
    c.x = x;
    c.xdot = xdot;
    c.y = y;
    c.ydot = ydot;
    mcar3d_step(&c, cx, cy, out);
    return c;
}

static void test_free_step_formula(void **state)
{
    (void)state;
    mcar3d_params_t p = mcar3d_params_paper();
    env_step_t out;
    mcar3d_t c = step_from(&p, 0.0, 0.01, -0.5, -0.02, 1.0, 0.0, &out);
    /* x: v = (0.01 + 0.001 - 0.0025 cos 0) * 0.999 = 0.0084915; x = 0.0084915.
     * y: v = (-0.02 - 0.0025 cos(-1.5)) * 0.999; y = -0.5 + v. */
    assert_near(c.xdot, 0.0084915, 1e-15);
    assert_near(c.x, 0.0084915, 1e-15);
    double vy = (-0.02 - 0.0025 * cos(-1.5)) * 0.999;
    assert_near(c.ydot, vy, 1e-15);
    assert_near(c.y, -0.5 + vy, 1e-15);
    assert_near(out.reward, -1.0, 0.0);
    assert_false(out.terminal);

    /* Textbook: no friction. */
    mcar3d_params_t t = mcar3d_params_textbook();
    c = step_from(&t, 0.0, 0.01, t.start_y, 0.0, 1.0, 0.0, &out);
    assert_near(c.xdot, 0.0085, 1e-15);
}

static void test_diagonal_command_is_normalised(void **state)
{
    (void)state;
    mcar3d_params_t p = mcar3d_params_textbook();
    env_step_t out;
    /* At x = y = pi/6 cos(3x) = 0: only the command moves the car. */
    mcar3d_t c = step_from(&p, M_PI / 6.0, 0.0, M_PI / 6.0, 0.0, 1.0, -1.0, &out);
    assert_near(c.xdot, 0.001 / sqrt(2.0), 1e-15);
    assert_near(c.ydot, -0.001 / sqrt(2.0), 1e-15);
    p.normalise_command = 0;
    c = step_from(&p, M_PI / 6.0, 0.0, M_PI / 6.0, 0.0, 1.0, -1.0, &out);
    assert_near(c.xdot, 0.001, 1e-15);
}

static void test_speed_clip_and_walls(void **state)
{
    (void)state;
    mcar3d_params_t p = mcar3d_params_paper();
    env_step_t out;
    /* Left wall: from x = -1.19 at -0.05 the car would pass -1.2: it stops there. */
    mcar3d_t c = step_from(&p, -1.19, -0.05, p.start_y, 0.0, -1.0, 0.0, &out);
    assert_near(c.x, -1.2, 0.0);
    assert_near(c.xdot, 0.0, 0.0);
    /* Speed clipped to 0.07 (the raw update would give 0.0795...). */
    c.x = 0.0;
    c.xdot = 0.069;
    c.y = 0.0;
    c.ydot = 0.0;
    mcar3d_step(&c, 1.0, 0.0, &out);
    assert_near(c.xdot, (0.069 + 0.001 - 0.0025) * 0.999, 1e-15); /* under the clip */
    c.xdot = 0.0799;
    c.x = 0.1;
    mcar3d_step(&c, 1.0, 0.0, &out);
    assert_near(c.xdot, 0.07, 0.0);
    /* Right wall: from 0.58 at +0.07 the car hits 0.6 and stops. */
    c.x = 0.58;
    c.xdot = 0.07;
    mcar3d_step(&c, 1.0, 0.0, &out);
    assert_near(c.x, 0.6, 0.0);
    assert_near(c.xdot, 0.0, 0.0);
    /* The outward rule agrees here: the car moved out of bounds. */
    p.wall = MCAR3D_WALL_OUTWARD;
    c = step_from(&p, -1.19, -0.05, p.start_y, 0.0, -1.0, 0.0, &out);
    assert_near(c.x, -1.2, 0.0);
    assert_near(c.xdot, 0.0, 0.0);
}

static void test_goal_and_agent_rewards(void **state)
{
    (void)state;
    mcar3d_params_t p = mcar3d_params_paper();
    env_step_t out;
    /* x passes 0.5, y does not: agent x is paid 0, agent y -1, the joint reward -1. */
    mcar3d_t c = step_from(&p, 0.49, 0.03, 0.3, 0.0, 1.0, 0.0, &out);
    assert_true(c.x >= 0.5);
    assert_near(out.agent_reward[0], 0.0, 0.0);
    assert_near(out.agent_reward[1], -1.0, 0.0);
    assert_near(out.reward, -1.0, 0.0);
    /* the shaped rewards, the mean of own and joint: x (-0 + -1) / 2, y (-1 + -1) / 2 */
    assert_near(out.agent_reward[2], -0.5, 0.0);
    assert_near(out.agent_reward[3], -1.0, 0.0);
    assert_false(out.terminal);
    /* Both past 0.5: the goal, reward 0, terminal. */
    c.y = 0.49;
    c.ydot = 0.03;
    c.xdot = 0.01;
    mcar3d_step(&c, 1.0, 1.0, &out);
    assert_true(out.goal && out.terminal);
    assert_near(out.reward, 0.0, 0.0);
    assert_near(out.agent_reward[1], 0.0, 0.0);
    assert_near(out.agent_reward[2], 0.0, 0.0);
    assert_near(out.agent_reward[3], 0.0, 0.0);
    /* Only y at the goal: the shaped rewards -1 (x) and -0.5 (y), by the formula alone. */
    assert_near(mcar3d_reward(MCAR3D_GOAL_Y, 2), -1.0, 0.0);
    assert_near(mcar3d_reward(MCAR3D_GOAL_Y, 3), -0.5, 0.0);
    assert_near(mcar3d_reward(MCAR3D_GOAL_Y, 1), 0.0, 0.0);
    assert_near(mcar3d_reward(MCAR3D_GOAL_Y, -1), -1.0, 0.0);
    assert_near(mcar3d_reward(0, 3), -1.0, 0.0);
}

static void test_env_reset_and_observe(void **state)
{
    (void)state;
    mcar3d_params_t p = mcar3d_params_paper();
    mcar3d_t c;
    mcar3d_init(&c, &p);
    env_t e = mcar3d_env(&c);
    /* The view's sizes: state (x, xdot, y, ydot), command (x, y), one reward per agent. */
    assert_int_equal(e.nstate, 4);
    assert_int_equal(e.ncmd, 2);
    assert_int_equal(e.nrewards, 2);
    rl_rng_t rng;
    rl_rng_seed(&rng, 1);
    c.x = 0.3;
    e.ops->reset(e.self, &rng);
    /* The start at the bottom of both hills, at rest: (x, xdot, y, ydot). */
    const double start[4] = {-M_PI / 6, 0.0, -M_PI / 6, 0.0};
    double x[4];
    e.ops->observe(e.self, x);
    for (int i = 0; i < 4; i++)
        assert_near(x[i], start[i], 0.0);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_free_step_formula),
    cmocka_unit_test(test_diagonal_command_is_normalised),
    cmocka_unit_test(test_speed_clip_and_walls),
    cmocka_unit_test(test_goal_and_agent_rewards),
    cmocka_unit_test(test_env_reset_and_observe))
