/* Unit tests of the ball-pushing simulator (sim/ballpush.h) against hand-computed expectations,
 * noise off unless a test says otherwise. Default preset: 0.2 s control period, 20 sub-steps,
 * wheel acceleration 2 m/s^2, wheelbase 0.07 m. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <string.h>

#include "sim/rng.h"
#include "sim/status.h"
#include "sim/ballpush.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define NEAR(a, b, tol) assert_true(fabs((a) - (b)) <= (tol))

/* Box2D keeps positions as float in centimetres: 1e-7 m resolution on this field, so position
 * checks allow 1e-5 m and angle checks 1e-5 rad unless a model error is larger. */
#define POS_TOL 1e-5
#define ANG_TOL 1e-5

static ballpush_t *make(int noise, int max_steps)
{
    ballpush_preset_t p = ballpush_default_preset();
    p.noise = noise;
    if (max_steps > 0)
        p.max_steps = max_steps;
    ballpush_t *bp = NULL;
    assert_int_equal(ballpush_create(&p, &bp), RL_OK);
    assert_non_null(bp);
    return bp;
}

static void place(ballpush_t *bp, double rx, double ry, double rth, double bx, double by)
{
    field_pose_t r = {rx, ry, rth};
    field_point_t b = {bx, by};
    assert_int_equal(ballpush_set_poses(bp, &r, &b), RL_OK);
}

static env_step_t step(ballpush_t *bp, double vl, double aw)
{
    double cmd[BALLPUSH_NCMD] = {vl, aw};
    env_step_t st;
    memset(&st, 0xff, sizeof st);
    ballpush_step(bp, cmd, NULL, &st);
    return st;
}

/* From rest at v = 0.1 m/s for 10 control steps (2 s): the wheels ramp at 2 m/s^2 for 0.05 s,
 * so the robot covers v t - v^2 / (2 a) = 0.2 - 0.0025 = 0.1975 m along its heading. */
static void test_drive_straight(void **unused)
{
    ballpush_t *bp = make(0, 0);
    const double v = 0.1, a = 2.0, t = 2.0;
    const double d = v * t - v * v / (2 * a);
    static const double headings[] = {0.0, 30 * DEG, -120 * DEG};
    for (int h = 0; h < 3; h++) {
        double th = headings[h];
        place(bp, -0.3, 0.0, th, 0.55, 0.3);
        for (int k = 0; k < 10; k++) {
            env_step_t st = step(bp, v, 0.0);
            assert_int_equal(st.terminal, 0);
        }
        field_pose_t r;
        ballpush_get_poses(bp, &r, NULL);
        NEAR(r.x, -0.3 + d * cos(th), POS_TOL);
        NEAR(r.y, d * sin(th), POS_TOL);
        NEAR(r.theta, th, ANG_TOL);
        double wl, wr;
        ballpush_wheel_speeds(bp, &wl, &wr);
        NEAR(wl, v, 1e-12);
        NEAR(wr, v, 1e-12);
    }
    ballpush_destroy(bp);
}

/* Wheels at -v and +v turn the robot on the spot at 2 v / wheelbase; with the ramp, after T the
 * heading is 2 (v T - v^2 / (2 a)) / wheelbase: 0.5 rad after one 0.2 s step at v = 0.1 m/s,
 * 2.7857 rad after 1 s. The centre does not move. */
