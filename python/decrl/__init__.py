"""decrl: decentralized and centralized SARSA(lambda) on the 3-D mountain car and robot
ball-pushing, from Python.

The simulators and the learner are the project's C code (the extension module decrl._core,
built from the same sources as drl-train); the tools read, plot and sweep LCM logs and
experiment folders.
"""

__version__ = "0.1.0"


def __getattr__(name):
    """decrl.train and decrl.learn (decrl.learner's), imported on first use."""
    if name in ("train", "learn"):
        from . import learner
        return getattr(learner, name)
    raise AttributeError(f"module 'decrl' has no attribute {name!r}")
