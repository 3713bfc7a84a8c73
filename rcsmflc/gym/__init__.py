"""rcsmflc's rover as a Gymnasium environment (the ``[gym]`` extra): importing this module
registers ``rcsmflc/RoverSpeed-v0``.

    import gymnasium as gym
    import rcsmflc.gym
    env = gym.make("rcsmflc/RoverSpeed-v0", scenario="rover-uphill")

:class:`ControllerPolicy` drives it with any registered controller; docs/gym.md.
"""

from __future__ import annotations

import gymnasium as gym

from .env import OBSERVATION, RoverSpeedEnv
from .policy import ControllerPolicy

ENV_ID = "rcsmflc/RoverSpeed-v0"

if ENV_ID not in gym.registry:
    # the environment enforces reset-before-step and checks its actions itself (the tests run
    # gymnasium's env_checker on it): the two wrappers would cost a tenth of a step each
    gym.register(id=ENV_ID, entry_point="rcsmflc.gym.env:RoverSpeedEnv", order_enforce=False,
                 disable_env_checker=True)

__all__ = ["ENV_ID", "OBSERVATION", "ControllerPolicy", "RoverSpeedEnv"]