static void test_turn_on_the_spot(void **unused)
{
    ballpush_t *bp = make(0, 0);
    const double v = 0.1, a = 2.0, b = 0.070;
    place(bp, 0.0, 0.0, 0.0, 0.55, 0.0);
    env_step_t st;
    ballpush_step_wheels(bp, -v, v, NULL, &st);
    field_pose_t r;
    ballpush_get_poses(bp, &r, NULL);
    NEAR(r.theta, 2 * (v * 0.2 - v * v / (2 * a)) / b, ANG_TOL);
    NEAR(r.theta, 0.5, ANG_TOL);
    for (int k = 0; k < 4; k++)
        ballpush_step_wheels(bp, -v, v, NULL, &st);
    ballpush_get_poses(bp, &r, NULL);
    NEAR(r.theta, 2 * (v * 1.0 - v * v / (2 * a)) / b, ANG_TOL);
    NEAR(r.x, 0.0, POS_TOL);
    NEAR(r.y, 0.0, POS_TOL);
    /* Steady rate: one more step adds exactly 2 v T / b. */
    double before = r.theta;
    ballpush_step_wheels(bp, -v, v, NULL, &st);
    ballpush_get_poses(bp, &r, NULL);
    NEAR(ballpush_wrap_angle(r.theta - before), ballpush_wrap_angle(2 * v * 0.2 / b), ANG_TOL);
    /* And the other way round. */
    place(bp, 0.0, 0.0, 0.0, 0.55, 0.0);
    ballpush_step_wheels(bp, v, -v, NULL, &st);
    ballpush_get_poses(bp, &r, NULL);
    NEAR(r.theta, -0.5, ANG_TOL);
    ballpush_destroy(bp);
}

/* [v_l, v_w] maps to wheel speeds v_l -+ v_w * wheelbase / 2 (left, right). */
static void test_command_to_wheels(void **unused)
{
    ballpush_t *bp = make(0, 0);
    place(bp, -0.3, 0.0, 0.0, 0.55, 0.0);
    step(bp, 0.05, 2 * DEG);
    double wl, wr;
    ballpush_wheel_speeds(bp, &wl, &wr);
    NEAR(wl, 0.05 - 2 * DEG * 0.035, 1e-12);
    NEAR(wr, 0.05 + 2 * DEG * 0.035, 1e-12);
    /* v_l is clipped to [0, 0.1] m/s. */
    step(bp, 0.5, 0.0);
    step(bp, 0.5, 0.0);
    ballpush_wheel_speeds(bp, &wl, &wr);
    NEAR(0.5 * (wl + wr), 0.1, 1e-12);
    step(bp, -0.5, 0.0);
    step(bp, -0.5, 0.0);
    ballpush_wheel_speeds(bp, &wl, &wr);
    NEAR(0.5 * (wl + wr), 0.0, 1e-12);
    ballpush_destroy(bp);
}

/* v_w(k) = v_w(k-1) + a_w, clipped to +-10 deg/s, reported as x[3]. With v_l = 0 the heading
 * grows by T w_k per step, less dt (w_k - w_{k-1}) / 2 for the wheel ramp inside the first
 * 10 ms sub-step (each change is far below a dt = 0.02 m/s). */
static void test_vw_integration_and_clip(void **unused)
{
    ballpush_t *bp = make(0, 0);
    place(bp, 0.0, 0.0, 0.0, 0.55, 0.0);
    static const double aw_deg[] = {2, 2, 2, 2, 2, 2, -2, -2, 2, -2, -2};
    static const double vw_deg[] = {2, 4, 6, 8, 10, 10, 8, 6, 8, 6, 4};
    const double T = 0.2, dt = 0.01;
    double heading = 0, prev = 0;
    for (int k = 0; k < 11; k++) {
        step(bp, 0.0, aw_deg[k] * DEG);
        double x[BALLPUSH_NSTATE];
        ballpush_observe(bp, x);
        NEAR(x[BALLPUSH_VW], vw_deg[k] * DEG, 1e-12);
        NEAR(ballpush_vw(bp), vw_deg[k] * DEG, 1e-12);
        double w = vw_deg[k] * DEG;
        heading += T * w - dt * (w - prev) / 2;
        prev = w;
    }
    field_pose_t r;
    ballpush_get_poses(bp, &r, NULL);
    NEAR(r.theta, heading, ANG_TOL);
    /* Clipping the other way. */
    for (int k = 0; k < 20; k++)
        step(bp, 0.0, -2 * DEG);
    NEAR(ballpush_vw(bp), -10 * DEG, 1e-12);
    /* A new episode starts with v_w = 0. */
    place(bp, 0.0, 0.0, 0.0, 0.55, 0.0);
    NEAR(ballpush_vw(bp), 0.0, 0);
    ballpush_destroy(bp);
}

