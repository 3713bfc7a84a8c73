"""ROS robots as published (issue 17): the example URDFs of every layout, casters, missing
limits, package paths, xacro, visual meshes that cannot be read, runs that end early.

Everything here parses real URDF and xacro files, drives real MuJoCo physics and reads real
recordings; bad input runs the real command line in-process.  The runs are short: a few
metres of each paper grade.
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import read_rrd, texts

from rcsmflc.plants.robot import RobotError, UrdfRobot, load_robot
from rcsmflc.plants.rover import RoverPlant
from rcsmflc.plants.terrain import GradeProfile
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.rover_run import build_plant

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
DIFFBOT = MODELS / "diffbot.urdf"
FLAT = GradeProfile([(10.0, 0.0)])
#: each paper grade cut to a few metres (the robots here are slow)
SHORT = ["terrain.segments.0.length_m=6", "terrain.segments.1.length_m=8",
         "terrain.segments.2.length_m=8"]

#: file -> (driven wheel joints, caster wheel joints, wheel radius m, effort N m, mass kg,
#: top speed m/s = <limit velocity> x radius)
EXAMPLES = {
    "burger_like.urdf": (["wheel_left_joint", "wheel_right_joint"], ["caster_wheel_joint"],
                         0.033, 1.5, 1.0, 0.22),
    "freight_like.urdf": (["l_wheel_joint", "r_wheel_joint"],
                          ["front_caster_wheel_joint", "back_caster_wheel_joint"],
                          0.0613, 8.85, 70.0, 1.07),
    "jackal_like.urdf": (["front_left_wheel", "front_right_wheel", "rear_left_wheel",
                          "rear_right_wheel"], [], 0.098, 6.0, 17.0, 2.0),
    "husky_like.urdf": (["front_left_wheel", "front_right_wheel", "rear_left_wheel",
                         "rear_right_wheel"], [], 0.1651, 20.0, 50.0, 1.0),
}


def sets(overrides: list[str]) -> list[str]:
    return [a for s in overrides for a in ("--set", s)]


def edited(path: Path, edit, out: Path) -> Path:
    """``path``'s URDF after ``edit(root)``, written to ``out`` (beside a copy of the meshes)."""
    root = ET.parse(path).getroot()
    edit(root)
    out.parent.mkdir(parents=True, exist_ok=True)
    shutil.copytree(MODELS / "meshes", out.parent / "meshes", dirs_exist_ok=True)
    out.write_text(ET.tostring(root, encoding="unicode"))
    return out


def warnings_of(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith("rcsmflc: warning: ")]


