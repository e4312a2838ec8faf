"""Gymnasium vector environments over decrl._core.VecEnv: num_envs C simulators of one
configuration stepped in one C call (NumPy arrays in and out, no Python loop over the
environments), with next-step autoreset."""
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _core

_U64 = np.iinfo(np.uint64).max


class CoreVectorEnv(_core.VecEnv, VectorEnv):
    """num_envs copies of a one-agent (CRL) scheme of a problem. step(actions) takes one
    action index per environment and returns (obs (num_envs, nstate) float64, rewards,
    terminated, truncated, {}); an environment whose episode ended at the previous step is
    reset instead of stepped (AutoresetMode.NEXT_STEP: reward 0, flags false).
    reset(seed=s) seeds every environment's C generator from np_random;
    reset(options={"reset_mask": mask}) resets only where mask is true, each environment
    continuing its own generator (as an autoreset does; with seed= as well, all are seeded
    anew)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, problem, scheme, num_envs, preset="paper", options=None):
        _core.VecEnv.__init__(self, problem, scheme, num_envs, preset, options)
        low, high, nactions = self.bounds()
        self.num_envs = num_envs
        self.single_observation_space = spaces.Box(low, high, dtype=np.float64)
        self.single_action_space = spaces.Discrete(nactions)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None

    def reset(self, *, seed=None, options=None):
        VectorEnv.reset(self, seed=seed)
        options = options or {}
        unknown = set(options) - {"reset_mask"}
        if unknown:
            raise ValueError(f"reset options: unknown {sorted(unknown)} (known: reset_mask)")
        mask = options.get("reset_mask")
        if seed is not None or mask is None:
            self.rng_seed(self.np_random.integers(0, _U64, size=self.num_envs, dtype=np.uint64,
                                                  endpoint=True))
        return _core.VecEnv.reset(self, mask), {}


def _noise(noise, options):
    return dict(options or {}, noise="on" if noise else "off")


class MountainCar3DVectorEnv(CoreVectorEnv):
    """num_envs 3-D mountain cars (decrl.envs.MountainCar3DEnv's actions, preset)."""

    def __init__(self, num_envs, actions=5, preset="paper", options=None):
        if actions not in (5, 9):
            raise ValueError(f"actions must be 5 or 9 (CRL-5a, CRL-9a), not {actions!r}")
        super().__init__("mcar3d", f"crl{actions}", num_envs, preset, options)


class BallPushingVectorEnv(CoreVectorEnv):
    """num_envs ball-pushing fields (decrl.envs.BallPushingEnv's preset, noise)."""

    def __init__(self, num_envs, preset="paper", noise=True, options=None):
        super().__init__("ballpush", "crl", num_envs, preset, _noise(noise, options))


class DribblingVectorEnv(CoreVectorEnv):
    """num_envs dribbling fields (decrl.envs.DribblingEnv's noise)."""

    def __init__(self, num_envs, noise=True, options=None):
        super().__init__("dribbling", "crl5", num_envs, "paper", _noise(noise, options))
