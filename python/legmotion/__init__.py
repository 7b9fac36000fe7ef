"""legmotion: reactive leg motion generation with geometric constraints.

Implements Kanehiro, Morisawa, Suleiman, Kaneko and Yoshida, "Integrating Geometric
Constraints into Reactive Leg Motion Generation" (IROS 2010).
"""
from legmotion._core import *  # noqa: F401,F403
from legmotion._core import Side, Pose2  # noqa: F401

__version__ = "0.1.0"
