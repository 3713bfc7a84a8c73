"""Robots from URDF (rcsmflc/robot.py): real yourdfpy parsing, real MuJoCo.

``models/rover.urdf`` must stay the rover of ``models/rover.xml``; the paper-case runs are
shortened as in ``tests/test_rover_run.py``.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from rcsmflc.robot import RobotError, UrdfRobot, load_robot
from rcsmflc.rover import RoverPlant
from rcsmflc.terrain import GradeProfile

REPO = Path(__file__).resolve().parent.parent
ROVER_XML = REPO / "models" / "rover.xml"
ROVER_URDF = REPO / "models" / "rover.urdf"
FLAT = GradeProfile([(10.0, 0.0)])
#: the paper cases shortened for CI, as in test_rover_run.py
SHORT = ["terrain.segments.0.length_m=20", "terrain.segments.1.length_m=45",
         "terrain.segments.2.length_m=45"]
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


def test_wheel_overrides_choose_the_wheels_and_their_radius():
    """rover.wheels picks the driven joints and rover.wheel_radius_m replaces the radius
    read from the collision geometry (for the contact spheres and the plant)."""
    robot = load_robot(ROVER_URDF, wheel_radius_m=0.16, wheels=["wheel_rl", "wheel_rr"])
    assert [(w.joint, w.radius_m, w.source) for w in robot.wheels] == [
        ("wheel_rl", 0.16, "rover.wheel_radius_m"), ("wheel_rr", 0.16, "rover.wheel_radius_m")]
    plant = RoverPlant(FLAT, robot=robot)
    assert plant.wheel_names == ["wheel_rl", "wheel_rr"] and plant.wheel_radius_m == 0.16
    assert plant.model.nu == 2


# -- bad input ----------------------------------------------------------------------------------------
def test_load_robot_raises_robot_error_a_value_error():
    """RobotError is a ValueError (so build_plant turns it into exit 2), raised by load."""
    assert issubclass(RobotError, ValueError)
    with pytest.raises(RobotError, match=r"robot .*rover\.xml: rover\.wheel_radius_m"):
        load_robot(ROVER_XML, wheel_radius_m=0.1)
