"""decrl.learn: the project's SARSA(lambda) + RBF learner and schemes on environments of the
user's (Gymnasium and PettingZoo), checked on a corridor whose best return is known."""
import gymnasium
import numpy as np
import pytest
from gymnasium import spaces

import decrl
import decrl.envs as E


class Corridor(gymnasium.Env):
    """Position 0..L-1 on a line, start 0, goal L-1; actions 0 left, 1 stay, 2 right (or, as
    MultiDiscrete, one such action per axis of a grid); -1 per step. The best return from
    the start is -(L-1) per axis (the goal of the grid: every coordinate at L-1)."""

    def __init__(self, length=6, dims=1, limit=60):
        self.length, self.dims, self.limit = length, dims, limit
        self.observation_space = spaces.Box(0.0, length - 1.0, (dims,), np.float64)
        self.action_space = spaces.Discrete(3) if dims == 1 else spaces.MultiDiscrete([3] * dims)
        self.max_episode_steps = limit

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = np.zeros(self.dims)
        self.t = 0
        return self.x.copy(), {}

    def step(self, action):
        a = np.atleast_1d(np.asarray(action))
        self.x = np.clip(self.x + a - 1, 0, self.length - 1)
        self.t += 1
        done = bool(np.all(self.x == self.length - 1))
        return self.x.copy(), -1.0, done, not done and self.t >= self.limit, {}


def test_crl_learns_the_shortest_walk():
    r = decrl.learn(Corridor(), "crl", episodes=150, cores=6, seed=3, epsilon=0.05)
    steps = r["steps"][0]
    assert r["global_return"].shape == (1, 150)
    assert np.array_equal(r["global_return"][0], -steps.astype(float))
    # the best walk is 5 steps; late episodes are near it (epsilon 0.05 * 0.99^e explores
    # little by then), and better than the first ones
    assert steps[-20:].mean() <= 6.0 and steps.min() == 5
    assert r["goal"][0][-20:].all()


def test_learning_is_reproducible_from_the_seed():
    a = decrl.learn(Corridor(), "crl", episodes=30, cores=6, seed=9)
    b = decrl.learn(Corridor(), "crl", episodes=30, cores=6, seed=9)
    c = decrl.learn(Corridor(), "crl", episodes=30, cores=6, seed=10)
    assert np.array_equal(a["global_return"], b["global_return"])
    assert not np.array_equal(a["global_return"], c["global_return"])


@pytest.mark.parametrize("scheme", ["drl", "drl-ca", "drl-lenient"])
def test_drl_schemes_on_a_multidiscrete_grid(scheme):
    r = decrl.learn(Corridor(length=4, dims=2), scheme, episodes=120, cores=4, seed=1)
    assert r["agents"] == ("agent", "agent") and r["agent_return"].shape == (1, 120, 2)
    steps = r["steps"][0]
    assert steps.min() >= 3  # both coordinates move at once: 3 steps at best
    assert steps[-20:].mean() < steps[:20].mean()


def test_pettingzoo_env_own_and_joint_rewards():
    own = decrl.learn(E.MountainCar3DParallelEnv(), "drl", episodes=2, cores=5, seed=2)
    joint = decrl.learn(E.MountainCar3DParallelEnv(), "drl", episodes=2, cores=5, seed=2,
                        reward="joint")
    # the joint reward is -1 a step until the joint goal, 0 on reaching it
    for r in (own, joint):
        want = -(r["steps"][0] - r["goal"][0]).astype(float)
        assert np.array_equal(r["global_return"][0], want)
    # own rewards: each agent stops paying once its coordinate is at the goal
    assert np.all(own["agent_return"][0] >= own["global_return"][0][:, None])
    assert np.array_equal(joint["agent_return"][0][:, 0], joint["global_return"][0])


def test_bad_environments_are_refused_by_name():
    with pytest.raises(ValueError, match="finite"):
        decrl.learn(gymnasium.make("CartPole-v1"), "crl", episodes=1)
    with pytest.raises(ValueError, match="Discrete actions"):
        decrl.learn(gymnasium.make("MountainCarContinuous-v0"), "crl", episodes=1)
    with pytest.raises(ValueError, match="crl takes one"):
        decrl.learn(Corridor(), "drl", episodes=1)
    with pytest.raises(ValueError, match="scheme must be"):
        decrl.learn(Corridor(), "sarsa", episodes=1)
    env = Corridor()
    del env.max_episode_steps
    with pytest.raises(ValueError, match="max_steps"):
        decrl.learn(env, "crl", episodes=1)


def test_an_exception_in_the_environment_reaches_the_caller():
    class Broken(Corridor):
        def step(self, action):
            raise RuntimeError("the robot fell over")

    with pytest.raises(RuntimeError, match="fell over"):
        decrl.learn(Broken(), "crl", episodes=3)