# -- the example robots ---------------------------------------------------------
@pytest.mark.parametrize("name", list(EXAMPLES))
def test_each_example_names_its_real_robot_and_figures(name):
    """Each example URDF says in its comment which real robot it is modelled on and gives the
    figures the issue asks for (mass, wheel radius, track, motor effort, top speed)."""
    text = (MODELS / name).read_text()
    head = text[:text.index("<robot ")].lower()
    assert "modelled on" in head
    for figure in ("mass", "wheel radius", "track", "motor effort", "top speed"):
        assert figure in head, figure


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_each_example_loads_with_its_wheels_and_casters_identified(name):
    """Each example loads; its driven wheels are exactly the drive joints (radius, effort, top
    speed as the file states), its casters' wheels are casters with a free hinge and no
    motor, and the compiled robot has the stated mass."""
    wheels, casters, radius, effort, mass, top = EXAMPLES[name]
    robot = UrdfRobot(MODELS / name)
    assert [w.joint for w in robot.wheels] == wheels
    assert all(w.radius_m == pytest.approx(radius, abs=1e-6) and w.effort_nm == effort
               for w in robot.wheels)
    assert min(w.velocity_rad_s * w.radius_m for w in robot.wheels) == pytest.approx(top, rel=0.01)
    assert [c.joint for c in robot.casters] == casters
    plant = RoverPlant(FLAT, robot=robot)
    m = plant.model
    assert plant.wheel_names == wheels and m.nu == len(wheels)
    assert plant.nominal_mass_kg == pytest.approx(mass, rel=1e-9)
    for c in casters:
        hinge = m.joint("rover/" + c)
        assert hinge.type[0] == mujoco.mjtJoint.mjJNT_HINGE
        assert not any(m.actuator_trnid[a, 0] == hinge.id for a in range(m.nu))
        geom = m.geom("rover/" + c)  # its contact sphere
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and geom.bodyid[0] == hinge.bodyid[0]


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_a_parked_example_rests_on_its_wheels_and_casters(name):
    """Parked (no torque) for 2 s, each example stands on all its wheels and casters and on
    nothing else, level (roll and pitch < 0.01 rad) and still (< 1 mm/s)."""
    wheels, casters, *_ = EXAMPLES[name]
    plant = RoverPlant(FLAT, robot=MODELS / name)
    plant.reset(0)
    for _ in range(1000):
        obs = plant.step(0.0)
    m, d = plant.model, plant.data
    touching = set()
    for c in d.contact[:d.ncon]:
        for g in (c.geom1, c.geom2):
            if m.geom_bodyid[g] != 0:
                touching.add(m.geom(g).name.removeprefix("rover/"))
    assert touching == set(wheels + casters)
    roll, pitch = plant.roll_pitch_rad()
    assert abs(roll) < 0.01 and abs(pitch) < 0.01
    assert abs(obs.y_true) < 1e-3


def test_casters_roll_and_swivel_behind_their_axis():
    """Driven forward at about 0.5 m/s with both casters first turned 1.2 rad aside, the
    freight_like's casters swing round to trail their swivel axis (|angle| < 0.1 rad) and
    their wheels roll at v / r (within 5 %), so they do not drag."""
    plant = RoverPlant(FLAT, robot=MODELS / "freight_like.urdf")
    m, d = plant.model, plant.data
    obs = plant.reset(0)
    swivels = [m.joint(f"rover/{s}_caster_swivel_joint") for s in ("front", "back")]
    for j in swivels:
        d.qpos[j.qposadr[0]] = 1.2
    mujoco.mj_forward(m, d)
    for _ in range(2000):
        obs = plant.step(60.0 if obs.y_true < 0.5 else 0.0)
    for j in swivels:
        angle = math.remainder(float(d.qpos[j.qposadr[0]]), 2 * math.pi)
        assert abs(angle) < 0.1, (j.name, angle)
    for s in ("front", "back"):
        spin = float(d.qvel[m.joint(f"rover/{s}_caster_wheel_joint").dofadr[0]])
        assert spin == pytest.approx(obs.y_true / 0.03, rel=0.05), s


@pytest.mark.parametrize("name, speed", [("jackal_like.urdf", 1.5), ("husky_like.urdf", 0.9)])
@pytest.mark.parametrize("scenario", ["rover-uphill", "rover-downhill"])
def test_skid_steer_examples_drive_the_paper_grades_on_equal_torques(cli_json, name, speed,
                                                                    scenario):
    """The four-wheel skid-steer examples, at a speed they can reach, with equal torques on
    every wheel (no heading loop), converge on every grade of the shortened paper cases, with
    lateral drift <= 0.3 m and a final |e| <= 0.02 m/s."""
    s = cli_json(scenario, "--robot", str(MODELS / name), "--no-rrd",
                 *sets(SHORT + [f"speed.target_mps={speed}", "heading.controller=none"]))
    assert s["heading"]["controller"] == "none"
    assert s["converged"] and "stopped" not in s
    assert s["lateral_drift_m"] <= 0.3
    assert s["distance_m"] >= 22.0
    for p in s["phases"]:
        assert p["settling_time_s"] is not None and p["final_abs_error"] <= 0.02, p


