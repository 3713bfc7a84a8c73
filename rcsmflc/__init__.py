"""rcsmflc: the Reduced-Complexity Sliding-Mode Fuzzy-Logic Controller of Tzafestas & Rigatos
(1999), its baselines, and the plants it is judged on (MuJoCo rover, arc-welding model)."""

import os

# dm_control's mjcf module imports its renderer on import; nothing here renders through it,
# and on a headless machine the default (GLFW) backend only prints a warning.
os.environ.setdefault("MUJOCO_GL", "disable")

__version__ = "0.1.0"
