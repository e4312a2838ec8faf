"""The project's SARSA(lambda) learner with Gaussian RBF features, from Python.

train() runs drl-train's runs of one of the project's problems (the same configuration, seeds
and C code, so the same episode returns bit for bit); learn() runs the same learner and schemes
(crl, drl, drl-ca, drl-ca-inc, drl-lenient) on a Gymnasium environment or a PettingZoo
ParallelEnv of the user's, with Discrete actions and a finite Box observation.
"""
import numpy as np

from . import _core

SCHEMES = ("crl", "drl", "drl-ca", "drl-ca-inc", "drl-lenient")


def train(problem, scheme, preset="paper", seed=1, runs=1, episodes=None, options=None):
    """drl-train --problem PROBLEM --scheme SCHEME --preset PRESET --seed SEED --runs RUNS
    [--episodes N] [--OPTION VALUE ...], in this process. Returns a dict of arrays (runs x
    episodes): global_return, agent_return (x agents), steps, goal, gave_up, explore,
    paper_index; seeds (each run's seed), agents (names)."""
    return _core.train(problem, scheme, preset, int(seed), int(runs), int(episodes or 0),
                       options)


def _box(space, what):
    from gymnasium import spaces
    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        raise ValueError(f"{what}: a one-dimensional Box observation wanted, not {space}")
    return np.asarray(space.low, float), np.asarray(space.high, float)


def _discrete(space, what):
    from gymnasium import spaces
    if not isinstance(space, spaces.Discrete):
        raise ValueError(f"{what}: Discrete actions wanted, not {space}")
    return int(space.n), int(space.start)


def _max_steps(env, max_steps):
    if max_steps is not None:
        return int(max_steps)
    for obj in (env, getattr(env, "unwrapped", env)):
        spec = getattr(obj, "spec", None)
        if spec is not None and spec.max_episode_steps:
            return int(spec.max_episode_steps)
        if getattr(obj, "max_episode_steps", None):
            return int(obj.max_episode_steps)
    raise ValueError("the environment has no step limit: give max_steps=")


def learn(env, scheme="crl", episodes=100, max_steps=None, cores=10, seed=1, low=None,
          high=None, reward="own", **params):
    """Trains the project's learner on `env` for `episodes` episodes and returns the episode
    records (the dict of train(), one run).

    env: a gymnasium.Env with a Discrete action space (scheme "crl": one agent over its
    actions) or a MultiDiscrete one (the drl schemes: one agent per component), or a
    pettingzoo ParallelEnv whose agents have Discrete actions (the drl schemes; the learners
    see the first agent's observation; an
    episode is scored by the infos' "joint_reward" when they have one, else by the sum of the
    agents' rewards).
    The observation must be a one-dimensional Box with finite bounds (or give low=, high=);
    cores: RBF centres per dimension (a number or one per dimension). reward="own" lets each
    PettingZoo agent learn from its own reward, "joint" all from their sum. max_steps: the
    episode cap (default the environment's limit). params: alpha, lam, gamma, trace,
    explore, epsilon, epsilon_decay, tau0, dec (as drl-train's options).
    The first reset is seeded with `seed`, later ones continue the environment's generator."""
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, not {scheme!r}")
    if reward not in ("own", "joint"):
        raise ValueError(f"reward must be 'own' or 'joint', not {reward!r}")
    parallel = hasattr(env, "possible_agents")
    seeded = [False]

    def seed_once():
        if seeded[0]:
            return None
        seeded[0] = True
        return int(seed)

    if parallel:
        names = list(env.possible_agents)
        box = _box(env.observation_space(names[0]), "observation")
        acts = [_discrete(env.action_space(a), f"agent {a}") for a in names]

        def reset():
            obs, _ = env.reset(seed=seed_once())
            return obs[names[0]]

        def step(a):
            obs, rew, term, trunc, info = env.step({n: a[i] + acts[i][1]
                                                    for i, n in enumerate(names)})
            r = [float(rew.get(n, 0.0)) for n in names]
            x = obs[names[0]] if names[0] in obs else np.zeros(box[0].shape)
            joint = info.get(names[0], {}).get("joint_reward")
            return (x, float(sum(r) if joint is None else joint), r, any(term.values()),
                    any(trunc.values()) and not any(term.values()))
    else:
        from gymnasium import spaces
        box = _box(env.observation_space, "observation")
        if isinstance(env.action_space, spaces.MultiDiscrete):
            nvec = np.asarray(env.action_space.nvec).ravel()
            start = np.asarray(getattr(env.action_space, "start", np.zeros_like(nvec))).ravel()
            acts = [(int(n), int(s)) for n, s in zip(nvec, start)]
        else:
            acts = [_discrete(env.action_space, "action")]
        multi = len(acts) > 1 or isinstance(env.action_space, spaces.MultiDiscrete)

        def reset():
            obs, _ = env.reset(seed=seed_once())
            return obs

        def step(a):
            act = np.array([a[i] + acts[i][1] for i in range(len(a))]) if multi else a[0] + acts[0][1]
            obs, r, term, trunc, _ = env.step(act)
            return obs, float(r), [float(r)] * len(a), bool(term), bool(trunc) and not term

    if (scheme == "crl") != (len(acts) == 1):
        raise ValueError(f"scheme {scheme} over {len(acts)} agents: crl takes one Discrete "
                         "action, the drl schemes a MultiDiscrete one or a PettingZoo "
                         "environment's agents")
    lo = box[0] if low is None else np.asarray(low, float)
    hi = box[1] if high is None else np.asarray(high, float)
    if lo.shape != box[0].shape or hi.shape != box[0].shape:
        raise ValueError(f"low and high must have {box[0].size} values, one per observation "
                         "dimension")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("the observation's Box bounds must be finite (the RBF grid spans "
                         "them): give low= and high=")
    nc = np.broadcast_to(np.asarray(cores, float), lo.shape)
    return _core.learn(reset, step, list(lo), list(hi), list(nc), [n for n, _ in acts], scheme,
                       int(episodes), _max_steps(env, max_steps), seed=int(seed),
                       own_rewards=reward == "own", **params)