/* Nothing touches the ball: it stays exactly where it is, over 25 steps of the robot standing and
 * then driving away. */
static void test_ball_at_rest_stays(void **unused)
{
    ballpush_t *bp = make(0, 0);
    place(bp, -0.2, 0.2, PI, 0.55, 0.0);
    field_point_t b0, b;
    ballpush_get_poses(bp, NULL, &b0);
    for (int k = 0; k < 25; k++) {
        env_step_t st = step(bp, k < 10 ? 0.0 : 0.05, 0.0);
        assert_int_equal(st.terminal, 0);
    }
    ballpush_get_poses(bp, NULL, &b);
    assert_true(b.x == b0.x && b.y == b0.y);
    NEAR(b.x, 0.55, POS_TOL);
    ballpush_destroy(bp);
}

/* A run from set poses, straight ahead at 0.1 m/s until the episode ends (at most 100 steps):
 * it must end, with a goal or without one as expected. The caller destroys bp. */
typedef struct {
    ballpush_t *bp;
    env_step_t st; /* the last step's result */
    int n;         /* the steps it took */
} run_t;

static run_t drive_to_end(double rx, double ry, double rth, double bx, double by, int goal)
{
    run_t r = {.bp = make(0, 0)};
    place(r.bp, rx, ry, rth, bx, by);
    while (r.n < 100) {
        r.st = step(r.bp, 0.1, 0.0);
        r.n++;
        if (r.st.terminal)
            break;
    }
    assert_int_equal(r.st.terminal, 1);
    assert_int_equal(r.st.goal, goal);
    return r;
}

/* The robot behind the ball on the goal axis drives straight: the flat face pushes the ball
 * along x, it crosses the line at y = 0 and the reward is eq. (1)'s K (1.1 - 0) = 11. The robot
 * needs 1.9 s to reach the ball and the ball 0.2 m more to the line: about 20 steps. */
static void test_push_into_goal_centre(void **unused)
{
    run_t run = drive_to_end(0.30, 0.0, 0.0, 0.55, 0.0, 1);
    assert_true(run.n >= 18 && run.n <= 25);
    double y = ballpush_last_goal_y(run.bp);
    NEAR(y, 0.0, 1e-4);
    NEAR(run.st.reward, 10.0 * (1.1 - fabs(y) / 0.075), 1e-12);
    NEAR(run.st.reward, 11.0, 0.02);
    NEAR(run.st.agent_reward[0], run.st.reward, 0);
    NEAR(run.st.agent_reward[1], run.st.reward, 0);
    /* A finished episode does not move on. */
    field_pose_t r0, r1;
    ballpush_get_poses(run.bp, &r0, NULL);
    env_step_t after = step(run.bp, 0.1, 0.0);
    ballpush_get_poses(run.bp, &r1, NULL);
    assert_int_equal(after.terminal, 1);
    assert_int_equal(after.goal, 1);
    NEAR(after.reward, 0.0, 0);
    assert_true(r0.x == r1.x && r0.y == r1.y);
    ballpush_destroy(run.bp);
}

/* Off-centre push with the flat face: the contact normal is the face normal, so the ball still
 * runs along x and scores at its own y = 0.04: reward 10 (1.1 - 0.04 / 0.075) = 5.667. */
static void test_push_off_centre_flat_face(void **unused)
{
    run_t run = drive_to_end(0.30, 0.01, 0.0, 0.55, 0.04, 1);
    double y = ballpush_last_goal_y(run.bp);
    NEAR(y, 0.04, 1e-3);
    NEAR(run.st.reward, 10.0 * (1.1 - y / 0.075), 1e-12);
    NEAR(run.st.reward, 10.0 * (1.1 - 0.04 / 0.075), 0.15);
    ballpush_destroy(run.bp);
}

