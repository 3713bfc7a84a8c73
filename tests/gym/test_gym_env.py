"""rcsmflc/RoverSpeed-v0 on real MuJoCo physics: its API, spaces, ends and bad input; and our
controllers driving it as policies give the run's own results."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rcsmflc  # noqa: E402
import rcsmflc.gym as rg  # noqa: E402
from rcsmflc.config import ConfigError  # noqa: E402

#: rover-uphill with 10 m grades: about 4300 physics steps, a tenth of a second a run
SHORT = {"terrain.segments.0.length_m": 10.0, "terrain.segments.1.length_m": 10.0,
         "terrain.segments.2.length_m": 10.0}


def make(**kw):
    return gym.make(rg.ENV_ID, scenario=kw.pop("scenario", "rover-uphill"),
                    overrides=kw.pop("overrides", SHORT), **kw)


def episode(env, policy, seed=0):
    """Run one episode; returns (observations, rewards, last info, terminated, truncated)."""
    obs, info = env.reset(seed=seed)
    seen, rewards = [obs], []
    while True:
        obs, r, terminated, truncated, info = env.step(policy(obs))
        seen.append(obs)
        rewards.append(r)
        if terminated or truncated:
            return np.array(seen), np.array(rewards), info, terminated, truncated


def zero(_obs):
    return np.zeros(1)


def test_check_env_passes():
    """gymnasium's env_checker finds nothing wrong with the environment."""
    from gymnasium.utils.env_checker import check_env

    env = make()
    check_env(env.unwrapped, skip_render_check=True)


def test_rcsmflc_policy_gives_the_runs_per_phase_iae():
    """Driven by ControllerPolicy('rcsmflc'), an episode's per-phase IAE is within 1 % of
    `rcsmflc.run` on the same (shortened) rover-uphill and seed, and its summary has the run's
    fields and phases."""
    env = make()
    *_, info, terminated, truncated = episode(env, rg.ControllerPolicy("rcsmflc", env), seed=3)
    run = rcsmflc.run("rover-uphill", overrides=SHORT, seed=3).summary
    got = info["summary"]
    assert truncated and not terminated
    assert set(got) == set(run) and got["controller"] == "rcsmflc"
    assert [p["name"] for p in got["phases"]] == [p["name"] for p in run["phases"]]
    for g, r in zip(got["phases"], run["phases"]):
        assert g["iae"] == pytest.approx(r["iae"], rel=0.01)


def test_pid_policy_gives_the_runs_summary_on_noise():
    """ControllerPolicy('pid') with speed noise gives the run's per-phase IAE and its resolved
    critical-damping gains."""
    ov = {**SHORT, "noise.velocity_std": 0.02}
    env = make(overrides=ov)
    *_, info, _, _ = episode(env, rg.ControllerPolicy("pid", env), seed=5)
    run = rcsmflc.run("rover-uphill", controller="pid", overrides=ov, seed=5).summary
    assert info["summary"]["pid"] == run["pid"]
    for g, r in zip(info["summary"]["phases"], run["phases"]):
        assert g["iae"] == pytest.approx(r["iae"], rel=0.01)


def test_zero_action_is_the_pd_and_feedforward_alone():
    """The zero action is the hybrid law with adaptive term `none`: the same per-phase IAE as
    `rcsmflc.run(controller='none')`, and the rewards sum to minus the whole run's IAE."""
    env = make(action_cost=0.0)
    _, rewards, info, _, _ = episode(env, zero)
    run = rcsmflc.run("rover-uphill", controller="none", overrides=SHORT, seed=0)
    for g, r in zip(info["summary"]["phases"], run.summary["phases"]):
        assert g["iae"] == pytest.approx(r["iae"], rel=1e-9)
    tr = run.trace
    assert -rewards.sum() == pytest.approx(np.sum(np.abs(tr.y_true - tr.y_d)) * 0.002, rel=1e-9)


