"""Robots for the rover plant: an MJCF file, or a URDF parsed and checked with yourdfpy.

Both sources end as the same MJCF robot element (a dm_control ``mjcf.RootElement``, no free
joint), which :func:`rcsmflc.plants.terrain.build_world` attaches to the arena; the plant
(:class:`rcsmflc.plants.rover.RoverPlant`) reads everything physical from the compiled model.  The
contract a robot element meets (``models/rover.xml`` by hand, a URDF by :class:`UrdfRobot`):

* its first top-level body is the chassis, with a site ``imu`` at the chassis origin;
* every ``<motor>`` drives one wheel's hinge; the motor, the hinge and the wheel's contact
  geom (a sphere of the wheel radius, default class ``wheel_contact``) share the wheel's
  name, positive torque rolls the robot towards the chassis' +x;
* sensors ``forward_vel`` (velocimeter at ``imu``), ``chassis_pos`` then ``chassis_quat``
  (frame sensors of ``imu``) and ``<wheel>_vel`` (jointvel) for every wheel.

URDF to MJCF (:class:`UrdfRobot`)
---------------------------------
Frames follow REP-103 (x forward, y left, z up at the root link).  One body per link, named
after it, posed by its joint's origin; continuous and revolute joints become hinges, prismatic
ones slides, fixed joints weld (no joint); each link's ``<inertial>`` becomes the body's
inertia, so the geoms carry no mass.  Collision geometry becomes geoms (boxes, cylinders,
spheres, meshes as their vertices) that touch the ground but not each other: a URDF's collision
shapes often overlap, and ROS simulators ignore self-collision by default too.  A wheel touches
the ground through a sphere of its radius at its collision shape's centre (one contact point,
as ``models/rover.xml`` does; a cylinder's line contact rocks the chassis); so does a caster's
wheel (:attr:`UrdfRobot.casters`), on its passive hinge, which rolls and swivels freely.  Joint damping and
friction come from ``<dynamics>``; joints other than the wheels are passive.  A link's
``<gazebo reference>`` mu1/mu2 set its ground contacts' friction (its geoms outrank the
ground's: MuJoCo's ``priority``); what MuJoCo cannot express (mu1 != mu2 oriented by the
wheel, kp/kd) gets the nearest, in one warning (``rover.gazebo_friction = false``: ignored).  Visual geometry
stays out of the physics: :meth:`UrdfRobot.visuals` gives it, from yourdfpy's trimesh scene,
for the recording (only then are visual meshes read; one that cannot be found or read is left
out with a warning, while a collision mesh that cannot be is bad input).

Files and packages
------------------
A ``.xacro`` file is expanded first with the ``xacro`` package from PyPI (the optional extra
``rcsmflc[xacro]``), its ``$(find NAME)`` resolved as a mesh's ``package://NAME/``: by the
package's name, in the folders holding the URDF, then ``rover.package_paths``, then
``ROS_PACKAGE_PATH`` (:class:`Packages`), its ``$(arg NAME)`` from ``rover.xacro_args``.  A
``.urdf`` still holding xacro is expanded the same way (one warning line says so); without the
extra it gets the same hint.  A collision mesh not found is bad input, or with
``rover.missing_meshes = "primitive"`` replaced by a cylinder (a wheel's) or its link's
inertia-equivalent box (:meth:`UrdfRobot._primitive`), listed in one warning.

Wheel detection
---------------
The driven wheels are the continuous joints whose parent link is the chassis (the root link,
or a link fixed to it) and whose axis is lateral (within ``LATERAL_TOLERANCE_DEG`` of the
chassis y axis); each one's radius is that of its child link's collision cylinder (coaxial
with the joint), sphere or mesh (its farthest vertex from the axle), the largest if there are
several.  A caster's swivelling wheel is not on the chassis, a lidar's spin axis is not
lateral: neither is driven.  The casters are the other continuous joints about a horizontal
axis whose link has such a shape: passive, touching the ground through a sphere like a wheel.
When the guess is wrong, the scenario says (``rover.wheels``: the wheel joints' names;
``rover.wheel_radius_m``: the radius, for wheels without collision geometry;
``rover.wheel_effort_nm``: the motors' torque limit, for wheels without ``<limit effort>``).

Doubtful input is warned of in one line each (:func:`rcsmflc.config.warn`) and the run goes
on: a wheel whose inertia about its axle exceeds m r^2, a radius override more than
``RADIUS_WARN_FRACTION`` off the collision shape's, Gazebo friction MuJoCo cannot express (or
the tags, ignored, with ``rover.gazebo_friction = false``), meshes replaced by primitives.

Bad input raises :class:`RobotError` (a ValueError; exit status 2 on the command line) naming
the file and the element, before anything is built: among others every number of a link or a
joint outside its physical range (``_NUMBERS``: NaN and inf never pass), a link or joint name
given twice, and a robot MuJoCo will not compile (its error joined into one line).
"""

from __future__ import annotations

import contextlib
import copy
import io
import logging
import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from dm_control import mjcf

from ..config import warn

URDF_SUFFIX = ".urdf"
XACRO_SUFFIX = ".xacro"
#: what to do about a xacro file or a URDF still holding xacro
XACRO_HINT = ("expand it with the xacro extra (pip install 'rcsmflc[xacro]'), or run "
              "`xacro FILE.xacro > FILE.urdf` first")
#: a radius override this far (relative) from the wheel's collision shape is warned of
RADIUS_WARN_FRACTION = 0.05
#: Gazebo's friction tags (``<gazebo reference=...><mu1>``, SDF's ``<surface><friction>``)
_GAZEBO_FRICTION = ("mu1", "mu2", "mu")
#: Gazebo's friction when a link gives only one of mu1, mu2 (SDF's default ``<ode><mu>``)
GAZEBO_DEFAULT_MU = 1.0
#: a geom carrying Gazebo friction outranks the ground (priority 0): MuJoCo then uses that
#: geom's friction for the contact as given, instead of the larger of the two geoms'
_GAZEBO_PRIORITY = 1
#: MuJoCo's torsional and rolling friction (its defaults, the ground's), kept on such a geom
_SPIN_ROLL = [0.005, 0.0001]
#: what ``rover.missing_meshes`` may be: refuse a collision mesh not found, or replace it
MISSING_MESHES = ("strict", "primitive")
#: a replaced wheel's width when its inertia gives none, m
DEFAULT_WHEEL_WIDTH_M = 0.05
_XACRO_NS = "{http://www.ros.org/wiki/xacro}"
#: a wheel's axis may lean this far from the chassis y axis (camber, toe), degrees
LATERAL_TOLERANCE_DEG = 10.0
#: two wheel radii closer than this count as one (the plant drives every wheel alike), m
RADIUS_TOLERANCE_M = 1e-6
#: collision geoms of a URDF robot: contype 2 & the ground's conaffinity 1 = 0 and the ground's
#: contype 1 & conaffinity 1 = 1, so they touch the ground (contype = conaffinity = 1) but
#: never each other
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1
#: MuJoCo's geom group for collision shapes: hidden in its viewer and in the recording
_COLLISION_GROUP = 3
_MOVING = ("continuous", "revolute", "prismatic")
#: URDF geometry shapes and the attributes each needs
_SHAPES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",),
           "mesh": ("filename",)}

