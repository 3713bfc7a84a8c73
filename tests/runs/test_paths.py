"""One rule for paths (issue 31 point 1): a path on the command line (``--robot``, ``--set``, a
scenario or spec path) is relative to the working directory, a path inside a file (a
scenario's ``base``, ``rover.robot``, a rule base's ``file``; a sweep spec's scenarios and
robots) to that file's folder; the shipped robots have names, found from anywhere; a missing
relative path is refused naming the folder it was taken from.  And the default file names
that carry the robot (point 3).

Every test runs from a folder of its own (the conftest's autouse ``chdir`` to ``tmp_path``),
never from the checkout.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from rcsmflc.resources import DEFAULT_ROBOT_XML, EXAMPLE_RULES, MODELS_DIR, ROBOTS
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs import sweep

#: a rover run of two simulated seconds: enough to build the robot and step it
SHORT = ["--set", "rover.max_duration_s=2", "--set", "speed.target_mps=1.0"]
JACKAL = MODELS_DIR / "jackal_like.urdf"


@pytest.fixture
def project(tmp_path) -> Path:
    """A user's own folder, away from the working directory: ``my.toml`` extends
    ``parent.toml`` (which extends the built-in rover-uphill) and drives ``bots/mybot.urdf``
    (a copy of the jackal); the working directory is ``tmp_path/elsewhere``."""
    proj = tmp_path / "project"
    (proj / "bots").mkdir(parents=True)
    shutil.copy(JACKAL, proj / "bots" / "mybot.urdf")
    (proj / "parent.toml").write_text('base = "rover-uphill"\n', encoding="utf-8")
    (proj / "my.toml").write_text('base = "parent.toml"\n[rover]\nrobot = "bots/mybot.urdf"\n',
                                  encoding="utf-8")
    (tmp_path / "elsewhere").mkdir()
    os.chdir(tmp_path / "elsewhere")
    return proj


def test_a_scenario_file_finds_its_own_base_and_robot_from_any_folder(cli_json, project):
    """A scenario file's ``base`` and ``rover.robot`` are relative to its folder, not to the
    working directory nor to the checkout: the run drives the file's own robot."""
    s = cli_json(str(project / "my.toml"), *SHORT, "--no-rrd")
    assert s["robot"] == str(project / "bots" / "mybot.urdf")
    assert s["mass_kg"] == pytest.approx(17.0, abs=0.01)  # the jackal's


def test_a_command_line_path_is_relative_to_the_working_directory(cli_json, refused, project):
    """``--robot PATH`` and ``--set rover.robot=PATH`` are taken from the working directory:
    from the project's folder ``bots/mybot.urdf`` runs, from another folder it is refused
    naming that folder and the command line's rule."""
    os.chdir(project)
    for args in (["--robot", "bots/mybot.urdf"], ["--set", "rover.robot=bots/mybot.urdf"]):
        s = cli_json("rover-uphill", *args, *SHORT, "--no-rrd")
        assert s["robot"] == str(project / "bots" / "mybot.urdf")
    os.chdir(project.parent / "elsewhere")
    cwd = str(project.parent / "elsewhere")
    refused(["run", "rover-uphill", "--robot", "bots/mybot.urdf", "--no-rrd"],
            "--robot", cwd, "working directory")
    refused(["run", "rover-uphill", "--set", "rover.robot=bots/mybot.urdf", "--no-rrd"],
            "rover.robot", cwd, "working directory")


@pytest.mark.parametrize("how", ["--robot", "--set", "file"])
def test_a_shipped_robot_is_found_by_its_name_from_any_folder(cli_json, tmp_path, how):
    """``--robot jackal_like``, ``--set rover.robot=jackal_like`` and ``robot = "jackal_like"``
    in a user's file all drive the shipped models/jackal_like.urdf, from a folder that has no
    models/ of its own."""
    assert not (tmp_path / "models").exists()
    if how == "--robot":
        s = cli_json("rover-uphill", "--robot", "jackal_like", *SHORT, "--no-rrd")
    elif how == "--set":
        s = cli_json("rover-uphill", "--set", "rover.robot=jackal_like", *SHORT, "--no-rrd")
    else:
        (tmp_path / "j.toml").write_text('base = "rover-uphill"\n[rover]\nrobot = "jackal_like"\n',
                                         encoding="utf-8")
        s = cli_json("j.toml", *SHORT, "--no-rrd")
    assert s["robot"] == str(JACKAL)


def test_a_missing_path_in_a_file_names_the_files_folder(refused, project):
    """A robot, a base or a rules file a scenario file names but that is not in its folder is
    refused (exit 2, one line) naming the field, the folder it was taken from and the rule."""
    folder = str(project)
    (project / "my.toml").write_text('base = "rover-uphill"\n[rover]\nrobot = "nope.urdf"\n',
                                     encoding="utf-8")
    refused(["run", str(project / "my.toml"), "--no-rrd"],
            "rover.robot", "'nope.urdf'", folder, "relative to that file's folder")
    (project / "my.toml").write_text('base = "nope.toml"\n', encoding="utf-8")
    refused(["run", str(project / "my.toml"), "--no-rrd"], "base", folder, "nope.toml")
    (project / "my.toml").write_text(
        'base = "welding-step"\n[controller]\nname = "rulebase"\n'
        '[controller.rulebase]\nfile = "rules.toml"\n', encoding="utf-8")
    refused(["run", str(project / "my.toml"), "--no-rrd"],
            "controller.rulebase.file", folder, "relative to that file's folder")