@pytest.mark.parametrize("name, speed", [("burger_like.urdf", 0.2), ("freight_like.urdf", 1.0)])
@pytest.mark.parametrize("scenario", ["rover-uphill", "rover-downhill"])
def test_caster_examples_drive_the_paper_grades_with_the_heading_loop(cli_json, name, speed,
                                                                      scenario):
    """The two-wheel examples with casters (rear; front and back), at a speed they can reach
    and with the default heading loop, converge on every grade of the shortened paper cases,
    with lateral drift <= 0.3 m and a final |e| <= 0.02 m/s."""
    s = cli_json(scenario, "--robot", str(MODELS / name), "--no-rrd",
                 *sets(SHORT + [f"speed.target_mps={speed}"]))
    assert s["converged"] and "stopped" not in s
    assert s["lateral_drift_m"] <= 0.3
    assert s["distance_m"] >= 22.0
    for p in s["phases"]:
        assert p["settling_time_s"] is not None and p["final_abs_error"] <= 0.02, p


# -- the speed check ---------------------------------------------------------
def test_a_target_speed_beyond_the_wheels_is_refused_naming_both(refused):
    """The burger_like at the paper's 4.2 m/s (its wheels reach 6.67 rad/s x 0.033 m = 0.22
    m/s) is refused before the run, exit 2, naming the target and the wheels' top speed."""
    refused(["run", "rover-uphill", "--robot", str(MODELS / "burger_like.urdf")],
            "speed.target_mps = 4.2 m/s", "0.22 m/s", "6.67", "0.033 m")


def test_a_target_speed_the_wheels_reach_is_not_refused():
    """The same robot at 0.2 m/s passes the check (the plant is built)."""
    scn = scenarios.load("rover-uphill", ["speed.target_mps=0.2", *SHORT],
                         robot=str(MODELS / "burger_like.urdf"))
    assert build_plant(scn).wheel_names == ["wheel_left_joint", "wheel_right_joint"]


# -- missing or wrong limits ---------------------------------------------------------
def without_efforts(root) -> None:
    for name in ("left_wheel_joint", "right_wheel_joint"):
        joint = root.find(f"joint[@name='{name}']")
        joint.remove(joint.find("limit"))


def test_a_missing_effort_names_the_option_that_supplies_it(refused, tmp_path):
    """A wheel without <limit effort> is refused naming the joint and rover.wheel_effort_nm."""
    path = edited(DIFFBOT, without_efforts, tmp_path / "in" / "robot.urdf")
    refused(["run", "rover-uphill", "--robot", str(path), "--no-rrd"],
            "joint 'left_wheel_joint': no <limit effort=...>", "set rover.wheel_effort_nm")


def test_wheel_effort_supplies_a_missing_limit_and_overrides_a_given_one(cli_json, tmp_path):
    """rover.wheel_effort_nm = 4 makes the effort-less diffbot run (to the end of a short
    case), and on the shipped diffbot (5 N m) sets the motors to +-4 N m, u_max = 2 x 4 / 0.12."""
    path = edited(DIFFBOT, without_efforts, tmp_path / "in" / "robot.urdf")
    s = cli_json("rover-uphill", "--robot", str(path), "--no-rrd",
                 *sets(SHORT + ["rover.wheel_effort_nm=4"]))
    assert s["distance_m"] >= 22.0
    robot = load_robot(DIFFBOT, wheel_effort_nm=4.0)
    assert {w.effort_nm for w in robot.wheels} == {4.0}
    plant = RoverPlant(FLAT, robot=robot)
    assert plant.u_max == pytest.approx(2 * 4.0 / 0.12)
    np.testing.assert_array_equal(plant.model.actuator_ctrlrange[0], [-4.0, 4.0])


@pytest.mark.parametrize("value, words", [
    ("-1", ["rover.wheel_effort_nm", ">= 0"]), ("1e300", ["rover.wheel_effort_nm", "100000"])])