# Physical ranges of the numbers a URDF gives (checked once, in _check_xml, before anything is
# built).  Each is generous for a wheeled robot and keeps every figure derived from it (u_max
# = N tau / r, I_R = sum I / r^2, MuJoCo's own sums) finite and far below MuJoCo's mjMAXVAL
# (1e10), beyond which it zeroes the controls or calls the state diverged.
#: a robot's extent: positions and sizes, m (a large mining truck is 15 m)
MAX_LENGTH_M = 100.0
#: smallest size of a geometry (wheel radius included), m: no robot part is smaller than a
#: micrometre, and a wheel radius near zero would send u_max = N tau / r towards overflow
MIN_SIZE_M = 1e-6
#: a link's mass, kg: 1 mg (MuJoCo rejects moving bodies near its mjMINVAL, 1e-15) to 100 t
MIN_MASS_KG, MAX_MASS_KG = 1e-6, 1e5
#: an inertia tensor's entries, kg m^2: the heaviest link spread over the largest extent
MAX_INERTIA_KGM2 = MAX_MASS_KG * MAX_LENGTH_M**2
#: an effort limit (a wheel motor's torque limit, N m; N for a prismatic joint): a car's
#: wheel sees a few kN m, 1e5 leaves room for any vehicle and for the large "unlimited"
#: placeholders URDFs give passive joints, while u_max stays far below mjMAXVAL
MAX_EFFORT_NM = 1e5
#: a velocity limit, rad/s or m/s (unused here: bounded so that no absurd number passes
#: silently; 1e5 rad/s is a million rpm)
MAX_VELOCITY = 1e5
#: joint range limits, rad (160 turns) or m
MAX_TRAVEL = 1e3
#: origin rpy, rad: two turns either way; more is no rotation a robot file means (degrees
#: written as radians, most likely)
MAX_ANGLE_RAD = 4.0 * math.pi
#: a joint axis or a mesh scale, dimensionless: only the axis' direction is used, but a huge
#: component would overflow its norm
MAX_FACTOR = 1e3
#: (element, attribute) -> (lowest, highest, unit) of every number of a link or a joint that
#: yourdfpy reads into the model; each space-separated value of the attribute is checked
_NUMBERS = {
    ("origin", "xyz"): (-MAX_LENGTH_M, MAX_LENGTH_M, "m"),
    ("origin", "rpy"): (-MAX_ANGLE_RAD, MAX_ANGLE_RAD, "rad"),
    ("axis", "xyz"): (-MAX_FACTOR, MAX_FACTOR, ""),
    ("box", "size"): (MIN_SIZE_M, MAX_LENGTH_M, "m"),
    ("cylinder", "radius"): (MIN_SIZE_M, MAX_LENGTH_M, "m"),
    ("cylinder", "length"): (MIN_SIZE_M, MAX_LENGTH_M, "m"),
    ("sphere", "radius"): (MIN_SIZE_M, MAX_LENGTH_M, "m"),
    ("mesh", "scale"): (-MAX_FACTOR, MAX_FACTOR, ""),
    ("mass", "value"): (MIN_MASS_KG, MAX_MASS_KG, "kg"),
    **{("inertia", a): (-MAX_INERTIA_KGM2, MAX_INERTIA_KGM2, "kg m^2")
       for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    ("limit", "lower"): (-MAX_TRAVEL, MAX_TRAVEL, "rad or m"),
    ("limit", "upper"): (-MAX_TRAVEL, MAX_TRAVEL, "rad or m"),
    ("limit", "effort"): (0.0, MAX_EFFORT_NM, "N m or N"),
    ("limit", "velocity"): (0.0, MAX_VELOCITY, "rad/s or m/s"),
    ("dynamics", "damping"): (0.0, MAX_EFFORT_NM, "N m s/rad or N s/m"),
    ("dynamics", "friction"): (0.0, MAX_EFFORT_NM, "N m or N"),
}


class RobotError(ValueError):
    """A robot file that cannot be used; the message names the file and the element."""


@dataclass(frozen=True)
class Wheel:
    """A driven wheel of a URDF robot.

    ``joint`` names the wheel (motor, hinge, contact geom, ``<joint>_vel`` sensor);
    ``center`` is the contact sphere's centre in the wheel link's frame (m); ``flip`` is True
    when the URDF axis points to the chassis' -y, so the hinge is built about the opposite
    axis (same joint, positive torque still rolls the robot forward).
    """

    joint: str
    link: str
    radius_m: float
    effort_nm: float
    center: tuple[float, float, float]
    flip: bool
    source: str
    #: the joint's ``<limit velocity>``, rad/s; 0 = not given
    velocity_rad_s: float = 0.0


@dataclass(frozen=True)
class Caster:
    """A passive rolling wheel (a caster's, or any continuous joint about a horizontal axis
    off the chassis): it touches the ground through a sphere of ``radius_m`` at ``center``
    (m, in the link's frame), named after the joint, on a free hinge."""

    joint: str
    link: str
    radius_m: float
    center: tuple[float, float, float]


class Packages:
    """Where ``package://NAME/...`` and xacro's ``$(find NAME)`` point: the folder of package
    NAME, by its ``package.xml`` ``<name>`` (or, without one, the folder's own name).

    Searched in order: the URDF's folder and those above it (a URDF kept in its package),
    then below each folder of ``rover.package_paths`` and of ``ROS_PACKAGE_PATH`` (the folder
    itself, or any folder under it; a package's own subfolders are not searched).
    """

    def __init__(self, urdf_dir: Path, package_paths=()) -> None:
        self.urdf_dir = urdf_dir.resolve()
        self.given = [Path(p) for p in package_paths]
        env = os.environ.get("ROS_PACKAGE_PATH", "")
        self.env = [Path(p) for p in env.split(os.pathsep) if p]
        self._found: dict[str, Path | None] = {}

    @staticmethod
    def name_of(folder: Path) -> str:
        """The package name of ``folder``: its package.xml's <name>, else the folder name."""
        manifest = folder / "package.xml"
        if manifest.is_file():
            with contextlib.suppress(ET.ParseError, OSError):
                name = ET.parse(manifest).getroot().findtext("name")
                if name and name.strip():
                    return name.strip()
        return folder.name

    def find(self, name: str) -> Path | None:
        """The folder of package ``name``, or None."""
        if name not in self._found:
            self._found[name] = self._search(name)
        return self._found[name]

    def _search(self, name: str) -> Path | None:
        for folder in (self.urdf_dir, *self.urdf_dir.parents):
            if self.name_of(folder) == name:
                return folder
        for root in (*self.given, *self.env):
            if not root.is_dir():
                continue
            for here, subdirs, _ in os.walk(root):
                folder = Path(here)
                if self.name_of(folder) == name:
                    return folder
                if (folder / "package.xml").is_file():
                    subdirs[:] = []  # no package inside a package
                else:
                    subdirs[:] = sorted(d for d in subdirs if not d.startswith("."))
        return None

    def searched(self) -> str:
        """Where :meth:`find` looked, for a message."""
        def listed(paths):
            return "[" + ", ".join(str(p) for p in paths) + "]"

        return (f"the URDF's folder and up, rover.package_paths {listed(self.given)}, "
                f"ROS_PACKAGE_PATH {listed(self.env)}")

    def resolve(self, filename: str, base: Path) -> tuple[Path | None, str]:
        """(the file ``filename`` names, or None; why not) for a URDF in folder ``base``:
        ``package://NAME/REST``, ``file://PATH``, an absolute path or one relative to it."""
        if filename.startswith("package://"):
            name, _, rest = filename[len("package://"):].partition("/")
            folder = self.find(name)
            if folder is None:
                return None, f"package '{name}' not found (searched {self.searched()})"
            path = folder / rest
        elif filename.startswith("file://"):
            path = Path(filename[len("file://"):])
        else:
            path = base / filename
        if not path.is_file():
            return None, f"file not found ({path})"
        return path, ""


@dataclass(frozen=True)
class VisualMesh:
    """One visual of a link as a triangle mesh in the link's frame (for the recording).

    ``colors`` is one RGBA (uint8 [4]) for a uniform colour, else per vertex ([V, 4]).
    """

    link: str
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    colors: np.ndarray


def mujoco_error(exc: ValueError) -> str:
    """MuJoCo's compiler error as one line (it gives the error, then the element)."""
    return "MuJoCo cannot compile it: " + "; ".join(str(exc).splitlines())


def _check_compiles(label: str, root: mjcf.RootElement) -> None:
    """RobotError, one line, if MuJoCo rejects the robot element (compiled on its own)."""
    try:
        mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    except ValueError as exc:
        raise RobotError(f"{label}: {mujoco_error(exc)}") from None


class MjcfRobot:
    """A robot already in MJCF (``models/rover.xml``): the file is the robot element."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise RobotError(f"robot {self.path}: no such file")
        self.name = self.path.stem
        # Parsed and compiled now, so a file that is not MJCF, or a robot MuJoCo rejects (a
        # negative mass, say), is bad input before anything runs.
        try:
            root = self.mjcf()
        except Exception as exc:  # lxml, dm_control and OS errors alike: all mean "not usable"
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise RobotError(f"robot {self.path}: not a usable MJCF or URDF file (a URDF must "
                             f"end in {URDF_SUFFIX}): {first}") from None
        _check_compiles(f"robot {self.path}", root)

    def mjcf(self) -> mjcf.RootElement:
        """A fresh robot element (build_world adds to it, so every build gets its own)."""
        return mjcf.from_path(str(self.path))

    def visuals(self) -> None:
        """None: the recording draws the compiled model's own visible geoms."""
        return None


def load_robot(path: str | Path, wheel_radius_m: float = 0.0,
               wheels: tuple[str, ...] | list[str] = (), *, wheel_effort_nm: float = 0.0,
               package_paths=(), gazebo_friction: bool = True, xacro_args=None,
               missing_meshes: str = "strict") -> MjcfRobot | UrdfRobot:
    """The robot of file ``path``: a URDF (``.urdf`` or ``.xacro``, parsed and checked now)
    or an MJCF.

    Parameters
    ----------
    path : path
    wheel_radius_m : float
        URDF only: the wheels' radius (m) instead of their collision shapes'; 0 = read it.
    wheels : list of str
        URDF only: the driven wheels' joint names instead of the detected ones; empty = detect.
    wheel_effort_nm : float
        URDF only: the wheel motors' torque limit (N m) instead of their ``<limit effort>``;
        0 = read it.
    package_paths : list of path
        URDF only: folders holding ROS packages, searched for ``package://NAME`` before
        ``ROS_PACKAGE_PATH`` (see :class:`Packages`).
    gazebo_friction : bool
        URDF only: each link's ``<gazebo reference>`` mu1/mu2 set its contacts' friction
        (False: ignored, every contact uses the ground's 1.0, with a warning).
    xacro_args : dict of str to str
        URDF only: xacro's arguments, passed as ``name:=value``.
    missing_meshes : {"strict", "primitive"}
        URDF only: a collision mesh not found is bad input, or replaced by a primitive.

    Raises
    ------
    RobotError
        Bad input, naming the file and the element.
    """
    if Path(path).suffix.lower() in (URDF_SUFFIX, XACRO_SUFFIX):
        return UrdfRobot(path, wheel_radius_m, wheels, wheel_effort_nm=wheel_effort_nm,
                         package_paths=package_paths, gazebo_friction=gazebo_friction,
                         xacro_args=xacro_args, missing_meshes=missing_meshes)
    if (wheel_radius_m or wheels or wheel_effort_nm or package_paths or xacro_args
            or missing_meshes != "strict"):
        raise RobotError(f"robot {path}: rover.wheel_radius_m, rover.wheels, "
                         f"rover.wheel_effort_nm, rover.package_paths, rover.xacro_args and "
                         f"rover.missing_meshes apply to a URDF robot "
                         f"only (the MJCF names its wheels by its motors)")
    return MjcfRobot(path)


def check_target_speed(robot: MjcfRobot | UrdfRobot, target_mps: float) -> None:
    """RobotError if ``target_mps`` is above what the wheels can reach: a wheel joint's
    ``<limit velocity>`` (rad/s) times the wheel radius (m), the slowest wheel's.

    The limit is the only speed figure a URDF gives (no torque-speed curve), an MJCF none.
    """
    limited = [w for w in getattr(robot, "wheels", []) if w.velocity_rad_s > 0.0]
    if not limited:
        return
    w = min(limited, key=lambda w: w.velocity_rad_s * w.radius_m)
    top_mps = w.velocity_rad_s * w.radius_m
    if target_mps > top_mps:
        raise RobotError(f"speed.target_mps = {target_mps:g} m/s is more than the wheels can "
                         f"reach: joint '{w.joint}' <limit velocity=\"{w.velocity_rad_s:g}\"> "
                         f"rad/s x radius {w.radius_m:g} m = {top_mps:.3g} m/s "
                         f"(robot {robot.path})")


def xacro_installed() -> bool:
    """True if the ``xacro`` package (the ``rcsmflc[xacro]`` extra) can be imported."""
    try:
        import xacro  # noqa: F401
    except ImportError:
        return False
    return True


def holds_xacro(text: str) -> bool:
    """True if URDF ``text`` holds xacro: a ``xacro:`` element, or ``${...}`` / ``$(...)`` in
    an attribute (False for text that is not XML: the URDF checks say so)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return False
    return any(str(el.tag).startswith(_XACRO_NS)
               or any("${" in v or "$(" in v for v in el.attrib.values()) for el in root.iter())


def expand_xacro(path: Path, packages: Packages, args=None) -> str:
    """The URDF text of xacro file ``path``, its ``$(find NAME)`` resolved by ``packages``,
    its ``$(arg NAME)`` by ``args`` (``rover.xacro_args``: name -> value, as ``name:=value``).

    Raises
    ------
    RobotError
        Without the xacro package (saying what to install or run), if xacro fails, or for an
        argument without a value (naming it and the key that sets it).
    """
    try:
        import xacro
        from xacro import substitution_args
    except ImportError:
        raise RobotError(f"robot {path}: a xacro file; {XACRO_HINT}") from None

    def find(name: str) -> str:
        folder = packages.find(name)
        if folder is None:
            raise RobotError(f"robot {path}: $(find {name}): package '{name}' not found "
                             f"(searched {packages.searched()})")
        return str(folder)

    # xacro finds packages through ROS 2's ament index only; the same search as for meshes
    # instead, put back after (xacro keeps its state in module globals)
    saved = substitution_args._eval_find, substitution_args._eval_dict["find"]
    substitution_args._eval_find = substitution_args._eval_dict["find"] = find
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            doc = xacro.process_file(str(path), mappings=dict(args or {}))
        return doc.toxml()
    except RobotError:
        raise
    except Exception as exc:  # xacro's own errors, XML errors, a missing include
        cause = exc
        while getattr(cause, "exc", None) is not None:  # xacro wraps errors, in layers
            cause = cause.exc
        if isinstance(cause, RobotError):  # find()'s
            raise cause from None
        if isinstance(cause, substitution_args.ArgException):
            name = str(cause)  # xacro's ArgException is the argument's name
            raise RobotError(f"robot {path}: xacro argument '{name}' has no value (no default "
                             f"in the file): set rover.xacro_args.{name} (--set "
                             f"rover.xacro_args.{name}=VALUE)") from None
        first = (str(exc).splitlines() or [type(exc).__name__])[0]
        raise RobotError(f"robot {path}: xacro cannot expand it ({type(exc).__name__}: "
                         f"{first})") from None
    finally:
        substitution_args._eval_find, substitution_args._eval_dict["find"] = saved


@contextlib.contextmanager
def _quiet_yourdfpy():
    # yourdfpy logs what it cannot parse or find on the root logger's last-resort handler
    # (stderr); every such case is reported here as one RobotError line instead
    log = logging.getLogger("yourdfpy")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        log.setLevel(level)


def _repeated(names: list[str]) -> str | None:
    """The first name (in sorted order) that ``names`` holds more than once, or None."""
    twice = sorted({n for n in names if names.count(n) > 1})
    return twice[0] if twice else None


def _z_along(axis: np.ndarray) -> np.ndarray:
    """A rotation whose z column is the unit vector ``axis``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(axis, x), axis])


