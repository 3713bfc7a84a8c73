"""Robots from URDF (rcsmflc/robot.py): real yourdfpy parsing, real MuJoCo, real recordings.

``models/rover.urdf`` must stay the rover of ``models/rover.xml``; ``models/diffbot.urdf``
is the second robot.  The bad-input cases edit a copy of a shipped URDF in a temporary
folder and run the real command line in-process; the paper-case runs are shortened as in
``tests/test_rover_run.py``.
"""

from __future__ import annotations

import copy
import logging
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pyarrow as pa
import pytest
from rerun.chunk import RrdReader

from rcsmflc.cli import main
from rcsmflc.plants.robot import RobotError, UrdfRobot, load_robot
from rcsmflc.plants.rover import RoverPlant
from rcsmflc.plants.terrain import GradeProfile
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

REPO = Path(__file__).resolve().parents[2]
ROVER_XML = REPO / "models" / "rover.xml"
ROVER_URDF = REPO / "models" / "rover.urdf"
DIFFBOT = REPO / "models" / "diffbot.urdf"
RERUN = Path(sys.executable).parent / "rerun"
FLAT = GradeProfile([(10.0, 0.0)])
#: the paper cases shortened for CI, as in test_rover_run.py
SHORT = ["terrain.segments.0.length_m=20", "terrain.segments.1.length_m=45",
         "terrain.segments.2.length_m=45"]
TINY = ["terrain.segments.0.length_m=6", "terrain.segments.1.length_m=6",
        "terrain.segments.2.length_m=6"]


def sets(overrides: list[str]) -> list[str]:
    return [a for s in overrides for a in ("--set", s)]


def body_inertia_matrix(model, body: int) -> np.ndarray:
    """A body's inertia about its CoM, in the body frame (MuJoCo stores principal axes)."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    rot = rot.reshape(3, 3)
    return rot @ np.diag(model.body_inertia[body]) @ rot.T


# -- models/rover.urdf is the rover of models/rover.xml ------------------------------------------------
def test_rover_urdf_and_mjcf_build_the_same_robot():
    """Built from rover.urdf and from rover.xml, the compiled robots agree body by body (mass,
    CoM, inertia, position), joint by joint (axis, position, damping), motor by motor (torque
    limit), and in wheel radius and I_R."""
    a, b = RoverPlant(FLAT, robot=ROVER_XML), RoverPlant(FLAT, robot=ROVER_URDF)
    ma, mb = a.model, b.model
    names = [ma.body(i).name for i in range(ma.nbody)]
    assert names == [mb.body(i).name for i in range(mb.nbody)]
    for i, name in enumerate(names):
        j = mb.body(name).id
        assert mb.body_mass[j] == pytest.approx(ma.body_mass[i], rel=1e-12), name
        np.testing.assert_allclose(mb.body_ipos[j], ma.body_ipos[i], atol=1e-12, err_msg=name)
        np.testing.assert_allclose(body_inertia_matrix(mb, j), body_inertia_matrix(ma, i),
                                   rtol=1e-9, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(mb.body_pos[j], ma.body_pos[i], atol=1e-12, err_msg=name)
    for w in a.wheel_names:
        ja, jb = ma.joint("rover/" + w), mb.joint("rover/" + w)
        np.testing.assert_allclose(jb.axis, ja.axis, atol=1e-12, err_msg=w)
        np.testing.assert_allclose(jb.pos, ja.pos, atol=1e-12, err_msg=w)
        assert mb.dof_damping[jb.dofadr[0]] == ma.dof_damping[ja.dofadr[0]], w
        np.testing.assert_array_equal(mb.actuator("rover/" + w).ctrlrange,
                                      ma.actuator("rover/" + w).ctrlrange)
    assert b.wheel_names == a.wheel_names
    assert b.wheel_radius_m == a.wheel_radius_m == pytest.approx(0.15)
    assert b.nominal_mass_kg == pytest.approx(a.nominal_mass_kg, rel=1e-12)
    assert b.reflected_inertia_kg == pytest.approx(a.reflected_inertia_kg, rel=1e-9)
    assert b.u_max == a.u_max


def test_rover_urdf_runs_the_paper_case_like_the_mjcf_rover(cli_json):
    """`run rover-uphill --robot models/rover.urdf` gives every phase's settling time, final,
    max and integrated error within 10 % (or 0.01 absolute) of the MJCF rover's."""
    mjcf_run = cli_json("rover-uphill", *sets(SHORT), "--no-rrd")
    urdf_run = cli_json("rover-uphill", *sets(SHORT), "--no-rrd", "--robot",
                        str(ROVER_URDF))
    assert urdf_run["converged"] and mjcf_run["converged"]
    for pa_, pb in zip(mjcf_run["phases"], urdf_run["phases"], strict=True):
        for key in ("settling_time_s", "final_abs_error", "max_abs_error", "iae"):
            assert pb[key] == pytest.approx(pa_[key], rel=0.10, abs=0.01), (pa_["name"], key)


