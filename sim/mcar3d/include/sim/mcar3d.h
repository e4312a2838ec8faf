/* The extended 3-D mountain car (Taylor et al. 2008; Leottau et al. 2016, section 3.1).
 *
 * A car on the surface h(x, y) = sin(3x) + sin(3y) must reach x >= goal and y >= goal. Per
 * control step and per axis p in {x, y}, with command component F in [-1, 1]:
 *   v <- (v + force * F - gravity * cos(3 p)) * friction,  v clipped to [-vel_max, vel_max]
 *   p <- p + v,  then the wall rule, then p clipped to [pos_min, pos_max]
 * Wall rules: MCAR3D_WALL_EITHER (authors' code): v = 0 whenever p <= pos_min or p >= pos_max
 * after the move; MCAR3D_WALL_OUTWARD (RL-Library): v = 0 only when at a bound and moving out.
 * The command (F_x, F_y) is divided by its Euclidean norm when normalise_command is set, so a
 * diagonal action pushes 1/sqrt(2) per axis (for CRL-9a and for DRL's joint command alike).
 *
 * State/observation: [x, xdot, y, ydot] (the RBF grid's dimension order).
 * Rewards: global r = 0 at the joint goal, else -1; agent x: 0 if x >= goal else -1; agent y
 * likewise. The episode ends at the joint goal; the step cap is the runner's. */
#ifndef SIM_MCAR3D_H
#define SIM_MCAR3D_H

#include "sim/env.h"

typedef enum { MCAR3D_WALL_EITHER = 0, MCAR3D_WALL_OUTWARD = 1 } mcar3d_wall_t;

typedef struct {
    double force;       /* 0.001 */
    double gravity;     /* 0.0025 (the paper's text says 0.025: a typo; the authors' code and the 2-D task use 0.0025) */
    double friction;    /* speed factor per step: 0.999 in the authors' code, 1 textbook */
    double pos_min, pos_max; /* -1.2, 0.6 */
    double vel_max;     /* 0.07 */
    double goal;        /* 0.5 */
    mcar3d_wall_t wall;
    double start_x, start_y; /* -pi/6 (the bottom of the hill) */
    double start_noise; /* half-width of a uniform offset added to the start positions (0) */
    int normalise_command; /* 1 */
} mcar3d_params_t;

typedef struct {
    mcar3d_params_t p;
    double x, xdot, y, ydot;
} mcar3d_t;

/* The authors' conventions (friction 0.999, either-wall rule): the `paper` preset's physics. */
mcar3d_params_t mcar3d_params_paper(void);
/* Taylor / RL-Library conventions (no friction, outward-wall rule). */
mcar3d_params_t mcar3d_params_textbook(void);

void mcar3d_init(mcar3d_t *car, const mcar3d_params_t *p);

/* The env_t view of a car (nstate 4, ncmd 2, nrewards 2: the agents' own rewards; the shaped
 * ones follow them in agent_reward). The car must outlive it. */
env_t mcar3d_env(mcar3d_t *car);

/* One step with command (fx, fy); fills out (rewards, terminal, goal): mcar3d_command, then
 * mcar3d_advance; the rewards are mcar3d_reward's, the end of the episode is both coordinates
 * at the goal. */
void mcar3d_step(mcar3d_t *car, double fx, double fy, env_step_t *out);

/* The two halves of mcar3d_step, for a caller that applies one of a few fixed commands many
 * times (the vector environment): mcar3d_command turns a command into the one the car
 * applies (scaled to unit length under normalise_command; a zero command stays zero), and
 * mcar3d_advance applies such a command and says which coordinates are at the goal. */
enum { MCAR3D_GOAL_X = 1, MCAR3D_GOAL_Y = 2, MCAR3D_GOAL_BOTH = 3 };
void mcar3d_command(const mcar3d_params_t *p, double *fx, double *fy);
int mcar3d_advance(mcar3d_t *car, double fx, double fy);

/* The rewards of a step whose coordinates at the goal are `goals` (mcar3d_advance's bits):
 * index -1 the joint-goal reward (0 at both, else -1; env_step_t.reward); 0 and 1 the x and
 * y agents' own (0 at their coordinate's goal, else -1; the paper's DRL rewards); 2 and 3 the
 * shaped ones, the mean of the agent's own and the joint-goal reward (0, -0.5 or -1: each
 * agent keeps its own signal and is paid for the joint goal too). env_step_t.agent_reward
 * holds all four. */
#define MCAR3D_REWARD_SHAPED 2 /* the index of the x agent's shaped reward; y's is one more */
static inline double mcar3d_reward(int goals, int index)
{
    double joint = goals == MCAR3D_GOAL_BOTH ? 0.0 : -1.0;
    if (index < 0)
        return joint;
    double own = goals & (index % 2 ? MCAR3D_GOAL_Y : MCAR3D_GOAL_X) ? 0.0 : -1.0;
    return index < MCAR3D_REWARD_SHAPED ? own : 0.5 * (own + joint);
}

#endif