def _matrix(origin) -> np.ndarray:
    return np.eye(4) if origin is None else np.asarray(origin, dtype=float)


def _pos_quat(t: np.ndarray) -> tuple[list[float], list[float]]:
    """A homogeneous transform as MJCF ``pos`` and ``quat`` (w, x, y, z)."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(t[:3, :3]).ravel())
    return t[:3, 3].tolist(), quat.tolist()


class UrdfRobot:
    """A URDF robot: parsed and checked with yourdfpy, built as the MJCF robot element.

    Parameters
    ----------
    path : path
        The ``.urdf`` file, or a ``.xacro`` (expanded by :func:`expand_xacro`); meshes are
        found by :class:`Packages` (relative to the file, ``file://``, ``package://NAME``).
    wheel_radius_m, wheels, wheel_effort_nm, package_paths, gazebo_friction, xacro_args, \
    missing_meshes
        See :func:`load_robot`.

    Attributes
    ----------
    name : str
        The ``<robot name>``.
    root : str
        The root link (the chassis).
    wheels : list of Wheel
        The driven wheels, in the URDF's joint order.
    casters : list of Caster
        The passive rolling wheels (casters'), in the URDF's joint order.
    packages : Packages
        Where ``package://`` names are looked for.
    urdf : yourdfpy.URDF
        The parsed model (no meshes loaded).

    Raises
    ------
    RobotError
        For a file that is not URDF or does not parse, xacro left in it (or a ``.xacro``
        without the xacro package), a link or joint name given twice, a number out of its
        range (``_NUMBERS``: origins, axes, geometry, masses, inertias, limits, dynamics), no
        wheel joints, a wheel without a radius, a missing mass or inertia or one that is not
        positive definite, a collision mesh not found (naming where it was searched),
        unreadable or with vertices out of range, a wheel's effort limit missing or 0, a
        wheel named twice in ``rover.wheels``, a robot MuJoCo rejects.  Doubtful input is a
        warning instead (see the module docstring).
    """

    def __init__(self, path: str | Path, wheel_radius_m: float = 0.0,
                 wheels: tuple[str, ...] | list[str] = (), *, wheel_effort_nm: float = 0.0,
                 package_paths=(), gazebo_friction: bool = True, xacro_args=None,
                 missing_meshes: str = "strict") -> None:
        # imported here: yourdfpy (with trimesh) takes ~0.7 s to import, which an MJCF run skips
        import yourdfpy

        self.path = Path(path)
        self._label = f"robot {self.path}"
        if not self.path.is_file():
            self._fail("no such file")
        # the radius the wheels get: this one, or a collision shape's (in the same range by
        # _check_numbers)
        if not (wheel_radius_m == 0.0 or MIN_SIZE_M <= wheel_radius_m <= MAX_LENGTH_M):
            raise RobotError(f"rover.wheel_radius_m = {wheel_radius_m} must be 0 (read it from "
                             f"the wheels' collision geometry) or in [{MIN_SIZE_M:g}, "
                             f"{MAX_LENGTH_M:g}] m")
        if not (wheel_effort_nm == 0.0 or 0.0 < wheel_effort_nm <= MAX_EFFORT_NM):
            raise RobotError(f"rover.wheel_effort_nm = {wheel_effort_nm} must be 0 (read it from "
                             f"the wheel joints' <limit effort>) or in (0, {MAX_EFFORT_NM:g}] N m")
        if missing_meshes not in MISSING_MESHES:
            raise RobotError(f"rover.missing_meshes = {missing_meshes!r} is unknown; allowed: "
                             f"{', '.join(repr(m) for m in MISSING_MESHES)}")
        self._missing_meshes = missing_meshes
        self._radius_override = float(wheel_radius_m)
        self._gazebo_on = bool(gazebo_friction)
        self.packages = Packages(self.path.parent, package_paths)
        if self.path.suffix.lower() == XACRO_SUFFIX:
            text = expand_xacro(self.path, self.packages, xacro_args)
        else:
            try:
                text = self.path.read_text()
            except (OSError, UnicodeDecodeError) as exc:
                self._fail(f"cannot read it ({exc})")
            # a .urdf holding xacro (as some ROS packages publish them) is expanded as a
            # .xacro would be; without the extra, _check_xml says what to install
            if holds_xacro(text) and xacro_installed():
                text = expand_xacro(self.path, self.packages, xacro_args)
                self._warn("a .urdf holding xacro: expanded with xacro as a .xacro file")
        #: link -> the friction its ground contacts get (Gazebo's mu1/mu2)
        self.friction: dict[str, float] = {}
        self._check_xml(text)
        self._mesh_cache: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        with _quiet_yourdfpy():
            try:
                self.urdf = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=False,
                                               load_meshes=False, mesh_dir=str(self.path.parent),
                                               filename_handler=self._resolve)
            except Exception as exc:  # lxml, float(), missing tags: all mean "does not parse"
                self._fail(f"does not parse as URDF ({type(exc).__name__}: {exc})")
        self.name = self.urdf.robot.name
        self._links = self.urdf.link_map
        self._joints = list(self.urdf.robot.joints)
        self.root = self._check_tree()
        self._children = {n: [j for j in self._joints if j.parent == n] for n in self._links}
        self._chassis_links = self._fixed_to(self.root)
        for joint in self._joints:
            self._check_joint(joint)
        replaced: list[str] = []
        for link in self._links.values():
            self._check_inertial(link)
            self._check_meshes(link, replaced)
        if replaced:
            self._warn("collision meshes not found, replaced by primitives "
                       "(rover.missing_meshes = 'primitive'): " + "; ".join(replaced))
        self.wheels = self._detect_wheels(float(wheel_radius_m), list(wheels),
                                          float(wheel_effort_nm))
        self.casters = self._detect_casters()
        with _quiet_yourdfpy():
            if not self.urdf.validate():  # what yourdfpy checks beyond the above
                self._fail(f"invalid URDF: {self.urdf.errors[0]}")
        _check_compiles(self._label, self.mjcf())  # what MuJoCo checks beyond that
        self._warn_inertia()

    def _resolve(self, fname: str) -> str:
        """yourdfpy's filename handler: the file a mesh names (the name itself if none)."""
        found, _ = self.packages.resolve(fname, self.path.parent)
        return str(found) if found is not None else fname

    # -- checks -------------------------------------------------------------------------------

    def _fail(self, message: str):
        raise RobotError(f"{self._label}: {message}")

    def _warn(self, message: str) -> None:
        warn(f"{self._label}: {message}")

    def _check_xml(self, text: str) -> None:
        # Parsed here first: on a file that is not XML, yourdfpy logs the error and
        # "recovers" whatever it can, instead of saying it is not a URDF.
        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            self._fail(f"not a URDF: the XML does not parse ({exc})")
        if root.tag != "robot":
            self._fail(f"not a URDF: the root element is <{root.tag}>, not <robot>")
        for el in root.iter():
            held = next((f"{a}=\"{v[:40]}\"" for a, v in el.attrib.items() if "${" in v or "$(" in v),
                        None)
            if str(el.tag).startswith(_XACRO_NS) or held is not None:
                tag = (f"xacro:{el.tag[len(_XACRO_NS):]}" if str(el.tag).startswith(_XACRO_NS)
                       else el.tag)
                what = f"<{tag}>" if held is None else f"<{tag} {held}>"
                self._fail(f"holds xacro ({what}): {XACRO_HINT}")
        if not root.get("name"):
            self._fail("<robot> has no name")
        if self._gazebo_on:
            self.friction = self._gazebo_friction(root)
        else:
            self._warn_gazebo_friction(root)
        for tag in ("link", "joint"):
            names = []
            for i, el in enumerate(root.findall(tag)):
                if not el.get("name"):
                    self._fail(f"<{tag}> number {i + 1} has no name")
                names.append(el.get("name"))
            twice = _repeated(names)
            if twice is not None:  # yourdfpy would keep one of them silently
                self._fail(f"{names.count(twice)} <{tag}>s are named '{twice}' (each {tag} "
                           f"needs a name of its own)")
            for el in root.findall(tag):
                self._check_numbers(el, f"{tag} '{el.get('name')}'")
        for el in root.findall("joint"):
            for end in ("parent", "child"):
                sub = el.find(end)
                if sub is None or not sub.get("link"):
                    self._fail(f"joint '{el.get('name')}': no <{end} link=...>")
        for link in root.findall("link"):
            for kind in ("visual", "collision"):
                for el in link.findall(kind):
                    geometry = el.find("geometry")
                    shape = None if geometry is None else next(iter(geometry), None)
                    where = f"link '{link.get('name')}' <{kind}>"
                    if shape is None or shape.tag not in _SHAPES:
                        got = "nothing" if shape is None else f"<{shape.tag}>"
                        self._fail(f"{where}: <geometry> needs one of <box>, <cylinder>, "
                                   f"<sphere>, <mesh>; got {got}")
                    missing = [a for a in _SHAPES[shape.tag] if shape.get(a) is None]
                    if missing:
                        self._fail(f"{where} <{shape.tag}>: no {missing[0]}=...")

    def _check_numbers(self, el, where: str) -> None:
        """Every number of ``el``'s sub-elements in its range of ``_NUMBERS`` (NaN and inf
        never are), naming the element and the attribute."""
        for child in el:
            inner = where if child.tag == "geometry" else f"{where} <{child.tag}>"
            for attr, raw in child.attrib.items():
                bounds = _NUMBERS.get((child.tag, attr))
                if bounds is None:
                    continue
                lo, hi, unit = bounds
                try:
                    ok = all(lo <= float(v) <= hi for v in raw.split())  # False for NaN
                except ValueError:
                    ok = False
                if not ok:
                    self._fail(f"{where} <{child.tag} {attr}=\"{raw}\">: "
                               f"{'each value ' if len(raw.split()) > 1 else ''}must be a "
                               f"number in [{lo:g}, {hi:g}]{' ' + unit if unit else ''}")
            self._check_numbers(child, inner)

    def _check_tree(self) -> str:
        children = [j.child for j in self._joints]
        for j in self._joints:
            for end in ("parent", "child"):
                if getattr(j, end) not in self._links:
                    self._fail(f"joint '{j.name}': {end} link '{getattr(j, end)}' is not a <link>")
        twice = _repeated(children)
        if twice is not None:
            self._fail(f"link '{twice}' is the child of more than one joint")
        roots = [n for n in self._links if n not in children]
        if len(roots) != 1:
            what = ", ".join(f"'{r}'" for r in roots) if roots else "none (a loop)"
            self._fail(f"the links must form one tree; root links: {what}")
        return roots[0]

    def _fixed_to(self, link: str) -> set[str]:
        """``link`` and every link welded to it through fixed joints."""
        out, todo = {link}, [link]
        while todo:
            for j in self._children[todo.pop()]:
                if j.type == "fixed":
                    out.add(j.child)
                    todo.append(j.child)
        return out

    def _check_joint(self, j) -> None:
        if j.type not in _MOVING + ("fixed",):
            self._fail(f"joint '{j.name}': type '{j.type}' is not supported "
                       f"(continuous, revolute, prismatic or fixed)")
        if j.type in ("revolute", "prismatic") and (
                j.limit is None or j.limit.lower is None or j.limit.upper is None):
            self._fail(f"joint '{j.name}': a {j.type} joint needs <limit lower=... upper=...>")
        if j.type != "fixed" and not np.linalg.norm(j.axis) > 0.0:
            self._fail(f"joint '{j.name}' <axis xyz=\"{' '.join(map(str, j.axis))}\">: zero axis")

    def _moved_by(self, link: str):
        return next((j for j in self._joints if j.child == link and j.type != "fixed"), None)

    def _check_inertial(self, link) -> None:
        where = f"link '{link.name}'"
        inertial = link.inertial
        if inertial is None:
            mover = self._moved_by(link.name)
            if mover is not None:
                self._fail(f"{where} (moved by joint '{mover.name}'): no <inertial> "
                           f"(a moving link needs a mass and an inertia)")
            return  # a frame welded to its parent (base_footprint, sensor frames): massless
        # the mass's and the tensor's numbers are in range (_check_numbers); here: are they there
        if inertial.mass is None:
            self._fail(f"{where} <inertial>: no <mass>")
        if inertial.inertia is None:
            self._fail(f"{where} <inertial>: no <inertia>")
        inertia = np.asarray(inertial.inertia, dtype=float)
        moments = np.linalg.eigvalsh(inertia)
        # MuJoCo's test: positive principal moments obeying the triangle inequality
        if moments[0] <= 0.0 or moments[0] + moments[1] < moments[2] * (1.0 - 1e-9):
            self._fail(f"{where} <inertia>: principal moments {np.round(moments, 9).tolist()} kg m^2 "
                       f"must be > 0 with the two smaller summing to at least the largest")

    def _check_meshes(self, link, replaced: list[str]) -> None:
        # collision meshes only: a visual one is read (or left out) by visuals()
        for item in list(link.collisions):
            mesh = item.geometry.mesh if item.geometry is not None else None
            if mesh is None:
                continue
            found, why = self.packages.resolve(mesh.filename, self.path.parent)
            if found is None:
                if self._missing_meshes != "primitive":
                    self._fail(f"link '{link.name}' <collision> mesh '{mesh.filename}': {why} "
                               f"(or set rover.missing_meshes = \"primitive\")")
                replaced.append(self._primitive(link, item))

    def _primitive(self, link, item) -> str:
        """Replace collision ``item`` of ``link`` (its mesh not found) by a primitive and say
        what it became: a wheel's (a continuous joint about a horizontal axis) by a cylinder
        about its axle of the wheel's radius (``rover.wheel_radius_m`` for a driven wheel,
        else a solid cylinder's of its inertia, r^2 = 2 I_axle / m) and width (w^2 = 12
        I_across / m - 3 r^2, or ``DEFAULT_WHEEL_WIDTH_M``); any other link's by its inertia's
        equivalent box (the box of the same mass and principal moments, along the principal
        axes); either at the collision's origin.  A link without ``<inertial>`` loses it."""
        import yourdfpy

        name = f"'{link.name}'"
        inertial = link.inertial
        if inertial is None:
            link.collisions.remove(item)
            return f"{name} left without it (no <inertial> to size a primitive)"
        ti = _matrix(inertial.origin)
        mass = float(inertial.mass)
        tensor = ti[:3, :3] @ np.asarray(inertial.inertia, dtype=float) @ ti[:3, :3].T
        origin = np.eye(4)
        origin[:3, 3] = _matrix(item.origin)[:3, 3]
        mover = self._moved_by(link.name)
        horizontal = math.sin(math.radians(LATERAL_TOLERANCE_DEG))
        axis = None
        if mover is not None and mover.type == "continuous":
            axis = np.asarray(mover.axis, dtype=float) / np.linalg.norm(mover.axis)
            if abs((self._root_rotation(link.name) @ axis)[2]) >= horizontal:
                axis = None
        if axis is not None:
            i_axle = float(axis @ tensor @ axis)
            i_across = 0.5 * (float(np.trace(tensor)) - i_axle)
            driven = mover.parent in self._chassis_links and self._radius_override > 0.0
            radius = self._radius_override if driven else math.sqrt(2.0 * i_axle / mass)
            width2 = 12.0 * i_across / mass - 3.0 * radius**2
            width, note = (math.sqrt(width2), "") if width2 >= MIN_SIZE_M**2 else (
                DEFAULT_WHEEL_WIDTH_M, f", its inertia gives no width: "
                f"{DEFAULT_WHEEL_WIDTH_M:g} m used")
            origin[:3, :3] = _z_along(axis)
            item.geometry = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=radius,
                                                                          length=width))
            item.origin = origin
            return (f"{name} cylinder r {radius:.4g} m (from "
                    f"{'rover.wheel_radius_m' if driven else 'its inertia'}) x {width:.4g} m{note}")
        moments, axes = np.linalg.eigh(tensor)
        if np.linalg.det(axes) < 0.0:
            axes[:, 0] = -axes[:, 0]
        total = float(np.sum(moments))
        sides = [max(math.sqrt(max(6.0 * (total - 2.0 * m) / mass, 0.0)), MIN_SIZE_M)
                 for m in moments]
        origin[:3, :3] = axes
        item.geometry = yourdfpy.Geometry(box=yourdfpy.Box(size=np.asarray(sides)))
        item.origin = origin
        return f"{name} box {' x '.join(f'{x:.4g}' for x in sides)} m (its inertia's)"

    def _gazebo_friction(self, root) -> dict[str, float]:
        """Each link's ground friction from ``<gazebo reference="LINK">``'s mu1, mu2 (element
        text or ``value=``; SDF's ``<mu>`` as mu1), checked; one warning for what MuJoCo cannot
        express: mu1 != mu2 (the smaller is used in every direction), kp/kd (ignored)."""
        links = {el.get("name") for el in root.findall("link")}
        out: dict[str, float] = {}
        unequal, least, stiff, unknown, fdir = [], [], [], [], False
        for g in root.iter("gazebo"):
            ref = g.get("reference")
            where = f'<gazebo reference="{ref}">' if ref else "<gazebo>"
            mu = {}
            for tag in ("mu1", "mu2", "mu"):
                el = next(g.iter(tag), None)
                if el is not None:
                    mu[tag] = self._gazebo_number(el, where)
            if "mu1" not in mu and "mu" in mu:
                mu["mu1"] = mu["mu"]
            el = next(g.iter("fdir1"), None)
            if el is not None:
                self._gazebo_direction(el, where)
            if any(g.find(t) is not None for t in ("kp", "kd")):
                stiff.append(f"'{ref or '(robot)'}'")
            if "mu1" not in mu and "mu2" not in mu:
                continue
            if ref not in links:
                unknown.append(f"'{ref or '(robot)'}'")
                continue
            mu1, mu2 = mu.get("mu1", GAZEBO_DEFAULT_MU), mu.get("mu2", GAZEBO_DEFAULT_MU)
            out[ref] = max(min(mu1, mu2), mujoco.mjMINMU)
            if mu1 != mu2:
                unequal.append(f"'{ref}' {mu1:g}/{mu2:g}")
                fdir = fdir or el is not None
            if min(mu1, mu2) < mujoco.mjMINMU:
                least.append(f"'{ref}'")
        notes = []
        if unequal:
            notes.append(f"mu1 != mu2 on {', '.join(unequal)}: the smaller used in every "
                         f"direction (MuJoCo orients a contact's friction by the ground's "
                         f"collider, not by the wheel{': fdir1 not followed' if fdir else ''})")
        if least:
            notes.append(f"mu below MuJoCo's least friction on {', '.join(least)}: "
                         f"{mujoco.mjMINMU:g} used")
        if stiff:
            notes.append(f"kp/kd on {', '.join(stiff)} ignored (Gazebo's stiffness, N/m, has "
                         f"no sound mapping to MuJoCo's solref, per unit mass)")
        if unknown:
            notes.append(f"mu1/mu2 on {', '.join(unknown)} ignored (not a link)")
        if notes:
            self._warn("Gazebo friction: " + "; ".join(notes))
        return out

    def _gazebo_number(self, el, where: str) -> float:
        raw = el.get("value") if el.get("value") is not None else (el.text or "")
        try:
            value = float(raw)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value >= 0.0):
            self._fail(f"{where} <{el.tag}>: {raw.strip()!r} must be a number >= 0 (a friction "
                       f"coefficient), or set rover.gazebo_friction = false to ignore it")
        return value

    def _gazebo_direction(self, el, where: str) -> None:
        raw = el.get("value") if el.get("value") is not None else (el.text or "")
        try:
            xyz = [float(v) for v in raw.split()]
        except ValueError:
            xyz = []
        if not (len(xyz) == 3 and all(math.isfinite(v) for v in xyz)
                and math.sqrt(sum(v * v for v in xyz)) > 0.0):
            self._fail(f"{where} <fdir1>: {raw.strip()!r} must be three numbers of non-zero "
                       f"length (a direction), or set rover.gazebo_friction = false to ignore it")

    def _warn_gazebo_friction(self, root) -> None:
        tagged = sorted({g.get("reference") or "(robot)" for g in root.iter("gazebo")
                         if any(g.iter(t) for t in _GAZEBO_FRICTION)})
        if tagged:
            self._warn(f"Gazebo friction tags (<mu1>/<mu2>) on {', '.join(tagged)} are ignored; "
                       f"every contact uses rcsmflc's sliding friction 1.0 of the ground and "
                       f"the wheels instead")

    def _warn_inertia(self) -> None:
        """A warning naming the wheels whose inertia about the axle exceeds a ring's, m r^2."""
        heavy = []
        for w in self.wheels:
            inertial = self._links[w.link].inertial
            j = next(j for j in self._joints if j.name == w.joint)
            axis = np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis)
            t = _matrix(inertial.origin)
            d = t[:3, 3]
            mass = float(inertial.mass)
            # about the axle through the link origin: rotated tensor plus the parallel-axis term
            tensor = t[:3, :3] @ np.asarray(inertial.inertia, dtype=float) @ t[:3, :3].T
            tensor = tensor + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
            moment = float(axis @ tensor @ axis)
            ring = mass * w.radius_m**2
            if moment > ring * (1.0 + 1e-9):
                heavy.append(f"'{w.joint}' {moment:.3g} > {ring:.3g} kg m^2")
        if heavy:
            self._warn(f"wheel inertia about the axle more than m r^2 (a ring of the wheel's "
                       f"mass): {', '.join(heavy)}; used as given")

    # -- wheels ---------------------------------------------------------------------------------

    def _root_rotation(self, link: str) -> np.ndarray:
        """Orientation of ``link``'s frame in the root link's frame, at the zero configuration."""
        rot = np.eye(3)
        while link != self.root:
            j = next(j for j in self._joints if j.child == link)
            rot = _matrix(j.origin)[:3, :3] @ rot
            link = j.parent
        return rot

    def _wheel_shape(self, j) -> tuple[float, tuple[float, float, float], str] | None:
        """(radius, centre in the link frame, what) of the wheel's cylinder (coaxial with
        the joint), sphere or mesh (the farthest vertex from the axle; the centre midway
        along the axle between its extreme vertices), the largest."""
        axis = np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis)
        best = None
        for c in self._links[j.child].collisions:
            g, t = c.geometry, _matrix(c.origin)
            if g is None:
                continue
            center = tuple(t[:3, 3].tolist())
            if g.sphere is not None:
                r, what = float(g.sphere.radius), "collision sphere"
            elif g.cylinder is not None and abs(float(t[:3, 2] @ axis)) > math.cos(
                    math.radians(LATERAL_TOLERANCE_DEG)):
                r, what = float(g.cylinder.radius), "collision cylinder"
            elif g.mesh is not None:
                vertices = self._mesh_arrays(g.mesh)[0] @ t[:3, :3].T + t[:3, 3]
                along = vertices @ axis
                r = float(np.max(np.linalg.norm(vertices - np.outer(along, axis), axis=1)))
                center = tuple((0.5 * (along.min() + along.max()) * axis).tolist())
                what = "collision mesh"
            else:
                continue
            if best is None or r > best[0]:
                best = (r, center, what)
        return best

    def _detect_wheels(self, radius_override: float, names: list[str],
                       effort_override: float) -> list[Wheel]:
        joints = {j.name: j for j in self._joints}
        lateral = math.cos(math.radians(LATERAL_TOLERANCE_DEG))
        if names:
            for n in names:
                if n not in joints:
                    self._fail(f"rover.wheels: no joint '{n}' (joints: {', '.join(joints)})")
                if joints[n].type != "continuous":
                    self._fail(f"rover.wheels: joint '{n}' is {joints[n].type}, not continuous")
            twice = _repeated(names)
            if twice is not None:  # most likely a typo for another wheel: silently dropping
                # the copy would drive fewer wheels than the list has
                self._fail(f"rover.wheels: joint '{twice}' is listed more than once (name "
                           f"each wheel joint once)")
            candidates = [joints[n] for n in names]
        else:
            candidates = [j for j in self._joints
                          if j.type == "continuous" and j.parent in self._chassis_links]
        wheels, off = [], []
        for j in candidates:
            axis = self._root_rotation(j.child) @ (np.asarray(j.axis, float) / np.linalg.norm(j.axis))
            if abs(axis[1]) < lateral:
                if names:
                    self._fail(f"rover.wheels: joint '{j.name}' turns about {np.round(axis, 3).tolist()} "
                               f"in the chassis frame, not about its y axis (a wheel rolls along x)")
                continue
            shape = self._wheel_shape(j)
            if radius_override > 0.0:
                center = shape[1] if shape is not None else (0.0, 0.0, 0.0)
                radius, source = radius_override, "rover.wheel_radius_m"
                if shape is not None and abs(radius - shape[0]) > RADIUS_WARN_FRACTION * shape[0]:
                    off.append(f"'{j.name}' {shape[2]} {shape[0]:g} m")
            elif shape is None:
                has = "no collision geometry" if not self._links[j.child].collisions else \
                    "no collision cylinder or sphere to read a radius from"
                self._fail(f"joint '{j.name}' (a wheel: continuous, lateral, on the chassis): "
                           f"link '{j.child}' has {has}; set rover.wheel_radius_m")
            else:
                radius, center, source = shape
            effort = None if j.limit is None else j.limit.effort
            if effort_override > 0.0:
                effort = effort_override
            elif effort is None:
                self._fail(f"joint '{j.name}': no <limit effort=...> (the wheel motor's torque "
                           f"limit, N m); set rover.wheel_effort_nm")
            if not effort > 0.0:  # within MAX_EFFORT_NM by _check_numbers; 0 is for passive joints
                self._fail(f"joint '{j.name}' <limit effort=\"{effort:g}\">: must be > 0 (the wheel "
                           f"motor's torque limit, N m), or set rover.wheel_effort_nm")
            velocity = (j.limit.velocity if j.limit is not None else None) or 0.0
            wheels.append(Wheel(j.name, j.child, radius, float(effort), center,
                                bool(axis[1] < 0.0), source, float(velocity)))
        if off:
            self._warn(f"rover.wheel_radius_m = {radius_override:g} m is more than "
                       f"{100 * RADIUS_WARN_FRACTION:g} % off the wheels' collision shapes "
                       f"({', '.join(off)}); the override is used")
        if not wheels:
            seen = [f"'{j.name}' ({j.type})" for j in self._joints if j.type != "fixed"]
            self._fail("no wheel joints found: a wheel is a continuous joint on the chassis "
                       "turning about the chassis y axis, its link carrying a collision "
                       "cylinder or sphere; movable joints here: " + (", ".join(seen) or "none")
                       + " (name them with rover.wheels)")
        radii = sorted({round(w.radius_m / RADIUS_TOLERANCE_M) for w in wheels})
        if len(radii) > 1:
            listed = ", ".join(f"'{w.joint}' {w.radius_m:g} m" for w in wheels)
            self._fail(f"the wheels' radii differ ({listed}); the plant drives every wheel with "
                       f"one torque: set rover.wheel_radius_m or choose rover.wheels")
        return wheels

    def _detect_casters(self) -> list[Caster]:
        driven = {w.joint for w in self.wheels}
        horizontal = math.sin(math.radians(LATERAL_TOLERANCE_DEG))
        casters = []
        for j in self._joints:
            if j.type != "continuous" or j.name in driven:
                continue
            axis = self._root_rotation(j.child) @ (np.asarray(j.axis, float) / np.linalg.norm(j.axis))
            shape = self._wheel_shape(j) if abs(axis[2]) < horizontal else None
            if shape is not None:
                casters.append(Caster(j.name, j.child, shape[0], shape[1]))
        return casters

    # -- the MJCF robot -------------------------------------------------------------------------

    def mjcf(self) -> mjcf.RootElement:
        """A fresh MJCF robot element (see the module docstring for what it holds)."""
        root = mjcf.RootElement(model=self.name)
        root.compiler.angle = "radian"
        root.default.geom.set_attributes(contype=_ROBOT_CONTYPE, conaffinity=_ROBOT_CONAFFINITY,
                                         group=_COLLISION_GROUP, mass=0)
        contact = root.default.add("default", dclass="wheel_contact")
        contact.geom.set_attributes(type="sphere", mass=0)
        # a caster's wheel touches the ground as a driven wheel does (a sphere), on a free hinge
        rolling = {w.joint: w for w in (*self.casters, *self.wheels)}
        hinges = {}
        chassis = self._add_body(root, contact, root.worldbody, self.root, None, rolling, hinges)
        chassis.add("site", name="imu", pos=[0, 0, 0], size=[0.02])
        for w in self.wheels:
            # positive torque about the (possibly flipped) hinge rolls the robot forward
            root.actuator.add("motor", name=w.joint, joint=hinges[w.joint], gear=[1],
                              ctrlrange=[-w.effort_nm, w.effort_nm],
                              forcerange=[-w.effort_nm, w.effort_nm])
        # the plant reads chassis_pos and chassis_quat as one 7-vector: keep them adjacent
        root.sensor.add("velocimeter", name="forward_vel", site="imu")
        root.sensor.add("framepos", name="chassis_pos", objtype="site", objname="imu")
        root.sensor.add("framequat", name="chassis_quat", objtype="site", objname="imu")
        for w in self.wheels:
            root.sensor.add("jointvel", name=f"{w.joint}_vel", joint=hinges[w.joint])
        return root

    def _add_body(self, root, contact, parent, link_name: str, joint, wheels: dict,
                  hinges: dict):
        """The body of ``link_name`` and its subtree; ``wheels``: the wheels and casters by
        joint name (each touches the ground through its sphere instead of its collisions)."""
        pos, quat = _pos_quat(_matrix(joint.origin) if joint is not None else np.eye(4))
        body = parent.add("body", name=link_name, pos=pos, quat=quat)
        if joint is not None and joint.type in _MOVING:
            driven = wheels.get(joint.name)
            hinges[joint.name] = self._add_joint(body, joint,
                                                 driven if isinstance(driven, Wheel) else None)
        link = self._links[link_name]
        if link.inertial is not None:
            t = _matrix(link.inertial.origin)
            r = t[:3, :3]
            full = r @ np.asarray(link.inertial.inertia, dtype=float) @ r.T
            body.add("inertial", pos=t[:3, 3].tolist(), mass=float(link.inertial.mass),
                     fullinertia=[full[0, 0], full[1, 1], full[2, 2],
                                  full[0, 1], full[0, 2], full[1, 2]])
        wheel = wheels.get(joint.name) if joint is not None else None
        if wheel is not None:
            geoms = [body.add("geom", name=wheel.joint, dclass=contact, size=[wheel.radius_m],
                              pos=list(wheel.center))]
        else:
            geoms = [self._add_collision(root, body, f"{link_name}_{i}", c)
                     for i, c in enumerate(link.collisions)]
        mu = self.friction.get(link_name)
        if mu is not None:  # Gazebo's friction, as given: this geom's, not the larger one
            for geom in filter(None, geoms):
                geom.set_attributes(priority=_GAZEBO_PRIORITY, friction=[mu, *_SPIN_ROLL])
        for child in self._children[link_name]:
            self._add_body(root, contact, body, child.child, child, wheels, hinges)
        return body

    @staticmethod
    def _add_joint(body, joint, wheel: Wheel | None):
        axis = np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
        if wheel is not None and wheel.flip:
            axis = -axis
        kind = "slide" if joint.type == "prismatic" else "hinge"
        attrs = {"name": joint.name, "type": kind, "axis": axis.tolist()}
        if joint.type != "continuous":
            attrs["range"] = [joint.limit.lower, joint.limit.upper]
        if joint.dynamics is not None:
            if joint.dynamics.damping is not None:
                attrs["damping"] = float(joint.dynamics.damping)
            if joint.dynamics.friction is not None:
                attrs["frictionloss"] = float(joint.dynamics.friction)
        return body.add("joint", **attrs)

    def _add_collision(self, root, body, name: str, c):
        g = c.geometry
        pos, quat = _pos_quat(_matrix(c.origin))
        if g.box is not None:
            return body.add("geom", type="box", size=(0.5 * np.asarray(g.box.size)).tolist(),
                            pos=pos, quat=quat)
        if g.cylinder is not None:
            return body.add("geom", type="cylinder",
                            size=[g.cylinder.radius, 0.5 * g.cylinder.length], pos=pos, quat=quat)
        if g.sphere is not None:
            return body.add("geom", type="sphere", size=[g.sphere.radius], pos=pos, quat=quat)
        if g.mesh is not None:
            vertices, faces = self._mesh_arrays(g.mesh)
            # inline vertices: MuJoCo reads only some file formats, trimesh reads them all;
            # the inertia is never used (the link's <inertial> is), "convex" always compiles
            asset = root.asset.add("mesh", name=name, vertex=vertices.ravel().tolist(),
                                   face=faces.ravel().tolist(), inertia="convex")
            return body.add("geom", type="mesh", mesh=asset, pos=pos, quat=quat)
        return None

    def _mesh_arrays(self, mesh) -> tuple[np.ndarray, np.ndarray]:
        """A collision mesh's (vertices [V, 3] m, scaled; faces [F, 3]), read once."""
        key = (mesh.filename, None if mesh.scale is None else tuple(np.ravel(mesh.scale)))
        if key not in self._mesh_cache:
            self._mesh_cache[key] = self._read_mesh(mesh)
        return self._mesh_cache[key]

    def _read_mesh(self, mesh) -> tuple[np.ndarray, np.ndarray]:
        import trimesh

        filename = self._resolve(fname=mesh.filename)
        try:
            # numpy's warnings on a file's absurd numbers (trimesh rounds them to merge
            # vertices) would be a second stderr line: the check below reports them
            with np.errstate(all="ignore"):
                tm = trimesh.load(filename, force="mesh")
        except Exception as exc:
            self._fail(f"mesh '{mesh.filename}' cannot be read ({exc})")
        scale = np.ones(3) if mesh.scale is None else np.broadcast_to(
            np.asarray(mesh.scale, dtype=float), (3,))
        vertices = np.asarray(tm.vertices, dtype=float) * scale
        # the file's numbers, as _check_numbers bounds the URDF's (a collision mesh is read
        # only when the model is built)
        if not (len(vertices) and np.all(np.abs(vertices) <= MAX_LENGTH_M)):  # False for NaN
            self._fail(f"mesh '{mesh.filename}': its vertices (times the scale) must be finite "
                       f"and within {MAX_LENGTH_M:g} m of the link's origin")
        return vertices, np.asarray(tm.faces, dtype=np.int64)

    # -- visuals -----------------------------------------------------------------------------------

    def _visual_problem(self, filename: str) -> str:
        """Why the visual mesh ``filename`` cannot be drawn ("" if it can), reading it as
        yourdfpy's scene will."""
        import trimesh

        found, why = self.packages.resolve(filename, self.path.parent)
        if found is None:
            return why
        try:
            with np.errstate(all="ignore"):
                loaded = trimesh.load(str(found), force="scene", ignore_broken=True)
        except Exception as exc:  # any reader's error: the file is not a mesh trimesh reads
            first = (str(exc).splitlines() or [type(exc).__name__])[0]
            return f"cannot be read ({type(exc).__name__}: {first[:80]})"
        if not loaded.geometry:
            return "holds no geometry trimesh can read"
        return ""

    def visuals(self) -> list[VisualMesh]:
        """Every visual of every link as a mesh in its link's frame, from yourdfpy's trimesh
        scene (primitives tessellated by trimesh, meshes loaded, materials applied).

        A visual mesh that cannot be found or read is left out, with one warning line naming
        the file and the link: the robot is drawn without it.
        """
        import yourdfpy

        robot = copy.deepcopy(self.urdf.robot)
        for link in robot.links:
            kept = []
            for v in link.visuals:
                mesh = v.geometry.mesh if v.geometry is not None else None
                problem = self._visual_problem(mesh.filename) if mesh is not None else ""
                if problem:
                    self._warn(f"link '{link.name}' <visual> mesh '{mesh.filename}': {problem}; "
                               f"drawn without it")
                else:
                    kept.append(v)
            link.visuals = kept
        with _quiet_yourdfpy():
            try:
                scene = yourdfpy.URDF(robot=robot, build_scene_graph=True, load_meshes=True,
                                      filename_handler=self._resolve).scene
            except Exception as exc:  # a visual never stops a run: drawn without any
                self._warn(f"the visuals cannot be built ({type(exc).__name__}: {exc}); "
                           f"drawn without them")
                return []
        parents = scene.graph.transforms.parents
        out = []
        for node in scene.graph.nodes_geometry:
            link = parents[node]  # yourdfpy hangs each visual on its link's frame
            t, geom_name = scene.graph.get(frame_to=node, frame_from=link)
            # one vertex per face corner: flat shading, crisp edges on boxes and cylinders
            geom = scene.geometry[geom_name]
            # a primitive (box, cylinder, sphere) is immutable: its triangles as a plain mesh
            mesh = geom.to_mesh() if hasattr(geom, "to_mesh") else geom.copy()
            mesh.apply_transform(t)
            mesh.unmerge_vertices()
            paint = mesh.visual.to_color() if mesh.visual.kind == "texture" else mesh.visual
            colors = np.asarray(paint.vertex_colors, dtype=np.uint8) if paint.kind is not None \
                else np.array([180, 180, 180, 255], dtype=np.uint8)  # trimesh's default grey
            if colors.ndim == 2 and len(colors) and np.all(colors == colors[0]):
                colors = colors[0]
            out.append(VisualMesh(link, node, np.asarray(mesh.vertices, dtype=np.float32),
                                  np.asarray(mesh.faces, dtype=np.uint32),
                                  np.asarray(mesh.vertex_normals, dtype=np.float32), colors))
        return out
