"""PettingZoo ParallelEnvs for the decentralized (DRL) views of the C simulators: one agent per
command component, each observing the joint state, each with its own reward as in the paper
(reward="own") or all with the joint-goal (global) reward (reward="joint"). The problem's own
options of drl-train go in options: for the mountain car options={"reward": "shaped"} pays each
agent the mean of its own and the joint-goal reward, as drl-train --reward shaped."""
import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from .. import _core
from .render import FieldCanvas, McarCanvas

_U64 = np.iinfo(np.uint64).max


class CoreParallelEnv(ParallelEnv):
    """The agents of drl-train's `drl` scheme of a problem (names and action counts from the
    preset). reset(seed=s) seeds the C generator from a generator seeded with s;
    options={"rng_seed": n} seeds it with n itself. Agents leave `agents` when the episode
    ends (terminated at the goal or failure, truncated at the step cap). Every step's info
    holds "joint_reward", the problem's global reward (what reward="joint" gives every agent,
    and what decrl.learn scores an episode by)."""

    metadata = {"render_modes": ["rgb_array"], "name": "decrl_parallel", "render_fps": 5}

    def __init__(self, problem, preset="paper", options=None, reward="own", render_mode=None):
        if reward not in ("own", "joint"):
            raise ValueError(f"reward must be 'own' or 'joint', not {reward!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: this environment has "
                             f"{', '.join(self.metadata['render_modes'])}")
        self.core = _core.Env(problem, "drl", preset, options)
        conf = self.core.info()
        agents = self.core.agents()
        self.possible_agents = [name for name, _, _ in agents]
        self.agents = []
        self.commands = {name: cmds for name, _, cmds in agents}
        self._obs_space = spaces.Box(conf["low"], conf["high"], dtype=np.float64)
        self._act_spaces = {name: spaces.Discrete(n) for name, n, _ in agents}
        self.max_episode_steps = conf["max_steps"]
        self.joint = reward == "joint"
        self.render_mode = render_mode
        self._rng = np.random.default_rng()
        self._canvas = None
        self._frames = 0

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return self._obs_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return self._act_spaces[agent]

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            for i, a in enumerate(self.possible_agents):
                self._act_spaces[a].seed(seed + i)
        options = options or {}
        c_seed = options.get("rng_seed")
        if c_seed is None:
            c_seed = int(self._rng.integers(0, _U64, dtype=np.uint64, endpoint=True))
        self.core.rng_seed(int(c_seed))
        obs = self.core.reset()
        self.agents = list(self.possible_agents)
        return {a: obs.copy() for a in self.agents}, {a: {} for a in self.agents}

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions missing for agents {missing}")
        obs, own, joint, term, trunc = self.core.step_agents([actions[a] for a in self.agents])
        names = self.agents
        rewards = {a: (joint if self.joint else r) for a, r in zip(names, own)}
        out = ({a: obs.copy() for a in names}, rewards, {a: term for a in names},
               {a: trunc for a in names}, {a: {"joint_reward": joint} for a in names})
        if term or trunc:
            self.agents = []
        return out

    def state(self):
        return self.core.observe()

    def render(self):
        if self.render_mode == "camera_rgb_array":
            from .. import _camera  # OpenCV: loaded only for this
            self._frames += 1
            return _camera.camera_frame(self.core.poses(), frame=self._frames - 1)
        if self.render_mode != "rgb_array":
            return None
        if self._canvas is None:
            field = self.core.field()
            conf = self.core.info()
            self._canvas = (McarCanvas(conf["low"][0], conf["high"][0]) if field is None
                            else FieldCanvas(field))
        pose = self.core.poses()
        if pose is None:
            obs = self.core.observe()
            return self._canvas.frame(obs[0], obs[2])
        return self._canvas.frame(pose)

    def close(self):
        pass


class MountainCar3DParallelEnv(CoreParallelEnv):
    """The two 3-D mountain car agents x and y (3 actions each: neutral, minus, plus); own
    reward: 0 once the agent's own coordinate has reached the goal, else -1."""

    metadata = dict(CoreParallelEnv.metadata, name="decrl_mountain_car_3d_v0", render_fps=50)

    def __init__(self, preset="paper", options=None, reward="own", render_mode=None):
        super().__init__("mcar3d", preset, options, reward, render_mode)


class BallPushingParallelEnv(CoreParallelEnv):
    """The two ball-pushing agents v_l (7 actions in the paper preset, 5 in authors) and a_w
    (3); their own reward is the common reward of eq. (1), as in the paper. render_mode
    "camera_rgb_array": the synthetic overhead camera's frame (as BallPushingEnv)."""

    metadata = dict(CoreParallelEnv.metadata, name="decrl_ball_pushing_v0",
                    render_modes=["rgb_array", "camera_rgb_array"])

    def __init__(self, preset="paper", noise=True, options=None, reward="own", render_mode=None):
        opts = dict(options or {}, noise="on" if noise else "off")
        super().__init__("ballpush", preset, opts, reward, render_mode)


class DribblingParallelEnv(CoreParallelEnv):
    """The three dribbling agents vx, vy, vtheta (17 actions each), each with its own reward."""

    metadata = dict(CoreParallelEnv.metadata, name="decrl_dribbling_v0")

    def __init__(self, noise=True, options=None, reward="own", render_mode=None):
        opts = dict(options or {}, noise="on" if noise else "off")
        super().__init__("dribbling", "paper", opts, reward, render_mode)