# -- wheel detection ---------------------------------------------------------------------------------
def test_rover_urdf_wheels_are_its_four_continuous_joints():
    """On rover.urdf the wheels are the four continuous joints, radius 0.15 m from their
    collision cylinders, effort 8 N m, none with a flipped axis."""
    robot = UrdfRobot(ROVER_URDF)
    assert [w.joint for w in robot.wheels] == ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"]
    assert {(w.radius_m, w.effort_nm, w.flip, w.source) for w in robot.wheels} == {
        (0.15, 8.0, False, "collision cylinder")}


def test_diffbot_wheels_are_the_two_drive_joints_not_the_caster():
    """On diffbot.urdf the wheels are left/right_wheel_joint (radius 0.12 m, 5 N m; the
    right one's -y axis flipped so that positive torque drives forward); the caster's swivel
    (vertical) and wheel (on the swivelling fork) joints are not driven; the plant has two
    motors, u_max = 2 x 5 / 0.12 N, m = 18.9 kg and I_R = 1.2 kg."""
    robot = UrdfRobot(DIFFBOT)
    assert [(w.joint, w.radius_m, w.effort_nm, w.flip) for w in robot.wheels] == [
        ("left_wheel_joint", 0.12, 5.0, False), ("right_wheel_joint", 0.12, 5.0, True)]
    plant = RoverPlant(FLAT, robot=robot)
    assert plant.wheel_names == ["left_wheel_joint", "right_wheel_joint"]
    assert plant.u_max == pytest.approx(2 * 5.0 / 0.12)
    assert plant.nominal_mass_kg == pytest.approx(18.9)
    assert plant.reflected_inertia_kg == pytest.approx(1.2)
    # both hinges turn about the chassis +y: equal positive torques roll the robot forward
    plant.reset(0)
    for _ in range(250):
        obs = plant.step(20.0)
    assert obs.y_true > 0.3 and all(w > 0.0 for w in plant.wheel_speeds_rad_s())
    assert abs(plant.lateral_m()) < 1e-6


def test_wheel_overrides_choose_the_wheels_and_their_radius():
    """rover.wheels picks the driven joints and rover.wheel_radius_m replaces the radius
    read from the collision geometry (for the contact spheres and the plant)."""
    robot = load_robot(ROVER_URDF, wheel_radius_m=0.16, wheels=["wheel_rl", "wheel_rr"])
    assert [(w.joint, w.radius_m, w.source) for w in robot.wheels] == [
        ("wheel_rl", 0.16, "rover.wheel_radius_m"), ("wheel_rr", 0.16, "rover.wheel_radius_m")]
    plant = RoverPlant(FLAT, robot=robot)
    assert plant.wheel_names == ["wheel_rl", "wheel_rr"] and plant.wheel_radius_m == 0.16
    assert plant.model.nu == 2


