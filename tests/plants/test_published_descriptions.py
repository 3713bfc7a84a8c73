"""Published robot descriptions drive as their authors meant (issue 28): Gazebo friction
(``<gazebo reference>`` mu1/mu2), xacro inside a ``.urdf`` and xacro arguments, collision
meshes in a package that is not installed; our three examples of them, and their bad input.

Real URDF and xacro files, real MuJoCo physics, the real command line in-process; the runs are
a few metres of each paper grade.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
from test_ros_robots import FLAT, MODELS, sets, warnings_of

import rcsmflc
from rcsmflc.plants.robot import load_robot
from rcsmflc.plants.rover import RoverPlant

CASTER = MODELS / "fixed_caster.urdf"
XACRO_SKID = MODELS / "xacro_skid.urdf"
ABSENT = MODELS / "absent_meshes.urdf"
#: each paper grade cut to a few metres (8 m of flat: a steady stretch after the ramp)
SHORT = ["terrain.segments.0.length_m=8", "terrain.segments.1.length_m=8",
         "terrain.segments.2.length_m=8"]

#: example -> (the overrides it needs, a speed it reaches m/s)
EXAMPLES = {
    CASTER: ([], 1.0),
    XACRO_SKID: (["rover.xacro_args.namespace=bot_"], 1.2),
    ABSENT: (["rover.missing_meshes=primitive"], 1.0),
}


def touching(plant: RoverPlant) -> dict[str, list[float]]:
    """Body name -> the sliding friction of each of its contacts with the ground, parked."""
    plant.reset(0)
    for _ in range(500):
        plant.step(0.0)
    m, d = plant.model, plant.data
    out: dict[str, list[float]] = {}
    for c in d.contact[:d.ncon]:
        body = m.body(m.geom_bodyid[c.geom1] or m.geom_bodyid[c.geom2]).name
        out.setdefault(body.removeprefix("rover/"), []).append(float(c.friction[0]))
    return out


# -- 1. Gazebo friction ------------------------------------------------------------------------
def flat_force_n(gazebo_friction: bool) -> float:
    """The fixed-caster robot's mean drive force at a steady 1 m/s on the flat, N."""
    r = rcsmflc.run("rover-uphill", controller="rcsmflc", robot=CASTER, overrides=[
        *SHORT, "speed.target_mps=1.0", f"rover.gazebo_friction={str(gazebo_friction).lower()}"])
    x = r.trace.extra["x_m"]
    steady = (x > 3.0) & (x < 6.5)  # after the ramp, before the first grade's blend
    assert abs(float(np.mean(r.trace.y[steady])) - 1.0) < 0.03
    return float(np.mean(r.trace.u[steady]))


def test_gazebo_friction_lets_a_fixed_caster_slide():
    """A caster fixed to the chassis and made frictionless by <gazebo> mu1 = mu2 = 0 slides:
    holding 1 m/s on the flat takes less than 10 % of the force it takes when the tags are
    ignored and the caster drags with the ground's friction 1.0 (measured: 1.2 N against
    25 N, the rest being the wheels' joint damping)."""
    on, off = flat_force_n(True), flat_force_n(False)
    assert on < 0.1 * off, (on, off)
    # the drag ignored tags leave is the caster's share of the weight (about a quarter)
    assert 15.0 < off < 35.0


def test_each_links_gazebo_friction_is_its_ground_contacts_friction():
    """Parked, the caster's contact with the ground has friction 0 (<mu1>0.0</mu1>, the
    element form; MuJoCo's least, 1e-5) and each wheel's 0.5 (<mu1 value="0.5"/> with mu2
    50, the attribute form: the smaller, as MuJoCo cannot orient the ellipse by the wheel);
    with rover.gazebo_friction = false every one has the ground's 1.0."""
    on = touching(RoverPlant(FLAT, robot=load_robot(CASTER)))
    assert on == {"caster": [mujoco.mjMINMU], "left_wheel": [0.5], "right_wheel": [0.5]}
    off = touching(RoverPlant(FLAT, robot=load_robot(CASTER, gazebo_friction=False)))
    assert off == {"caster": [1.0], "left_wheel": [1.0], "right_wheel": [1.0]}