def test_spaces_come_from_the_robot_and_the_observation_is_documented():
    """The action Box is the robot's force limit (+-u_max adaptive, [u_min, u_max] total); the
    observation has the 7 documented elements and starts at rest on the flat."""
    env = make()
    obs, info = env.reset(seed=0)
    plant = env.unwrapped.episode.plant
    assert env.action_space.high[0] == plant.u_max and env.action_space.low[0] == -plant.u_max
    total = make(action="total")
    assert total.action_space.low[0] == plant.u_min
    assert obs.shape == (len(rg.OBSERVATION),) and env.observation_space.contains(obs)
    assert obs[0] == 0.0 and info["phase"] == "flat" and info["grade"] == 0.0


def test_observations_kept_are_not_changed_by_later_steps():
    """Every observation is its own array: one kept over an episode (past the block the
    environment makes them in) still holds what it held when it was returned, and its pitch
    is the IMU quaternion's, asin(2 (x z - w y))."""
    from rcsmflc.gym.env import _OBS_BLOCK

    env = make()
    obs, _ = env.reset(seed=0)
    quat = env.unwrapped.episode.plant.pose_view[3:]
    kept, copies, pitch_err = [obs], [obs.copy()], 0.0
    for _ in range(2 * _OBS_BLOCK + 10):
        obs, *_ = env.step(np.full(1, 5.0))
        w, x, y, z = quat
        pitch_err = max(pitch_err, abs(obs[5] - math.asin(2.0 * (x * z - w * y))))
        kept.append(obs)
        copies.append(obs.copy())
    assert len({id(o) for o in kept}) == len(kept)
    np.testing.assert_array_equal(np.array(kept), np.array(copies))
    assert pitch_err < 1e-12


def test_info_carries_the_true_grade_and_phase():
    """info's grade and phase follow the terrain: the last step is on the +10 % grade."""
    env = make()
    *_, info, _, _ = episode(env, zero)
    assert info["phase"] == "uphill-10%" and info["grade"] == pytest.approx(0.10)


@pytest.mark.parametrize("scenario, overrides", [
    ("rover-uphill", SHORT),
    ("rover-rolling", {"terrain.rolling_length_m": 40.0, "rover.max_duration_s": 6.0}),
])
def test_info_grade_is_the_profiles_at_every_step(scenario, overrides):
    """info's grade, looked up only where the chassis leaves a stretch of constant grade, is
    the profile's grade at info's x_m at every step, blends included (to 1e-12)."""
    env = make(scenario=scenario, overrides=overrides)
    env.reset(seed=4)
    grade_at = env.unwrapped.episode.plant.profile.grade_at
    seen, blends = 0, 0
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(1))
        g = grade_at(info["x_m"])
        assert info["grade"] == pytest.approx(g, abs=1e-12)
        seen += 1
        blends += g not in env.unwrapped.episode.plant.profile.grades
        if terminated or truncated:
            break
    assert seen > 1000 and blends > 10  # the episode crossed blends, not only flat stretches


def test_seed_drives_noise_as_the_run_seed_does():
    """reset(seed) seeds the speed noise: the same seed gives the same observations, another
    seed others."""
    env = make(overrides={**SHORT, "noise.velocity_std": 0.02, "rover.max_duration_s": 0.5})
    a = episode(env, zero, seed=1)[0]
    b = episode(env, zero, seed=1)[0]
    c = episode(env, zero, seed=2)[0]
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_time_limit_truncates():
    """A scenario's time limit (rover.max_duration_s) ends the episode as truncated, 250
    steps of 2 ms, and the summary says so."""
    env = make(overrides={**SHORT, "rover.max_duration_s": 0.5})
    obs, _, info, terminated, truncated = episode(env, zero)
    assert truncated and not terminated and len(obs) == 251
    assert info["summary"]["stopped"].startswith("time limit")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))


def test_plant_fault_terminates():
    """Leaving the terrain (a plant fault: sliding off a 1 m wide 50 % side slope with no
    heading loop) terminates the episode, the fault in info and in the summary."""
    ov = {f"terrain.segments.{i}.{k}": v for i in range(3)
          for k, v in (("length_m", 10.0), ("cross_grade", -0.5))}
    env = make(scenario="rover-sideslope",
               overrides={**ov, "heading.controller": "none", "terrain.width_m": 1.0})
    _, _, info, terminated, truncated = episode(env, zero)
    assert terminated and not truncated and "left the terrain" in info["fault"]
    assert info["summary"]["stopped"] == info["fault"]


