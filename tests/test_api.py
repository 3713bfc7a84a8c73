"""The Python API of the package face: make_controller in one's own loop, rcsmflc.run for
notebooks; both on real plants."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import assert_close_tree, read_rrd

import rcsmflc
from rcsmflc.config import ConfigError

SHORT = {"phases.0.duration_s": 3.0}


def test_make_controller_holds_a_first_order_lag_through_a_load_step():
    """RC-SMFLC from make_controller, in a plain loop on a first-order lag (gain 2, 0.5 s),
    brings y to the set-point and back after a load step, its output within the limits."""
    ctl = rcsmflc.make_controller("rcsmflc", dt_s=0.01, u_min=0.0, u_max=10.0)
    y, us, ys = 0.0, [], []
    for k in range(3000):
        load = -0.5 if k >= 1500 else 0.0
        u = ctl.update(y, 5.0)
        y += 0.01 / 0.5 * (2.0 * (u + load) - y)
        us.append(u)
        ys.append(y)
    assert all(0.0 <= u <= 10.0 for u in us)
    assert abs(ys[1499] - 5.0) < 0.05 and abs(ys[-1] - 5.0) < 0.05


def test_make_controller_refuses_an_unknown_parameter_in_one_line():
    """A misspelt law parameter is a one-line ConfigError naming it and the allowed keys."""
    with pytest.raises(ConfigError) as exc:
        rcsmflc.make_controller("pid", dt_s=0.01, u_min=0.0, u_max=1.0, kpp=1.0)
    assert "pid.kpp" in str(exc.value) and "kp" in str(exc.value) and "\n" not in str(exc.value)


def test_run_returns_what_the_command_line_prints(tmp_path):
    """rcsmflc.run's summary is the --json object of the same run (the wall-clock fields
    aside), and its trace holds one sample per step as numpy arrays."""
    res = rcsmflc.run("welding-step", controller="pid", overrides=SHORT, seed=0)
    out = subprocess.run([sys.executable, "-m", "rcsmflc.cli", "run", "welding-step",
                          "--controller", "pid", "--set", "phases.0.duration_s=3.0", "--json",
                          "--no-rrd"], capture_output=True, text=True, check=True, cwd=tmp_path)
    cli = json.loads(out.stdout)
    drop = {"wall_time_s", "real_time_factor", "recording"}
    assert_close_tree({k: v for k, v in cli.items() if k not in drop},
                      {k: v for k, v in res.summary.items() if k not in drop})
    assert len(res.trace.y) == res.summary["steps"] == len(res.trace.t_s)


def test_run_writes_a_recording_only_when_asked(tmp_path, monkeypatch):
    """Without rrd no file appears; with rrd a real .rrd with the run's series is written."""
    monkeypatch.chdir(tmp_path)
    rcsmflc.run("welding-step", overrides=SHORT)
    assert list(tmp_path.iterdir()) == []
    rcsmflc.run("welding-step", overrides=SHORT, rrd=tmp_path / "step.rrd")
    ents = read_rrd(tmp_path / "step.rrd")
    assert {"output/y_k_per_s", "input/u_kw", "rc/delta_kw"} <= set(ents), sorted(ents)


def test_run_refuses_a_bad_override_before_running(tmp_path):
    """An override out of range is a ConfigError naming the field, and no file is written."""
    with pytest.raises(ConfigError, match="controller.n_subsets"):
        rcsmflc.run("welding-step", overrides=["controller.n_subsets=1"], rrd=tmp_path / "x.rrd")
    assert not (tmp_path / "x.rrd").exists()


def test_importing_the_package_loads_no_physics_and_no_viewer():
    """``import rcsmflc`` (and make_controller) loads neither MuJoCo nor Rerun: a controls
    user's loop pays for neither."""
    code = ("import sys, rcsmflc; rcsmflc.make_controller(dt_s=0.01, u_min=0, u_max=1); "
            "print([m for m in ('mujoco', 'rerun', 'dm_control') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ})
    assert out.stdout.strip() == "[]"


def test_run_finds_a_shipped_robot_by_name_from_any_folder(tmp_path, monkeypatch):
    """``rcsmflc.run(..., robot="jackal_like")`` drives the shipped Jackal-like URDF from a
    folder of the user's own, as ``--robot jackal_like`` does; a missing relative path is
    refused naming the folder it was looked for in."""
    monkeypatch.chdir(tmp_path)
    short = {"speed.target_mps": 1.5, **{f"terrain.segments.{i}.length_m": 10 for i in range(3)}}
    res = rcsmflc.run("rover-uphill", robot="jackal_like", overrides=short)
    assert res.summary["robot"].endswith("models/jackal_like.urdf")
    assert res.summary["distance_m"] == pytest.approx(30, abs=0.5)
    with pytest.raises(ConfigError, match=f"in {tmp_path}"):
        rcsmflc.run("rover-uphill", robot="mybot.urdf")
