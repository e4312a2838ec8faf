"""drl-train --reward shared: every DRL agent learns from the joint-goal reward. Then each
agent's own return is the joint-goal return, so the paper's DRL index (the mean of the agents'
own returns) equals the joint-goal return episode by episode; with --reward own (the default)
the index is never below it and is above it in the episodes where one coordinate arrives
first."""
import json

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


def test_reward_option_errors(drl_train, tmp_path):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 1, "--episodes", 1,
             "--reward", "joint", "--quiet", "--out", tmp_path / "a"])
    assert r.returncode != 0 and "--reward wants own (the paper's) or shared" in r.stderr
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "crl5", "--runs", 1, "--episodes", 1,
             "--reward", "shared", "--quiet", "--out", tmp_path / "b"])
    assert r.returncode != 0 and "--reward applies to the DRL schemes only" in r.stderr