def test_a_name_that_is_no_shipped_robot_says_so(refused):
    """``--robot jackal`` (no such name, no such file) is refused saying it is neither a
    shipped robot's name nor a file in the working directory, and where the names are."""
    refused(["run", "rover-uphill", "--robot", "jackal", "--no-rrd"],
            "--robot", "'jackal'", "shipped robot's name", "rcsmflc robots")


def test_a_rules_file_named_in_a_scenario_file_is_relative_to_it(cli_json, project):
    """``[controller.rulebase] file = "rules.toml"`` in a scenario file drives with the rules
    file beside it, whatever the working directory."""
    shutil.copy(EXAMPLE_RULES, project / "rules.toml")
    (project / "rb.toml").write_text(
        'base = "welding-step"\n[controller]\nname = "rulebase"\n'
        '[controller.rulebase]\nfile = "rules.toml"\n', encoding="utf-8")
    s = cli_json(str(project / "rb.toml"), "--no-rrd")
    assert s["controller"] == "rulebase" and s["steps"] > 0


def test_a_sweep_specs_paths_are_relative_to_the_spec(project):
    """A spec's scenario file and robots are taken from the spec's folder (a robot may be a
    shipped one's name); a missing robot is refused naming the spec's folder."""
    spec = project / "s.toml"
    spec.write_text('scenario = "my.toml"\nrobots = ["jackal_like", "bots/mybot.urdf"]\n'
                    'controllers = ["rcsmflc"]\n', encoding="utf-8")
    tasks = sweep.load_spec(spec).tasks
    assert [t.robot_path for t in tasks] == [str(JACKAL), str(project / "bots" / "mybot.urdf")]
    assert tasks[0].ref == str(project / "my.toml")
    spec.write_text('scenario = "my.toml"\nrobots = ["nope.urdf"]\n', encoding="utf-8")
    with pytest.raises(scenarios.ConfigError, match=r"robots\[0\].*nope.urdf") as exc:
        sweep.load_spec(spec)
    assert str(project) in str(exc.value) and "relative to that file's folder" in str(exc.value)


def test_rcsmflc_robots_lists_every_shipped_robot_by_name(cli):
    """``rcsmflc robots`` prints one line per robot file in models/ (each .urdf and .xml but
    the ROS package.xml), its name first, then the file and a description; ``rover`` is the
    default robot's MJCF."""
    rc, out, _ = cli(["robots"])
    assert rc == 0
    lines = {ln.split()[0]: ln.split()[1:] for ln in out.splitlines() if ln.strip()}
    shipped = sorted(p.name for p in MODELS_DIR.iterdir()
                     if p.suffix in (".urdf", ".xml") and p.name != "package.xml")
    assert sorted(v[0] for v in lines.values()) == shipped
    assert lines["rover"][0] == DEFAULT_ROBOT_XML.name
    assert set(lines) == set(ROBOTS) and all(len(v) > 2 for v in lines.values())


def test_a_recording_names_the_robot_when_it_is_not_the_default(cli, tmp_path):
    """``run``'s and ``compare``'s default recordings carry the robot's name when it is not
    the default rover (``rover-uphill-jackal_like-rcsmflc.rrd``), and not when it is."""
    for argv, name in ((["run", "rover-uphill", "--robot", "jackal_like"],
                        "rover-uphill-jackal_like-rcsmflc.rrd"),
                       (["compare", "rover-uphill", "--robot", "jackal_like", "--controllers",
                         "rcsmflc"], "rover-uphill-jackal_like-compare.rrd"),
                       (["run", "rover-uphill"], "rover-uphill-rcsmflc.rrd")):
        rc, _, err = cli([*argv, *SHORT, "--quiet"])
        assert rc == 0, err
        assert (tmp_path / "recordings" / name).is_file(), sorted(
            p.name for p in (tmp_path / "recordings").iterdir())


def test_a_plots_default_name_carries_the_robot_and_the_controllers(cli, tmp_path):
    """``rcsmflc plot`` names its figure after the scenario, the robot (when not the default)
    and the controllers drawn."""
    rc, out, err = cli(["plot", "rover-uphill", "--robot", "jackal_like", "--controllers",
                        "rcsmflc,none", *SHORT])
    assert rc == 0, err
    assert (tmp_path / "plots" / "rover-uphill-jackal_like-rcsmflc_none.png").is_file(), out


def test_the_time_limit_names_its_field(cli_json):
    """A rover run stopped by its time limit says so naming ``rover.max_duration_s``."""
    s = cli_json("rover-uphill", *SHORT, "--no-rrd")
    assert s["stopped"].startswith("time limit") and "rover.max_duration_s = 2 s" in s["stopped"]


def test_sweep_lines_name_the_runs_robot_as_an_absolute_path(tmp_path):
    """A sweep task's assignments hold the robot's absolute path, so a worker in any folder
    loads the same file."""
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "rover-uphill"\nrobots = ["diffbot"]\ncontrollers = ["none"]\n',
                    encoding="utf-8")
    (task,) = sweep.load_spec(spec).tasks
    robot = [a for a in task.set_args() if a.startswith("rover.robot=")]
    assert robot == [f"rover.robot={json.dumps(str(MODELS_DIR / 'diffbot.urdf'))}"]
