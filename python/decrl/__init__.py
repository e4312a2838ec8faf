"""decrl: decentralized and centralized SARSA(lambda) on the 3-D mountain car and robot
ball-pushing, from Python.

The simulators and the learner are the project's C code (the extension module decrl._core,
built from the same sources as drl-train); the tools read, plot and sweep LCM logs and
experiment folders.
"""

__version__ = "0.1.0"
