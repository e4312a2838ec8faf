/* The LCM channel of every message, written once. The C and C++ programs include this header
 * (it comes with the drl_lcmtypes library); the Python tools import the same names from the
 * module drl_constants, which the build writes from this file and sim/field.h
 * (build/lcmtypes/python/drl_constants.py). A program's --channel options default to these. */
#ifndef DRL_CHANNELS_H
#define DRL_CHANNELS_H

#define DRL_CHANNEL_IMAGE "DRL_IMAGE"         /* image_t: camera frames (drl-camera, drl-field) */
#define DRL_CHANNEL_TRACK "DRL_TRACK"         /* track_t: drl-track's robot and ball poses */
#define DRL_CHANNEL_STATE "DRL_STATE"         /* state_t: drl-link's ball-pushing state */
#define DRL_CHANNEL_CMD "DRL_CMD"             /* cmd_t: the decision sent to the robot */
#define DRL_CHANNEL_SIM_POSE "DRL_SIM_POSE"   /* sim_pose_t: drl-field's true poses */
#define DRL_CHANNEL_RUN "DRL_RUN"             /* run_t: one per finished training run */
#define DRL_CHANNEL_EPISODE "DRL_EPISODE"     /* episode_t: one per training episode */
#define DRL_CHANNEL_EVAL "DRL_EVAL"           /* episode_t: one per greedy evaluation episode */
#define DRL_CHANNEL_EVAL_STEP "DRL_EVAL_STEP" /* eval_step_t: drl-eval's per-step trajectory */

#endif
