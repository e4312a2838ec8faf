/* The hooks the two robot-and-ball problems (problem_ballpush.c, problem_dribbling.c) share,
 * written once. PROBLEM_FIELD_HOOKS(sim) defines, as statics of the including file:
 *   preset_of(cfg)      the SIM_preset_t inside the problem's parameters (SIM_problem_t, whose
 *                       member `preset` drl-train's options change before the workers start)
 *   set_option          the one option, --noise on|off (problem_noise_option)
 *   env_create          SIM_create on that preset, and SIM_env of it
 *   env_destroy         SIM_destroy
 *   poses               SIM_get_poses into robot x, y, theta and ball x, y (problem_pose5)
 *   control_period_s    the preset's control period
 *   field_option_names  {"noise", NULL}
 * and PROBLEM_FIELD_ENTRIES lists them in the problem_t.
 * for a simulator with SIM_t, SIM_create(const SIM_preset_t *, SIM_t **) returning 0 on
 * success, SIM_env(SIM_t *), SIM_destroy(SIM_t *) and
 * SIM_get_poses(const SIM_t *, field_pose_t *, field_point_t *). */
#ifndef TRAIN_PROBLEM_FIELD_H
#define TRAIN_PROBLEM_FIELD_H

#include "problem.h"

#define PROBLEM_FIELD_HOOKS(sim)                                                              \
    static sim##_preset_t *preset_of(const train_config_t *cfg)                               \
    {                                                                                         \
        return &((sim##_problem_t *)cfg->problem_params)->preset;                             \
    }                                                                                         \
    static int set_option(train_config_t *cfg, const char *name, const char *value, char *msg, \
                          size_t n)                                                           \
    {                                                                                         \
        return problem_noise_option(&preset_of(cfg)->noise, name, value, msg, n);             \
    }                                                                                         \
    static void *env_create(const train_config_t *cfg, env_t *env)                            \
    {                                                                                         \
        sim##_t *s = NULL;                                                                    \
        if (sim##_create(preset_of(cfg), &s) != 0)                                            \
            return NULL;                                                                      \
        *env = sim##_env(s);                                                                  \
        return s;                                                                             \
    }                                                                                         \
    static void env_destroy(void *handle) { sim##_destroy(handle); }                          \
    static int poses(void *handle, double *pose5)                                             \
    {                                                                                         \
        field_pose_t r;                                                                       \
        field_point_t b;                                                                      \
        sim##_get_poses(handle, &r, &b);                                                      \
        return problem_pose5(&r, &b, pose5);                                                  \
    }                                                                                         \
    static double control_period_s(const train_config_t *cfg)                                 \
    {                                                                                         \
        return preset_of(cfg)->control_period;                                                \
    }                                                                                         \
    static const char *const field_option_names[] = {"noise", NULL}

#define PROBLEM_FIELD_ENTRIES                                                                 \
    .set_option = set_option, .option_names = field_option_names, .env_create = env_create,   \
    .env_destroy = env_destroy, .poses = poses, .control_period_s = control_period_s

#endif