def test_a_bad_wheel_effort_is_refused(refused, value, words):
    """A negative or absurd rover.wheel_effort_nm is refused naming the field."""
    refused(["run", "rover-uphill", "--robot", str(DIFFBOT), "--no-rrd", "--set",
             f"rover.wheel_effort_nm={value}"], *words)


def test_wheel_effort_on_an_mjcf_robot_is_refused(refused):
    """rover.wheel_effort_nm on the MJCF rover (its motors name their limits) is refused."""
    refused(["run", "rover-uphill", "--no-rrd", "--set", "rover.wheel_effort_nm=3"],
            "rover.wheel_effort_nm", "URDF robot only")


@pytest.mark.parametrize("radius, warned", [(0.20, True), (0.125, False)])
def test_a_radius_override_off_the_collision_cylinder_is_warned_once(cli, radius, warned):
    """rover.wheel_radius_m 0.20 m on the diffbot's 0.12 m cylinders (67 % off) prints one
    warning line naming both radii, and the run goes on; 0.125 m (4 % off) prints none."""
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(DIFFBOT), "--no-rrd", "--json",
                        *sets(SHORT + [f"rover.wheel_radius_m={radius}"])])
    assert rc == 0, err
    assert json.loads(out)["wheel_radius_m"] == radius
    lines = warnings_of(err)
    assert err.strip().splitlines() == lines  # nothing else on stderr
    if warned:
        assert len(lines) == 1 and "rover.wheel_radius_m = 0.2 m" in lines[0]
        assert "collision cylinder 0.12 m" in lines[0]
    else:
        assert lines == []


# -- runs that end early say why ---------------------------------------------------------
def test_leaving_the_terrain_is_its_own_fault_not_a_flip(cli, tmp_path):
    """The diffbot with a heavy left wheel (it lags: the robot turns left) and no heading loop
    leaves a 4 m wide ground (terrain.width_m): exit 1, "left the terrain at x = ... m, y = ...
    m" with y past the 2 m edge by at most what a check interval (64 steps of 2 ms) allows at
    4.5 m/s, and not "flipped"."""
    path = edited(DIFFBOT, heavy_wheels("left_wheel"), tmp_path / "in" / "robot.urdf")
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(path), "--no-rrd",
                        *sets(SHORT + ["terrain.width_m=4", "heading.controller=none"])])
    assert rc == 1 and out == ""
    line = err.strip().splitlines()[-1]
    assert "left the terrain at x = " in line and "flipped" not in line, line
    y = float(line.split("y = ")[1].split(" m")[0])
    assert 2.0 < y < 2.0 + 64 * 0.002 * 4.5


@pytest.mark.parametrize("width", [3.0, 10.0])
def test_terrain_width_sets_the_grounds_width(width):
    """terrain.width_m sets the ground boxes' width (10 m by default, as before)."""
    over = [] if width == 10.0 else [f"terrain.width_m={width}"]
    scn = scenarios.load("rover-uphill", over)
    assert scn.terrain.width_m == width
    m = build_plant(scn).model
    sizes = {round(float(m.geom_size[g, 1]), 9) for g in range(m.ngeom)
             if m.geom(g).name.startswith("ground_")}
    assert sizes == {width / 2}


def test_terrain_width_out_of_range_is_refused(refused):
    """A ground narrower than 1 m is refused naming terrain.width_m."""
    refused(["run", "rover-uphill", "--no-rrd", "--set", "terrain.width_m=0.5"],
            "terrain.width_m", "[1, 100] m")