/* Pushed over the goal line outside the posts (y = 0.2): the episode ends, no goal, the
 * non-goal reward. */
static void test_ball_out_beside_goal(void **unused)
{
    run_t run = drive_to_end(0.30, 0.2, 0.0, 0.55, 0.2, 0);
    assert_true(run.n < 60);
    assert_true(isnan(ballpush_last_goal_y(run.bp)));
    NEAR(run.st.reward, ballpush_reward_step(ballpush_true_state(run.bp), ballpush_preset(run.bp)),
         1e-12);
    assert_true(run.st.reward < 0);
    field_point_t b;
    ballpush_get_poses(run.bp, NULL, &b);
    assert_true(b.x >= 0.75);
    ballpush_destroy(run.bp);
}

/* The robot drives at the side line from y = 0 at 0.1 m/s: its centre reaches y = 0.5 after
 * (0.5 + 0.0025) / 0.1 = 5.025 s, i.e. in control step 26, which ends the episode. */
static void test_robot_leaves_field(void **unused)
{
    run_t run = drive_to_end(0.0, 0.0, PI / 2, 0.55, 0.0, 0);
    assert_int_equal(run.n, 26);
    assert_int_equal(ballpush_steps(run.bp), 26);
    field_pose_t r;
    ballpush_get_poses(run.bp, &r, NULL);
    assert_true(r.y >= 0.5 && r.y < 0.5 + 0.011);
    ballpush_destroy(run.bp);
}

/* The ball pushed over the side line ends the episode too. */
static void test_ball_leaves_side(void **unused)
{
    run_t run = drive_to_end(0.0, 0.32, PI / 2, 0.0, 0.44, 0);
    field_pose_t r;
    field_point_t b;
    ballpush_get_poses(run.bp, &r, &b);
    assert_true(b.y >= 0.5);
    assert_true(r.y < 0.5);
    ballpush_destroy(run.bp);
}

/* The step cap ends an episode unsuccessfully. */
static void test_step_cap(void **unused)
{
    ballpush_t *bp = make(0, 5);
    place(bp, 0.0, 0.0, 0.0, 0.55, 0.0);
    for (int k = 1; k <= 5; k++) {
        env_step_t st = step(bp, 0.0, 0.0);
        assert_int_equal(st.terminal, k == 5);
        assert_int_equal(st.goal, 0);
    }
    ballpush_destroy(bp);
}

/* Observations for set poses (noise off) against hand computation, signs as Fig. 2:
 * gamma > 0 ball to the robot's left, phi > 0 goal to the left of the robot->ball line. */
static void test_observation_set_poses(void **unused)
{
    ballpush_t *bp = make(0, 0);
    env_t env = ballpush_env(bp);
    assert_int_equal(env.nstate, 4);
    assert_int_equal(env.ncmd, 2);
    assert_int_equal(env.nrewards, 2);
    struct {
        double rx, ry, rth, bx, by;
        double rho, gamma, phi;
    } c[] = {
        /* straight ahead, behind and aligned with the goal */
        {0.25, 0.0, 0.0, 0.55, 0.0, 0.3, 0.0, 0.0},
        /* robot turned 0.3 rad right: ball to its left */
        {0.25, 0.0, -0.3, 0.55, 0.0, 0.3, 0.3, 0.0},
        /* robot turned 0.3 rad left: ball to its right */
        {0.25, 0.0, 0.3, 0.55, 0.0, 0.3, -0.3, 0.0},
        /* robot above the axis facing +x: ball to the right, goal left of the push line */
        {0.25, 0.1, 0.0, 0.55, 0.0, sqrt(0.1), -atan2(0.1, 0.3), atan2(0.1, 0.3)},
        /* robot below the axis facing the ball: goal right of the push line */
        {0.35, -0.2, 45 * DEG, 0.55, 0.0, sqrt(0.08), 0.0, -45 * DEG},
        /* ball 90 deg to the right and robot far away: both clipped */
        {-0.6, 0.0, PI / 2, 0.55, 0.0, 1.0, -45 * DEG, 0.0},
        /* ball beside the robot, goal behind the push line: phi clipped */
        {0.55, -0.2, PI / 2, 0.55, 0.0, 0.2, 0.0, -45 * DEG},
    };
    for (unsigned i = 0; i < sizeof c / sizeof c[0]; i++) {
        place(bp, c[i].rx, c[i].ry, c[i].rth, c[i].bx, c[i].by);
        double x[BALLPUSH_NSTATE];
        env.ops->observe(env.self, x);
        NEAR(x[BALLPUSH_RHO], c[i].rho, 1e-6);
        NEAR(x[BALLPUSH_GAMMA], c[i].gamma, 1e-6);
        NEAR(x[BALLPUSH_PHI], c[i].phi, 1e-6);
        NEAR(x[BALLPUSH_VW], 0.0, 0);
    }
    ballpush_destroy(bp);
}

