/* The dribbling simulator against formulas: straight drive and sideways drive under the
 * per-step speed limit, rotation, the ball's impact speed (1 + e) v off the kinematic robot and
 * its rolling-out distance ((1 + e) v)^2 / (2 a); the state (rho, gamma, phi) and the three
 * rewards at placed poses, worked by hand; the fitness encoding of the global return; the ends. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <string.h>

#include "../near.h"
#include "sim/status.h"
#include "sim/dribbling.h"

#define DEG (3.14159265358979323846 / 180.0)

static dribbling_t *make(double restitution)
{
    dribbling_preset_t p = dribbling_default_preset();
    p.noise = 0;
    p.ball_restitution = restitution;
    dribbling_t *d;
    assert_int_equal(dribbling_create(&p, &d), RL_OK);
    return d;
}

static void place(dribbling_t *d, double rx, double ry, double rth, double bx, double by)
{
    field_pose_t r = {rx, ry, rth};
    field_point_t b = {bx, by};
    assert_int_equal(dribbling_place(d, &r, &b), 0);
}

/* vx = 0.1 m/s commanded from rest: the speed rises by at most 0.0333 per 0.2 s step
 * (0.0333, 0.0666, 0.0999, 0.1, ...) and is held over each step: after 10 steps
 * x = 0.2 (0.0333 + 0.0666 + 0.0999 + 7 x 0.1) = 0.17996 m. */
static void test_straight_drive(void **state)
{
    (void)state;
    dribbling_t *d = make(0.2);
    place(d, -0.5, 0.0, 0.0, 0.4, 0.3); /* ball out of the way, ahead (no end) */
    double cmd[3] = {0.1, 0.0, 0.0};
    env_step_t out;
    for (int k = 0; k < 10; k++)
        dribbling_step(d, cmd, NULL, &out);
    field_pose_t r;
    double v[3];
    dribbling_get(d, &r, NULL, v);
    assert_near(r.x, -0.5 + 0.17996, 2e-5);
    assert_near(r.y, 0.0, 1e-6);
    assert_near(v[0], 0.1, 1e-12);
    dribbling_destroy(d);
}

/* vy = 0.04 m/s: 0.0133, 0.0266, 0.0399, 0.04 ...: after 6 steps y = 0.2 (0.0798 + 3 x 0.04). */
static void test_sideways_drive(void **state)
{
    (void)state;
    dribbling_t *d = make(0.2);
    place(d, -0.5, 0.0, 0.0, 0.3, 0.0);
    double cmd[3] = {0.0, 0.04, 0.0};
    env_step_t out;
    for (int k = 0; k < 6; k++)
        dribbling_step(d, cmd, NULL, &out);
    field_pose_t r;
    dribbling_get(d, &r, NULL, NULL);
    assert_near(r.y, 0.2 * (0.0798 + 3 * 0.04), 2e-5);
    assert_near(r.x, -0.5, 1e-6);
    dribbling_destroy(d);
}

/* vtheta = 40 deg/s: 20, 40, 40, ... deg/s: after 5 steps the heading is 0.2 (20 + 4 x 40) =
 * 36 deg; then vx = 0.1 for the ramp moves the robot along the turned heading. */