def test_a_run_reaching_its_time_limit_says_so_everywhere(cli, tmp_path):
    """A run stopped by rover.max_duration_s = 4 s before the end of the terrain exits 0 and
    says "time limit at X m of 22.0 m (rover.max_duration_s = 4 s)" in the table line, in the
    JSON (converged false) and in the recording's events/stopped."""
    base = ["run", "rover-uphill", "--robot", str(MODELS / "jackal_like.urdf"),
            *sets(SHORT + ["speed.target_mps=1.5", "rover.max_duration_s=4"])]
    rc, out, err = cli(base + ["--no-rrd", "--json"])
    assert rc == 0, err
    s = json.loads(out)
    assert s["converged"] is False
    assert s["stopped"] == (f"time limit at {s['distance_m']:.1f} m of 22.0 m "
                            f"(rover.max_duration_s = 4 s)")
    assert 2.0 < s["distance_m"] < 22.0
    path = tmp_path / "limit.rrd"
    rc, out, err = cli(base + ["--rrd", str(path)])
    assert rc == 0, err
    head = out.splitlines()[0]
    assert "converged: no" in head and f"stopped: {s['stopped']}" in head
    assert any(s["stopped"] in t for t in texts(read_rrd(path)["events/stopped"]))


# -- visuals never block a run ---------------------------------------------------------
def lidar_mesh(filename: str):
    return lambda root: root.find("link[@name='lidar_link']/visual/geometry/mesh").set(
        "filename", filename)


def test_without_a_recording_no_visual_mesh_is_read(cli, tmp_path):
    """With --no-rrd a missing visual mesh is not even looked at: the run ends normally and
    stderr is empty."""
    path = edited(DIFFBOT, lidar_mesh("meshes/missing.obj"), tmp_path / "in" / "robot.urdf")
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(path), "--no-rrd", *sets(SHORT)])
    assert rc == 0 and err == ""


@pytest.mark.parametrize("bad", ["missing", "malformed"])
def test_an_unreadable_visual_mesh_is_left_out_with_one_warning(cli, tmp_path, bad):
    """A visual mesh that is missing, or a .dae that is not COLLADA, prints one warning line
    naming the file and the link; the recording is written, the robot drawn without it (its
    other visuals there)."""
    name = "meshes/missing.obj" if bad == "missing" else "meshes/broken.dae"
    path = edited(DIFFBOT, lidar_mesh(name), tmp_path / "in" / "robot.urdf")
    if bad == "malformed":
        (path.parent / name).write_text("<COLLADA><not really")
    rrd = tmp_path / "run.rrd"
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(path), "--rrd", str(rrd),
                        *sets(SHORT)])
    assert rc == 0, err
    lines = warnings_of(err)
    assert len(lines) == 1 and f"'{name}'" in lines[0] and "link 'lidar_link'" in lines[0]
    ents = read_rrd(rrd)
    assert "world/rover/base_link/base_shell" in ents
    assert not [e for e in ents if e.startswith("world/rover/lidar_link/")]


# -- package paths and xacro ---------------------------------------------------------
def husky_elsewhere(tmp_path: Path) -> tuple[Path, Path]:
    """husky_like.urdf alone in a folder, and a folder holding its package rcsmflc_models."""
    urdf = tmp_path / "robot" / "husky.urdf"
    urdf.parent.mkdir()
    shutil.copy(MODELS / "husky_like.urdf", urdf)
    pkgs = tmp_path / "ws" / "src"
    shutil.copytree(MODELS / "meshes", pkgs / "models_pkg" / "meshes")
    shutil.copy(MODELS / "package.xml", pkgs / "models_pkg" / "package.xml")
    return urdf, pkgs


def test_a_package_not_found_lists_the_places_searched(cli, tmp_path, monkeypatch):
    """A URDF kept outside its package: package://rcsmflc_models is refused (exit 2, one
    line, nothing run) naming the package and the places searched (the URDF's folders,
    rover.package_paths, ROS_PACKAGE_PATH)."""
    urdf, _ = husky_elsewhere(tmp_path)
    monkeypatch.setenv("ROS_PACKAGE_PATH", "/opt/ros/share")
    rc, out, err = cli(["run", "rover-uphill", "--robot", str(urdf), "--no-rrd", "--set",
                        'rover.package_paths=["/no/such/ws"]'])
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    for words in ("'package://rcsmflc_models/meshes/husky_like_wheel.obj'",
                  "package 'rcsmflc_models' not found", "the URDF's folder and up",
                  "rover.package_paths [/no/such/ws]", "ROS_PACKAGE_PATH [/opt/ros/share]"):
        assert words in err, (words, err)


