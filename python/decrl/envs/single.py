"""Gymnasium environments over the project's C simulators (decrl._core.Env): the centralized
(CRL) views, one Discrete action per step from the scheme's joint action list."""
import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from .render import FieldCanvas, McarCanvas

_U64 = np.iinfo(np.uint64).max


class CoreEnv(_core.Env, gym.Env):
    """A problem as drl-train configures it (problem, scheme, preset, options as drl-train's
    long options, e.g. {"noise": "off"}), behind the Gymnasium API. step() is one C call that
    returns the whole 5-tuple; the episode's step cap (drl-train's --max-steps, the paper's
    limit) ends it as truncated. reset(seed=...) seeds the C generator from np_random;
    reset(options={"rng_seed": n}) seeds it with n itself (drl-eval seeds episode e of a
    --seed S evaluation with decrl._core.derive_seed(derive_seed(S, 2), e))."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, problem, scheme, preset="paper", options=None, render_mode=None):
        _core.Env.__init__(self, problem, scheme, preset, options)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: this environment has "
                             f"{', '.join(self.metadata['render_modes'])}")
        conf = self.info()
        ((_, nactions, commands),) = self.agents()  # CRL: one agent over the joint actions
        self.commands = commands  # the command values of each joint action
        self.observation_space = spaces.Box(conf["low"], conf["high"], dtype=np.float64)
        self.action_space = spaces.Discrete(nactions)
        self.max_episode_steps = conf["max_steps"]
        self.render_mode = render_mode
        self._canvas = None
        self._frames = 0

    def reset(self, *, seed=None, options=None):
        gym.Env.reset(self, seed=seed)
        options = options or {}
        unknown = set(options) - {"rng_seed"}
        if unknown:
            raise ValueError(f"reset options: unknown {sorted(unknown)} (known: rng_seed)")
        c_seed = options.get("rng_seed")
        if c_seed is None:
            c_seed = int(self.np_random.integers(0, _U64, dtype=np.uint64, endpoint=True))
        self.rng_seed(int(c_seed))
        return _core.Env.reset(self), {}

    def render(self):
        if self.render_mode == "camera_rgb_array":
            from .. import _camera  # OpenCV: loaded only for this
            self._frames += 1
            return _camera.camera_frame(self.poses(), frame=self._frames - 1)
        if self.render_mode != "rgb_array":
            return None
        if self._canvas is None:
            field = self.field()
            if field is None:
                conf = self.info()
                self._canvas = McarCanvas(conf["low"][0], conf["high"][0])
            else:
                self._canvas = FieldCanvas(field)
        pose = self.poses()
        if pose is None:  # the mountain car: its position is the observation's x and y
            obs = self.observe()
            return self._canvas.frame(obs[0], obs[2])
        return self._canvas.frame(pose)


class MountainCar3DEnv(CoreEnv):
    """The 3-D mountain car (observation x, xdot, y, ydot), CRL-5a (actions=5: neutral, west,
    east, south, north) or CRL-9a (actions=9, with the diagonals); reward -1 per step until the
    joint goal x, y >= 0.5; 5000 steps at most. preset paper (the authors' friction and walls)
    or textbook."""

    def __init__(self, actions=5, preset="paper", options=None, render_mode=None):
        if actions not in (5, 9):
            raise ValueError(f"actions must be 5 or 9 (CRL-5a, CRL-9a), not {actions!r}")
        super().__init__("mcar3d", f"crl{actions}", preset, options, render_mode)


class BallPushingEnv(CoreEnv):
    """MiaBot ball-pushing (observation rho, gamma, phi, v_w), the CRL view: 15 joint actions
    v_l x a_w; preset paper or authors; noise=False turns off the camera and actuation noise.
    render_mode "rgb_array" draws the field from above, "camera_rgb_array" gives the synthetic
    overhead camera's 640 x 480 frame (the tracker's view: perspective, lighting, pixel
    noise)."""

    metadata = {"render_modes": ["rgb_array", "camera_rgb_array"], "render_fps": 5}

    def __init__(self, preset="paper", noise=True, options=None, render_mode=None):
        opts = dict(options or {}, noise="on" if noise else "off")
        super().__init__("ballpush", "crl", preset, opts, render_mode)


class DribblingEnv(CoreEnv):
    """Ball-dribbling with an omnidirectional robot (observation rho, gamma, phi), the coarse
    CRL view: 125 joint actions vx x vy x vtheta (5 levels each), learning the sum of the three
    agents' rewards; noise=False turns off the actuator noise."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(self, noise=True, options=None, render_mode=None):
        opts = dict(options or {}, noise="on" if noise else "off")
        super().__init__("dribbling", "crl5", "paper", opts, render_mode)
