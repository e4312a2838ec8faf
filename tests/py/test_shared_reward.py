"""drl-train --reward shared: every DRL agent learns from the joint-goal reward. Then each
agent's own return is the joint-goal return, so the paper's DRL index (the mean of the agents'
own returns) equals the joint-goal return episode by episode; with --reward own (the default)
the index is never below it and is above it in the episodes where one coordinate arrives
first. --reward shaped pays each agent the mean of its own and the joint-goal reward: its
return is (own + joint) / 2, so twice the shaped index less the joint-goal return is the mean
of the agents' own returns, a multiple of 0.5 between the joint-goal return and 0."""
import json

import numpy as np

from conftest import run
from decrl import logs


def train(drl_train, out, *extra):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 12,
             "--quiet", "--out", out, *extra])
    assert r.returncode == 0, r.stderr
    return logs.load([str(out)])[("mcar3d", "drl")]


def test_shared_reward_scores_every_agent_by_the_joint_goal(drl_train, tmp_path):
    own = train(drl_train, tmp_path / "own")
    shared = train(drl_train, tmp_path / "shared", "--reward", "shared")
    assert (shared.paper_index == shared.global_return).all()
    assert (own.paper_index >= own.global_return).all()
    assert (own.paper_index > own.global_return).any()
    # --reward own is the default: the same learning, episode by episode
    again = train(drl_train, tmp_path / "own2", "--reward", "own")
    assert (again.paper_index == own.paper_index).all()
    # the option is part of the configuration: recorded in the manifest
    m = json.loads((tmp_path / "shared" / "manifest.json").read_text())
    assert "--reward" in m["command"] and "shared" in m["command"]


def test_shaped_reward_is_the_mean_of_own_and_joint(drl_train, tmp_path):
    shaped = train(drl_train, tmp_path / "shaped", "--reward", "shaped")
    g = shaped.global_return
    own_mean = 2 * shaped.paper_index - g
    assert (own_mean >= g).all() and (own_mean <= 0).all()
    assert np.allclose(own_mean * 2, np.round(own_mean * 2))
    assert (shaped.paper_index > g).any()  # one coordinate arrived first somewhere
    # learning differs from both other rewards
    own = train(drl_train, tmp_path / "own")
    shared = train(drl_train, tmp_path / "shared", "--reward", "shared")
    assert not np.array_equal(shaped.global_return, own.global_return)
    assert not np.array_equal(shaped.global_return, shared.global_return)


def test_reward_option_errors(drl_train, tmp_path):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 1, "--episodes", 1,
             "--reward", "joint", "--quiet", "--out", tmp_path / "a"])
    assert r.returncode != 0 and "--reward wants own (the paper's), shared" in r.stderr
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "crl5", "--runs", 1, "--episodes", 1,
             "--reward", "shared", "--quiet", "--out", tmp_path / "b"])
    assert r.returncode != 0 and "--reward applies to the DRL schemes only" in r.stderr


def test_reward_names_its_group_and_the_paper_drl_is_the_reference(drl_train, tmp_path):
    """Experiments that differ by --reward alone are labelled by it ('reward shared', and
    'reward own' for the paper's, which carries no such parameter), and the probability of
    improvement is of the paper's DRL over the other."""
    from decrl.tools import plot
    for kind in ("own", "shared"):
        r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes",
                 5, "--quiet", "--reward", kind, "--out", tmp_path / kind])
        assert r.returncode == 0, r.stderr
    groups = list(logs.load([str(tmp_path / "own"), str(tmp_path / "shared")]).values())
    by = {g.suffix(): g for g in groups}
    assert set(by) == {"reward own", "reward shared"}
    assert plot.reference_drl(groups) is by["reward own"]
    agg = plot.aggregates(groups, "mcar3d")
    shared = agg[next(i for i, g in enumerate(groups) if g is by["reward shared"])]
    assert 0.0 <= shared["paper_index"]["p_drl_better"] <= 1.0