def test_a_collision_mesh_becomes_a_mesh_geom(tmp_path):
    """A <collision> <mesh> (here the lidar OBJ on the chassis) is built as a MuJoCo mesh
    geom with the file's vertices."""
    def add_collision(root):
        visual = link(root, "lidar_link").find("visual")
        collision = ET.SubElement(link(root, "lidar_link"), "collision")
        collision.append(copy.deepcopy(visual.find("geometry")))

    text = diffbot_edited(add_collision)
    path = write_variant(tmp_path, text)
    plant = RoverPlant(FLAT, robot=path)
    m = plant.model
    meshes = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) == 1 and m.body(m.geom_bodyid[meshes[0]]).name == "rover/lidar_link"
    assert m.mesh_vertnum[m.geom_dataid[meshes[0]]] == 42


# -- the second robot on the paper cases -----------------------------------------------------------
@pytest.mark.parametrize("name", ["rover-uphill", "rover-downhill"])
def test_diffbot_meets_the_paper_figures_from_a_scenario_file(cli_json, tmp_path, name):
    """The diffbot, named by rover.robot in a scenario file (the JSON says so, with its two
    wheels), settles on every grade of the paper cases within 8 s to 4.2 +/- 0.05 m/s with
    final |e| <= 0.02 m/s, upright and straight (roll < 0.05 rad, drift < 0.5 m)."""
    scn = tmp_path / f"{name}-diffbot.toml"
    scn.write_text(f'base = "{name}"\n[rover]\nrobot = "diffbot"\n')
    s = cli_json(str(scn), *sets(SHORT), "--no-rrd")
    assert s["converged"] and s["mass_kg"] == pytest.approx(18.9)
    assert s["robot"] == str(REPO / "models" / "diffbot.urdf")
    assert s["wheels"] == ["left_wheel_joint", "right_wheel_joint"] and s["wheel_radius_m"] == 0.12
    for p in s["phases"]:
        if p["grade"] != 0.0:
            assert p["settling_time_s"] is not None and p["settling_time_s"] <= 8.0, p
            assert p["final_abs_error"] <= 0.02, p
    assert s["max_abs_roll_rad"] < 0.05 and s["lateral_drift_m"] < 0.5


# -- bad input: one line, exit 2, naming the element, nothing written --------------------------------
def write_variant(tmp_path: Path, text: str, name: str = "robot.urdf") -> Path:
    """A URDF beside a copy of the shipped meshes (so relative mesh paths resolve)."""
    shutil.copytree(REPO / "models" / "meshes", tmp_path / "meshes", dirs_exist_ok=True)
    path = tmp_path / name
    path.write_text(text)
    return path


def diffbot_edited(edit) -> str:
    """diffbot.urdf after ``edit(root)`` changed its XML tree."""
    root = ET.fromstring(DIFFBOT.read_text())
    edit(root)
    return ET.tostring(root, encoding="unicode")


def link(root, name: str):
    return root.find(f"link[@name='{name}']")


def joint(root, name: str):
    return root.find(f"joint[@name='{name}']")


def drop(parent, path: str) -> None:
    """Remove the element at ``path`` below ``parent``."""
    head, _, tag = path.rpartition("/")
    holder = parent.find(head) if head else parent
    holder.remove(holder.find(tag))


def set_attr(kind: str, name: str, path: str, attr: str, value: str) -> str:
    """diffbot.urdf with ``attr`` of the element at ``path`` in <kind name=...> set."""
    return diffbot_edited(lambda r: r.find(f"{kind}[@name='{name}']/{path}").set(attr, value))


def without(kind: str, name: str, path: str) -> str:
    """diffbot.urdf without the element at ``path`` in <kind name=...>."""
    return diffbot_edited(lambda r: drop(r.find(f"{kind}[@name='{name}']"), path))


def both_wheels_fixed(root) -> None:
    for name in ("left_wheel_joint", "right_wheel_joint"):
        joint(root, name).set("type", "fixed")


def twice(kind: str, name: str):
    """An edit adding a copy of <kind name=...> (the same name twice)."""
    return lambda root: root.append(copy.deepcopy(root.find(f"{kind}[@name='{name}']")))