static void test_rotation(void **state)
{
    (void)state;
    dribbling_t *d = make(0.2);
    place(d, -0.5, 0.0, 0.0, 0.3, 0.3);
    double cmd[3] = {0.0, 0.0, 40.0 * DEG};
    env_step_t out;
    for (int k = 0; k < 5; k++)
        dribbling_step(d, cmd, NULL, &out);
    field_pose_t r;
    dribbling_get(d, &r, NULL, NULL);
    assert_near(r.theta, 36.0 * DEG, 1e-5);
    /* Now stop turning (40 -> 20 -> 0 deg/s: +4 +0 deg) while driving at 0.0333 then 0.0666. */
    double go[3] = {0.1, 0.0, 0.0};
    dribbling_step(d, go, NULL, &out);
    dribbling_step(d, go, NULL, &out);
    dribbling_get(d, &r, NULL, NULL);
    assert_near(r.theta, 40.0 * DEG, 1e-5);
    /* Step 1: heading 36 -> 40 deg at 20 deg/s while moving 0.00666 m; step 2: 0.01332 m at
     * 40 deg. The first is an arc: its chord is 0.00666 sinc(2 deg) along 38 deg. */
    double c1 = 0.00666 * sin(2.0 * DEG) / (2.0 * DEG);
    double ex = -0.5 + c1 * cos(38.0 * DEG) + 0.01332 * cos(40.0 * DEG);
    double ey = c1 * sin(38.0 * DEG) + 0.01332 * sin(40.0 * DEG);
    assert_near(r.x, ex, 3e-5);
    assert_near(r.y, ey, 3e-5);
    dribbling_destroy(d);
}

/* The robot reaches 0.1 m/s far from the ball, hits it, then is told to stop. Off a kinematic
 * (infinitely heavy) robot the ball leaves at (1 + e) v = 0.15 m/s (e = 0.5) and rolls out
 * against the deceleration a = 0.15 m/s^2 over ((1 + e) v)^2 / (2 a) = 0.075 m. */
static void test_ball_contact(void **state)
{
    (void)state;
    dribbling_t *d = make(0.5);
    dribbling_preset_t p = dribbling_default_preset();
    double contact = p.robot_radius + p.ball_radius;
    place(d, -0.5, 0.0, 0.0, -0.5 + contact + 0.05, 0.0);
    double go[3] = {0.1, 0.0, 0.0}, stop[3] = {0.0, 0.0, 0.0};
    env_step_t out;
    field_point_t b, b0;
    dribbling_get(d, NULL, &b0, NULL);
    int k = 0;
    for (; k < 20; k++) {
        dribbling_step(d, go, NULL, &out);
        dribbling_get(d, NULL, &b, NULL);
        if (b.x > b0.x + 1e-6)
            break;
    }
    assert_true(k < 20);
    /* The robot covered 0.2 (0.0333 + 0.0666 + 0.0999) = 0.03996 m before it reached 0.1 m/s,
     * so with a 0.05 m gap the hit came at full speed, in the fourth step or later. */
    assert_true(k >= 3);
    for (int j = 0; j < 40; j++)
        dribbling_step(d, stop, NULL, &out);
    field_pose_t r_end;
    dribbling_get(d, &r_end, &b, NULL);
    /* The ball was hit where it sat (b0.x): the roll-out runs from there. */
    printf("ball roll-out %.5f m (formula 0.075)\n", b.x - b0.x);
    assert_near(b.x - b0.x, 0.075, 0.004);
    assert_near(b.y, 0.0, 1e-4);
    assert_true(r_end.x + contact < b.x); /* no second contact */
    dribbling_destroy(d);
}

/* State and rewards at placed poses (nothing moves: zero command, one step).
 * Robot at (0, 0) facing +x, ball at (0.2, 0.02): rho = hypot(0.2, 0.02) - 0.0825,
 * gamma = atan2(0.02, 0.2) = 5.71 deg; target (1, 0): phi = atan2(-0.02, 0.8) - 5.71 deg. */