def test_package_paths_and_ros_package_path_find_a_package_by_its_name(cli_json, tmp_path,
                                                                        monkeypatch):
    """The package is found by its package.xml <name> (its folder is models_pkg), through
    rover.package_paths or through ROS_PACKAGE_PATH; the husky then drives."""
    urdf, pkgs = husky_elsewhere(tmp_path)
    args = ["--robot", str(urdf), "--no-rrd", *sets(SHORT + ["speed.target_mps=0.9"])]
    s = cli_json("rover-uphill", *args, "--set", f'rover.package_paths=["{pkgs.parent}"]')
    assert s["converged"] and s["wheel_radius_m"] == pytest.approx(0.1651, abs=1e-6)
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"/no/such/folder:{pkgs}")
    assert cli_json("rover-uphill", *args)["converged"]


def test_a_wrong_package_name_loads_no_other_packages_mesh(tmp_path):
    """A folder whose package.xml names another package is not taken for one of its folder's
    name: the mesh of package://models_pkg/... is not found there."""
    urdf, pkgs = husky_elsewhere(tmp_path)
    text = urdf.read_text().replace("package://rcsmflc_models/", "package://models_pkg/")
    urdf.write_text(text)
    with pytest.raises(RobotError, match=r"package 'models_pkg' not found"):
        load_robot(urdf, package_paths=[pkgs])


XACRO = """<?xml version="1.0"?>
<robot name="xacro_skid" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="r" value="0.1651"/>
  <xacro:property name="mesh" value="$(find rcsmflc_models)/meshes/husky_like_wheel.obj"/>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.06"/><mass value="39.6"/>
      <inertia ixx="1.69" ixy="0" ixz="0" iyy="3.44" iyz="0" izz="4.72"/></inertial>
    <collision><origin xyz="0 0 0.08"/><geometry><box size="0.99 0.45 0.25"/></geometry></collision>
  </link>
  <xacro:macro name="wheel" params="name x y">
    <link name="${name}_link">
      <inertial><mass value="2.6"/>
        <inertia ixx="0.02055" ixy="0" ixz="0" iyy="${0.5 * 2.6 * r * r}" iyz="0" izz="0.02055"/>
      </inertial>
      <collision><geometry><mesh filename="file://${mesh}"/></geometry></collision>
    </link>
    <joint name="${name}" type="continuous">
      <parent link="base_link"/><child link="${name}_link"/>
      <origin xyz="${x} ${y} 0"/><axis xyz="0 1 0"/><limit effort="20" velocity="6.06"/>
    </joint>
  </xacro:macro>
  <xacro:wheel name="fl" x="0.256" y="0.2854"/>
  <xacro:wheel name="fr" x="0.256" y="-0.2854"/>
  <xacro:wheel name="rl" x="-0.256" y="0.2854"/>
  <xacro:wheel name="rr" x="-0.256" y="-0.2854"/>
</robot>
"""


def test_a_xacro_file_is_expanded_with_its_finds_resolved(tmp_path):
    """A .urdf.xacro with properties, a macro and $(find rcsmflc_models) (found through the
    package paths) loads: four wheels of the mesh's radius, the macro's computed inertia."""
    path = tmp_path / "skid.urdf.xacro"
    path.write_text(XACRO)
    robot = load_robot(path, package_paths=[MODELS])
    assert [w.joint for w in robot.wheels] == ["fl", "fr", "rl", "rr"]
    assert robot.wheels[0].radius_m == pytest.approx(0.1651, abs=1e-6)
    plant = RoverPlant(FLAT, robot=robot)
    assert plant.reflected_inertia_kg == pytest.approx(4 * 0.5 * 2.6, rel=1e-4)
    with pytest.raises(RobotError, match=r"\$\(find rcsmflc_models\): package 'rcsmflc_models' "
                                         r"not found"):
        load_robot(path)