def test_control_period_holds_the_action():
    """control_period_s = 10 ms is five physics steps per env step."""
    env = make(control_period_s=0.01, overrides={**SHORT, "rover.max_duration_s": 0.5})
    obs, *_ = episode(env, zero)
    assert len(obs) == 51 and env.unwrapped.episode.k == 250


@pytest.mark.parametrize("kwargs, name", [
    ({"scenario": "no-such-scenario"}, "scenario"),
    ({"scenario": "welding-step"}, "scenario"),
    ({"action": "torque"}, "action"),
    ({"control_period_s": 0.003}, "control_period_s"),
    ({"action_cost": -1.0}, "action_cost"),
    ({"overrides": {"speed.target_mps": -1.0}}, "speed.target_mps"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    """Bad input to gym.make raises a ConfigError naming the argument or field."""
    with pytest.raises(ConfigError, match=name.replace(".", r"\.")):
        make(**kwargs)


@pytest.mark.parametrize("action", [np.array([1e6]), np.array([math.nan]), np.array([-math.inf]),
                                    np.zeros(2), np.zeros((1, 1)), [math.nan], "x"])
def test_bad_action_raises_and_reaches_no_motor(action):
    """An action outside the Box, NaN, inf, of the wrong shape or not a number raises a
    ValueError naming `action`, and the plant is not stepped."""
    env = make()
    env.reset(seed=0)
    env.step(np.zeros(1))
    ep = env.unwrapped.episode
    before = (ep.k, ep.plant.steps, ep.plant.data.ctrl.copy())
    with pytest.raises(ValueError, match="action"):
        env.step(action)
    assert (ep.k, ep.plant.steps) == before[:2] and np.array_equal(ep.plant.data.ctrl, before[2])


def test_rerun_render_writes_the_runs_recording(tmp_path):
    """render_mode='rerun' writes the episode as a recording with the entity paths of
    `rcsmflc run`'s recording of the same scenario."""
    from rerun.chunk import RrdReader

    ov = {**SHORT, "rover.max_duration_s": 1.0}
    env = make(overrides=ov, render_mode="rerun", rrd=tmp_path / "gym.rrd")
    episode(env, rg.ControllerPolicy("rcsmflc", env))
    rcsmflc.run("rover-uphill", overrides=ov, seed=0, rrd=tmp_path / "run.rrd")

    def paths(p):
        return {c.entity_path for c in RrdReader(str(p)).stream().to_chunks()}

    assert len(paths(tmp_path / "run.rrd")) > 10
    assert paths(tmp_path / "gym.rrd") == paths(tmp_path / "run.rrd")


def test_rgb_array_renders_or_says_why_not():
    """render_mode='rgb_array' gives an (H, W, 3) frame where MuJoCo has a GL backend, and
    otherwise a RuntimeError naming render_mode."""
    try:
        env = make(render_mode="rgb_array")
    except RuntimeError as exc:
        assert "render_mode='rgb_array'" in str(exc) and "MUJOCO_GL" in str(exc)
        return
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3


def test_a_shipped_robot_is_found_by_name_and_a_missing_path_names_its_folder(tmp_path,
                                                                              monkeypatch):
    """``robot="jackal_like"`` drives the shipped Jackal-like URDF from a folder of one's own
    (its action Box is that robot's force limit, not the rover's), and a relative path that
    does not exist is refused at ``gym.make`` naming the working directory it was taken from."""
    monkeypatch.chdir(tmp_path)
    jackal = make(robot="jackal_like", overrides={**SHORT, "speed.target_mps": 1.5})
    rover = make()
    # four 6 N m motors on 0.098 m wheels, not the rover's 213 N
    assert jackal.action_space.high[0] == pytest.approx(4 * 6.0 / 0.098, rel=1e-9)
    assert rover.action_space.high[0] == pytest.approx(213.3, abs=0.1)
    jackal.reset(seed=0)
    _, _, terminated, _, _ = jackal.step(np.zeros(1))
    assert not terminated
    with pytest.raises(ConfigError, match=str(tmp_path)):
        make(robot="mybot.urdf")