/* A non-goal step's reward: -(rho/1 + |gamma|/(pi/4) + |phi|/(pi/4)) of the state after the
 * step; the robot stands still, so that is the set pose's state. */
static void test_reward_non_goal_step(void **unused)
{
    ballpush_t *bp = make(0, 0);
    place(bp, 0.25, 0.1, 0.2, 0.55, 0.0);
    env_step_t st = step(bp, 0.0, 0.0);
    double rho = sqrt(0.1), gamma = -atan2(0.1, 0.3) - 0.2, phi = atan2(0.1, 0.3);
    double want = -(rho / 1.0 + fabs(gamma) / (PI / 4) + fabs(phi) / (PI / 4));
    NEAR(st.reward, want, 1e-6);
    NEAR(st.reward, -1.3902, 1e-3);
    NEAR(st.agent_reward[0], st.reward, 0);
    NEAR(st.agent_reward[1], st.reward, 0);
    assert_int_equal(st.terminal, 0);
    assert_int_equal(st.goal, 0);
    ballpush_destroy(bp);
}

/* Start poses after reset lie in the preset's region: ball at (0.55, 0), robot 0.2..0.6 m behind
 * it within +-45 deg of -x, heading within +-30 deg of the ball; all inside the field. */
static void test_reset_start_region(void **unused)
{
    ballpush_t *bp = make(0, 0);
    rl_rng_t rng;
    rl_rng_seed(&rng, 7);
    double min_d = 1, max_d = 0, max_bear = 0;
    for (int i = 0; i < 500; i++) {
        ballpush_reset(bp, &rng);
        field_pose_t r;
        field_point_t b;
        ballpush_get_poses(bp, &r, &b);
        NEAR(b.x, 0.55, POS_TOL);
        NEAR(b.y, 0.0, POS_TOL);
        double d = hypot(r.x - b.x, r.y - b.y);
        double bear = ballpush_wrap_angle(atan2(r.y - b.y, r.x - b.x) - PI);
        ballpush_state_t s = ballpush_true_state(bp);
        assert_true(d >= 0.2 - POS_TOL && d <= 0.6 + POS_TOL);
        assert_true(fabs(bear) <= 45 * DEG + ANG_TOL);
        assert_true(fabs(s.gamma) <= 30 * DEG + ANG_TOL);
        assert_true(fabs(r.x) < 0.75 && fabs(r.y) < 0.5);
        assert_int_equal(ballpush_steps(bp), 0);
        NEAR(ballpush_vw(bp), 0.0, 0);
        min_d = fmin(min_d, d);
        max_d = fmax(max_d, d);
        max_bear = fmax(max_bear, fabs(bear));
    }
    assert_true(min_d < 0.22 && max_d > 0.58 && max_bear > 40 * DEG); /* the region is covered */
    ballpush_destroy(bp);
}

