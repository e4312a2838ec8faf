#!/usr/bin/env bash
# The Python environments (decrl.envs) against Gymnasium's own, side by side in one run, one
# core (taskset to the first CPU when available), uniformly random actions drawn beforehand,
# episodes reset as they end: steps per second through gymnasium.make with its default
# wrappers, and of the vector environments at N = 256 (gymnasium.make_vec, vector entry
# point). Targets: the 3-D mountain car >= 5x MountainCar-v0; its vector environment at
# N = 256 >= 10 M steps/s; ball pushing >= LunarLander-v3 per step. LunarLander-v3 needs
# Box2D (requirements-bench.txt, which make bench installs into .venv from wheels); run
# without it (tools/bench.sh alone) the figure of the same
# machine's earlier measurement, 23.7 k steps/s, stands in (said so in the output).
# Rates are per second of the process's CPU time (one thread: per core-second), so that other
# work on the machine costs its share of the cores but not the figures; the wall-clock rates
# follow in brackets. PY_BENCH_SECONDS (default 2) is the CPU time spent on each environment.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${DRL_PYTHON:-$PWD/.venv/bin/python}
pin=()
if command -v taskset > /dev/null && taskset -c 0 true 2> /dev/null; then pin=(taskset -c 0); fi
"${pin[@]}" "$PY" - "${PY_BENCH_SECONDS:-2}" << 'PY'
import sys
import time

import gymnasium
import numpy as np

import decrl.envs  # noqa: F401  (registers the decrl/ ids)

SECONDS = float(sys.argv[1])
LUNAR_EARLIER = 23.7e3


def single(env_id, **kw):
    env = gymnasium.make(env_id, **kw)
    env.reset(seed=0)
    n = env.action_space.n
    acts = np.random.default_rng(0).integers(0, n, 1 << 16).tolist()
    step, reset = env.step, env.reset
    done, k, c0, w0 = 0, 0, time.process_time(), time.perf_counter()
    while True:
        for _ in range(2000):
            _, _, term, trunc, _ = step(acts[k & 0xFFFF])
            k += 1
            if term or trunc:
                reset()
        done += 2000
        t = time.process_time() - c0
        if t >= SECONDS:
            return done / t, done / (time.perf_counter() - w0)


def vector(env_id, num_envs=256, **kw):
    env = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                             **kw)
    env.reset(seed=0)
    n = env.single_action_space.n
    acts = np.random.default_rng(0).integers(0, n, (64, num_envs))
    step = env.step
    calls, c0, w0 = 0, time.process_time(), time.perf_counter()
    while True:
        for i in range(64):
            step(acts[i])
        calls += 64
        t = time.process_time() - c0
        if t >= SECONDS:
            return calls * num_envs / t, calls * num_envs / (time.perf_counter() - w0)


def row(name, rates):
    cpu, wall = rates
    print(f"  {name:40s} {cpu / 1e3:9.1f} k steps/s  ({wall / 1e3:.1f} k wall)")
    return cpu


print("python-envs: steps per CPU second, one core, random actions (gymnasium.make, default "
      "wrappers)")
mc = row("gymnasium MountainCar-v0", single("MountainCar-v0"))
row("gymnasium CartPole-v1", single("CartPole-v1"))
try:
    import Box2D  # noqa: F401
    lunar = row("gymnasium LunarLander-v3", single("LunarLander-v3"))
    lunar_note = "measured here"
except ImportError:
    lunar = LUNAR_EARLIER
    lunar_note = "Box2D missing: the earlier 23.7 k of this machine"
    print(f"  {'gymnasium LunarLander-v3':44s}    (not run: {lunar_note})")
m5 = row("decrl/MountainCar3D-5a-v0", single("decrl/MountainCar3D-5a-v0"))
row("decrl/MountainCar3D-9a-v0", single("decrl/MountainCar3D-9a-v0"))
bp = row("decrl/BallPushing-v0", single("decrl/BallPushing-v0"))
row("decrl/Dribbling-v0", single("decrl/Dribbling-v0"))
print("vector environments, N = 256 (make_vec, vector_entry_point)")
row("gymnasium CartPole-v1 (native vector)", vector("CartPole-v1"))
vm = row("decrl/MountainCar3D-5a-v0", vector("decrl/MountainCar3D-5a-v0"))
row("decrl/BallPushing-v0", vector("decrl/BallPushing-v0"))
ok = lambda c: "met" if c else "MISSED"  # noqa: E731
print(f"targets: mcar3d / MountainCar-v0 = {m5 / mc:.1f}x (>= 5: {ok(m5 >= 5 * mc)}); "
      f"vector mcar3d N=256 {vm / 1e6:.1f} M steps/s (>= 10 M: {ok(vm >= 10e6)}); "
      f"ballpush / LunarLander-v3 = {bp / lunar:.2f}x (>= 1, {lunar_note}: {ok(bp >= lunar)})")
PY