def collision_mesh(filename: str):
    """An edit giving lidar_link a collision mesh read from ``filename``."""
    def edit(root):
        collision = ET.SubElement(link(root, "lidar_link"), "collision")
        ET.SubElement(ET.SubElement(collision, "geometry"), "mesh", filename=filename)
    return edit


def capsule_caster(root) -> None:
    link(root, "caster_wheel").find("collision/geometry/sphere").tag = "capsule"


BAD_INPUTS = {
    "not-xml": (lambda: "[rover]\nrobot = 'this is TOML'\n", r"not a URDF: the XML does not parse"),
    "not-urdf": (lambda: ROVER_XML.read_text(), r"not a URDF: the root element is <mujoco>"),
    "does-not-parse": (lambda: diffbot_edited(capsule_caster),
                       r"link 'caster_wheel' <collision>: <geometry> needs one of .*got <capsule>"),
    "bad-number": (lambda: set_attr("link", "base_link", "inertial/mass", "value", "sixteen"),
                   r"link 'base_link' <inertial> <mass value=\"sixteen\">: must be a number in "
                   r"\[1e-06, 100000\] kg"),
    "no-wheels": (lambda: diffbot_edited(both_wheels_fixed),
                  r"no wheel joints found.*'caster_swivel_joint' \(continuous\)"),
    "wheel-without-collision": (lambda: without("link", "left_wheel", "collision"),
                                r"joint 'left_wheel_joint' .*link 'left_wheel' has no collision "
                                r"geometry; set rover\.wheel_radius_m"),
    "no-mass": (lambda: without("link", "left_wheel", "inertial/mass"),
                r"link 'left_wheel' <inertial>: no <mass>"),
    "zero-mass": (lambda: set_attr("link", "base_link", "inertial/mass", "value", "0"),
                  r"link 'base_link' <inertial> <mass value=\"0\">: must be a number in "
                  r"\[1e-06, 100000\] kg"),
    "no-inertia": (lambda: without("link", "left_wheel", "inertial/inertia"),
                   r"link 'left_wheel' <inertial>: no <inertia>"),
    "negative-inertia": (lambda: set_attr("link", "caster_wheel", "inertial/inertia", "ixx", "-3e-4"),
                         r"link 'caster_wheel' <inertia>: principal moments"),
    "moving-link-without-inertial": (
        lambda: without("link", "caster_fork", "inertial"),
        r"link 'caster_fork' \(moved by joint 'caster_swivel_joint'\): no <inertial>"),
    "collision-mesh-not-found": (
        lambda: diffbot_edited(collision_mesh("meshes/missing.obj")),
        r"link 'lidar_link' <collision> mesh 'meshes/missing\.obj': file not found"),
    "zero-effort": (lambda: set_attr("joint", "left_wheel_joint", "limit", "effort", "0"),
                    r"joint 'left_wheel_joint' <limit effort=\"0\">: must be > 0"),
    "no-effort": (lambda: without("joint", "left_wheel_joint", "limit"),
                  r"joint 'left_wheel_joint': no <limit effort=\.\.\.>"),
    "nan-origin": (lambda: set_attr("joint", "base_joint", "origin", "xyz", "nan 0 0.12"),
                   r"joint 'base_joint' <origin xyz=\"nan 0 0\.12\">: each value must be a "
                   r"number in \[-100, 100\] m"),
    "inf-axis": (lambda: set_attr("joint", "caster_wheel_joint", "axis", "xyz", "0 inf 0"),
                 r"joint 'caster_wheel_joint' <axis xyz=\"0 inf 0\">: each value must be a number"),
    "nan-inertia": (lambda: set_attr("link", "caster_fork", "inertial/inertia", "iyy", "nan"),
                    r"link 'caster_fork' <inertial> <inertia iyy=\"nan\">: must be a number in"),
    "huge-radius": (
        lambda: set_attr("link", "left_wheel", "collision/geometry/cylinder", "radius", "1e300"),
        r"link 'left_wheel' <collision> <cylinder radius=\"1e300\">: must be a number in "
        r"\[1e-06, 100\] m"),
    "huge-box": (lambda: set_attr("link", "base_link", "visual/geometry/box", "size", "0.5 1e9 0.1"),
                 r"link 'base_link' <visual> <box size=\"0\.5 1e9 0\.1\">: each value must be"),
    "huge-effort": (lambda: set_attr("joint", "right_wheel_joint", "limit", "effort", "1e300"),
                    r"joint 'right_wheel_joint' <limit effort=\"1e300\">: must be a number in "
                    r"\[0, 100000\] N m"),
    "nan-damping": (lambda: set_attr("joint", "caster_swivel_joint", "dynamics", "damping", "nan"),
                    r"joint 'caster_swivel_joint' <dynamics damping=\"nan\">: must be a number "
                    r"in \[0, 100000\]"),
    "duplicate-link": (lambda: diffbot_edited(twice("link", "base_footprint")),
                       r"2 <link>s are named 'base_footprint'"),
    "duplicate-joint": (lambda: diffbot_edited(twice("joint", "lidar_joint")),
                        r"2 <joint>s are named 'lidar_joint'"),
    "radii-differ": (
        lambda: set_attr("link", "right_wheel", "collision/geometry/cylinder", "radius", "0.1"),
        r"the wheels' radii differ \('left_wheel_joint' 0\.12 m, 'right_wheel_joint' 0\.1 m\)"),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_robot_is_a_one_line_exit_2_naming_the_element_and_writes_nothing(
        capsys, tmp_path, case):
    """Every bad URDF the issues list (not XML/URDF, no parse, no wheels, a wheel without
    collision, missing or non-positive mass or inertia, a missing collision mesh, effort 0 or none; a
    NaN/inf or out-of-range number in an origin, axis, inertia, geometry, limit or dynamics;
    a link or joint name given twice), and wheels of different radii, exits 2 with one stderr
    line naming the element (and attribute), and writes no recording."""
    make, pattern = BAD_INPUTS[case]
    path = write_variant(tmp_path / "in", make())
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    for argv in (["run", "rover-uphill", "--rrd", str(out_dir / "run.rrd")],
                 ["compare", "rover-uphill", "--controllers", "pid,none"]):  # default path
        capsys.readouterr()
        assert main(argv + ["--robot", str(path)]) == 2, argv
        out, err = capsys.readouterr()
        lines = err.strip().splitlines()
        assert out == "" and len(lines) == 1, err
        assert re.search(pattern, lines[0]), lines[0]
        assert str(path) in lines[0]
        assert list(out_dir.iterdir()) == []
        assert sorted(p.name for p in tmp_path.iterdir()) == before  # no recordings/ either


def test_a_radius_override_accepts_a_wheel_without_collision(cli_json, tmp_path):
    """The wheel without collision geometry that is rejected above runs once
    rover.wheel_radius_m gives its radius."""
    make, _ = BAD_INPUTS["wheel-without-collision"]
    path = write_variant(tmp_path, make())
    s = cli_json("rover-uphill", *sets(TINY), "--no-rrd", "--robot", str(path), "--set",
                 "rover.wheel_radius_m=0.12")
    assert s["steps"] > 0 and s["distance_m"] >= 18.0


@pytest.mark.parametrize("argv, field", [
    (["run", "welding-step", "--robot", str(DIFFBOT)], "--robot"),
    (["run", "rover-uphill", "--set", "rover.wheel_radius_m=0.2"], "URDF robot only"),
    (["run", "rover-uphill", "--set", "rover.wheel_radius_m=-1", "--robot", str(DIFFBOT)],
     "rover.wheel_radius_m"),
    (["run", "rover-uphill", "--set", 'rover.wheels=["caster_swivel_joint"]', "--robot",
      str(DIFFBOT)], "rover.wheels: joint 'caster_swivel_joint' turns about"),
    (["run", "rover-uphill", "--set", "rover.wheel_radius_m=1e300", "--robot", str(DIFFBOT)],
     "rover.wheel_radius_m"),
    (["run", "rover-uphill", "--set", 'rover.wheels=["left_wheel_joint","left_wheel_joint"]',
      "--robot", str(DIFFBOT)], "rover.wheels: joint 'left_wheel_joint' is listed more than once"),
    (["run", "rover-uphill", "--robot", "no/such/robot.urdf"], "no such file"),
])
def test_robot_options_out_of_place_exit_2(capsys, tmp_path, argv, field):
    """--robot on a welding scenario, a wheel override on the MJCF rover, a negative or a
    huge radius, a named wheel that does not roll along x, a wheel named twice, a missing
    file: one line, exit 2."""
    capsys.readouterr()
    assert main(argv + ["--no-rrd"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and field in err, err


def test_load_robot_raises_robot_error_a_value_error():
    """RobotError is a ValueError (so build_plant turns it into exit 2), raised by load."""
    assert issubclass(RobotError, ValueError)
    with pytest.raises(RobotError, match=r"robot .*rover\.xml: rover\.wheel_radius_m"):
        load_robot(ROVER_XML, wheel_radius_m=0.1)


# -- the recording of a URDF robot ----------------------------------------------------------------------
def test_recording_of_a_urdf_robot_holds_its_visual_meshes_posed_every_frame(tmp_path):
    """A diffbot run's recording holds every visual of the URDF (yourdfpy's trimesh scene:
    primitives and the lidar OBJ mesh) as a Mesh3D under world/rover/<link>/<visual> with
    the scene's triangles, each link posed >= 30 times per simulated second, the chassis
    ending where the run ends; `rerun rrd verify` accepts the file."""
    scn = scenarios.load("rover-uphill", TINY, robot=str(DIFFBOT))
    result = run(scn, bodies=True)
    path = tmp_path / "diffbot.rrd"
    from rcsmflc.views import recording

    recording.write([result], path)
    ents: dict[str, list[pa.RecordBatch]] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        ents.setdefault(chunk.entity_path.lstrip("/"), []).append(chunk.to_record_batch())
    visuals = UrdfRobot(DIFFBOT).visuals()
    assert {v.link for v in visuals} == {"base_link", "left_wheel", "right_wheel", "caster_fork",
                                         "caster_wheel", "lidar_link"}
    sim_s = result.summary["sim_time_s"]
    for v in visuals:
        rb = ents[f"world/rover/{v.link}/{v.name}"][0]
        tris = np.asarray(rb.column("Mesh3D:triangle_indices").to_pylist()[0])
        verts = np.asarray(rb.column("Mesh3D:vertex_positions").to_pylist()[0])
        assert len(tris) == len(v.faces) and len(verts) == len(v.vertices) > 0, v.name
        poses = [b for b in ents[f"world/rover/{v.link}"] if "Transform3D:translation" in b.schema.names]
        assert sum(b.num_rows for b in poses) >= 30 * sim_s, v.link
    lidar = next(v for v in visuals if v.name == "lidar")
    assert len(lidar.faces) == 80  # the OBJ file's triangles
    poses = [b for b in ents["world/rover/base_link"] if "Transform3D:translation" in b.schema.names]
    last = np.asarray(poses[-1].column("Transform3D:translation").to_pylist()[-1][0])
    body = result.model.body("rover/base_link").id
    np.testing.assert_allclose(last, result.trace.extra["body_pos"][-1, body], atol=1e-5)
    assert not [e for e in ents if re.fullmatch(r"world/rover/[^/]+/.*_\d+", e)]  # no collision geoms
    proc = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_a_robot_file_that_is_neither_urdf_nor_mjcf_is_a_one_line_exit_2(capsys, tmp_path):
    """A --robot file without the .urdf suffix is read as MJCF; if it is not MJCF either the
    run exits 2 with one stderr line naming the file (no traceback)."""
    path = tmp_path / "robot.txt"
    path.write_text("not a robot at all\n")
    assert main(["run", "rover-uphill", "--no-rrd", "--robot", str(path)]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and len(lines) == 1 and str(path) in lines[0]
    assert "not a usable MJCF or URDF file" in lines[0]


@pytest.mark.filterwarnings("error")  # a numpy warning would be a second stderr line
def test_a_collision_mesh_with_a_huge_vertex_is_a_one_line_exit_2(capsys, tmp_path):
    """A collision mesh whose file has a vertex beyond MAX_LENGTH_M (1e300 m) exits 2 with one
    line naming the mesh (no traceback, nothing run)."""
    (tmp_path / "huge.obj").write_text("v 0 0 0\nv 1e300 0 0\nv 0 0.1 0\nv 0 0 0.1\n"
                                       "f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n")

    def add_collision(root):
        collision = ET.SubElement(link(root, "lidar_link"), "collision")
        ET.SubElement(ET.SubElement(collision, "geometry"), "mesh", filename="huge.obj")

    path = write_variant(tmp_path, diffbot_edited(add_collision))
    assert main(["run", "rover-uphill", "--no-rrd", "--robot", str(path)]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and len(lines) == 1, err
    assert "mesh 'huge.obj': its vertices (times the scale) must be finite" in lines[0]


# -- MuJoCo's own fault reports and limits -------------------------------------------------------------
def test_a_mujoco_bad_control_warning_is_a_plant_fault_at_the_next_check():
    """A control MuJoCo flags as bad (mjWARN_BADCTRL: it zeroes the motors and carries on)
    is a PlantFault at the plant's next state check, naming the warning."""
    from rcsmflc.plants.base import PlantFault

    plant = RoverPlant(FLAT, robot=DIFFBOT)
    plant.data.ctrl[:] = np.nan  # what step() never writes: MuJoCo's own check must see it
    mujoco.mj_step(plant.model, plant.data)
    with pytest.raises(PlantFault, match=r"mjWARN_BADCTRL"):
        plant.check_state()


def test_mujocos_unstable_log_line_is_dropped(caplog):
    """MuJoCo's own "simulation is unstable" log line (a second stderr line next to the
    PlantFault that names the same warning) is not logged."""
    plant = RoverPlant(FLAT, robot=DIFFBOT)
    plant.data.ctrl[:] = np.nan
    with caplog.at_level(logging.DEBUG):
        mujoco.mj_step(plant.model, plant.data)
    assert plant.data.warning[mujoco.mjtWarning.mjWARN_BADCTRL].number == 1
    assert not [r for r in caplog.records if "unstable" in r.getMessage()]


def test_an_mjcf_motor_beyond_mujocos_range_is_a_one_line_exit_2(capsys, tmp_path):
    """An MJCF rover whose motors' ctrlrange is +-1e300 N m (MuJoCo zeroes controls beyond
    mjMAXVAL = 1e10) exits 2 with one line naming the file and the torque limit."""
    path = tmp_path / "huge.xml"
    path.write_text(re.sub(r'(ctrl|force)range="[^"]*"', r'\1range="-1e300 1e300"',
                           ROVER_XML.read_text()))
    assert main(["run", "rover-uphill", "--no-rrd", "--robot", str(path)]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and len(lines) == 1, err
    assert str(path) in lines[0] and "motor torque limit 1e+300 N m must be in" in lines[0]


def test_an_mjcf_robot_mujoco_rejects_is_a_one_line_exit_2(capsys, tmp_path):
    """An MJCF rover MuJoCo will not compile (a negative wheel mass) exits 2 with one line
    holding MuJoCo's error and the element it names."""
    path = tmp_path / "negative.xml"
    path.write_text(ROVER_XML.read_text().replace('mass="0" friction', 'mass="-5" friction', 1))
    assert main(["run", "rover-uphill", "--no-rrd", "--robot", str(path)]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and len(lines) == 1, err
    assert f"robot {path}: MuJoCo cannot compile it:" in lines[0] and "'wheel_fl'" in lines[0]
