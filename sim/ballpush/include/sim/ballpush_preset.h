/* The one set of numbers of the ball-pushing problem (Leottau et al. 2016, section 3.2, Tables 1
 * and 3): field, MiaBot Pro robot, golf ball, start poses, timing, noise, state, action ranges
 * and the reward (eq. 1): the world and the task, not how it is learnt (the RBF grid, action
 * counts and learning parameters are host/train/problem_ballpush.c's). Every program, test and
 * benchmark of the problem reads them from ballpush_default_preset(); change a field of the
 * returned struct, never the defaults in place, so adding a field never breaks a caller (the
 * b2DefaultWorldDef style).
 *
 * Units: SI (m, kg, s, rad) unless a name says otherwise; the paper's mm and degrees appear only
 * as comments here. Frames: sim/field.h. Plain C, no Box2D: the robot link can use it. */
#ifndef SIM_BALLPUSH_PRESET_H
#define SIM_BALLPUSH_PRESET_H

#ifdef __cplusplus
extern "C" {
#endif

#define BALLPUSH_NSTATE 4       /* [rho, gamma, phi, v_w] */
#define BALLPUSH_NCMD 2         /* [v_l, a_w] */
#define BALLPUSH_NREWARDS 2     /* one per DRL agent (v_l, a_w); the reward is common */

/* State vector indices (observation order). */
enum { BALLPUSH_RHO = 0, BALLPUSH_GAMMA = 1, BALLPUSH_PHI = 2, BALLPUSH_VW = 3 };
/* Command vector indices. */
enum { BALLPUSH_CMD_VL = 0, BALLPUSH_CMD_AW = 1 };

typedef struct {
    /* --- Field (sim/field.h frame) --- */
    double field_length;     /* m along x; 1.5 */
    double field_width;      /* m along y; 1.0 */
    double goal_half_width;  /* m, goal centre to post; also the reward's gpSize; 0.075 */
    double target_x, target_y; /* the goal centre (phi's target); (0.75, 0) */
    double ball_start_x, ball_start_y; /* 200 mm in front of the goal centre: (0.55, 0) */

    /* --- Robot: MiaBot Pro --- */
    double robot_size;       /* m, side of the square body; 0.075 */
    double robot_mass;       /* kg; 0.55. For reference: the simulated robot is kinematic (its
                                motors hold the wheel speeds against the ball), see ballpush.h */
    double wheel_diameter;   /* m; 0.052 (for converting to wheel rad/s or encoder units) */
    double wheelbase;        /* m, wheel to wheel; 0.070 */
    double wheel_speed_max;  /* m/s, each wheel's ground speed is clipped to +-this; 1.0 */
    double wheel_accel_max;  /* m/s^2, each wheel's speed changes by at most this; 2.0 */
    double robot_friction;   /* Coulomb coefficient of the robot face against the ball; 0.2 */
    double robot_restitution; /* 0.0 */

    /* --- Ball: golf ball --- */
    double ball_diameter;    /* m; 0.0427 */
    double ball_mass;        /* kg; 0.046 */
    double ball_inertia_factor; /* translational mass multiplier of a rolling ball: 1 + I/(m r^2),
                                   7/5 for a solid sphere, so a push accelerates it as a rolling
                                   ball, not as a sliding disc; 1.4 */
    double ball_rolling_mu;  /* rolling-resistance coefficient: ground friction force
                                mu * m * g (b2FrictionJoint); 0.05 -> deceleration 0.35 m/s^2 */
    double ball_spin_mu;     /* resistance to spin about the vertical, torque mu * m * g * r;
                                0.05 */
    double ball_friction;    /* Coulomb coefficient ball-robot (Box2D mixes sqrt(a*b)); 0.2 */
    double ball_restitution; /* ball-robot bounce (Box2D takes the max of the two); 0.3 */
    double restitution_threshold; /* m/s, impacts slower than this do not bounce; 0.01 */
    double gravity;          /* m/s^2, for the friction forces only (the world is top-down); 9.81 */

    /* --- Start of an episode: robot behind the ball, the ball between robot and goal --- */
    double start_dist_min, start_dist_max; /* m, robot centre to ball centre, uniform; 0.2, 0.6 */
    double start_bearing_max; /* rad, robot's bearing seen from the ball, uniform within
                                 +-this of the -x direction; 45 deg */
    double start_heading_max; /* rad, heading = direction to the ball + uniform +-this; 30 deg */

    /* --- Timing --- */
    double control_period;   /* s, one env step; 0.2 (the authors' value) */
    int substeps;            /* physics steps per control step; 20 (100 Hz) */
    int velocity_iterations; /* Box2D solver; 8 */
    int position_iterations; /* Box2D solver; 3 */
    int max_steps;           /* control steps per episode before it ends unsuccessfully; 500 */

    /* --- Noise (Gaussian; drawn from the rng passed to reset/step) --- */
    int noise;               /* 1: observation and actuation noise on (default); 0: off */
    double obs_pos_sigma;    /* m, on each tracked x, y of robot and ball (camera); 0.003 */
    double obs_theta_sigma;  /* rad, on the tracked robot heading; 1.5 deg */
    double act_wheel_sigma;  /* m/s, absolute, on each wheel's commanded speed, drawn once per
                                control step, independently per wheel; 0.001 */
    double act_wheel_rel_sigma; /* relative part: sigma = abs + rel * |commanded speed|; 0.02.
                                At 0.1 m/s that is 3 mm/s per wheel, i.e. a turn-rate error of
                                about 3.5 deg/s (the whole v_w range is +-10 deg/s) */

    /* --- Commands (Table 1) --- */
    double vl_min, vl_max;   /* m/s, linear speed, clipped; 0, 0.1 (0..100 mm/s) */
    double aw_step;          /* rad/s added to v_w per control step by a_w = +-1 level;
                                the paper's "2 deg/s^2" read as deg/s per step: 2 deg/s */
    int aw_levels;           /* a_w actions {-aw_step, 0, +aw_step}; 3 */

    /* --- State (Table 1): observations are clipped to [state_lo, state_hi]; the commanded
     * v_w itself is clipped to [state_lo[3], state_hi[3]] (+-10 deg/s); the reward normalises
     * by state_hi[0..2] (rho_max 1 m, gamma_max = phi_max = 45 deg). --- */
    double state_lo[BALLPUSH_NSTATE];
    double state_hi[BALLPUSH_NSTATE];

    /* --- Reward, eq. (1): goal: reward_k * (reward_goal_offset - |P_bg| / goal_half_width);
     * otherwise -(rho/rho_max + |gamma|/gamma_max + |phi|/phi_max) --- */
    double reward_k;           /* 10 */
    double reward_goal_offset; /* 1.1 */
} ballpush_preset_t;

/* The paper's problem as described above. */
ballpush_preset_t ballpush_default_preset(void);

/* Checks a preset: positive sizes and masses, substeps >= 1 with the wheel speed limit moving
 * at most 1 cm per physics step (half of Box2D's translation limit, see sim/world2d), a
 * start region inside the field and clear of the ball, and ranges lo < hi. Returns RL_OK (0)
 * or RL_ERR_ARG. */
int ballpush_preset_check(const ballpush_preset_t *p);

/* Value of v_l action level i of n (evenly spaced over [vl_min, vl_max], both ends; n >= 2). */
double ballpush_preset_vl_level(const ballpush_preset_t *p, int n, int i);

/* Value of a_w action level i of aw_levels: (i - (aw_levels - 1) / 2) * aw_step, so for 3
 * levels -aw_step, 0, +aw_step. */
double ballpush_preset_aw_level(const ballpush_preset_t *p, int i);

#ifdef __cplusplus
}
#endif

#endif
