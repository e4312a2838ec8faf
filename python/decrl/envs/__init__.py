"""Gymnasium and PettingZoo environments over the project's C simulators.

Importing this module registers the Gymnasium ids (``import decrl`` alone does not, so the log
tools stay quick to start; Gymnasium 1.x loads no plugin entry points, but
``gymnasium.make("decrl.envs:decrl/BallPushing-v0")`` imports this module itself):

    decrl/MountainCar3D-5a-v0     CRL-5a (Discrete(5)); kwargs preset="paper"|"textbook"
    decrl/MountainCar3D-9a-v0     CRL-9a (Discrete(9), with the diagonals)
    decrl/BallPushing-v0          the paper preset, 15 joint actions; kwargs noise=True|False
    decrl/BallPushing-authors-v0  the authors' preset (800 mm field, 60 mm/s)
    decrl/Dribbling-v0            125 coarse joint actions; kwargs noise=True|False

each with a vector_entry_point (gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")). The decentralized views are PettingZoo
ParallelEnvs: MountainCar3DParallelEnv, BallPushingParallelEnv, DribblingParallelEnv.
"""
import gymnasium

from .parallel import BallPushingParallelEnv, DribblingParallelEnv, MountainCar3DParallelEnv
from .single import BallPushingEnv, CoreEnv, DribblingEnv, MountainCar3DEnv
from .vector import (BallPushingVectorEnv, CoreVectorEnv, DribblingVectorEnv,
                     MountainCar3DVectorEnv)

IDS = {
    "decrl/MountainCar3D-5a-v0": ("MountainCar3D", {"actions": 5}),
    "decrl/MountainCar3D-9a-v0": ("MountainCar3D", {"actions": 9}),
    "decrl/BallPushing-v0": ("BallPushing", {"preset": "paper"}),
    "decrl/BallPushing-authors-v0": ("BallPushing", {"preset": "authors"}),
    "decrl/Dribbling-v0": ("Dribbling", {}),
}


def register():
    """Registers the ids above with Gymnasium (again: nothing changes)."""
    for env_id, (name, kwargs) in IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=f"decrl.envs.single:{name}Env",
                           vector_entry_point=f"decrl.envs.vector:{name}VectorEnv",
                           kwargs=dict(kwargs))


register()

__all__ = ["IDS", "register", "CoreEnv", "MountainCar3DEnv", "BallPushingEnv", "DribblingEnv",
           "CoreVectorEnv", "MountainCar3DVectorEnv", "BallPushingVectorEnv", "DribblingVectorEnv",
           "MountainCar3DParallelEnv", "BallPushingParallelEnv", "DribblingParallelEnv"]