def test_what_mujoco_cannot_express_is_one_warning(cli):
    """mu1 != mu2 and kp/kd are named in one warning line saying what is used; with
    rover.gazebo_friction = false the one line says the tags are ignored."""
    base = ["run", "rover-uphill", "--robot", str(CASTER), "--no-rrd", *sets(SHORT),
            "--set", "speed.target_mps=1.0"]
    rc, _, err = cli(base)
    assert rc == 0, err
    lines = warnings_of(err)
    assert len(lines) == 1 and err.strip().splitlines() == lines, err
    for w in ("'left_wheel' 0.5/50", "'right_wheel' 0.5/50", "the smaller used in every "
              "direction", "least friction on 'caster': 1e-05 used",
              "kp/kd on 'left_wheel', 'right_wheel' ignored"):
        assert w in lines[0], (w, lines[0])
    rc, _, err = cli(base + ["--set", "rover.gazebo_friction=false"])
    assert rc == 0, err
    lines = warnings_of(err)
    assert len(lines) == 1 and "caster, left_wheel, right_wheel are ignored" in lines[0], err


# -- 4. the examples --------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["rover-uphill", "rover-downhill"])
@pytest.mark.parametrize("path", list(EXAMPLES), ids=lambda p: p.stem)
def test_each_example_drives_the_paper_grades_with_the_heading_loop(cli_json, path, scenario):
    """Each example (fixed frictionless caster, xacro with an argument, absent collision
    meshes) settles every grade of the paper's cases at a speed it reaches, with the heading
    loop, drifting off its line by at most 0.1 m."""
    overrides, speed = EXAMPLES[path]
    s = cli_json(scenario, "--robot", str(path), "--no-rrd",
                 *sets([*SHORT, *overrides, f"speed.target_mps={speed}"]))
    assert s["converged"], s["phases"]
    assert s["lateral_drift_m"] <= 0.1


# -- 2. xacro ----------------------------------------------------------------------------------
def test_a_urdf_holding_xacro_is_expanded_with_its_arguments(cli, refused):
    """A .urdf holding xacro and $(arg namespace) is expanded with rover.xacro_args (one
    stderr line says so): the links carry the prefix given; without the argument the error
    names it and the key that sets it."""
    robot = load_robot(XACRO_SKID, xacro_args={"namespace": "bot_"})
    assert robot.root == "bot_base_footprint"
    assert [w.joint for w in robot.wheels] == [
        f"bot_{n}_wheel_joint" for n in ("front_left", "front_right", "rear_left", "rear_right")]
    assert load_robot(XACRO_SKID, xacro_args={"namespace": ""}).root == "base_footprint"
    rc, _, err = cli(["run", "rover-uphill", "--robot", str(XACRO_SKID), "--no-rrd", *sets(
        [*SHORT, "speed.target_mps=1.2", "rover.xacro_args.namespace="])])
    assert rc == 0, err
    assert warnings_of(err) == [f"rcsmflc: warning: robot {XACRO_SKID}: a .urdf holding xacro: "
                                f"expanded with xacro as a .xacro file"]
    refused(["run", "rover-uphill", "--robot", str(XACRO_SKID), "--no-rrd"],
            "xacro argument 'namespace'", "rover.xacro_args.namespace")


def test_without_the_extra_a_urdf_holding_xacro_says_what_to_install(refused, monkeypatch):
    """Without the xacro package the .urdf holding xacro is refused with the install hint."""
    monkeypatch.setitem(sys.modules, "xacro", None)
    refused(["run", "rover-uphill", "--robot", str(XACRO_SKID), "--no-rrd"],
            "holds xacro", "pip install 'rcsmflc[xacro]'")