/* FNV-1a over raw bytes. */
static uint64_t hash_bytes(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* Three episodes of random DRL actions with noise on, hashing every observation, reward and
 * true pose. */
static uint64_t scenario_hash(ballpush_t *bp, uint64_t seed)
{
    const ballpush_preset_t *p = ballpush_preset(bp);
    env_t env = ballpush_env(bp);
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);
    uint64_t h = 14695981039346656037ull;
    for (int e = 0; e < 3; e++) {
        env.ops->reset(env.self, &rng);
        for (int k = 0; k < 150; k++) {
            double cmd[BALLPUSH_NCMD] = {
                ballpush_preset_vl_level(p, 7, (int)rl_rng_below(&rng, 7)),
                ballpush_preset_aw_level(p, (int)rl_rng_below(&rng, 3))};
            env_step_t st;
            env.ops->step(env.self, cmd, &rng, &st);
            double x[BALLPUSH_NSTATE];
            env.ops->observe(env.self, x);
            field_pose_t r;
            field_point_t b;
            ballpush_get_poses(bp, &r, &b);
            h = hash_bytes(h, x, sizeof x);
            h = hash_bytes(h, &st.reward, sizeof st.reward);
            h = hash_bytes(h, &st.terminal, sizeof st.terminal);
            h = hash_bytes(h, &r, sizeof r);
            h = hash_bytes(h, &b, sizeof b);
            if (st.terminal)
                break;
        }
    }
    return h;
}

/* Same seed, same episodes bit for bit: in a second instance, and in the same instance after
 * other episodes (the world is rebuilt at each reset). A different seed differs. */
static void test_same_seed_same_episodes(void **unused)
{
    ballpush_t *a = make(1, 0), *b = make(1, 0);
    uint64_t ha = scenario_hash(a, 42);
    uint64_t hb = scenario_hash(b, 42);
    assert_true(ha == hb);
    (void)scenario_hash(b, 1234);
    assert_true(scenario_hash(b, 42) == ha);
    assert_true(scenario_hash(a, 43) != ha);
    ballpush_destroy(a);
    ballpush_destroy(b);
}

/* Noise on: the observation is near the true state but not equal to it; noise off: equal. */
static void test_noise_switch(void **unused)
{
    ballpush_t *noisy = make(1, 0), *clean = make(0, 0);
    rl_rng_t r1, r2;
    rl_rng_seed(&r1, 5);
    rl_rng_seed(&r2, 5);
    int differs = 0;
    for (int i = 0; i < 20; i++) {
        ballpush_reset(noisy, &r1);
        ballpush_reset(clean, &r2);
        double xn[BALLPUSH_NSTATE], xc[BALLPUSH_NSTATE];
        ballpush_observe(noisy, xn);
        ballpush_observe(clean, xc);
        ballpush_state_t s = ballpush_true_state(clean);
        NEAR(xc[BALLPUSH_RHO], s.rho, 1e-12);
        NEAR(xc[BALLPUSH_GAMMA], s.gamma, 1e-12);
        NEAR(xc[BALLPUSH_PHI], s.phi, 1e-12);
        ballpush_state_t sn = ballpush_true_state(noisy);
        NEAR(xn[BALLPUSH_RHO], sn.rho, 0.05);
        NEAR(xn[BALLPUSH_GAMMA], sn.gamma, 0.2);
        differs += xn[BALLPUSH_RHO] != sn.rho;
    }
    assert_true(differs >= 19);
    ballpush_destroy(noisy);
    ballpush_destroy(clean);
}

/* The task is feasible within the command limits: a scripted controller on the true poses (drive
 * to a point 8 cm behind the ball on the ball-goal line, turning on the spot when the heading
 * error is over 0.3 rad, then push) scores from nearly every random start, noise on. */
