"""decrl.envs: the Gymnasium, PettingZoo and vector environments over the C simulators, checked
by the libraries' own checkers and against the C programs (drl-eval's recorded episodes)."""
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import decrl.envs as E
from decrl import _core
from decrl.logs import constants, events, import_types

from conftest import program, run

_U64 = np.iinfo(np.uint64).max

SINGLE = [(env_id, {}) for env_id in E.IDS] + [
    ("decrl/BallPushing-v0", {"noise": False}),
    ("decrl/BallPushing-authors-v0", {"noise": False}),
    ("decrl/Dribbling-v0", {"noise": False}),
]


@pytest.mark.parametrize("env_id,kwargs", SINGLE)
def test_check_env_passes_without_warnings(env_id, kwargs):
    env = gymnasium.make(env_id, render_mode="rgb_array", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    space = env.observation_space
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    # the paper's episode limit is the truncation: the step cap in force is drl-train's
    assert env.unwrapped.max_episode_steps == {"decrl/MountainCar3D-5a-v0": 5000,
                                               "decrl/MountainCar3D-9a-v0": 5000}.get(
        env_id, env.unwrapped.max_episode_steps)
    obs, _ = env.reset(seed=3)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for _ in range(20):
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        assert space.contains(obs)
        if term or trunc:
            break
    # the drawing follows the simulation (the car or robot has moved)
    assert not np.array_equal(env.render(), first)


def test_action_counts_of_the_views():
    assert gymnasium.make("decrl/MountainCar3D-5a-v0").action_space.n == 5
    assert gymnasium.make("decrl/MountainCar3D-9a-v0").action_space.n == 9
    # the CRL ball pusher: 5 speeds x 3 turn rates in both presets (the DRL v_l agent of the
    # paper preset has 7 speeds)
    assert gymnasium.make("decrl/BallPushing-v0").action_space.n == 5 * 3
    assert gymnasium.make("decrl/BallPushing-authors-v0").action_space.n == 5 * 3
    assert gymnasium.make("decrl/Dribbling-v0").action_space.n == 5 ** 3


def test_mcar3d_reward_and_truncation_at_the_paper_limit():
    env = gymnasium.make("decrl/MountainCar3D-5a-v0")
    env.reset(seed=0)
    steps, total = 0, 0.0
    while True:
        _, r, term, trunc, _ = env.step(0)  # neutral: the car never leaves the valley
        steps += 1
        total += r
        if term or trunc:
            break
    assert (steps, total, term, trunc) == (5000, -5000.0, False, True)


def test_seeded_reset_draws_the_c_generator_from_np_random():
    a = gymnasium.make("decrl/BallPushing-v0").unwrapped
    b = gymnasium.make("decrl/BallPushing-v0").unwrapped
    o1, _ = a.reset(seed=11)
    # the C seed is np_random's first 64-bit draw: seeding the C generator with it by hand
    # gives the same start and the same noisy steps
    c_seed = int(seeding.np_random(11)[0].integers(0, _U64, dtype=np.uint64, endpoint=True))
    o2, _ = b.reset(options={"rng_seed": c_seed})
    assert np.array_equal(o1, o2)
    for act in (0, 5, 14, 3):
        assert np.array_equal(a.step(act)[0], b.step(act)[0])
    o3, _ = a.reset(seed=12)
    assert not np.array_equal(o1, o3)
    with pytest.raises(ValueError, match="unknown .*rng_sed"):
        a.reset(options={"rng_sed": 1})


PARALLEL = [
    (E.MountainCar3DParallelEnv, {}, {"x": 3, "y": 3}),
    (E.BallPushingParallelEnv, {}, {"v_l": 7, "a_w": 3}),
    (E.BallPushingParallelEnv, {"preset": "authors", "noise": False}, {"v_l": 5, "a_w": 3}),
    (E.DribblingParallelEnv, {}, {"vx": 17, "vy": 17, "vtheta": 17}),
]


@pytest.mark.parametrize("cls,kwargs,counts", PARALLEL)
def test_parallel_envs_pass_pettingzoo_tests(cls, kwargs, counts):
    env = cls(**kwargs)
    assert {a: env.action_space(a).n for a in env.possible_agents} == counts
    parallel_api_test(cls(**kwargs), num_cycles=100)
    parallel_seed_test(lambda: cls(**kwargs))


def test_mcar3d_agents_own_rewards_and_the_joint_option():
    own = E.MountainCar3DParallelEnv()
    joint = E.MountainCar3DParallelEnv(reward="joint")
    own.reset(seed=2)
    joint.reset(seed=2)
    seen = set()
    rng = np.random.default_rng(0)
    for _ in range(3000):
        acts = {a: int(rng.integers(3)) for a in own.agents}
        _, ro, _, tr, info = own.step(acts)
        _, rj, _, _, _ = joint.step(acts)
        g = info["x"]["joint_reward"]
        # own: 0 once the agent's own coordinate is at the goal, else -1 (paper, eq. 3)
        assert ro["x"] in (-1.0, 0.0) and ro["y"] in (-1.0, 0.0)
        assert rj == {"x": g, "y": g} and g == -1.0  # no joint goal yet in 3000 random steps
        seen.add((ro["x"], ro["y"]))
        if tr["x"]:
            break
    assert (-1.0, -1.0) in seen
    with pytest.raises(ValueError, match="reward must be"):
        E.MountainCar3DParallelEnv(reward="shared")


def test_vector_env_matches_single_envs_and_autoresets_next_step():
    n, steps = 6, 9
    vec = gymnasium.make_vec("decrl/BallPushing-v0", num_envs=n,
                             vectorization_mode="vector_entry_point",
                             options={"max-steps": 4})
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs, _ = vec.reset(seed=5)
    seeds = seeding.np_random(5)[0].integers(0, _U64, size=n, dtype=np.uint64, endpoint=True)
    singles = [E.BallPushingEnv(options={"max-steps": 4}) for _ in range(n)]
    want = [s.reset(options={"rng_seed": int(c)})[0] for s, c in zip(singles, seeds)]
    assert np.array_equal(obs, np.array(want))
    rng = np.random.default_rng(1)
    ended = np.zeros(n, bool)
    for t in range(steps):
        acts = rng.integers(0, 15, size=n)
        obs, rew, term, trunc, _ = vec.step(acts)
        for i, s in enumerate(singles):
            if ended[i]:  # next-step autoreset: a new episode, reward 0, no flags
                o, r, te, tr = _core.Env.reset(s), 0.0, False, False
            else:
                o, r, te, tr, _ = s.step(int(acts[i]))
            assert np.array_equal(obs[i], o) and rew[i] == r
            assert (term[i], trunc[i]) == (te, tr)
        ended = term | trunc
        if t == 3:  # the cap of 4 steps truncates every episode that did not end before
            assert ended.all()
    with pytest.raises(ValueError, match="outside 0..14"):
        vec.step(np.full(n, 15))


def _pumping_actions(actions):
    """{(sign of the x push, sign of the y push): action} of the mountain car with `actions`
    actions, found by stepping a car at rest once with each action."""
    table = {}
    for a in range(actions):
        env = E.MountainCar3DEnv(actions=actions)
        o0, _ = env.reset(seed=0)
        o1 = env.step(a)[0]
        rest = E.MountainCar3DEnv(actions=actions)
        rest.reset(seed=0)
        n = rest.step(0)[0]  # action 0 is neutral: gravity alone
        table[(int(np.sign(round(o1[1] - n[1], 12))), int(np.sign(round(o1[3] - n[3], 12))))] = a
    return table


@pytest.mark.parametrize("actions,preset", [(9, "paper"), (5, "paper"), (9, "textbook")])
def test_mountain_car_vector_env_matches_single_envs(actions, preset):
    """The vector environment's own mountain-car loop (commands normalised once per action)
    against single environments: the same observations, rewards and flags, bit for bit, over
    episodes that reach the goal, time out and reset on the next step."""
    n, cap = 6, 300
    table = _pumping_actions(actions)
    assert table[(0, 0)] == 0 and len(table) == actions
    opts = {"max-steps": cap}
    vec = gymnasium.make_vec(f"decrl/MountainCar3D-{actions}a-v0", num_envs=n,
                             vectorization_mode="vector_entry_point", preset=preset,
                             options=opts)
    obs, _ = vec.reset(seed=11)
    seeds = seeding.np_random(11)[0].integers(0, _U64, size=n, dtype=np.uint64, endpoint=True)
    singles = [E.MountainCar3DEnv(actions=actions, preset=preset, options=opts)
               for _ in range(n)]
    want = [s.reset(options={"rng_seed": int(c)})[0] for s, c in zip(singles, seeds)]
    assert np.array_equal(obs, np.array(want))
    rng = np.random.default_rng(3)
    ended = np.zeros(n, bool)
    goals = truncations = 0
    for t in range(3 * cap):
        # push with the velocity (energy pumping) on both axes where the table has the pair,
        # else on x and y in turn (on y alone once x is at the goal); the second half of the
        # cars takes random actions (and times out)
        acts = []
        for i, o in enumerate(obs):
            sx, sy = (1 if o[1] >= 0 else -1), (1 if o[3] >= 0 else -1)
            on_x = o[0] < 0.5 and (o[2] >= 0.5 or t % 2)
            a = table.get((sx, sy), table[(sx, 0)] if on_x else table[(0, sy)])
            acts.append(int(rng.integers(0, actions)) if i >= n // 2 else a)
        obs, rew, term, trunc, _ = vec.step(np.array(acts))
        for i, s in enumerate(singles):
            if ended[i]:
                o, r, te, tr = _core.Env.reset(s), 0.0, False, False
            else:
                o, r, te, tr, _ = s.step(acts[i])
            assert np.array_equal(obs[i], o) and rew[i] == r
            assert (term[i], trunc[i]) == (te, tr)
        goals += int(term.sum())
        truncations += int(trunc.sum())
        ended = term | trunc
    assert goals > 0 and truncations > 0, (goals, truncations)  # both ends of an episode were exercised
    assert set(np.unique(rew)) <= {-1.0, 0.0}


def _eval_steps(log):
    drl, C = import_types(), constants()
    eps = {}
    for _, _, data in events(str(log), {C.DRL_CHANNEL_EVAL_STEP}):
        m = drl.eval_step_t.decode(data)
        eps.setdefault(m.episode, []).append(m)
    return [sorted(v, key=lambda m: m.step) for _, v in sorted(eps.items())]


@pytest.mark.parametrize("problem,scheme,env_id,kwargs,extra", [
    ("mcar3d", "crl9", "decrl/MountainCar3D-9a-v0", {}, []),
    ("ballpush", "crl", "decrl/BallPushing-v0", {"noise": False}, ["--noise", "off"]),
    ("dribbling", "crl5", "decrl/Dribbling-v0", {"noise": False}, ["--noise", "off"]),
])
def test_replays_drl_eval_episodes_bit_for_bit(tmp_path, problem, scheme, env_id, kwargs, extra):
    """drl-eval's random-policy episodes, recorded step by step, replayed in the Python
    environment: episode e of --seed S runs on the generator seeded with
    derive(derive(S, 2), e), and its logged commands give the same observations, rewards and
    poses to the last bit. (Without noise the policy's tie-breaking draws, which share
    drl-eval's generator, do not touch the simulation.)"""
    log = tmp_path / "eval.lcmlog"
    r = run([program("drl-eval"), "--problem", problem, "--random", scheme, "--episodes", 2,
             "--seed", 77, "--quiet", "--log", log, *extra])
    assert r.returncode == 0, r.stderr
    env = gymnasium.make(env_id, **kwargs).unwrapped
    index = {tuple(c): a for a, c in enumerate(env.commands)}
    episodes = _eval_steps(log)
    assert len(episodes) == 2
    for e, steps in enumerate(episodes):
        seed = _core.derive_seed(_core.derive_seed(77, 2), e)
        obs, _ = env.reset(options={"rng_seed": seed})
        assert np.array_equal(obs, np.array(steps[0].state))
        for m in steps[1:]:
            obs, _, term, trunc, _ = env.step(index[tuple(m.cmd)])
            assert np.array_equal(obs, np.array(m.state)), (e, m.step)
            assert env.rewards()[0] == m.reward
            pose = env.poses()
            if pose is not None:
                assert pose == (*m.robot, *m.ball)
        assert term == bool(m.terminal) or trunc
        assert len(steps) - 1 in (env.max_episode_steps, env.info()["steps"])


def _train_returns(log):
    drl, C = import_types(), constants()
    rows = [drl.episode_t.decode(d) for _, _, d in events(str(log), {C.DRL_CHANNEL_EPISODE})]
    rows.sort(key=lambda m: m.episode)
    return (np.array([m.global_return for m in rows]),
            np.array([list(m.agent_return) for m in rows]), np.array([m.steps for m in rows]))


@pytest.mark.parametrize("problem,scheme,episodes", [
    ("mcar3d", "drl", 6), ("ballpush", "drl-ca", 12), ("dribbling", "drl-lenient", 4)])
def test_train_gives_drl_trains_returns_bit_for_bit(tmp_path, problem, scheme, episodes):
    import decrl
    log = tmp_path / "train.lcmlog"
    r = run([program("drl-train"), "--problem", problem, "--scheme", scheme, "--runs", 1,
             "--episodes", episodes, "--seed", 4242, "--quiet", "--log", log])
    assert r.returncode == 0, r.stderr
    ret, agent, steps = _train_returns(log)
    got = decrl.train(problem, scheme, seed=4242, episodes=episodes)
    assert got["global_return"].shape == (1, episodes)
    assert np.array_equal(got["global_return"][0], ret)  # exact, not approximate
    assert np.array_equal(got["agent_return"][0], agent)
    assert np.array_equal(got["steps"][0], steps)


def test_gymnasium_make_finds_the_ids_through_the_module_name():
    """In a fresh interpreter with only gymnasium imported, "decrl.envs:ID" registers and
    makes the environment (Gymnasium 1.x loads no plugin entry points, so the bare id needs
    `import decrl.envs` first)."""
    import subprocess
    import sys
    code = ("import gymnasium, sys\n"
            "env = gymnasium.make('decrl.envs:decrl/MountainCar3D-9a-v0')\n"
            "assert env.action_space.n == 9 and 'decrl' in sys.modules\n"
            "vec = gymnasium.make_vec('decrl.envs:decrl/Dribbling-v0', num_envs=3,\n"
            "                         vectorization_mode='vector_entry_point')\n"
            "assert vec.reset(seed=1)[0].shape == (3, 3)\n")
    r = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_vector_reset_mask_resets_only_those_environments():
    vec = gymnasium.make_vec("decrl/BallPushing-v0", num_envs=4,
                             vectorization_mode="vector_entry_point")
    twin = gymnasium.make_vec("decrl/BallPushing-v0", num_envs=4,
                              vectorization_mode="vector_entry_point")
    start, _ = vec.reset(seed=8)
    twin.reset(seed=8)
    acts = np.array([1, 4, 7, 10])
    moved, *_ = vec.step(acts)
    twin.step(acts)
    mask = np.array([True, False, True, False])
    obs, _ = vec.reset(options={"reset_mask": mask})
    assert np.array_equal(obs[~mask], moved[~mask])  # untouched
    assert not np.array_equal(obs[mask], moved[mask])
    # the environments left running keep their generators: their next noisy step is the
    # one their twins take without any reset
    after, *_ = vec.step(acts)
    ref, *_ = twin.step(acts)
    assert np.array_equal(after[~mask], ref[~mask])


@pytest.mark.parametrize("cls", [E.BallPushingEnv, E.DribblingEnv])
def test_the_step_cap_truncates_rather_than_terminates(cls):
    env = cls(noise=False, options={"max-steps": 3})
    still = env.commands.index(tuple([0.0] * len(env.commands[0])))  # standing still
    env.reset(seed=4)
    flags = [env.step(still)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def _magenta_centre(img):
    """Centre (column, row) of the robot's magenta front patch in an RGB frame."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    rows, cols = np.nonzero((r > 150) & (b > 150) & (g < 100))
    assert cols.size > 20, "no magenta patch in the frame"
    return cols.mean(), rows.mean()


def test_ballpush_camera_frames_show_the_robot_where_it_is():
    from decrl import _camera
    left = _camera.camera_frame((-0.3, 0.0, 0.0, 0.2, 0.1))
    right = _camera.camera_frame((0.3, 0.0, 0.0, 0.2, 0.1))
    assert left.shape == (480, 640, 3) and left.dtype == np.uint8
    (cl, rl), (cr, rr) = _magenta_centre(left), _magenta_centre(right)
    # field +x is image right (the camera 2 m up, focal 700 px: 0.6 m is about 210 px)
    assert 150 < cr - cl < 270 and abs(rr - rl) < 15
    env = gymnasium.make("decrl/BallPushing-v0", render_mode="camera_rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (480, 640, 3)
    pe = E.BallPushingParallelEnv(render_mode="camera_rgb_array")
    pe.reset(seed=1)
    assert pe.render().shape == (480, 640, 3)
    with pytest.raises(ValueError, match="has rgb_array$"):
        E.MountainCar3DParallelEnv(render_mode="camera_rgb_array")


def test_mountain_car_agents_learn_from_the_problems_reward_option():
    """options={"reward": "shaped"} (drl-train's --reward) sets what each agent of the
    ParallelEnv is paid: the mean of its own reward and the joint-goal reward: -0.5 for the
    x agent once x is at the goal (y not), -1 for the y agent, joint -1."""
    env = E.MountainCar3DParallelEnv(options={"reward": "shaped"})
    obs, _ = env.reset(seed=0)
    seen = set()
    for _ in range(3000):
        o = obs["x"]
        push = 1 if o[1] >= 0 else -1  # pump x with its velocity; y stays neutral
        ax = next(a for a, c in enumerate(env.commands["x"]) if c[0] == push)
        obs, r, _, _, info = env.step({"x": ax, "y": 0})
        seen.add((o[0] >= 0.5, r["x"], r["y"], info["x"]["joint_reward"]))
        if not env.agents:
            break
    assert (False, -1.0, -1.0, -1.0) in seen
    assert any(tuple(r) == (-0.5, -1.0, -1.0) for _, *r in seen)  # x arrived, y did not
    assert {r[1] for r in seen} <= {-1.0, -0.5} and {r[2] for r in seen} == {-1.0}