static void test_state_and_rewards(void **state)
{
    (void)state;
    dribbling_t *d = make(0.2);
    place(d, 0.0, 0.0, 0.0, 0.2, 0.02);
    double x[3];
    dribbling_observe(d, x);
    double g = atan2(0.02, 0.2), ph = atan2(-0.02, 0.8) - g;
    assert_near(x[0], hypot(0.2, 0.02) - 0.0825, 1e-6);
    assert_near(x[1], g, 1e-6);
    assert_near(x[2], ph, 1e-6);
    double zero[3] = {0, 0, 0};
    env_step_t out;
    dribbling_step(d, zero, NULL, &out);
    /* vx = 0 < V*: vx agent -(1 - 0) - nothing exceeded (rho 0.119 < 0.25, angles < 15 deg). */
    assert_near(out.agent_reward[0], -1.0, 1e-9);
    /* |phi| = 7.14 deg > 4.5: vy agent -1; vtheta agent -1. */
    assert_near(out.agent_reward[1], -1.0, 0.0);
    assert_near(out.agent_reward[2], -1.0, 0.0);
    assert_near(out.agent_reward[3], -3.0, 1e-9);
    /* global: 50 (1 + 0 - 0) */
    assert_near(out.reward, 50.0, 1e-9);

    /* Ball straight ahead on the target line, 0.3 m gap: rho over 0.25 (a fault):
     * vx agent -((1 - 0) + 0.3/0.25); vy agent 2; vtheta agent 3; global 50 (1 + 0 - 1) = 0. */
    place(d, 0.0, 0.0, 0.0, 0.3825, 0.0);
    dribbling_step(d, zero, NULL, &out);
    assert_near(out.agent_reward[0], -(1.0 + 0.3 / 0.25), 1e-5);
    assert_near(out.agent_reward[1], 2.0, 1e-6);
    assert_near(out.agent_reward[2], 3.0, 1e-6);
    assert_near(out.reward, 0.0, 1e-9);
    dribbling_destroy(d);
}

/* Steps with cmd until the episode ends or cap steps are done: returns the summed reward, the
 * last step's result in out and the number of steps in steps. */
static double run_episode(dribbling_t *d, const double cmd[3], int cap, env_step_t *out,
                          int *steps)
{
    double ret = 0.0;
    *steps = 0;
    do {
        dribbling_step(d, cmd, NULL, out);
        ret += out->reward;
        (*steps)++;
    } while (!out->terminal && *steps < cap);
    return ret;
}

/* The ends and the fitness encoding (global return / steps = 100 - fitness): a ball pushed
 * across the success line is a goal, with no fault and forward speed, so the index is above 50;
 * backing out of the course behind start_x fails at once; an episode whose every step is faulty
 * and which fails keeps a global return of 0 (50 (1 + v/vmax - 1) per step, and the speed part
 * taken back at the failure). */
static void test_fitness_and_ends(void **state)
{
    (void)state;
    dribbling_t *d = make(0.2);
    dribbling_preset_t p = dribbling_default_preset();
    /* At rest right behind the success line with the ball across it in one push. */
    place(d, p.success_x - 0.0825 - 0.01, 0.0, 0.0, p.success_x - 0.0005, 0.0);
    double go[3] = {0.1, 0.0, 0.0};
    env_step_t out;
    int steps;
    double ret = run_episode(d, go, 50, &out, &steps);
    assert_int_equal(out.terminal, 1);
    assert_int_equal(out.goal, 1);
    assert_true(ret / steps > 50.0);

    place(d, p.start_x + 0.001, 0.0, 0.0, p.start_x + 0.2, 0.0);
    double back[3] = {-0.1, 0.0, 0.0};
    dribbling_step(d, back, NULL, &out);
    assert_int_equal(out.terminal, 1);
    assert_int_equal(out.goal, 0);

    /* Failure after forward speed: the speed earned so far is taken back at the end. */
    place(d, 0.0, 0.0, 0.0, 0.3, 0.4); /* ball far off to the left: rho and angles exceeded */
    ret = run_episode(d, go, 2000, &out, &steps);
    assert_int_equal(out.goal, 0);
    assert_near(ret, 0.0, 1e-6);
    dribbling_destroy(d);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_straight_drive),
    cmocka_unit_test(test_sideways_drive),
    cmocka_unit_test(test_rotation),
    cmocka_unit_test(test_ball_contact),
    cmocka_unit_test(test_state_and_rewards),
    cmocka_unit_test(test_fitness_and_ends))