# -- 3. missing meshes -------------------------------------------------------------------------
def test_missing_collision_meshes_become_primitives_of_the_links_inertia(cli):
    """With rover.missing_meshes = "primitive" each wheel touches the ground through a sphere
    of the solid disc its inertia gives (r^2 = 2 I / m = 0.11 m), the chassis' mesh is its
    inertia's box (0.50 x 0.36 x 0.14 m), and parked the robot stands on its four wheels
    only; one warning lists the five replacements."""
    robot = load_robot(ABSENT, missing_meshes="primitive")
    assert [w.radius_m for w in robot.wheels] == pytest.approx([0.11] * 4, abs=1e-9)
    plant = RoverPlant(FLAT, robot=robot)
    box = [g for g in range(plant.model.ngeom)
           if plant.model.body(plant.model.geom_bodyid[g]).name == "rover/base_link"]
    assert plant.model.geom_size[box[0]] == pytest.approx([0.25, 0.18, 0.07], abs=1e-5)
    assert set(touching(plant)) == {f"{n}_wheel" for n in
                                    ("front_left", "front_right", "rear_left", "rear_right")}
    rc, _, err = cli(["run", "rover-uphill", "--robot", str(ABSENT), "--no-rrd", *sets(
        [*SHORT, "speed.target_mps=1.0", "rover.missing_meshes=primitive"])])
    assert rc == 0, err
    lines = warnings_of(err)
    assert len(lines) == 1 and lines[0].count("cylinder r 0.11 m") == 4, err
    assert "'base_link' box 0.5 x 0.36 x 0.14 m" in lines[0]


def test_a_wheel_whose_inertia_gives_no_width_gets_the_default_with_a_warning(tmp_path):
    """A thin-disc inertia (I_across = I_axle / 2) leaves no width: the replacement cylinder
    is 0.05 m wide, of the radius rover.wheel_radius_m gives, and the warning says so."""
    root = ET.parse(ABSENT).getroot()
    for inertia in root.iterfind("link/inertial/inertia"):
        if inertia.get("iyy") == "0.009075":
            inertia.set("ixx", "0.0045375")
            inertia.set("izz", "0.0045375")
    path = tmp_path / "thin.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    robot = load_robot(path, 0.12, missing_meshes="primitive")
    assert {w.radius_m for w in robot.wheels} == {0.12}
    wheel = robot.urdf.link_map["front_left_wheel"].collisions[0].geometry.cylinder
    assert (wheel.radius, wheel.length) == (0.12, 0.05)


def test_by_default_a_missing_collision_mesh_is_refused_naming_the_way_on(cli):
    """Strict by default: one error line names the mesh, the package and
    rover.missing_meshes."""
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(ABSENT), "--no-rrd"])
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    for w in ("package://absent_description/meshes/base.stl", "package 'absent_description' "
              "not found", 'or set rover.missing_meshes = "primitive"'):
        assert w in err, (w, err)


# -- 5. bad input -------------------------------------------------------------------------------
def caster_tag(tag: str, text: str | None = None, value: str | None = None):
    def edit(root):
        g = root.find("gazebo[@reference='caster']")
        for el in list(g):
            g.remove(el)
        el = ET.SubElement(g, tag)
        if value is not None:
            el.set("value", value)
        el.text = text
    return edit


@pytest.mark.parametrize("edit, words", [
    (caster_tag("mu1", "-0.1"), ['<gazebo reference="caster"> <mu1>', "'-0.1'", ">= 0"]),
    (caster_tag("mu2", value="slippery"), ["<mu2>", "'slippery'", "a number >= 0"]),
    (caster_tag("mu1", "nan"), ["<mu1>", "'nan'", "a number >= 0"]),
    (caster_tag("fdir1", "0 0 0"), ["<fdir1>", "'0 0 0'", "non-zero length"]),
])
def test_bad_gazebo_friction_is_refused_naming_the_tag(refused, tmp_path, edit, words):
    """A friction coefficient negative or not a number, or a zero-length fdir1: exit 2."""
    root = ET.parse(CASTER).getroot()
    edit(root)
    path = tmp_path / "bad.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    refused(["run", "rover-uphill", "--robot", str(path), "--no-rrd"], *words,
            "rover.gazebo_friction = false")


@pytest.mark.parametrize("setting, words", [
    ("rover.missing_meshes=boxes", ["rover.missing_meshes", "'strict', 'primitive'"]),
    ("rover.xacro_args=5", ["rover.xacro_args", "table of strings"]),
    ("rover.xacro_args.namespace=3", ["rover.xacro_args.namespace", "must be a string"]),
    ("rover.gazebo_friction=1", ["rover.gazebo_friction", "true or false"]),
])
def test_bad_rover_fields_are_refused_naming_the_field(refused, setting, words):
    """An unknown missing_meshes value, xacro_args not a table of strings: exit 2."""
    refused(["run", "rover-uphill", "--robot", str(XACRO_SKID), "--no-rrd", "--set", setting],
            *words)
