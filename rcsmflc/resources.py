"""Where the shipped files are: the scenarios, the robot models, the example rule base.

In a checkout they are the repository's top-level ``scenarios/`` and ``models/``; an installed
package (a wheel, ``pip install PATH``) carries the same two folders inside itself, under
``rcsmflc/_shipped/`` (pyproject.toml maps them there).  :data:`ROOT` is the folder that holds
both.  The shipped robots have names (:data:`ROBOTS`): ``--robot jackal_like`` or
``robot = "jackal_like"`` finds ``models/jackal_like.urdf`` here, from any folder, installed or
not.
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

#: the shipped robots by name: (file in :data:`MODELS_DIR`, one line saying what it is).  A
#: name is the file's stem, but for the rover's two descriptions: ``rover`` is the MJCF (the
#: default robot, what the scenarios drive), ``rover_urdf`` its URDF twin.
ROBOTS: dict[str, tuple[str, str]] = {
    "rover": ("rover.xml", "the default four-wheel rover, 40 kg, MJCF (Section 6.2's slopes)"),
    "rover_urdf": ("rover.urdf", "the same rover as a URDF (kept equal to rover.xml by a test)"),
    "diffbot": ("diffbot.urdf", "two-wheel differential drive, front caster, 18.9 kg"),
    "jackal_like": ("jackal_like.urdf", "four-wheel skid-steer, 17 kg, after the Clearpath "
                    "Jackal (2 m/s)"),
    "husky_like": ("husky_like.urdf", "four-wheel skid-steer with mesh wheels, 50 kg, after "
                   "the Clearpath Husky (1 m/s)"),
    "burger_like": ("burger_like.urdf", "two-wheel differential drive, rear caster, 1 kg, "
                    "after the TurtleBot3 Burger (0.22 m/s)"),
    "freight_like": ("freight_like.urdf", "two-wheel differential drive, front and rear "
                     "casters, 70 kg, after the Fetch Freight (1 m/s)"),
    "fixed_caster": ("fixed_caster.urdf", "differential drive whose fixed caster Gazebo tags "
                     "make frictionless, 9.3 kg (1.17 m/s)"),
    "xacro_skid": ("xacro_skid.urdf", "skid-steer published as a .urdf holding xacro; needs "
                   "rover.xacro_args.namespace (1.6 m/s)"),
    "absent_meshes": ("absent_meshes.urdf", "skid-steer whose collision meshes are missing; "
                      "needs rover.missing_meshes = \"primitive\" (1.32 m/s)"),
}


def shipped_robot(name: str) -> Path | None:
    """The file of shipped robot ``name`` (:data:`ROBOTS`), or None if it is no such name."""
    entry = ROBOTS.get(name)
    return None if entry is None else MODELS_DIR / entry[0]