def test_without_the_xacro_extra_the_error_says_what_to_install(refused, tmp_path, monkeypatch):
    """Without the xacro package a .xacro is refused saying to install rcsmflc[xacro] or to
    run xacro first."""
    monkeypatch.setitem(sys.modules, "xacro", None)  # what `import xacro` meets uninstalled
    path = tmp_path / "skid.urdf.xacro"
    path.write_text(XACRO)
    refused(["run", "rover-uphill", "--robot", str(path), "--no-rrd"],
            "a xacro file", "pip install 'rcsmflc[xacro]'", "xacro FILE.xacro > FILE.urdf")


def test_a_urdf_still_holding_xacro_gets_the_same_hint(refused, tmp_path, monkeypatch):
    """Without the xacro extra, the xacro file renamed .urdf is refused naming the ${...} it
    holds, with the hint (with it, it is expanded: tests/plants/test_published_descriptions.py)."""
    monkeypatch.setitem(sys.modules, "xacro", None)  # what `import xacro` meets uninstalled
    path = tmp_path / "skid.urdf"
    path.write_text(XACRO)
    refused(["run", "rover-uphill", "--robot", str(path), "--no-rrd"],
            "holds xacro", "pip install 'rcsmflc[xacro]'")


# -- doubtful input warned of ---------------------------------------------------------
def heavy_wheels(*links: str):
    """An edit giving the wheel ``links`` 0.5 kg m^2 about the axle (their z axis)."""
    def edit(root):
        for link in links:
            inertia = root.find(f"link[@name='{link}']/inertial/inertia")
            for axis, value in (("ixx", "0.3"), ("iyy", "0.3"), ("izz", "0.5")):
                inertia.set(axis, value)
    return edit


def gazebo_friction(root) -> None:
    for link in ("left_wheel", "right_wheel"):
        g = ET.SubElement(root, "gazebo", reference=link)
        ET.SubElement(g, "mu1").text = "0.9"
        ET.SubElement(g, "mu2").text = "0.5"


@pytest.mark.parametrize("edit, words", [
    (heavy_wheels("left_wheel", "right_wheel"),
     ["'left_wheel_joint' 0.5 > 0.0173 kg m^2", "'right_wheel_joint' 0.5", "more than m r^2"]),
    (gazebo_friction, ["Gazebo friction", "mu1 != mu2", "'left_wheel' 0.9/0.5",
                       "'right_wheel' 0.9/0.5", "the smaller used in every direction"]),
])
def test_doubtful_input_is_one_warning_line_and_the_run_goes_on(cli, tmp_path, edit, words):
    """Wheels heavier about the axle than a ring of their mass (0.5 > 1.2 x 0.12^2 kg m^2), or
    Gazebo mu1 != mu2 (which MuJoCo cannot orient by the wheel), print one warning line (once
    in a comparison of two laws) and the run goes on to the end."""
    path = edited(DIFFBOT, edit, tmp_path / "in" / "robot.urdf")
    for argv in (["run", "rover-uphill", "--json"],
                 ["compare", "rover-uphill", "--controllers", "rcsmflc,none"]):
        rc, out, err = cli(argv + ["--robot", str(path), "--no-rrd", *sets(SHORT)])
        assert rc == 0, err
        lines = warnings_of(err)
        assert len(lines) == 1 and err.strip().splitlines() == lines, err
        for w in words:
            assert w in lines[0], (w, lines[0])
        assert str(path) in lines[0]


def test_a_xacro_error_is_one_line_naming_xacros_message(refused, tmp_path):
    """A .xacro xacro cannot expand (an undefined property) is refused with xacro's message."""
    path = tmp_path / "bad.urdf.xacro"
    path.write_text(XACRO.replace("${name}_link", "${nope}_link", 1))
    refused(["run", "rover-uphill", "--robot", str(path), "--no-rrd"],
            "xacro cannot expand it", "name 'nope' is not defined")