static void test_scripted_controller_scores(void **unused)
{
    ballpush_t *bp = make(1, 0);
    const ballpush_preset_t *p = ballpush_preset(bp);
    rl_rng_t rng;
    rl_rng_seed(&rng, 3);
    int goals = 0;
    const int n = 100;
    for (int e = 0; e < n; e++) {
        ballpush_reset(bp, &rng);
        int pushing = 0;
        for (;;) {
            field_pose_t r;
            field_point_t b;
            ballpush_get_poses(bp, &r, &b);
            double gx = p->target_x - b.x, gy = p->target_y - b.y, gn = hypot(gx, gy);
            double ax = b.x - 0.08 * gx / gn, ay = b.y - 0.08 * gy / gn;
            if (!pushing && hypot(ax - r.x, ay - r.y) < 0.03)
                pushing = 1;
            double tx = pushing ? b.x : ax, ty = pushing ? b.y : ay;
            double err = ballpush_wrap_angle(atan2(ty - r.y, tx - r.x) - r.theta);
            double want = 2.5 * err, vw = ballpush_vw(bp);
            double aw = want > vw ? p->aw_step : (want < vw ? -p->aw_step : 0.0);
            double cmd[BALLPUSH_NCMD] = {fabs(err) > 0.3 ? 0.0 : 0.1 * cos(err), aw};
            env_step_t st;
            ballpush_step(bp, cmd, &rng, &st);
            if (st.terminal) {
                goals += st.goal;
                break;
            }
        }
    }
    assert_true(goals >= 95);
    ballpush_destroy(bp);
}

static void test_create_and_set_poses_reject(void **unused)
{
    ballpush_t *bp = NULL;
    ballpush_preset_t p = ballpush_default_preset();
    p.robot_mass = 0;
    assert_int_equal(ballpush_create(&p, &bp), RL_ERR_ARG);
    assert_null(bp);
    assert_int_equal(ballpush_create(NULL, NULL), RL_ERR_ARG);
    assert_int_equal(ballpush_create(NULL, &bp), RL_OK);
    place(bp, 0.1, 0.1, 0.0, 0.55, 0.0);
    field_pose_t out = {0.8, 0.0, 0.0}, on_ball = {0.51, 0.0, 0.0};
    field_point_t ball = {0.55, 0.0}, ball_out = {0.0, 0.6};
    field_pose_t ok = {0.0, 0.0, 0.0};
    assert_int_equal(ballpush_set_poses(bp, &out, &ball), RL_ERR_ARG);
    assert_int_equal(ballpush_set_poses(bp, &ok, &ball_out), RL_ERR_ARG);
    assert_int_equal(ballpush_set_poses(bp, &on_ball, &ball), RL_ERR_ARG);
    field_pose_t r;
    ballpush_get_poses(bp, &r, NULL);
    NEAR(r.x, 0.1, POS_TOL); /* unchanged */
    NEAR(r.y, 0.1, POS_TOL);
    ballpush_destroy(bp);
    ballpush_destroy(NULL);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_drive_straight),
    cmocka_unit_test(test_turn_on_the_spot),
    cmocka_unit_test(test_command_to_wheels),
    cmocka_unit_test(test_vw_integration_and_clip),
    cmocka_unit_test(test_ball_at_rest_stays),
    cmocka_unit_test(test_push_into_goal_centre),
    cmocka_unit_test(test_push_off_centre_flat_face),
    cmocka_unit_test(test_ball_out_beside_goal),
    cmocka_unit_test(test_robot_leaves_field),
    cmocka_unit_test(test_ball_leaves_side),
    cmocka_unit_test(test_step_cap),
    cmocka_unit_test(test_observation_set_poses),
    cmocka_unit_test(test_reward_non_goal_step),
    cmocka_unit_test(test_reset_start_region),
    cmocka_unit_test(test_same_seed_same_episodes),
    cmocka_unit_test(test_noise_switch),
    cmocka_unit_test(test_scripted_controller_scores),
    cmocka_unit_test(test_create_and_set_poses_reject))
