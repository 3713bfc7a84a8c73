"""Where the shipped files are: the scenarios, the robot models, the example rule base.

In a checkout they are the repository's top-level ``scenarios/`` and ``models/``; an installed
package (a wheel, ``pip install PATH``) carries the same two folders inside itself, under
``rcsmflc/_shipped/`` (pyproject.toml maps them there).  :data:`ROOT` is the folder that holds
both: robot paths in scenario files (``models/rover.xml``) are relative to it.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def _root() -> Path:
    installed = Path(str(files("rcsmflc") / "_shipped"))
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parent.parent  # a checkout (or `pip install -e .`)


#: the folder holding ``scenarios/`` and ``models/``
ROOT = _root()
SCENARIO_DIR = ROOT / "scenarios"
MODELS_DIR = ROOT / "models"
#: the default robot: the four-wheel rover in MJCF
DEFAULT_ROBOT_XML = MODELS_DIR / "rover.xml"
#: the rules file the shipped example and the generic controller tests drive with
EXAMPLE_RULES = SCENARIO_DIR / "rules" / "welding-step-rcsmflc.toml"
